include(GoogleTest)

add_library(pvn3d_test_support STATIC support/device_test.cpp support/compare.cpp
            support/rgb_reference.cpp
            support/point_reference.cpp support/golden.cpp
            support/network_golden.cpp support/real_depth_scene.cpp
            support/knn_reference.cpp)
target_link_libraries(pvn3d_test_support PUBLIC pvn3d_internal GTest::gtest)
# Where the committed test data and models are (not __FILE__: compiler caches rewrite it).
target_compile_definitions(pvn3d_test_support PUBLIC
                           PVN3D_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
pvn3d_warnings(pvn3d_test_support)

# The device the tests use, opened once before the conformance and slow tests (the ctest fixture
# vulkan_device): it prints the device and driver, and a PVN3D_DEVICE naming no device fails here,
# once, while the cases that need it are reported "not run" instead of failing one by one.
add_executable(pvn3d_device_check support/device_check.cpp)
target_link_libraries(pvn3d_device_check PRIVATE pvn3d_test_support)
pvn3d_warnings(pvn3d_device_check)
add_test(NAME device.check COMMAND pvn3d_device_check)
set_tests_properties(device.check PROPERTIES LABELS "conformance;slow" FIXTURES_SETUP vulkan_device
                     PASS_REGULAR_EXPRESSION "device check: OK"
                     FAIL_REGULAR_EXPRESSION "validation (error|warning)")

# One binary per label; every test runs in its own process (gtest_discover_tests), on the device
# pvn3d would choose (lavapipe in CI), with the validation layer on (tests/support).
function(pvn3d_test_binary target label)
  add_executable(${target} ${ARGN})
  target_link_libraries(${target} PRIVATE pvn3d_test_support GTest::gtest_main)
  pvn3d_warnings(${target})
  set(fixture "")
  if(NOT label STREQUAL "unit")
    set(fixture FIXTURES_REQUIRED vulkan_device)
  endif()
  gtest_discover_tests(${target} DISCOVERY_MODE PRE_TEST PROPERTIES LABELS ${label} ${fixture}
                       DISCOVERY_TIMEOUT 60)
endfunction()

file(GLOB unit_sources CONFIGURE_DEPENDS unit/*.cpp runtime/*.cpp)
pvn3d_test_binary(pvn3d_unit_tests unit ${unit_sources})
# The external-device test's own compute shader (the application's, not pvn3d's), as SPIR-V words.
set(copy_words_spv "${PROJECT_BINARY_DIR}/generated/tests/copy_words_spv.h")
add_custom_command(OUTPUT "${copy_words_spv}"
                   COMMAND ${PVN3D_GLSLANG} -V --target-env vulkan1.2 --quiet --vn kCopyWordsSpirv
                           -o "${copy_words_spv}" "${CMAKE_CURRENT_SOURCE_DIR}/shaders/copy_words.comp"
                   DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/shaders/copy_words.comp" VERBATIM)
target_sources(pvn3d_unit_tests PRIVATE "${copy_words_spv}")
# The charts of pvn3d eval --plot, drawn with OpenCV: the CLI's dependency, so not in the unit
# binary (which runs on machines without OpenCV).
if(PVN3D_BUILD_CLI)
  pvn3d_test_binary(pvn3d_plot_tests unit plots/plots_test.cpp ${PROJECT_SOURCE_DIR}/host/cli/plots.cpp
                    ${PROJECT_SOURCE_DIR}/host/cli/eval_plots.cpp
                    ${PROJECT_SOURCE_DIR}/host/cli/output_paths.cpp)
  target_link_libraries(pvn3d_plot_tests PRIVATE pvn3d_cli_options ${OpenCV_LIBS})
  target_include_directories(pvn3d_plot_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endif()
file(GLOB conformance_sources CONFIGURE_DEPENDS conformance/*.cpp)
pvn3d_test_binary(pvn3d_conformance_tests conformance ${conformance_sources})
file(GLOB slow_sources CONFIGURE_DEPENDS slow/*.cpp)
pvn3d_test_binary(pvn3d_slow_tests slow ${slow_sources})
# Golden data made at test time (tests/golden/*.sh make it and run this binary, which is not
# discovered: without the data its one test has nothing to compare).
add_executable(pvn3d_golden_network_test golden/golden_network_test.cpp)
target_link_libraries(pvn3d_golden_network_test PRIVATE pvn3d_test_support GTest::gtest_main)
pvn3d_warnings(pvn3d_golden_network_test)
add_test(NAME slow.network_full_vs_pytorch
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/golden/network_full_size.sh ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR} $<TARGET_FILE:pvn3d_golden_network_test>)
add_test(NAME tools.checkpoint_to_device
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/golden/checkpoint_to_device.sh ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR} $<TARGET_FILE:pvn3d_golden_network_test>)
set_tests_properties(tools.checkpoint_to_device PROPERTIES LABELS unit TIMEOUT 600
                     PASS_REGULAR_EXPRESSION "PASSED"
                     FAIL_REGULAR_EXPRESSION "FAILED|validation (error|warning)")
set_tests_properties(slow.network_full_vs_pytorch PROPERTIES LABELS slow TIMEOUT 1800)

# --- process tests: the tools run as a user runs them ---------------------------------------------
# pvn3d_process_test(<name> EXIT <0|nonzero|N> EXPECT <regex> [ENV <k=v>...] [NO_VALIDATION]
#                    [SETUP <fixture>] [REQUIRES <fixture>] [TIMEOUT <s>] COMMAND <command...>)
# One row per test. Every test runs in label unit with the validation layer on (NO_VALIDATION for
# the tests about a missing layer or driver), must print EXPECT and exit as EXIT says
# (tests/support/run_process_test.sh), and fails on any validation message or sanitizer report.
set(process_test_runner "${CMAKE_CURRENT_SOURCE_DIR}/support/run_process_test.sh")
set(process_test_fail
    "validation (error|warning)|LeakSanitizer|AddressSanitizer|runtime error:|run_process_test: unexpected exit status")
function(pvn3d_process_test name)
  cmake_parse_arguments(PARSE_ARGV 1 T "NO_VALIDATION" "EXIT;EXPECT;SETUP;REQUIRES;TIMEOUT"
                        "ENV;COMMAND")
  if(NOT DEFINED T_EXIT OR NOT DEFINED T_EXPECT OR NOT T_COMMAND)
    message(FATAL_ERROR "pvn3d_process_test(${name}): EXIT, EXPECT and COMMAND are required")
  endif()
  add_test(NAME ${name} COMMAND ${process_test_runner} ${T_EXIT} ${T_COMMAND})
  set(env ${T_ENV})
  if(NOT T_NO_VALIDATION)
    list(PREPEND env "PVN3D_VALIDATION=1")
  endif()
  set_tests_properties(${name} PROPERTIES LABELS unit PASS_REGULAR_EXPRESSION "${T_EXPECT}"
                       FAIL_REGULAR_EXPRESSION "${process_test_fail}")
  if(env)
    set_tests_properties(${name} PROPERTIES ENVIRONMENT "${env}")
  endif()
  if(T_SETUP)
    set_tests_properties(${name} PROPERTIES FIXTURES_SETUP ${T_SETUP})
  endif()
  if(T_REQUIRES)
    set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED ${T_REQUIRES})
  endif()
  if(T_TIMEOUT)
    set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT})
  endif()
endfunction()

set(data "${CMAKE_CURRENT_SOURCE_DIR}/data")
set(out "${CMAKE_CURRENT_BINARY_DIR}")
# One string, for the `sh -c` command lines.
set(tiny_frame "--rgb ${data}/frame_tiny/rgb.png --depth ${data}/frame_tiny/depth.png --camera ${data}/frame_tiny/camera.json")
set(tiny_frame_args --rgb ${data}/frame_tiny/rgb.png --depth ${data}/frame_tiny/depth.png --camera ${data}/frame_tiny/camera.json)
set(shipped_model "${PROJECT_SOURCE_DIR}/models/compact.pvn3d")
set(sample_scene "${PROJECT_SOURCE_DIR}/models/sample_scene")
set(mini "${out}/cli_mini_dataset")

if(PVN3D_BUILD_CLI)
  set(cli $<TARGET_FILE:pvn3d_cli>)
  # Devices and the self-check; no loader, no driver, no layer, an unknown device: the message
  # names what fixes it.
  pvn3d_process_test(cli.selfcheck EXIT 0 EXPECT "selfcheck PASSED" COMMAND ${cli} selfcheck)
  pvn3d_process_test(cli.devices EXIT 0 EXPECT "\\* [0-9]+: .*storage range"
                     COMMAND ${cli} devices)
  pvn3d_process_test(cli.devices_without_driver EXIT nonzero EXPECT "mesa-vulkan-drivers"
                     NO_VALIDATION
                     ENV "VK_ICD_FILENAMES=/nonexistent/icd.json" "VK_DRIVER_FILES=/nonexistent/icd.json"
                     COMMAND ${cli} devices)
  pvn3d_process_test(cli.devices_without_loader EXIT nonzero NO_VALIDATION
                     EXPECT "no Vulkan loader: could not open /nonexistent/libvulkan.so.1.*libvulkan1 and mesa-vulkan-drivers"
                     ENV "PVN3D_VULKAN_LOADER=/nonexistent/libvulkan.so.1"
                     COMMAND ${cli} devices)
  pvn3d_process_test(cli.unknown_device EXIT nonzero
                     EXPECT "PVN3D_DEVICE='no-such-gpu' matches no Vulkan device"
                     ENV "PVN3D_DEVICE=no-such-gpu" COMMAND ${cli} selfcheck)
  pvn3d_process_test(cli.validation_layer_missing EXIT nonzero NO_VALIDATION
                     EXPECT "VK_LAYER_KHRONOS_validation is not installed: install vulkan-validationlayers"
                     ENV "PVN3D_VALIDATION=1" "VK_LAYER_PATH=/nonexistent" COMMAND ${cli} selfcheck)

  # Model files written and read back.
  pvn3d_process_test(cli.model_info EXIT 0 EXPECT "config +tiny: image 64 x 48 \\(width x height\\), 512 points"
                     COMMAND sh -c "${cli} make-random-model --config tiny --out ${out}/cli_tiny.pvn3d && ${cli} info ${out}/cli_tiny.pvn3d")
  pvn3d_process_test(cli.info_missing_file EXIT nonzero
                     EXPECT "/nonexistent/model.pvn3d: cannot open"
                     COMMAND ${cli} info /nonexistent/model.pvn3d)

  # `pvn3d estimate` end to end on the committed frame with a tiny random-weight model.
  pvn3d_process_test(cli.estimate_tiny_frame EXIT 0
                     EXPECT "frame +2831 valid depth points.*wrote .*cli_poses.json.*wrote .*cli_overlay.png"
                     COMMAND sh -c "${cli} make-random-model --config tiny --classes 6 --out ${out}/cli_estimate.pvn3d && ${cli} estimate --model ${out}/cli_estimate.pvn3d ${tiny_frame} --out ${out}/cli_poses.json --overlay ${out}/cli_overlay.png")
  # A JPEG colour image (baseline and progressive, PIL-encoded from the sample scene) with the
  # shipped model: the Huffman-table guard of host/io/image_io.cpp must let real JPEGs through,
  # and every object of the scene is found (--keep-all: the JPEG's clamp is found at a confidence
  # just below the default 0.2).
  foreach(kind IN ITEMS "" "_progressive")
    pvn3d_process_test(cli.estimate_jpeg_rgb${kind} EXIT 0
                       EXPECT "box .*can .*mug .*clamp .*clamp_xl"
                       COMMAND ${cli} estimate --model ${shipped_model}
                               --rgb ${data}/jpeg/sample_scene_rgb${kind}.jpg
                               --depth ${sample_scene}/test/000000/depth/000000.png
                               --camera ${sample_scene}/camera.json --keep-all
                               --out ${out}/jpeg${kind}_poses.json)
  endforeach()
  # Bad inputs of estimate, each refused by name before any work.
  pvn3d_process_test(cli.estimate_8bit_depth EXIT nonzero EXPECT "rgb.png.*16-bit"
                     COMMAND ${cli} estimate --model /nonexistent.pvn3d --rgb ${data}/frame_tiny/rgb.png
                             --depth ${data}/frame_tiny/rgb.png --camera ${data}/frame_tiny/camera.json)
  pvn3d_process_test(cli.estimate_missing_file EXIT nonzero EXPECT "/nonexistent/rgb.png"
                     COMMAND ${cli} estimate --model /nonexistent.pvn3d --rgb /nonexistent/rgb.png
                             --depth /nonexistent/depth.png --camera /nonexistent/camera.json)
  pvn3d_process_test(cli.estimate_camera_size_mismatch EXIT nonzero
                     EXPECT "camera file is for 128 x 96 images, the RGB image is 64 x 48"
                     COMMAND sh -c "printf '{\"fx\": 100, \"fy\": 100, \"cx\": 64, \"cy\": 48, \"depth_scale\": 0.1, \"width\": 128, \"height\": 96}' > ${out}/camera_128x96.json && ${cli} estimate --model /nonexistent.pvn3d --rgb ${data}/frame_tiny/rgb.png --depth ${data}/frame_tiny/depth.png --camera ${out}/camera_128x96.json")

  # Evaluation on a small generated BOP dataset: the ground truth fed back as predictions must
  # score 100 in every column; a tiny random-weight model at the dataset's size runs the
  # evaluation of real predictions end to end (its scores mean nothing).
  pvn3d_process_test(cli.synth_mini EXIT 0 SETUP mini_dataset EXPECT "wrote 4 frames in 2 scene"
                     COMMAND ${cli} synth --out ${mini} --frames 4 --frames-per-scene 2 --width 128
                             --height 96 --seed 3 --threads 2 --overwrite)
  # Video sequences (pvn3d synth --sequence): BOP scenes of consecutive frames.
  pvn3d_process_test(cli.synth_sequence EXIT 0 EXPECT "wrote 6 frames in 2 scene.*sequence.*moving_object\": true"
                     COMMAND sh -c "${cli} synth --out ${out}/synth_sequence --frames 6 --frames-per-scene 3 --width 64 --height 48 --sequence --moving-object --occlusion-start 1 --occlusion-frames 1 --threads 2 --overwrite && cat ${out}/synth_sequence/dataset_info.json")
  pvn3d_process_test(cli.synth_moving_object_needs_sequence EXIT 2
                     EXPECT "--moving-object: --moving-object and --occlusion-\\* need --sequence"
                     COMMAND ${cli} synth --out ${out}/never --moving-object)
  # pvn3d track: the shipped model detects, the tracker follows, evaluated as eval evaluates.
  pvn3d_process_test(cli.track_sequence EXIT 0
                     EXPECT "\nALL +[1-9][0-9]* .*tracking: 12 frames, [1-9][0-9]* detections .*tracking losses.*per frame [0-9.]+ ms mean"
                     COMMAND sh -c "${cli} synth --out ${out}/track_sequence --frames 12 --frames-per-scene 6 --width 160 --height 120 --sequence --moving-object --occlusion-frames 0 --seed 9 --threads 2 --overwrite > /dev/null && ${cli} track --model ${shipped_model} --dataset ${out}/track_sequence --redetect-every 4 --out ${out}/track_sequence/track.json")
  pvn3d_process_test(cli.track_keep_better EXIT 0
                     EXPECT "tracking: 6 frames, [1-9][0-9]* detections .*seed mode: keep better"
                     COMMAND sh -c "${cli} synth --out ${out}/track_keep_better --frames 6 --frames-per-scene 6 --width 160 --height 120 --sequence --moving-object --occlusion-frames 0 --seed 10 --threads 2 --overwrite > /dev/null && ${cli} track --model ${shipped_model} --dataset ${out}/track_keep_better --redetect-every 2 --keep-better --out ${out}/track_keep_better/track.json && grep -o 'seed_mode.: .keep better' ${out}/track_keep_better/track.json | sed 's/.*: ./seed mode: /'")
  pvn3d_process_test(cli.track_frame_of_another_size EXIT nonzero
                     EXPECT "64 x 48 but the tracker takes 160 x 120"
                     COMMAND sh -c "${cli} synth --out ${out}/track_small --frames 2 --frames-per-scene 2 --width 64 --height 48 --sequence --seed 9 --threads 2 --overwrite > /dev/null && ${cli} track --model ${shipped_model} --dataset ${out}/track_small --out ${out}/track_small/track.json")
  pvn3d_process_test(cli.track_model_missing EXIT nonzero EXPECT "missing.pvn3d: cannot open"
                     COMMAND ${cli} track --model missing.pvn3d --dataset ${sample_scene} --out ${out}/track_missing.json)
  pvn3d_process_test(cli.track_needs_a_model EXIT 2 EXPECT "pvn3d track: --model: required, not given"
                     COMMAND ${cli} track --dataset ${sample_scene})
  pvn3d_process_test(cli.eval_gt EXIT 0 REQUIRES mini_dataset
                     EXPECT "\nALL +[1-9][0-9]* +100.00 +100.00 +100.00 +100.00 +100.00 +100.00 +100.00\n"
                     COMMAND ${cli} eval --dataset ${mini} --predictor gt --out ${mini}/results.json)
  # --plot: four PNGs (the accuracy curves, the confidence histograms, the occlusion bins), and
  # the occlusion table; a --plot that is a file or whose parent is missing fails before any frame.
  pvn3d_process_test(cli.eval_plot_writes_pngs EXIT 0 REQUIRES mini_dataset
                     EXPECT "by occlusion .*\n  0-10 % .*and the plots in .*cli_plots.*png ok: 4 files of 800x560"
                     COMMAND sh -c "rm -rf ${out}/cli_plots && ${cli} eval --dataset ${mini} --predictor gt --out ${mini}/plot_results.json --plot ${out}/cli_plots && /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/support/check_png.py 800 560 ${out}/cli_plots/adds_accuracy.png ${out}/cli_plots/add_s_accuracy.png ${out}/cli_plots/confidence.png ${out}/cli_plots/occlusion.png")
  pvn3d_process_test(cli.eval_merge_plot_writes_pngs EXIT 0 REQUIRES mini_dataset
                     EXPECT "by occlusion .*and the plots in .*cli_merge_plots.*png ok: 4 files of 800x560"
                     COMMAND sh -c "rm -rf ${out}/cli_merge_plots && for i in 0 1; do ${cli} eval --dataset ${mini} --predictor gt --shard $i/2 --out ${out}/merge_plot_part$i.json > /dev/null || exit 1; done && ${cli} eval-merge ${out}/merge_plot_part0.json ${out}/merge_plot_part1.json --out ${out}/merge_plot.json --plot ${out}/cli_merge_plots && /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/support/check_png.py 800 560 ${out}/cli_merge_plots/adds_accuracy.png ${out}/cli_merge_plots/add_s_accuracy.png ${out}/cli_merge_plots/confidence.png ${out}/cli_merge_plots/occlusion.png")
  pvn3d_process_test(cli.eval_plot_dir_is_a_file EXIT 1 REQUIRES mini_dataset
                     EXPECT "rgb.png: is not a folder \\(--plot"
                     COMMAND ${cli} eval --dataset ${mini} --predictor gt --out ${out}/plot_file.json --plot ${data}/frame_tiny/rgb.png)
  set_property(TEST cli.eval_plot_dir_is_a_file APPEND PROPERTY FAIL_REGULAR_EXPRESSION "eval: .* frames")
  pvn3d_process_test(cli.eval_plot_dir_in_a_missing_folder EXIT 1 REQUIRES mini_dataset
                     EXPECT "nodir/figs: cannot make the folder \\(--plot\\): No such file"
                     COMMAND ${cli} eval --dataset ${mini} --predictor gt --out ${out}/plot_nodir.json --plot ${out}/nodir/figs)
  set_property(TEST cli.eval_plot_dir_in_a_missing_folder APPEND PROPERTY FAIL_REGULAR_EXPRESSION "eval: .* frames")
  # --gt-masks: a random-weight model's segmentation collapses onto few classes; voting within the
  # dataset's masks gives every instance a pose. Without masks, or without a model: the reason.
  pvn3d_process_test(cli.eval_gt_masks_give_every_instance_its_points EXIT 0 REQUIRES mini_dataset
                     EXPECT "predictor pvn3d:.* \\(ground-truth masks\\).*gt masks: every instance has a pose, [1-9][0-9]* of them only with the masks"
                     COMMAND sh -c "${cli} make-random-model --classes 6 --size 128x96 --out ${out}/gt_masks_random.pvn3d > /dev/null && ${cli} eval --dataset ${mini} --model ${out}/gt_masks_random.pvn3d --no-bop19 --out ${out}/gt_masks_predicted.json > /dev/null && ${cli} eval --dataset ${mini} --model ${out}/gt_masks_random.pvn3d --no-bop19 --gt-masks --out ${out}/gt_masks.json && /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/support/compare_gt_masks.py ${out}/gt_masks_predicted.json ${out}/gt_masks.json")
  pvn3d_process_test(cli.eval_gt_masks_without_mask_folder EXIT 1 REQUIRES mini_dataset
                     EXPECT "no_masks/test/000000/mask_visib: missing: --gt-masks votes within the instance masks there"
                     COMMAND sh -c "rm -rf ${out}/no_masks && cp -r ${mini} ${out}/no_masks && rm -rf ${out}/no_masks/test/*/mask_visib && ${cli} make-random-model --classes 6 --size 128x96 --out ${out}/no_masks/random.pvn3d > /dev/null && ${cli} eval --dataset ${out}/no_masks --model ${out}/no_masks/random.pvn3d --no-bop19 --gt-masks --out ${out}/no_masks/results.json")
  pvn3d_process_test(cli.eval_gt_masks_needs_model EXIT 2 REQUIRES mini_dataset
                     EXPECT "pvn3d eval: --gt-masks: needs --model"
                     COMMAND ${cli} eval --dataset ${mini} --predictor gt --gt-masks)
  pvn3d_process_test(cli.eval_model_missing EXIT nonzero REQUIRES mini_dataset
                     EXPECT "missing.pvn3d: cannot open"
                     COMMAND ${cli} eval --dataset ${mini} --model missing.pvn3d)
  pvn3d_process_test(cli.eval_random_model EXIT 0 REQUIRES mini_dataset EXPECT "\nALL +[1-9]"
                     COMMAND sh -c "${cli} make-random-model --classes 6 --size 128x96 --out ${mini}/random.pvn3d && ${cli} eval --dataset ${mini} --model ${mini}/random.pvn3d --out ${mini}/random_results.json")
  pvn3d_process_test(cli.eval_icp_needs_model EXIT nonzero REQUIRES mini_dataset
                     EXPECT "pvn3d eval: --icp: needs --model"
                     COMMAND ${cli} eval --dataset ${mini} --predictor gt --icp)
  # The shipped model on the shipped scene with ICP, as scripts/example.sh runs it without:
  # every object matched (5 instances), the confusion report printed.
  pvn3d_process_test(cli.eval_shipped_model_icp EXIT 0 EXPECT "\nALL +5 .*confusions .*: none"
                     COMMAND ${cli} eval --dataset ${sample_scene} --model ${shipped_model} --icp
                             --out ${out}/shipped_icp.json)
  # BOP results files and shards: any method's CSV scored with the same tables (--predictions);
  # the dataset split over 3 processes (--shard I/3) and merged gives one process's results.json
  # and CSV byte for byte; bad inputs are named; the CSV score is a confidence, not the inlier
  # ratio (every row 0 < score < 1 and no two alike on the shipped scene).
  set(shards "${out}/cli_shards")
  pvn3d_process_test(cli.eval_shards_merge_equal_one_process EXIT 0 REQUIRES mini_dataset
                     EXPECT "merged equals one process"
                     COMMAND sh -c "rm -rf ${shards} && mkdir -p ${shards}/one ${shards}/three && ${cli} eval --dataset ${mini} --predictor gt --out ${shards}/gt.json --csv ${shards}/gt.csv > /dev/null && cd ${shards}/one && ${cli} eval --dataset ${mini} --predictions ../gt.csv --out results.json > /dev/null && cd ${shards}/three && for i in 0 1 2; do ${cli} eval --dataset ${mini} --predictions ../gt.csv --shard $i/3 --out part$i.json > /dev/null || exit 1; done && ${cli} eval-merge part2.json part0.json part1.json --out results.json > /dev/null && cmp ../one/results.json results.json && cmp ../one/pvn3dvk_climinidataset-test.csv pvn3dvk_climinidataset-test.csv && echo 'merged equals one process'")
  pvn3d_process_test(cli.eval_predictions_bad_line EXIT nonzero REQUIRES mini_dataset
                     EXPECT "bad.csv line 2: R has 8 numbers, expected 9"
                     COMMAND sh -c "printf 'scene_id,im_id,obj_id,score,R,t,time\\n0,0,1,0.5,1 0 0 0 1 0 0 0,0 0 800,1\\n' > ${out}/bad.csv && ${cli} eval --dataset ${mini} --predictions ${out}/bad.csv --out ${out}/bad.json")
  pvn3d_process_test(cli.eval_shard_out_of_range EXIT nonzero REQUIRES mini_dataset
                     EXPECT "--shard 3/3: need 0 <= I < N"
                     COMMAND ${cli} eval --dataset ${mini} --predictor gt --shard 3/3)
  pvn3d_process_test(cli.eval_merge_missing_shard EXIT nonzero REQUIRES mini_dataset
                     EXPECT "shard\\(s\\) 1 of 2 missing"
                     COMMAND sh -c "${cli} eval --dataset ${mini} --predictor gt --shard 0/2 --out ${out}/only_part0.json > /dev/null && ${cli} eval-merge ${out}/only_part0.json --out ${out}/merged_missing.json")
  pvn3d_process_test(cli.eval_scores_are_confidences EXIT 0
                     EXPECT "scores: 5 rows, 5 in \\(0, 1\\), 5 distinct"
                     COMMAND sh -c "mkdir -p ${out}/confidence && ${cli} eval --dataset ${sample_scene} --model ${shipped_model} --out ${out}/confidence/results.json --csv ${out}/confidence/scores.csv > /dev/null && awk -F, 'NR > 1 { n++; if ($4 > 0 && $4 < 1) ok++; if (!($4 in seen)) d++; seen[$4] = 1 } END { printf \"scores: %d rows, %d in (0, 1), %d distinct\\n\", n, ok, d }' ${out}/confidence/scores.csv")
  # The pose confidence: estimate prints it with the fit residual; eval's confidence table at the
  # default threshold (0.2) keeps all 5 poses of the shipped scene (3 right; the clamps, at 2.3 and
  # 2.4 cm, count as neither right nor wrong, so precision is 60 %); frames without objects
  # (pvn3d synth seeds no fitting used) have nothing reported at the default threshold: 20 flat
  # walls none, 33 empty tables at most the 1 pose measured (bench/RESULTS.md).
  pvn3d_process_test(cli.estimate_prints_confidence EXIT 0
                     EXPECT "can +#0 +t = .* m +confidence 0\\.[0-9]+ +fit_rmse [0-9.]+ mm +\\(surface"
                     COMMAND ${cli} estimate --model ${shipped_model}
                             --rgb ${sample_scene}/test/000000/rgb/000000.png
                             --depth ${sample_scene}/test/000000/depth/000000.png
                             --camera ${sample_scene}/camera.json --keep-all)
  # fp16 features (--precision): every object of the scene again; a precision that is not one is
  # refused by name.
  pvn3d_process_test(cli.estimate_fp16 EXIT 0
                     EXPECT "box .*can .*mug .*clamp .*clamp_xl"
                     COMMAND ${cli} estimate --model ${shipped_model} --precision fp16
                             --rgb ${sample_scene}/test/000000/rgb/000000.png
                             --depth ${sample_scene}/test/000000/depth/000000.png
                             --camera ${sample_scene}/camera.json --keep-all)
  pvn3d_process_test(cli.estimate_bad_precision EXIT 2
                     EXPECT "--precision: expected auto, fp32 or fp16, got 'bf16'"
                     COMMAND ${cli} estimate --model ${shipped_model} --precision bf16
                             --rgb ${sample_scene}/test/000000/rgb/000000.png
                             --depth ${sample_scene}/test/000000/depth/000000.png
                             --camera ${sample_scene}/camera.json)
  pvn3d_process_test(cli.eval_confidence_table EXIT 0
                     EXPECT "confidence at threshold 0\\.20 .*\n  ALL +5 +3 +0 +100\\.0 +60\\.0 +100\\.0"
                     COMMAND ${cli} eval --dataset ${sample_scene} --model ${shipped_model}
                             --no-bop19 --out ${out}/confidence_table.json)
  pvn3d_process_test(cli.empty_walls_report_no_pose EXIT 0 TIMEOUT 300
                     EXPECT "\n  ALL +0 +0 +0 "
                     COMMAND sh -c "${cli} synth --out ${out}/empty_walls --frames 20 --seed 107 --width 160 --height 120 --min-objects 0 --max-objects 0 --min-elevation 89 --max-elevation 89 --overwrite > /dev/null 2>&1 && ${cli} eval --dataset ${out}/empty_walls --model ${shipped_model} --no-bop19 --min-confidence 0.2 --out ${out}/empty_walls/results.json")
  pvn3d_process_test(cli.empty_tables_report_at_most_one_pose EXIT 0 TIMEOUT 300
                     EXPECT "\n  ALL +[01] +0 +[01] "
                     COMMAND sh -c "${cli} synth --out ${out}/empty_tables --frames 33 --seed 108 --width 160 --height 120 --min-objects 0 --max-objects 0 --overwrite > /dev/null 2>&1 && ${cli} eval --dataset ${out}/empty_tables --model ${shipped_model} --no-bop19 --min-confidence 0.2 --out ${out}/empty_tables/results.json")
  # The box is 100 x 60 x 150 mm: radius = half the diagonal = 0.095 m, diameter 0.19 m.
  pvn3d_process_test(cli.object_info EXIT 0 REQUIRES mini_dataset
                     EXPECT "\"radius\": 0\\.09(5|49999)"
                     COMMAND ${cli} object-info ${mini}/models/obj_000001.ply)
  # The command line (CLI11, host/cli/cli_options.h): every command prints its own usage with
  # --help (exit 0); an option error names the option and what is wrong, points at --help and
  # exits 2.
  pvn3d_process_test(cli.synth_unknown_option EXIT 2
                     EXPECT "pvn3d synth: --framez: unknown option \\(see 'pvn3d synth --help'\\)"
                     COMMAND ${cli} synth --out ${mini}/x --framez 3)
  pvn3d_process_test(cli.help_lists_commands_and_exit_statuses EXIT 0
                     EXPECT "estimate .*eval .*exit status.*\n  2  a bad command line.*\n  3  estimate only"
                     COMMAND ${cli} help)
  foreach(command IN ITEMS devices selfcheck estimate info make-random-model synth eval track object-info)
    pvn3d_process_test(cli.help_${command} EXIT 0 EXPECT "Usage: pvn3d ${command} .*exit status: 0 done"
                       COMMAND ${cli} ${command} --help)
  endforeach()
  pvn3d_process_test(cli.help_of_a_command EXIT 0 EXPECT "Usage: pvn3d estimate .*--icp-models DIR"
                     COMMAND ${cli} help estimate)
  pvn3d_process_test(cli.unknown_command EXIT 2 EXPECT "pvn3d: 'estimat': unknown command"
                     COMMAND ${cli} estimat)
  pvn3d_process_test(cli.option_value_out_of_range EXIT 2
                     EXPECT "pvn3d estimate: --points: expected an integer in \\[0, 49152\\], got '2000000'"
                     COMMAND ${cli} estimate --model m --rgb r --depth d --camera c --points 2000000)
  pvn3d_process_test(cli.option_not_a_number EXIT 2
                     EXPECT "pvn3d estimate: --depth-scale: expected a positive number, got 'abc'"
                     COMMAND ${cli} estimate --model m --rgb r --depth d --camera c --depth-scale abc)
  pvn3d_process_test(cli.option_needs_a_value EXIT 2 EXPECT "pvn3d eval: --dataset: needs a value"
                     COMMAND ${cli} eval --dataset)
  pvn3d_process_test(cli.option_required EXIT 2
                     EXPECT "pvn3d make-random-model: --out: required, not given"
                     COMMAND ${cli} make-random-model --config tiny)
  pvn3d_process_test(cli.option_not_a_choice EXIT 2
                     EXPECT "pvn3d estimate: --mean-shift: expected auto, official or densest, got 'fast'"
                     COMMAND ${cli} estimate --model m --rgb r --depth d --camera c --mean-shift fast)
  # Untrusted inputs and outputs of estimate, info, eval and run-model (docs/inputs.md): each bad
  # one refused by name, before the work it would spoil. The malformed files are made at test
  # time from the committed tiny frame and golden model (tests/support/make_bad_inputs.py).
  set(bad "${out}/bad_inputs")
  set(golden_model "${data}/golden_tiny/model.pvn3d")
  set(frame "${data}/frame_tiny")
  pvn3d_process_test(cli.make_bad_inputs EXIT 0 SETUP bad_inputs EXPECT "make_bad_inputs: wrote"
                     COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/support/make_bad_inputs.py
                             ${data} ${bad})
  # Sizes: a model claiming 65536 x 65536 is refused when read; an image bigger than an estimator
  # takes is refused from its header (this one has no pixel data to decode).
  pvn3d_process_test(cli.model_claiming_a_huge_image EXIT 1 REQUIRES bad_inputs TIMEOUT 30
                     EXPECT "model_65536.pvn3d: network config: image 65536 x 65536 \\(width x height\\) must be 1 to 4096 pixels per side"
                     COMMAND ${cli} info ${bad}/model_65536.pvn3d)
  pvn3d_process_test(cli.estimate_image_bigger_than_the_model EXIT 1 REQUIRES bad_inputs TIMEOUT 60
                     EXPECT "rgb_16384.png: the image is 16384 x 16384 = 268435456 pixels, more than the 2764800 an estimator takes"
                     COMMAND ${cli} estimate --model ${golden_model} --rgb ${bad}/rgb_16384.png
                             --depth ${bad}/depth_16384.png --camera ${bad}/camera_16384.json)
  pvn3d_process_test(cli.estimate_depth_with_a_flipped_byte EXIT 1 REQUIRES bad_inputs
                     EXPECT "depth_flipped.png: corrupt PNG: chunk 'IDAT' at byte [0-9]+ fails its CRC check"
                     COMMAND ${cli} estimate --model ${golden_model} --rgb ${frame}/rgb.png
                             --depth ${bad}/depth_flipped.png --camera ${frame}/camera.json)
  # Silent conversions: a depth image or a grey one as --rgb; absurd intrinsics and depth scales
  # (refused before the model is read: the model named here does not exist).
  pvn3d_process_test(cli.estimate_depth_given_as_rgb EXIT 1
                     EXPECT "depth.png: 16-bit greyscale PNG \\(a depth image\\?\\): the colour input needs an 8-bit RGB image"
                     COMMAND ${cli} estimate --model /nonexistent.pvn3d --rgb ${frame}/depth.png
                             --depth ${frame}/depth.png --camera ${frame}/camera.json)
  pvn3d_process_test(cli.estimate_grey_rgb EXIT 1 REQUIRES bad_inputs
                     EXPECT "grey.png: 8-bit greyscale PNG: the colour input needs an RGB image \\(3 channels\\), not grey"
                     COMMAND ${cli} estimate --model /nonexistent.pvn3d --rgb ${bad}/grey.png
                             --depth ${frame}/depth.png --camera ${frame}/camera.json)
  set(camera_rows "fx\;fx = 1e-30 pixels is implausible for a 64 x 48 image"
                  "cx\;cx = 1e\\+30 is far outside the image"
                  "depth_scale\;'depth_scale' = 1e-300 millimetres per depth unit is implausible"
                  "width_only\;'width' without 'height': give both or neither")
  foreach(row IN LISTS camera_rows)
    list(GET row 0 name)
    list(GET row 1 expect)
    pvn3d_process_test(cli.estimate_camera_${name} EXIT 1 REQUIRES bad_inputs
                       EXPECT "camera_${name}.json: ${expect}"
                       COMMAND ${cli} estimate --model /nonexistent.pvn3d --rgb ${frame}/rgb.png
                               --depth ${frame}/depth.png --camera ${bad}/camera_${name}.json)
  endforeach()
  pvn3d_process_test(cli.estimate_depth_scale_option EXIT 2
                     EXPECT "--depth-scale: expected 1 to 1000000 raw depth units per metre"
                     COMMAND ${cli} estimate --model /nonexistent.pvn3d --rgb ${frame}/rgb.png
                             --depth ${frame}/depth.png --camera ${frame}/camera.json
                             --depth-scale 1e-30)
  pvn3d_process_test(cli.model_with_a_far_keypoint EXIT 1 REQUIRES bad_inputs
                     EXPECT "keypoint 0 lies 1e\\+30 m from the centre"
                     COMMAND ${cli} info ${bad}/model_keypoint.pvn3d)
  pvn3d_process_test(cli.model_with_a_newline_in_a_name EXIT 1 REQUIRES bad_inputs
                     EXPECT "classes\\[1\\] \"evil\\\\x0Aname\" holds a control character \\(U\\+000A\\)"
                     COMMAND ${cli} info ${bad}/model_name.pvn3d)
  # Only regular files are read: a FIFO, a directory, a device.
  pvn3d_process_test(cli.estimate_fifo_rgb EXIT 1 TIMEOUT 30
                     EXPECT "cli_fifo: is a FIFO \\(named pipe\\), not a regular file"
                     COMMAND sh -c "rm -f ${out}/cli_fifo && mkfifo ${out}/cli_fifo && ${cli} estimate --model ${golden_model} --rgb ${out}/cli_fifo --depth ${frame}/depth.png --camera ${frame}/camera.json")
  pvn3d_process_test(cli.info_directory EXIT 1 EXPECT "${data}: is a directory, not a file"
                     COMMAND ${cli} info ${data})
  pvn3d_process_test(cli.info_dev_zero EXIT 1
                     EXPECT "/dev/zero: is a character device, not a regular file"
                     COMMAND ${cli} info /dev/zero)
  # Outputs are checked before the work and never left half-written.
  pvn3d_process_test(cli.estimate_same_output_twice EXIT 2
                     EXPECT "--overlay: '${out}/./cli_same.png' names the same file as --out"
                     COMMAND ${cli} estimate --model ${golden_model} ${tiny_frame_args}
                             --out ${out}/cli_same.png --overlay ${out}/./cli_same.png)
  pvn3d_process_test(cli.estimate_output_over_an_input EXIT 2
                     EXPECT "--out: '${frame}/rgb.png' names the input file of --rgb"
                     COMMAND ${cli} estimate --model ${golden_model} ${tiny_frame_args}
                             --out ${frame}/rgb.png)
  pvn3d_process_test(cli.estimate_overlay_without_extension EXIT 2
                     EXPECT "--overlay: '${out}/cli_ov': no extension; name a .png or .jpg file"
                     COMMAND ${cli} estimate --model ${golden_model} ${tiny_frame_args}
                             --overlay ${out}/cli_ov)
  pvn3d_process_test(cli.estimate_overlay_in_a_missing_folder EXIT 1
                     EXPECT "nodir/ov.png: its folder .*nodir does not exist \\(--overlay\\).*no-partial-output"
                     COMMAND sh -c "rm -f ${out}/cli_partial.json; ${cli} estimate --model ${golden_model} ${tiny_frame} --out ${out}/cli_partial.json --overlay ${out}/nodir/ov.png; s=$?; test ! -e ${out}/cli_partial.json && echo no-partial-output; exit $s")
  pvn3d_process_test(cli.eval_out_in_a_missing_folder EXIT 1 REQUIRES mini_dataset
                     EXPECT "nodir/results.json: its folder .*nodir does not exist \\(--out\\)"
                     COMMAND ${cli} eval --dataset ${mini} --predictor gt --out ${mini}/nodir/results.json)
  set_property(TEST cli.eval_out_in_a_missing_folder APPEND PROPERTY FAIL_REGULAR_EXPRESSION "eval: .* frames")
  # An unusable frame exits 3 and still writes its poses file, saying why.
  pvn3d_process_test(cli.estimate_unusable_frame_exits_3 EXIT 3 REQUIRES bad_inputs
                     EXPECT "not usable, .*wrote .*cli_unusable.json.*\"usable\": false"
                     COMMAND sh -c "${cli} estimate --model ${golden_model} --rgb ${frame}/rgb.png --depth ${bad}/depth_zero.png --camera ${frame}/camera.json --out ${out}/cli_unusable.json; s=$?; cat ${out}/cli_unusable.json; exit $s")
  # Messages that name the input and the problem.
  pvn3d_process_test(cli.unknown_device_index EXIT nonzero
                     EXPECT "PVN3D_DEVICE='99999999999999999999' matches no Vulkan device \\(an index is 0 to"
                     ENV "PVN3D_DEVICE=99999999999999999999" COMMAND ${cli} selfcheck)
  pvn3d_process_test(cli.estimate_unknown_device_option EXIT 1
                     EXPECT "--device='no-such-gpu' matches no Vulkan device"
                     COMMAND ${cli} estimate --model /nonexistent.pvn3d ${tiny_frame_args} --device no-such-gpu)
  pvn3d_process_test(cli.estimate_missing_icp_models EXIT 1
                     EXPECT "/nonexistent/models: cannot open a folder of ICP models \\(--icp-models\\)"
                     COMMAND ${cli} estimate --model /nonexistent.pvn3d ${tiny_frame_args} --icp-models /nonexistent/models)
  pvn3d_process_test(cli.estimate_points_beyond_the_limit EXIT 2
                     EXPECT "--points: expected an integer in \\[0, 49152\\], got '1048576'"
                     COMMAND ${cli} estimate --model m --rgb r --depth d --camera c --points 1048576)
  pvn3d_process_test(cli.estimate_help_says_the_points_limit EXIT 0
                     EXPECT "at most 49152, 30000 with normals on the sampled points"
                     COMMAND ${cli} estimate --help)
  # run-model: the network alone on the golden inputs, compared by the command itself with the
  # PyTorch reference's outputs stored beside them (tools/tests/test_run_model.py runs PVN3D's
  # layout against a live PyTorch forward).
  pvn3d_process_test(cli.run_model_golden EXIT 0
                     EXPECT "512 points, channel-major.*compare +seg .*PASS.*compare +kp .*PASS.*compare +ctr .*PASS.*wrote .*run_model_out.safetensors"
                     COMMAND ${cli} run-model --model ${golden_model} --inputs ${data}/golden_tiny/io.safetensors
                             --out ${out}/run_model_out.safetensors)
  pvn3d_process_test(cli.run_model_bad_inputs EXIT 1
                     EXPECT "model.pvn3d: no tensor 'cloud' \\(inputs are rgb, cloud, choose"
                     COMMAND ${cli} run-model --model ${golden_model} --inputs ${golden_model}
                             --out ${out}/run_model_bad.safetensors)

  # Integers are decimal: CLI11 alone would read 010 as octal 8.
  pvn3d_process_test(cli.integers_are_decimal EXIT 0 EXPECT "classes +10 \\(with background\\)"
                     COMMAND sh -c "${cli} make-random-model --classes 010 --out ${out}/cli_decimal.pvn3d && ${cli} info ${out}/cli_decimal.pvn3d")
endif()

if(PVN3D_BUILD_BENCH)
  # Every bench tool on small shapes; each checks its results against the CPU references first.
  set(ops $<TARGET_FILE:pvn3d-bench-ops>)
  set(bench_wrong "wrong|differ|non-finite|NaN")
  set(bench_rows
      "gemm\;${ops} gemm --m 17 --k 33 --n 101 --reps 1\;GFLOP/s"
      "gemm_tiled\;${ops} gemm --m 17 --k 33 --n 101 --reps 1 --variant tiled\;GFLOP/s"
      "conv2d\;${ops} conv2d --cin 5 --cout 9 --h 11 --w 13 --reps 1\;GFLOP/s"
      "conv2d_direct\;${ops} conv2d --cin 5 --cout 9 --h 11 --w 13 --k 7 --stride 2 --pad 3 --algorithm direct --reps 1\;GFLOP/s"
      "rgb\;$<TARGET_FILE:pvn3d-bench-rgb> --config tiny --reps 1\;effective GFLOP/s"
      "pose_mean_shift\;$<TARGET_FILE:pvn3d-bench-pose> mean_shift --n 300 --groups 3 --reps 1\;check "
      "pose_post\;$<TARGET_FILE:pvn3d-bench-pose> post --n 1500 --objects 2 --classes 4 --reps 1 --densest\;check "
      "pose_pre\;$<TARGET_FILE:pvn3d-bench-pose> pre --height 48 --width 64 --n 512 --reps 1\;check ")
  foreach(row IN LISTS bench_rows)
    list(GET row 0 name)
    list(GET row 1 command)
    list(GET row 2 expect)
    separate_arguments(command)
    pvn3d_process_test(bench.${name}_smoke EXIT 0 EXPECT "${expect}" COMMAND ${command})
    set_property(TEST bench.${name}_smoke APPEND PROPERTY FAIL_REGULAR_EXPRESSION "${bench_wrong}")
  endforeach()
  set(points $<TARGET_FILE:pvn3d-bench-points>)
  set(points_rows
      "fps_loop\;fps --n 1000 --npoint 100 --variant loop --reps 1"
      "fps_auto\;fps --n 1000 --npoint 100 --reps 1"
      "fps_step\;fps --n 1000 --npoint 50 --variant step --reps 1"
      "fps_subgroup\;fps --n 1000 --npoint 100 --variant subgroup --reps 1"
      "ball_query\;ball_query --n 1000 --npoint 100 --reps 1"
      "ball_query_invocation\;ball_query --n 1000 --npoint 100 --reps 1 --ball-variant invocation --separate"
      "scaling\;scaling --ns 500,1000 --npoint 64 --reps 1"
      "heads\;heads --n 256 --config tiny --reps 1"
      "heads_broadcast\;heads --n 256 --config tiny --global broadcast --reps 1"
      "branch\;branch --n 512 --config tiny --reps 1")
  foreach(row IN LISTS points_rows)
    list(GET row 0 name)
    list(GET row 1 args)
    separate_arguments(args)
    pvn3d_process_test(bench.points_${name}_smoke EXIT 0 EXPECT "check " COMMAND ${points} ${args})
    set_property(TEST bench.points_${name}_smoke APPEND PROPERTY FAIL_REGULAR_EXPRESSION "${bench_wrong}")
  endforeach()
  # PVN3D_FPS reaches the FPS op (ContextOptions::from_environment): step runs one dispatch per
  # pick (the single-workgroup variants 1 here), and a bad value is named.
  pvn3d_process_test(bench.points_fps_env_forces_step EXIT 0 EXPECT "npoint=10 .* 10 dispatches"
                     ENV "PVN3D_FPS=step" COMMAND ${points} fps --n 100 --npoint 10 --reps 1)
  pvn3d_process_test(bench.points_fps_env_variant_checked EXIT 1
                     EXPECT "unknown FPS variant 'warp' \\(use auto, loop, step or subgroup\\)"
                     ENV "PVN3D_FPS=warp" COMMAND ${points} fps --n 100 --npoint 10 --reps 1)
  # pvn3d-bench end to end: tiny configuration, 3 frames, the JSON report written.
  pvn3d_process_test(bench.network_smoke EXIT 0
                     EXPECT "FPS +[0-9.]+ \\(median [0-9.]+ ms per frame.*over 3 frames.*top 15 of [0-9]+ nodes.*GFLOP/s.*json-ok"
                     COMMAND sh -c "$<TARGET_FILE:pvn3d-bench> --config tiny --frames 3 --warmup 1 --json ${out}/bench_smoke.json && grep -q '\"fps_median\"' ${out}/bench_smoke.json && echo json-ok")
  set_property(TEST bench.network_smoke APPEND PROPERTY FAIL_REGULAR_EXPRESSION "nan|inf ms")
  # pvn3d-bench --first-pose: four child starts (cold and warm caches, warm-up on and off), JSON.
  pvn3d_process_test(bench.first_pose_smoke EXIT 0 TIMEOUT 600
                     EXPECT "time to first pose on .*cold +on .*warm +on .*cold +off .*warm +off .*json-ok"
                     COMMAND sh -c "$<TARGET_FILE:pvn3d-bench> --config tiny --first-pose --frames 1 --json ${out}/first_pose.json && grep -q '\"first_pose_ms\"' ${out}/first_pose.json && echo json-ok")
  set_property(TEST bench.first_pose_smoke APPEND PROPERTY FAIL_REGULAR_EXPRESSION "nan|inf ms")
  # Every bench tool and mode prints its own usage; option errors read as pvn3d's and exit 2.
  set(help_rows
      "ops\;$<TARGET_FILE:pvn3d-bench-ops>\;gemm"
      "ops_gemm\;$<TARGET_FILE:pvn3d-bench-ops> gemm\;--variant"
      "ops_conv2d\;$<TARGET_FILE:pvn3d-bench-ops> conv2d\;--algorithm"
      "points\;${points}\;ball_query"
      "points_fps\;${points} fps\;--npoint"
      "points_ball_query\;${points} ball_query\;--ball-variant"
      "points_scaling\;${points} scaling\;--ns"
      "points_heads\;${points} heads\;--global"
      "points_branch\;${points} branch\;--config"
      "pose\;$<TARGET_FILE:pvn3d-bench-pose>\;mean_shift"
      "pose_mean_shift\;$<TARGET_FILE:pvn3d-bench-pose> mean_shift\;--iterations"
      "pose_post\;$<TARGET_FILE:pvn3d-bench-pose> post\;--objects"
      "pose_pre\;$<TARGET_FILE:pvn3d-bench-pose> pre\;--sampled"
      "rgb\;$<TARGET_FILE:pvn3d-bench-rgb>\;--conv"
      "network\;$<TARGET_FILE:pvn3d-bench>\;--network-only")
  foreach(row IN LISTS help_rows)
    list(GET row 0 name)
    list(GET row 1 command)
    list(GET row 2 expect)
    separate_arguments(command)
    pvn3d_process_test(bench.help_${name} EXIT 0 EXPECT "Usage: .*${expect}.*exit status: 0 done"
                       COMMAND ${command} --help)
  endforeach()
  pvn3d_process_test(bench.option_error EXIT 2
                     EXPECT "pvn3d-bench-ops gemm: --m: expected an integer in \\[1, 1048576\\], got '0' \\(see 'pvn3d-bench-ops gemm --help'\\)"
                     COMMAND ${ops} gemm --m 0)
  pvn3d_process_test(bench.no_mode EXIT 2 EXPECT "pvn3d-bench-points: a mode is required"
                     COMMAND ${points})
  pvn3d_process_test(bench.unknown_option EXIT 2 EXPECT "pvn3d-bench: --framez: unknown option"
                     COMMAND $<TARGET_FILE:pvn3d-bench> --framez 3)
  pvn3d_process_test(bench.usage_error_after_parsing EXIT 2
                     EXPECT "pvn3d-bench-pose mean_shift: --groups: must not exceed --n"
                     COMMAND $<TARGET_FILE:pvn3d-bench-pose> mean_shift --n 4 --groups 5)
endif()

# The Python tools (tools/tests: reference model, point ops, converter, golden files) with Debian's
# python3-torch. pvn3d_config_dump gives them the C++ configurations and weight lists to match.
add_executable(pvn3d_config_dump tools/config_dump.cpp)
target_link_libraries(pvn3d_config_dump PRIVATE pvn3d_internal)
pvn3d_warnings(pvn3d_config_dump)
# The device's point-sampling permutation, for tools/eval_reference.py.
add_executable(pvn3d_sample_order tools/sample_order.cpp)
target_link_libraries(pvn3d_sample_order PRIVATE pvn3d_internal)
pvn3d_warnings(pvn3d_sample_order)
# PVN3D_CLI and PVN3D_CONFORMANCE_TESTS: the binaries test_run_model.py, test_info.py and
# test_conformance_report.py run (unset when run by hand without a build: those tests skip).
set(python_env PVN3D_CONFIG_DUMP=$<TARGET_FILE:pvn3d_config_dump>
    PVN3D_CONFORMANCE_TESTS=$<TARGET_FILE:pvn3d_conformance_tests>)
if(PVN3D_BUILD_CLI)
  list(APPEND python_env PVN3D_CLI=$<TARGET_FILE:pvn3d_cli>)
endif()
add_test(NAME tools.python
         COMMAND ${CMAKE_COMMAND} -E env ${python_env}
                 /usr/bin/python3 -m unittest discover -s tools/tests -t tools
         WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
set_tests_properties(tools.python PROPERTIES LABELS unit TIMEOUT 600)

# The repository stands on its own: no tracked text file cites the private notes or an issue
# number (tests/support/check_self_contained.sh lists the forms); the second row proves on a
# scratch repository that the check catches each form and lets a GitHub issue URL through.
set(self_contained "${CMAKE_CURRENT_SOURCE_DIR}/support/check_self_contained.sh")
pvn3d_process_test(repo.self_contained EXIT 0 NO_VALIDATION EXPECT "check_self_contained: PASSED"
                   COMMAND ${self_contained} ${PROJECT_SOURCE_DIR})
pvn3d_process_test(repo.self_contained_catches_citations EXIT 0 NO_VALIDATION
                   EXPECT "self-test PASSED" COMMAND ${self_contained} --self-test)

# The conformance suite as a driver vendor runs it: the device and driver printed, an unknown
# device stopping the run once (no case runs), validation off on request, and the per-op table.
set(conformance $<TARGET_FILE:pvn3d_conformance_tests>)
pvn3d_process_test(conformance.prints_the_device_and_driver EXIT 0
                   EXPECT "\\[device\\] .* \\(.*\\), driver .*, Vulkan [0-9.]+, validation on.*PASSED"
                   COMMAND ${conformance} --gtest_filter=table/ArgmaxConformance.*)
pvn3d_process_test(conformance.unknown_device_stops_the_run_once EXIT nonzero
                   EXPECT "cannot open the device PVN3D_DEVICE='no-such-gpu' selects: PVN3D_DEVICE='no-such-gpu' matches no Vulkan device.*no test was run"
                   ENV "PVN3D_DEVICE=no-such-gpu" COMMAND ${conformance})
set_property(TEST conformance.unknown_device_stops_the_run_once APPEND PROPERTY
             FAIL_REGULAR_EXPRESSION "\\[ RUN")
pvn3d_process_test(conformance.device_check_fails_once EXIT 1
                   EXPECT "device check: PVN3D_DEVICE='no-such-gpu' matches no Vulkan device"
                   ENV "PVN3D_DEVICE=no-such-gpu" COMMAND $<TARGET_FILE:pvn3d_device_check>)
pvn3d_process_test(conformance.validation_off_for_a_bare_driver EXIT 0 NO_VALIDATION
                   EXPECT "\\[device\\] .*validation off \\(PVN3D_VALIDATION=0\\).*PASSED"
                   ENV "PVN3D_VALIDATION=0" COMMAND ${conformance} --gtest_filter=table/ArgmaxConformance.*)
pvn3d_process_test(conformance.report_table_and_json EXIT 0
                   EXPECT "device: .*\\| op \\| cases \\| passed \\|.*\\| Argmax \\| 6 \\| 6 \\|.*\\| Gemm \\| [0-9]+ \\| [0-9]+ \\| [0-9.e+-]+ \\|.*wrote .*conformance_report.json"
                   COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/conformance_report.py
                           --binary ${conformance} --json ${out}/conformance_report.json --
                           --gtest_filter=table/ArgmaxConformance.*:table/GemmConformance.*)

# gemm_subgroup at subgroup size 4 (llvmpipe with 128-bit vectors): narrower than the shader's 8
# rows, the path where each lane reads its W values itself. The size is checked, not assumed.
pvn3d_process_test(conformance.gemm_subgroup_at_subgroup_size_4 EXIT 0
                   EXPECT "\\[gemm_subgroup\\] subgroup size 4.*\\[  PASSED  \\] 12 tests"
                   ENV "PVN3D_DEVICE=llvmpipe" "LP_NATIVE_VECTOR_WIDTH=128"
                   COMMAND ${conformance} --gtest_filter=table/GpuGemmConformance.MatchesReference/gemm_subgroup*)
set_property(TEST conformance.gemm_subgroup_at_subgroup_size_4 APPEND PROPERTY
             FAIL_REGULAR_EXPRESSION "SKIPPED|subgroup size [^4]")

# Every compiled shader through spirv-val for the build's target (cmake/shaders.cmake: vulkan1.2),
# the cooperative-matrix and subgroup GEMMs among them by name.
find_program(PVN3D_SPIRV_VAL spirv-val)
pvn3d_require(PVN3D_SPIRV_VAL "spirv-val" spirv-tools)
pvn3d_process_test(shaders.spirv_val EXIT 0 NO_VALIDATION
                   EXPECT "spirv_val_shaders: [0-9]+ shaders valid for vulkan1.2"
                   COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/support/spirv_val_shaders.sh ${PVN3D_SPIRV_VAL}
                           ${PROJECT_BINARY_DIR}/shaders vulkan1.2 gemm_coopmat gemm_subgroup)

# The sanitizer stage's own check (scripts/test-sanitizers.sh): a leak of ours in a binary that
# uses the device must still be reported by LeakSanitizer and fail, now that the drivers stay
# mapped (runtime/driver_pinning.h); the same binary without the leak must pass clean.
if(PVN3D_SANITIZE MATCHES "address")
  add_executable(pvn3d_leak_probe support/leak_probe.cpp)
  target_link_libraries(pvn3d_leak_probe PRIVATE pvn3d_test_support)
  pvn3d_warnings(pvn3d_leak_probe)
  pvn3d_process_test(sanitizer.clean_device_run_passes EXIT 0 EXPECT "leak_probe: ran .* on "
                     COMMAND $<TARGET_FILE:pvn3d_leak_probe>)
  add_test(NAME sanitizer.own_leak_is_reported COMMAND $<TARGET_FILE:pvn3d_leak_probe> --leak)
  set_tests_properties(sanitizer.own_leak_is_reported PROPERTIES LABELS unit
                       ENVIRONMENT "PVN3D_VALIDATION=1"
                       PASS_REGULAR_EXPRESSION "Direct leak of 4096 byte.*leak_on_purpose"
                       FAIL_REGULAR_EXPRESSION "validation (error|warning)")
endif()

# scripts/gpu-check.sh, the check for a GPU machine, packed from this tree and run here on one op's
# conformance cases and the shipped model (slow label: it runs in the normal build on both
# lavapipes, not under the sanitizers).
if(PVN3D_BUILD_BENCH)
  pvn3d_process_test(gpu_check.pack_and_run EXIT 0
                     EXPECT "conformance +passed.*bench_fps_loop +passed.*bench_fps_subgroup +passed.*bench_compact +passed.*wrote .*summary.json"
                     ENV "GPU_CHECK_BUNDLE=${out}/gpu_check_bundle" "GPU_CHECK_BUILD=${CMAKE_BINARY_DIR}"
                         "GPU_CHECK_DOWNLOAD=0" "GPU_CHECK_FILTER=table/Argmax*" "GPU_CHECK_FRAMES=1"
                         "GPU_CHECK_BENCH=fps compact"
                     COMMAND sh -c "${PROJECT_SOURCE_DIR}/scripts/gpu-check.sh pack && ${PROJECT_SOURCE_DIR}/scripts/gpu-check.sh run ${out}/gpu_check_out && grep -q '\"steps\"' ${out}/gpu_check_out/summary.json")
  set_tests_properties(gpu_check.pack_and_run PROPERTIES LABELS slow)
endif()

# --- embedding: the C API from a program compiled as C11 ----------------------------------------
# It links pvn3d, the library an app links (not the internal objects), and runs the shipped model
# on the shipped scene against the scene's ground truth.
add_executable(pvn3d_c_api_test c_api/c_api_test.c)
set_target_properties(pvn3d_c_api_test PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON
                      C_EXTENSIONS OFF LINKER_LANGUAGE CXX)
target_link_libraries(pvn3d_c_api_test PRIVATE pvn3d m)
target_include_directories(pvn3d_c_api_test SYSTEM PRIVATE ${STB_INCLUDE_DIRS})
target_compile_options(pvn3d_c_api_test PRIVATE -Wall -Wextra -Werror -pedantic)
set(scene_frame "${sample_scene}/test/000000")
pvn3d_process_test(c_api.shipped_scene EXIT 0 EXPECT "c_api_test: PASSED" TIMEOUT 300
                   COMMAND $<TARGET_FILE:pvn3d_c_api_test> ${shipped_model}
                           ${scene_frame}/rgb/000000.png ${scene_frame}/depth/000000.png
                           ${sample_scene}/camera.json ${scene_frame}/scene_gt.json)

# --- embedding: the Python module with pytest on Debian's python3 (python/tests) ----------------
if(TARGET pvn3d_python)
  pvn3d_process_test(python.module EXIT 0 EXPECT "[0-9]+ passed" TIMEOUT 600
                     ENV "PYTHONPATH=${PROJECT_BINARY_DIR}/python"
                         "PVN3D_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
                     COMMAND /usr/bin/python3 -m pytest -p no:cacheprovider -q
                             ${PROJECT_SOURCE_DIR}/python/tests)
endif()

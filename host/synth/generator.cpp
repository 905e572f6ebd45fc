#include "host/synth/generator.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "host/eval/bop19.h"
#include "host/eval/bop_dataset.h"
#include "host/eval/bop_names.h"
#include "host/io/file_error.h"
#include "host/io/json_fields.h"
#include "host/synth/bop_writer.h"

namespace fs = std::filesystem;

namespace pvn3d::synth {

namespace {

// The random streams of the sequences' scene layouts, past any frame's stream.
constexpr uint64_t kSequenceStreams = uint64_t{1} << 40;

struct FrameRecord {
  nlohmann::json camera, gt, gt_info;
  size_t instances = 0;
};

void check_options(const SynthOptions& o) {
  if (o.out_dir.empty()) throw std::invalid_argument("synth: --out is required");
  if (o.frames < 1) throw std::invalid_argument("synth: --frames must be >= 1");
  if (o.frames_per_scene < 1) throw std::invalid_argument("synth: --frames-per-scene must be >= 1");
  if (o.camera.width < 8 || o.camera.height < 8 || o.camera.width > 8192 ||
      o.camera.height > 8192) {
    throw std::invalid_argument("synth: image size must be 8..8192 pixels a side");
  }
  if (!(o.camera.fx > 0) || !(o.camera.fy > 0))
    throw std::invalid_argument("synth: fx, fy must be > 0");
  if (o.objects.empty()) throw std::invalid_argument("synth: no objects");
  if (o.scene.min_objects < 0 || o.scene.max_objects < o.scene.min_objects) {
    throw std::invalid_argument("synth: need 0 <= --min-objects <= --max-objects");
  }
  if (o.scene.max_copies < 1) throw std::invalid_argument("synth: --copies must be >= 1");
  if (o.scene.min_distractors < 0 || o.scene.max_distractors < o.scene.min_distractors) {
    throw std::invalid_argument("synth: need 0 <= --min-distractors <= --max-distractors");
  }
  if (!(o.scene.min_elevation_deg >= 1) || !(o.scene.max_elevation_deg <= 89) ||
      o.scene.max_elevation_deg < o.scene.min_elevation_deg) {
    throw std::invalid_argument("synth: need 1 <= --min-elevation <= --max-elevation <= 89");
  }
  if (!(o.scene.min_distance > 0.05) || o.scene.max_distance < o.scene.min_distance) {
    throw std::invalid_argument("synth: need 0.05 < --min-distance <= --max-distance");
  }
}

// dataset_info.md, BOP's human-readable dataset notes: what the BOP toolkit needs to evaluate on
// this dataset (docs/evaluation.md has the whole walk-through).
void write_toolkit_notes(const std::string& path, const SynthOptions& o) {
  // The dataset's files do not depend on the folder they are written to; its toolkit name does.
  const std::string name = "NAME";
  const int scenes = (o.frames + o.frames_per_scene - 1) / o.frames_per_scene;
  std::string ids, sym;
  for (size_t i = 0; i < o.objects.size(); ++i) {
    ids += (i ? ", " : "") + std::to_string(i + 1);
    if (o.objects[i].symmetric_z || !o.objects[i].symmetries_discrete.empty())
      sym += (sym.empty() ? "" : ", ") + std::to_string(i + 1);
  }
  std::ofstream f(path, std::ios::binary);
  if (!f) throw FileError(path, "cannot create");
  f << "# pvn3d synth dataset (seed " << o.seed << ", " << o.frames << " frames, split " << o.split
    << ")\n\n"
    << "BOP format; models/ in mm, models_eval/ the same evenly resampled (" << kEvalSpacingMm
    << " mm between vertices, no repeated vertex), test_targets_bop19.json and\n"
    << "test_targets_bop24.json for the test split. Objects: see dataset_info.json.\n\n"
    << "## The BOP toolkit\n\n"
    << "The toolkit knows a dataset by the name of its folder, which must be letters and digits\n"
    << "only (NAME below; `pvn3d eval` drops other characters from the name it gives the results\n"
    << "file): the dataset must be reachable as `$BOP_PATH/NAME` and a results file named\n"
    << "`METHOD_NAME-" << bop::toolkit_split_name(o.split) << ".csv`. It needs NAME declared in\n"
    << "`bop_toolkit_lib/dataset_params.py` (its object ids, scenes and image size are tables\n"
    << "there):\n\n```python\n"
    << "# get_model_params(): add to the obj_ids and symmetric_obj_ids dicts\n"
    << "\"" << name << "\": [" << ids << "],\n"
    << "\"" << name << "\": [" << sym << "],\n"
    << "# get_split_params(): a branch before the final else\n"
    << "elif dataset_name == \"" << name << "\":\n"
    << "    p[\"scene_ids\"] = list(range(" << scenes << "))\n"
    << "    p[\"im_size\"] = (" << o.camera.width << ", " << o.camera.height << ")\n"
    << "```\n\n"
    << "and `scripts/eval_bop19_pose.py` its VSD tolerance in the `vsd_deltas` dict of its\n"
    << "parameters: `\"" << name << "\": 15,`. `tools/bop_toolkit_compare.py` of pvn3d-vk makes\n"
    << "both changes in a scratch copy of a toolkit checkout and runs the evaluation.\n";
  if (!f.flush()) throw FileError(path, "write failed");
}

bool writes_test_targets(const std::string& split) {
  return split.rfind("train", 0) != 0;
}

}  // namespace

std::vector<nlohmann::json> test_targets(const nlohmann::json& gt, const nlohmann::json& gt_info,
                                         int scene_id, int im_id) {
  // The toolkit's enumerate_test_targets.py: objects in the order of their first instance at
  // least kMinTargetVisibFract visible, each with the count of such instances.
  std::vector<std::pair<int, int>> counts;  // (obj_id, instances)
  for (size_t g = 0; g < gt.size(); ++g) {
    if (gt_info.at(g).at("visib_fract").get<double>() < bop19::kMinTargetVisibFract) continue;
    const int obj = gt.at(g).at("obj_id").get<int>();
    auto it =
        std::find_if(counts.begin(), counts.end(), [&](const auto& c) { return c.first == obj; });
    if (it == counts.end())
      counts.emplace_back(obj, 1);
    else
      ++it->second;
  }
  std::vector<nlohmann::json> out;
  for (const auto& [obj, n] : counts)
    out.push_back({{"im_id", im_id}, {"inst_count", n}, {"obj_id", obj}, {"scene_id", scene_id}});
  return out;
}

SynthSummary generate_dataset(const SynthOptions& o,
                              const std::function<void(size_t, size_t)>& progress) {
  check_options(o);
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path root(o.out_dir), split = root / o.split;
  if (o.overwrite) {
    fs::remove_all(split);
    fs::remove_all(root / "models");
    fs::remove_all(root / "models_eval");
  } else if (fs::exists(split) && !fs::is_empty(split)) {
    throw FileError(split.string(),
                    "exists and is not empty (choose another --out, or --overwrite)");
  }
  fs::create_directories(split);
  write_models(root.string(), o.objects);
  const double depth_scale = o.render.depth_scale_mm;
  write_camera_json((root / "camera.json").string(), o.camera, depth_scale);

  const int scenes = (o.frames + o.frames_per_scene - 1) / o.frames_per_scene;
  for (int s = 0; s < scenes; ++s) {
    for (const char* sub : {"rgb", "depth", "mask", "mask_visib"}) {
      if (std::string(sub) == "mask" && !o.render.full_masks) continue;
      fs::create_directories(split / bop::bop_id(s) / sub);
    }
  }

  std::vector<FrameRecord> records(o.frames);
  std::atomic<int> next{0}, done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&]() {
    for (;;) {
      const int i = next++;
      if (i >= o.frames || failed) return;
      try {
        Rng rng(o.seed, static_cast<uint64_t>(i));
        const int scene_id = i / o.frames_per_scene, im_id = i % o.frames_per_scene;
        SceneSample scene;
        if (o.sequence) {
          Rng layout(o.seed, kSequenceStreams + static_cast<uint64_t>(scene_id));
          scene = sequence_frame(sample_scene(o.objects, o.camera, o.scene, layout), o.objects,
                                 o.sequence_options, im_id);
        } else {
          scene = sample_scene(o.objects, o.camera, o.scene, rng);
        }
        const RenderedFrame frame = render_frame(o.objects, o.camera, scene, o.render, rng);
        write_frame_images((split / bop::bop_id(scene_id)).string(), im_id, frame);
        records[i] = {scene_camera_entry(o.camera, scene, depth_scale), scene_gt_entry(frame),
                      scene_gt_info_entry(frame), frame.gt.size()};
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
      ++done;
    }
  };
  int threads = o.threads > 0 ? o.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::max(1, std::min(threads, o.frames));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back(worker);
  while (done < o.frames && !failed) {
    if (progress) progress(static_cast<size_t>(done), static_cast<size_t>(o.frames));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  for (auto& t : pool)
    t.join();
  if (error) std::rethrow_exception(error);
  if (progress) progress(static_cast<size_t>(o.frames), static_cast<size_t>(o.frames));

  if (writes_test_targets(o.split)) {
    nlohmann::json bop19 = nlohmann::json::array(), bop24 = nlohmann::json::array();
    for (int i = 0; i < o.frames; ++i) {
      const int scene_id = i / o.frames_per_scene, im_id = i % o.frames_per_scene;
      for (const auto& t : test_targets(records[i].gt, records[i].gt_info, scene_id, im_id))
        bop19.push_back(t);
      bop24.push_back({{"im_id", im_id}, {"scene_id", scene_id}});
    }
    write_json_file((root / "test_targets_bop19.json").string(), bop19);
    write_json_file((root / "test_targets_bop24.json").string(), bop24);
  }

  SynthSummary summary;
  summary.frames = o.frames;
  summary.scenes = scenes;
  for (int s = 0; s < scenes; ++s) {
    nlohmann::json cam = nlohmann::json::object(), gt = nlohmann::json::object(),
                   info = nlohmann::json::object();
    for (int i = s * o.frames_per_scene; i < std::min(o.frames, (s + 1) * o.frames_per_scene);
         ++i) {
      const std::string key = std::to_string(i % o.frames_per_scene);
      cam[key] = records[i].camera;
      gt[key] = records[i].gt;
      info[key] = records[i].gt_info;
      summary.instances += records[i].instances;
    }
    const fs::path d = split / bop::bop_id(s);
    write_json_file((d / "scene_camera.json").string(), cam);
    write_json_file((d / "scene_gt.json").string(), gt);
    write_json_file((d / "scene_gt_info.json").string(), info);
  }

  nlohmann::json objs = nlohmann::json::array();
  for (size_t i = 0; i < o.objects.size(); ++i) {
    objs.push_back({{"obj_id", i + 1},
                    {"name", o.objects[i].name},
                    {"source", o.objects[i].source},
                    {"symmetric", o.objects[i].symmetric_z}});
  }
  write_toolkit_notes((root / "dataset_info.md").string(), o);
  nlohmann::json sequence = nullptr;
  if (o.sequence) {
    const SequenceOptions& q = o.sequence_options;
    sequence = {{"orbit_deg_per_frame", q.orbit_deg_per_frame},
                {"elevation_swing_deg", q.elevation_swing_deg},
                {"distance_swing_m", q.distance_swing},
                {"swing_period", q.swing_period},
                {"moving_object", q.moving_object},
                {"occlusion_frames", q.occlusion_frames},
                {"occlusion_start", q.occlusion_start},
                {"occlusion_ramp", q.occlusion_ramp}};
  }
  write_json_file((root / "dataset_info.json").string(),
                  {{"generator", "pvn3d synth"},
                   {"sequence", sequence},
                   {"seed", o.seed},
                   {"split", o.split},
                   {"frames", o.frames},
                   {"frames_per_scene", o.frames_per_scene},
                   {"units", "BOP: models and translations in mm; depth PNG x depth_scale = mm"},
                   {"models_eval_spacing_mm", kEvalSpacingMm},
                   {"objects", objs}});
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

}  // namespace pvn3d::synth

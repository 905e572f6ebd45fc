#!/usr/bin/env bash
# The GPU check: the conformance suite and pvn3d-bench on a machine with a real GPU that has no
# compiler and none of the project's packages, from binaries built here (same x86-64, glibc 2.36
# or newer there). Two steps:
#
#   scripts/gpu-check.sh pack          # here, after scripts/build.sh: fills build/gpu-check/
#   scripts/gpu-check.sh run OUT_DIR   # there, in a copy of the repository with build/gpu-check/
#
# `pack` copies the test and bench binaries (they load Vulkan with dlopen and need only libstdc++)
# and downloads the Debian packages of the Vulkan loader and the Khronos validation layer, which
# `run` unpacks into the bundle (never into /) and uses only where the machine has none. `run`
# prints the device and driver, runs the conformance label with validation on (the per-op table of
# tools/conformance_report.py where a python3 is found), then pvn3d-bench for the full
# configuration in fp32 and fp16 and the shipped compact model, and writes OUT_DIR/summary.json and summary.txt.
# Every step has a time limit; the whole run stays under 8 minutes on a GPU. A failing step is
# recorded and the next one still runs; the exit status is 1 when any step failed.
#
# Environment: PVN3D_DEVICE picks the device (default: discrete > integrated > CPU);
# GPU_CHECK_FILTER narrows the conformance cases (a gtest filter, e.g. for a quick look on
# lavapipe); GPU_CHECK_FRAMES sets the timed frames per bench run (10); GPU_CHECK_BENCH the bench
# runs ("fps full full_fp16 compact": FPS alone in its loop and subgroup variants, the full
# configuration in fp32 and fp16, the compact model); GPU_CHECK_BUNDLE the bundle folder (build/gpu-check); GPU_CHECK_BUILD
# the build tree `pack` takes the binaries from (build); GPU_CHECK_DOWNLOAD=0 packs no loader
# packages (for a machine known to have them, and for the test of this script).
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bundle=${GPU_CHECK_BUNDLE:-$root/build/gpu-check}

pack() {
  set -e
  local built=${GPU_CHECK_BUILD:-$root/build}
  local binaries=(tests/pvn3d_conformance_tests bench/pvn3d-bench bench/pvn3d-bench-points)
  for b in "${binaries[@]}"; do
    if [[ ! -x "$built/$b" ]]; then
      echo "gpu-check: $built/$b is missing; run scripts/build.sh first" >&2
      exit 1
    fi
  done
  rm -rf "$bundle" && mkdir -p "$bundle/bin" "$bundle/deb"
  for b in "${binaries[@]}"; do cp "$built/$b" "$bundle/bin/"; done
  [[ ${GPU_CHECK_DOWNLOAD:-1} == 0 ]] ||
    (cd "$bundle/deb" && apt-get -o APT::Sandbox::User=root download libvulkan1 vulkan-validationlayers >/dev/null)
  echo "gpu-check: packed $(du -sh "$bundle" | cut -f1) into $bundle:" \
    "$(cd "$bundle" && ls bin deb | grep -v ':$' | tr '\n' ' ')"
}

# The loader and the layer: the machine's own where it has them, else the bundle's.
use_vulkan() {
  local unpacked="$bundle/unpacked" lib="$bundle/unpacked/usr/lib/x86_64-linux-gnu"
  # (grep reads the whole list: with pipefail, grep -q would fail the pipe by closing it early.)
  if ! ldconfig -p 2>/dev/null | grep 'libvulkan\.so\.1 ' >/dev/null ||
    [[ ! -e /usr/share/vulkan/explicit_layer.d/VkLayer_khronos_validation.json ]]; then
    mkdir -p "$unpacked"
    if ! ls "$bundle"/deb/*.deb >/dev/null 2>&1; then
      echo "gpu-check: no Vulkan loader or validation layer here and none packed" >&2
      exit 1
    fi
    for deb in "$bundle"/deb/*.deb; do dpkg-deb -x "$deb" "$unpacked"; done
    export LD_LIBRARY_PATH="$lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
    export VK_ADD_LAYER_PATH="$unpacked/usr/share/vulkan/explicit_layer.d"
    echo "gpu-check: Vulkan loader and validation layer from the bundle ($lib)"
  fi
  # NVIDIA's container images mount the driver's manifest outside the loader's search path.
  local nvidia=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
  if [[ -z "${VK_DRIVER_FILES:-}${VK_ICD_FILENAMES:-}" && -e "$nvidia" ]] &&
    ! ls /usr/share/vulkan/icd.d/*nvidia* /etc/vulkan/icd.d/*nvidia* >/dev/null 2>&1; then
    export VK_DRIVER_FILES="$nvidia"
    echo "gpu-check: driver manifest $nvidia"
  fi
}

# step NAME SECONDS COMMAND...: runs one step with a time limit, its output in OUT/NAME.log.
step() {
  local name=$1 limit=$2
  shift 2
  local start=$SECONDS
  timeout "$limit" "$@" >"$out/$name.log" 2>&1
  local rc=$?
  local verdict=passed
  [[ $rc -eq 124 ]] && verdict="timed out after ${limit}s" || { [[ $rc -ne 0 ]] && verdict="failed (exit $rc)"; }
  [[ $rc -ne 0 ]] && failed=1
  steps+=("$(printf '{"step": "%s", "seconds": %d, "exit": %d, "verdict": "%s"}' \
    "$name" $((SECONDS - start)) "$rc" "$verdict")")
  printf 'gpu-check: %-12s %-28s %4d s (%s.log)\n' "$name" "$verdict" $((SECONDS - start)) "$name"
}

run() {
  out=${1:?"usage: scripts/gpu-check.sh run OUT_DIR"}
  mkdir -p "$out"
  out=$(cd "$out" && pwd)
  if [[ ! -x "$bundle/bin/pvn3d_conformance_tests" ]]; then
    echo "gpu-check: $bundle has no binaries; run 'scripts/gpu-check.sh pack' where they were built" >&2
    exit 1
  fi
  use_vulkan
  export PVN3D_SOURCE_DIR="$root"
  local frames=${GPU_CHECK_FRAMES:-10} filter=${GPU_CHECK_FILTER:-*}
  failed=0
  steps=()
  {
    echo "date: $(date -u +%FT%TZ)"
    echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), $(nproc) cores"
    command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version,memory.total \
      --format=csv,noheader
  } >"$out/machine.txt" 2>&1
  local conformance="$bundle/bin/pvn3d_conformance_tests"
  local python
  python=$(command -v python3 || true)
  if [[ -n "$python" ]]; then
    step conformance 210 "$python" "$root/tools/conformance_report.py" --binary "$conformance" \
      --json "$out/conformance.json" -- --gtest_filter="$filter"
  else
    step conformance 210 "$conformance" --gtest_filter="$filter" \
      --gtest_output="json:$out/conformance.json"
  fi
  local bench="$bundle/bin/pvn3d-bench"
  for name in ${GPU_CHECK_BENCH:-fps full full_fp16 compact}; do
    case $name in
      fps) for variant in loop subgroup; do
          step "bench_fps_$variant" 15 "$bundle/bin/pvn3d-bench-points" fps --n 12288 \
            --npoint 2048 --variant "$variant" --reps 7
        done ;;
      full) step bench_full 90 "$bench" --config full --precision fp32 --frames "$frames" \
        --warmup 2 --json "$out/bench_full.json" ;;
      full_fp16) step bench_full_fp16 90 "$bench" --config full --precision fp16 \
        --frames "$frames" --warmup 2 --json "$out/bench_full_fp16.json" ;;
      compact) step bench_compact 60 "$bench" --model "$root/models/compact.pvn3d" \
        --frames "$frames" --warmup 2 --json "$out/bench_compact.json" ;;
      *) echo "gpu-check: GPU_CHECK_BENCH: unknown run '$name' (fps, full, full_fp16, compact)" >&2 &&
        exit 2 ;;
    esac
  done
  summarize
  exit "$failed"
}

# summary.json: the machine, each step's verdict and time, each bench run's per-stage medians;
# summary.txt: the same for a reader, with the conformance table.
summarize() {
  {
    echo "{"
    echo "  \"machine\": $(json_string "$out/machine.txt"),"
    echo "  \"device\": $(grep -h -m1 -o 'device: .*' "$out/conformance.log" | json_string -),"
    echo "  \"steps\": [$(IFS=,; echo "${steps[*]}")],"
    echo "  \"bench\": {"
    local first=1
    for name in full full_fp16 compact; do
      local f="$out/bench_$name.json"
      [[ -s "$f" ]] || continue
      [[ $first -eq 1 ]] || echo ","
      first=0
      printf '    "%s": %s' "$name" "$(tr -d '\n' <"$f")"
    done
    echo ""
    echo "  }"
    echo "}"
  } >"$out/summary.json"
  {
    cat "$out/machine.txt"
    printf '%s\n' "${steps[@]}"
    echo
    sed -n '/| op /,$p' "$out/conformance.log"
    for variant in loop subgroup; do
      [[ -e "$out/bench_fps_$variant.log" ]] &&
        echo "== FPS $variant: $(grep -E '^time' "$out/bench_fps_$variant.log")"
    done
    for name in full full_fp16 compact; do
      echo
      echo "== pvn3d-bench ($name)"
      [[ -e "$out/bench_$name.log" ]] &&
        grep -E 'total|network|device|preprocess|voting|memory' "$out/bench_$name.log"
    done
    true
  } >"$out/summary.txt"
  echo "gpu-check: wrote $out/summary.json and $out/summary.txt"
}

# A text file (or stdin for -) as one JSON string.
json_string() {
  local text
  if [[ $1 == - ]]; then text=$(cat); else text=$(cat "$1"); fi
  text=${text//\\/\\\\}
  text=${text//\"/\\\"}
  text=${text//$'\n'/\\n}
  text=${text//$'\t'/\\t}
  printf '"%s"' "$text"
}

case ${1:-} in
  pack) pack ;;
  run) run "${2:-}" ;;
  *)
    sed -n '2,/^set /p' "$0" | grep '^#' | sed 's/^# \{0,1\}//'
    exit 2
    ;;
esac

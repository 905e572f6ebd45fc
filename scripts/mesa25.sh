#!/usr/bin/env bash
# Unpacks Mesa 25.0 lavapipe from Debian's bookworm-backports into build/mesa25/ (never over the
# system driver: nothing is installed) and prints the environment that selects it:
#
#   eval "$(scripts/mesa25.sh)"            # this shell now runs on Mesa 25.0 lavapipe
#   env $(scripts/mesa25.sh --env) build/pvn3d devices
#
# Stock Debian 12 ships Mesa 22.3, whose lavapipe silently ends a SIMD group's loops after 65535
# iterations (docs/developing.md, "The loop budget"); Mesa 25.0 has no such limit and different
# code generation, so the project is tested on both (.ci/run). The packages come from the
# backports suite through a private apt configuration under build/mesa25/apt (the system's
# sources and lists are not touched); it needs the network once, then reuses the folder.
# Options: --env prints VAR=value words for env(1) instead of export lines; MESA25_DIR overrides
# the folder.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
dir=${MESA25_DIR:-$root/build/mesa25}
format=export
if [ "${1:-}" = "--env" ]; then format=env; fi

lib="$dir/root/usr/lib/x86_64-linux-gnu"
icd="$dir/lvp_icd.json"
if [ ! -f "$lib/libvulkan_lvp.so" ] || [ ! -f "$icd" ]; then
  apt_dir="$dir/apt"
  mkdir -p "$apt_dir/lists/partial" "$apt_dir/cache/archives/partial" "$dir/debs"
  echo "deb [signed-by=/usr/share/keyrings/debian-archive-keyring.gpg] http://deb.debian.org/debian bookworm-backports main" \
    > "$apt_dir/sources.list"
  apt_opts=(-o "Dir::Etc::SourceList=$apt_dir/sources.list" -o "Dir::Etc::SourceParts=/dev/null"
            -o "Dir::State::Lists=$apt_dir/lists" -o "Dir::Cache=$apt_dir/cache"
            -o "Debug::NoLocking=1" -o "APT::Sandbox::User=root")
  echo "mesa25: fetching the bookworm-backports package lists" >&2
  apt-get "${apt_opts[@]}" update -qq >&2
  # lavapipe itself, and the libdrm it was built against (bookworm's is older); LLVM 15, zstd,
  # expat and the X/Wayland client libraries are the system's, as for Mesa 22.3.
  packages=(mesa-vulkan-drivers libdrm2 libdrm-amdgpu1)
  (cd "$dir/debs" && rm -f ./*.deb &&
   apt-get "${apt_opts[@]}" download "${packages[@]/%//bookworm-backports}" >&2)
  rm -rf "$dir/root"
  for deb in "$dir"/debs/*.deb; do dpkg-deb -x "$deb" "$dir/root"; done
  version=$(dpkg-deb -f "$dir"/debs/mesa-vulkan-drivers_*.deb Version)
  case "$version" in
    25.0.*) ;;
    *) echo "mesa25: bookworm-backports has mesa-vulkan-drivers $version, not 25.0.x" >&2; exit 1 ;;
  esac
  api=$(sed -n 's/.*"api_version": *"\([^"]*\)".*/\1/p' "$dir/root/usr/share/vulkan/icd.d/lvp_icd.json")
  printf '{\n  "file_format_version": "1.0.0",\n  "ICD": {\n    "library_path": "%s",\n    "api_version": "%s"\n  }\n}\n' \
    "$lib/libvulkan_lvp.so" "$api" > "$icd"
  echo "mesa25: unpacked mesa-vulkan-drivers $version into $dir" >&2
fi

if [ "$format" = env ]; then
  echo "VK_DRIVER_FILES=$icd VK_ICD_FILENAMES=$icd LD_LIBRARY_PATH=$lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
else
  echo "export VK_DRIVER_FILES=$icd"
  echo "export VK_ICD_FILENAMES=$icd"
  echo "export LD_LIBRARY_PATH=$lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
fi

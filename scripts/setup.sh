#!/usr/bin/env bash
# Installs the Debian packages pvn3d-vk builds, tests and runs with. Idempotent: packages that are
# already installed are not touched, so a second run costs one dpkg query.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git clang-format
  clang libclang-rt-14-dev llvm
  libvulkan-dev libvulkan1 mesa-vulkan-drivers vulkan-validationlayers vulkan-tools
  glslang-tools spirv-tools
  libeigen3-dev libopencv-dev libstb-dev libgtest-dev nlohmann-json3-dev
  # the option parser of pvn3d and the bench tools (header-only)
  libcli11-dev
  # tests only: the exact k-d tree reference of knn_normals (tests/support/knn_reference.h)
  libnanoflann-dev
  # tools/ (PyTorch reference, checkpoint converter, golden files): run with /usr/bin/python3
  python3 python3-numpy python3-torch libopenblas0-pthread python3-torchvision
  # tools/convert_checkpoint.py --models-info: LineMOD's models_info.yml
  python3-yaml
  # tools/train.py: the loss and validation curves as a PNG
  python3-matplotlib
  # the Python module (python/, `import pvn3d`) and its pytest tests, on /usr/bin/python3
  pybind11-dev python3-dev python3-pytest
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages already installed"
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then sudo="sudo"; else
    echo "setup: need root (or sudo) to install: ${missing[*]}" >&2
    exit 1
  fi
fi

echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"

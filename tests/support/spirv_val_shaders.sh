#!/usr/bin/env bash
# Runs spirv-val (SPIRV-Tools) on every shader the build compiled, for the Vulkan version the
# shaders are compiled for, and requires that the named shaders are among them: glslang accepts
# some modules the validator (and so a driver) would refuse, e.g. cooperative-matrix or subgroup
# code whose capabilities do not match the target environment.
# Usage: spirv_val_shaders.sh SPIRV_VAL SHADER_DIR TARGET_ENV [REQUIRED_NAME...]
set -uo pipefail
spirv_val=$1 dir=$2 env=$3
shift 3
for name in "$@"; do
  if [[ ! -f "$dir/$name.spv" ]]; then
    echo "spirv_val_shaders: $dir/$name.spv is missing" >&2
    exit 1
  fi
done
count=0 failed=0
for spv in "$dir"/*.spv; do
  count=$((count + 1))
  if ! "$spirv_val" --target-env "$env" "$spv"; then
    echo "spirv_val_shaders: $spv is not valid for $env" >&2
    failed=$((failed + 1))
  fi
done
if ((failed > 0 || count == 0)); then
  echo "spirv_val_shaders: $failed of $count shaders invalid" >&2
  exit 1
fi
echo "spirv_val_shaders: $count shaders valid for $env"

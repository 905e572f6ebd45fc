#!/usr/bin/env bash
# pvn3d as an app gets it, from the build tree scripts/build.sh made (nothing of the library is
# compiled again):
#   1. `cmake --install build` into build/install;
#   2. every installed header compiles alone (C++20; pvn3d.h also as C11) with nothing on the
#      include path but build/install/include;
#   3. examples/ is configured as a separate CMake project against the installed package
#      (find_package(pvn3d 0.2)), built, and run on the shipped model and scene, checking every
#      object's translation against the scene's ground truth;
#   4. a C program is compiled and linked through pkg-config (pvn3d.pc, --static);
#   5. the same objects linked as a shared library (target pvn3d_shared_check): its SONAME, that it
#      exports only the API (pvn3d::, pvn3d_*), and the C program linked against it and run;
#   6. `cpack -G DEB` builds the Debian package into build/package, and its contents are listed.
# Usage: scripts/package.sh
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build"
prefix="$build/install"
rm -rf "$prefix" "$build/examples"
cmake --install "$build" --prefix "$prefix" >/dev/null
echo "package: installed into $prefix:"
(cd "$prefix" && find . -type f | sort | sed 's/^/  /')

for h in "$prefix"/include/pvn3d/*.h; do
  name=$(basename "$h")
  echo "#include <pvn3d/$name>" | c++ -std=c++20 -Wall -Wextra -Werror -fsyntax-only \
    -I"$prefix/include" -x c++ - || { echo "package: $name does not compile alone"; exit 1; }
done
echo '#include <pvn3d/pvn3d.h>' | cc -std=c11 -Wall -Wextra -Werror -pedantic -fsyntax-only \
  -I"$prefix/include" -x c -
echo "package: every installed header compiles alone"

cmake -S "$root/examples" -B "$build/examples" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build "$build/examples"
frame="$root/models/sample_scene/test/000000"
# With the validation layer on: any message fails the run.
PVN3D_VALIDATION=1 "$build/examples/estimate_scene" "$root/models/compact.pvn3d" "$frame/rgb/000000.png" \
  "$frame/depth/000000.png" "$root/models/sample_scene/camera.json" "$frame/scene_gt.json" \
  2>&1 | tee "$build/examples/estimate_scene.log"
! grep -q -E "validation (error|warning)" "$build/examples/estimate_scene.log"

pc="$prefix/lib/pkgconfig"
cat > "$build/examples/version.c" <<'C'
#include <pvn3d/pvn3d.h>
#include <stdio.h>
#include <string.h>
int main(void) {
  printf("libpvn3d %s, headers %s\n", pvn3d_version(), PVN3D_VERSION_STRING);
  return strcmp(pvn3d_version(), PVN3D_VERSION_STRING) != 0;
}
C
# shellcheck disable=SC2046  # pkg-config's output is a list of flags
cc -std=c11 "$build/examples/version.c" -o "$build/examples/version" \
  $(PKG_CONFIG_PATH="$pc" pkg-config --cflags --libs --static pvn3d)
"$build/examples/version"

cmake --build "$build" --target pvn3d_shared_check
so="$build/shared-check/libpvn3d.so"
soname=$(readelf -d "$so" | sed -n 's/.*(SONAME).*\[\(.*\)\]/\1/p')
version=$(sed -n 's/^#define PVN3D_VERSION_STRING "\(.*\)"/\1/p' "$prefix/include/pvn3d/version.h")
test "$soname" = "libpvn3d.so.${version%.*}" || { echo "package: SONAME '$soname'"; exit 1; }
others=$(nm -D --defined-only "$so" | awk '{print $3}' | c++filt |
  grep -v -E '^(pvn3d::|pvn3d_|typeinfo (name )?for pvn3d::|vtable for pvn3d::)' || true)
test -z "$others" || { echo "package: the shared library exports more than the API:"; echo "$others"; exit 1; }
echo "package: $(basename "$(readlink -f "$so")"), SONAME $soname, $(nm -D --defined-only "$so" | wc -l) symbols exported, all of the API"
cc -std=c11 "$build/examples/version.c" -o "$build/examples/version-shared" -I"$prefix/include" \
  -L"$build/shared-check" -lpvn3d -Wl,-rpath,"$build/shared-check"
ldd "$build/examples/version-shared" | grep -q "libpvn3d.so.${version%.*} => $build/shared-check/"
"$build/examples/version-shared"

(cd "$build" && cpack -G DEB -B "$build/package" >/dev/null)
deb=$(ls "$build"/package/*.deb)
echo "package: $(basename "$deb")"
dpkg-deb --contents "$deb" | awk '{print "  " $6}' | grep -v '/$'

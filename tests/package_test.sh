#!/usr/bin/env bash
# ctest Install.DebianPackages: `cpack -G DEB` on the build makes curvemesh and curvemesh-dev, and
#   - every shared library that a binary of the packages needs directly (NEEDED) comes from a Debian
#     package that curvemesh depends on;
#   - curvemesh-dev depends on curvemesh of the same version and on -dev packages that exist;
#   - the packages' files, extracted (dpkg-deb -x), run: the extracted curvemesh runs the extracted
#     TetGen helper and writes a mesh of SAMPLE that the extracted curvemesh-check certifies.
#   package_test.sh CPACK BUILD_DIR SAMPLE.step
set -euo pipefail
cpack=$1 build=$(realpath "$2") sample=$(realpath "$3")
fail() { echo "package_test: $*" >&2; exit 1; }
work=$(mktemp -d "${TMPDIR:-/tmp}/curvemesh-package-test.XXXXXX")
trap 'rm -rf "$work"' EXIT

(cd "$build" && "$cpack" -G DEB -B "$work/debs" >"$work/cpack.log" 2>&1) ||
  fail "cpack failed: $(tail -5 "$work/cpack.log")"
runtime=$(echo "$work"/debs/curvemesh_*.deb) dev=$(echo "$work"/debs/curvemesh-dev_*.deb)
[[ -f $runtime && -f $dev ]] || fail "cpack made $(ls "$work/debs")"
version=$(dpkg-deb -f "$runtime" Version)
depends=", $(dpkg-deb -f "$runtime" Depends),"
dev_depends=", $(dpkg-deb -f "$dev" Depends),"
echo "curvemesh $version Depends: $depends"
echo "curvemesh-dev Depends: $dev_depends"

root=$work/root
dpkg-deb -x "$runtime" "$root"
dpkg-deb -x "$dev" "$root"
mapfile -t binaries < <(find "$root" -type f -perm -u+x)
[[ ${#binaries[@]} -eq 3 ]] || fail "expected curvemesh, curvemesh-check and curvemesh-tetgen, found: ${binaries[*]}"
mapfile -t modules < <(find "$root" -type f -name '_curvemesh*.so')  # the Python module, if built
for bin in "${binaries[@]}" "${modules[@]}"; do
  for needed in $(objdump -p "$bin" | awk '$1 == "NEEDED" {print $2}'); do
    # ldd lists the dynamic loader (NEEDED by PIE binaries) by its path: "/lib64/ld-linux-x86-64.so.2 (0x...)".
    path=$(ldd "$bin" | awk -v lib="$needed" '$1 == lib {print $3} $1 ~ ("/" lib "$") {print $1}')
    [[ -n $path ]] || fail "$(basename "$bin"): $needed not found"
    owner=$(dpkg -S "$path" 2>/dev/null || dpkg -S "$(realpath "$path")" 2>/dev/null) ||
      fail "$(basename "$bin"): no package owns $path"
    package=${owner%%:*}
    [[ $depends == *", $package "* || $depends == *", $package,"* ]] ||
      fail "$(basename "$bin") needs $needed from $package, which curvemesh does not depend on"
  done
done
[[ $dev_depends == *", curvemesh (= $version),"* ]] || fail "curvemesh-dev does not depend on curvemesh (= $version)"
IFS=',' read -ra wanted <<<"${dev_depends#, }"
for entry in "${wanted[@]}"; do
  package=$(awk '{print $1}' <<<"$entry")
  [[ -z $package || $package == curvemesh ]] && continue
  dpkg-query -W "$package" >/dev/null 2>&1 || fail "curvemesh-dev depends on $package, which is not a package here"
done

curvemesh=$(find "$root" -path '*/bin/curvemesh') check=$(find "$root" -path '*/bin/curvemesh-check')
helper=$(find "$root" -path '*/libexec/curvemesh/curvemesh-tetgen')
"$curvemesh" "$sample" -o "$work/sample.msh" -v 2>"$work/run.log" || fail "the packaged curvemesh failed: $(tail -3 "$work/run.log")"
grep -qF "TetGen ran in $helper" "$work/run.log" || fail "the packaged curvemesh did not run the packaged helper"
"$check" "$work/sample.msh" --cad "$sample" || fail "the packaged curvemesh's mesh is not certified"
if [[ ${#modules[@]} -gt 0 ]]; then  # the packaged Python module imports and meshes the sample certified
  PYTHONPATH=$(dirname "$(dirname "${modules[0]}")") /usr/bin/python3 -c '
import sys, curvemesh
r = curvemesh.mesh(sys.argv[1])
q = r["report"]["quality"]
assert q["certified_invalid"] == 0 and q["certified_valid"] == len(r["tets"]) > 0, q
assert curvemesh.__file__.startswith(sys.argv[2]), curvemesh.__file__
' "$sample" "$root" || fail "the packaged Python module failed"
fi
echo "package_test: $(basename "$runtime") and $(basename "$dev") declare their dependencies and run"

#!/usr/bin/env bash
# ctest Install.*: the build installed to a temporary prefix is a working package.
#   install_test.sh CMAKE BUILD_DIR SOURCE_DIR SAMPLE.step [COMPILER_LAUNCHER]
# - `cmake --install` puts the apps, the TetGen helper, the headers, the libraries and the CMake
#   package in the prefix, and no installed CMake file names the source or build tree;
# - the installed curvemesh runs the installed helper (found relative to itself), and its mesh is
#   certified by the installed curvemesh-check, with the distance to the CAD;
# - examples/ configures with find_package(curvemesh) against the prefix, builds, and writes a mesh
#   of SAMPLE that the installed curvemesh-check certifies.
set -euo pipefail
cmake=$1 build=$(realpath "$2") source=$(realpath "$3") sample=$4 launcher=${5:-}

work=$(mktemp -d "${TMPDIR:-/tmp}/curvemesh-install-test.XXXXXX")
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
fail() { echo "install_test: $*" >&2; exit 1; }

"$cmake" --install "$build" --prefix "$prefix" >"$work/install.log"
for f in bin/curvemesh bin/curvemesh-check libexec/curvemesh/curvemesh-tetgen; do
  [[ -x $prefix/$f ]] || fail "$f not installed"
done
[[ -f $prefix/include/curvemesh/pipeline/pipeline.h ]] || fail "headers not installed"
config=$(find "$prefix" -name curvemeshConfig.cmake)
[[ -n $config ]] || fail "curvemeshConfig.cmake not installed"
ls "$(dirname "$config")"/../../libcurvemesh_pipeline.a >/dev/null || fail "libraries not next to the CMake package"
if grep -rlF -e "$build" -e "$source" "$(dirname "$config")"; then fail "an installed CMake file names the build or source tree"; fi

"$prefix/bin/curvemesh" "$sample" -o "$work/cli.msh" -v 2>"$work/cli.log" || fail "installed curvemesh failed: $(tail -3 "$work/cli.log")"
grep -qF "TetGen ran in $prefix/libexec/curvemesh/curvemesh-tetgen" "$work/cli.log" ||
  fail "installed curvemesh did not run the installed helper: $(grep 'TetGen ran' "$work/cli.log")"
"$prefix/bin/curvemesh-check" "$work/cli.msh" --cad "$sample" || fail "the installed curvemesh's mesh is not certified"

launch=()
[[ -n $launcher ]] && launch=(-DCMAKE_CXX_COMPILER_LAUNCHER="$launcher")
"$cmake" -S "$source/examples" -B "$work/example" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_EXPORT_COMPILE_COMMANDS=ON "${launch[@]}" >"$work/example-configure.log" || fail "examples/ does not configure: $(tail -5 "$work/example-configure.log")"
"$cmake" --build "$work/example" >"$work/example-build.log" 2>&1 || fail "examples/ does not build: $(tail -20 "$work/example-build.log")"
commands=$work/example/compile_commands.json
includes=$(grep -oE '(-I|-isystem )[^ "]+' "$commands" | sort -u)
grep -qF "$prefix/include" <<<"$includes" || fail "the example does not compile against the installed headers"
if grep -F -e "$build" -e "$source" -e opencascade -e suitesparse <<<"$includes"; then
  fail "the example's include paths name the build or source tree, OCCT's or SuiteSparse's headers"
fi
"$work/example/mesh_part" "$sample" "$work/example.msh" || fail "the example failed"
"$prefix/bin/curvemesh-check" "$work/example.msh" --cad "$sample" || fail "the example's mesh is not certified"
echo "install_test: installed to $prefix, the CLI and examples/mesh_part wrote certified meshes"

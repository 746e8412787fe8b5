#!/usr/bin/env bash
# The packages on a fresh Debian 12 (issue 17): cpack -G DEB on BUILD_DIR, then in a minimal
# bookworm (debootstrap --variant=minbase) chroot under BUILD_DIR/fresh-debian/:
#   1. apt-get install ./curvemesh_*.deb alone (apt resolves its Depends from Debian's mirrors, no
#      Recommends): the installed curvemesh meshes cad-samples/torus.step (exit 0, a mesh that
#      curvemesh-check certifies, the installed TetGen helper ran), and
#      python3 -c "import curvemesh; ..." meshes it certified from /usr/lib/python3/dist-packages,
#      and its to_meshio() writes a VTU that meshio reads back;
#   2. apt-get install ./curvemesh-dev_*.deb cmake g++ make: examples/ configures with
#      find_package(curvemesh) from /usr, builds, and its mesh_part writes a certified mesh.
# So a Depends missing from cmake/install.cmake fails the check.
#   scripts/fresh-debian-check.sh BUILD_DIR [CPACK]
# The packages install under /usr whatever BUILD_DIR's CMAKE_INSTALL_PREFIX (scripts/package.sh's
# build-deb/ is configured so; the suite's build/ is repackaged with CPACK_PACKAGING_INSTALL_PREFIX).
# Cache, BUILD_DIR/fresh-debian/cache/ (delete it to start from the network again): the
# debootstrapped system as a tarball (unpacked afresh on every run) and the .debs apt downloaded.
# Exit 0 passed, 1 failed, 77 skipped: not root, no debootstrap, or the mirror unreachable. With
# CURVEMESH_FRESH_DEBIAN=required (set by .ci/run) these fail instead. CURVEMESH_DEBIAN_MIRROR
# overrides the mirror (http://deb.debian.org/debian; its -security twin gives bookworm-security).
set -euo pipefail
suite=bookworm
sample_name=torus.step

fail() { echo "fresh-debian: FAILED: $*" >&2; exit 1; }
skip() {
  [[ ${CURVEMESH_FRESH_DEBIAN:-} == required ]] && fail "$* (and CURVEMESH_FRESH_DEBIAN=required)"
  echo "fresh-debian: SKIPPED: $*" >&2
  exit 77
}
elapsed() { echo "fresh-debian: $1: $(($(date +%s) - $2)) s"; }

# ---- inside the chroot (this script copied to /root/check, run with --inside) ----

install_packages() {  # apt-get install, no Recommends; prints what it downloaded
  apt-get install -y -q --no-install-recommends "$@" >apt.log 2>&1 || fail "apt-get install $*: $(tail -5 apt.log)"
  grep -E "^(Need to get|After this operation)" apt.log | sed 's/^/fresh-debian:   /' || true
}

check_tool() {
  [[ $(command -v curvemesh) == /usr/bin/curvemesh ]] || fail "curvemesh is not installed in /usr/bin"
  local code=0
  curvemesh "$sample_name" -o tool.msh -v 2>tool.log || code=$?
  [[ $code -eq 0 ]] || fail "the installed curvemesh exited $code: $(tail -3 tool.log)"
  [[ -s tool.msh ]] || fail "the installed curvemesh wrote no mesh"
  grep -qF "TetGen ran in /usr/libexec/curvemesh/curvemesh-tetgen" tool.log ||
    fail "the installed curvemesh did not run the installed helper: $(grep 'TetGen ran' tool.log)"
  curvemesh-check tool.msh --cad "$sample_name" >check.log 2>&1 || fail "the installed curvemesh's mesh is not certified: $(tail -3 check.log)"
}

check_python() {
  python3 -c '
import sys, curvemesh
r = curvemesh.mesh(sys.argv[1])
q = r["report"]["quality"]
assert q["certified_invalid"] == 0 and q["certified_valid"] == len(r["tets"]) > 0, q
assert curvemesh.__file__.startswith("/usr/lib/python3/dist-packages/curvemesh/"), curvemesh.__file__
curvemesh.to_meshio(r).write("python.vtu")
import meshio
back = meshio.read("python.vtu")
assert back.points.shape == r["nodes"].shape and len(back.cells_dict["tetra10"]) == len(r["tets"]), back
print("fresh-debian:   python3: %d certified tets from %s" % (len(r["tets"]), curvemesh.__file__))
' "$sample_name" || fail "python3 -c 'import curvemesh' did not mesh $sample_name certified, or to_meshio failed"
}

check_example() {
  cmake -S examples -B build-example -DCMAKE_BUILD_TYPE=Release >example.log 2>&1 ||
    fail "examples/ does not configure against the package: $(grep -m1 -A3 'CMake Error' example.log || tail -5 example.log)"
  grep -q '^curvemesh_DIR:PATH=/usr/lib/' build-example/CMakeCache.txt || fail "find_package(curvemesh) did not find it in /usr/lib"
  cmake --build build-example -j "$(nproc)" >>example.log 2>&1 || fail "examples/ does not build: $(tail -5 example.log)"
  build-example/mesh_part "$sample_name" example.msh 2>>example.log || fail "mesh_part exited $?: $(tail -3 example.log)"
  curvemesh-check example.msh --cad "$sample_name" >check.log 2>&1 || fail "mesh_part's mesh is not certified: $(tail -3 check.log)"
}

inside() {  # each step timed; no && chains (set -e does not reach into a function called in one)
  cd /root/check
  local t=$(date +%s)
  apt-get update -q >apt.log 2>&1 || fail "apt-get update: $(tail -5 apt.log)"
  install_packages ./curvemesh_*.deb
  elapsed "install curvemesh" "$t"
  t=$(date +%s)
  check_tool
  elapsed "installed curvemesh meshes $sample_name, certified" "$t"
  t=$(date +%s)
  check_python
  elapsed "python3 -c 'import curvemesh' meshes it, certified, VTU through meshio" "$t"
  t=$(date +%s)
  install_packages ./curvemesh-dev_*.deb cmake g++ make
  elapsed "install curvemesh-dev cmake g++ make" "$t"
  t=$(date +%s)
  check_example
  elapsed "examples/ builds with find_package(curvemesh), certified" "$t"
}

# ---- on the host ----

mirror_reachable() {  # a TCP connection to the mirror's host
  local url=${1#*://} port=80
  [[ $1 == https://* ]] && port=443
  timeout 15 bash -c "exec 3<>/dev/tcp/${url%%/*}/$port" 2>/dev/null
}

unmount_under() {  # every mount below $1, deepest first (debootstrap's own proc and sys included)
  local point
  awk -v dir="$1/" 'index($2, dir) == 1 {print $2}' /proc/mounts | sort -r | while read -r point; do
    umount "$point" 2>/dev/null || umount -l "$point"
  done
}

cleanup() {
  local t=$(date +%s)
  unmount_under "$base"
  if awk -v dir="$base/" 'index($2, dir) == 1 {found = 1} END {exit !found}' /proc/mounts; then
    echo "fresh-debian: a mount is left under $base, not deleting it" >&2
  else
    rm -rf --one-file-system "$base/root"
    elapsed "unmounted, chroot deleted" "$t"
  fi
}

make_debs() {
  rm -rf "$base/debs"
  (cd "$build" && "$cpack" -G DEB -B "$base/debs" -D CPACK_PACKAGING_INSTALL_PREFIX=/usr) >"$base/cpack.log" 2>&1 ||
    fail "cpack failed: $(tail -5 "$base/cpack.log")"
  ls "$base"/debs/curvemesh_*.deb "$base"/debs/curvemesh-dev_*.deb >/dev/null || fail "cpack made $(ls "$base/debs")"
  du -ch "$base"/debs/*.deb | sed 's/^/fresh-debian:   /'
}

make_root() {  # $base/root: a pristine minbase system, debootstrapped once into the cache's tarball
  local root=$base/root tarball=$base/cache/$suite-minbase.tar t=$(date +%s)
  rm -rf --one-file-system "$root" && mkdir "$root"
  # In memory when there is room (1.3 GB once installed): dpkg's unpacking and the deletion at the
  # end take minutes on a busy disk.
  local available=$(awk '$1 == "MemAvailable:" {print int($2 / 1048576)}' /proc/meminfo)
  if [[ ${available:-0} -ge 6 ]]; then mount -t tmpfs -o size=3g,mode=755 curvemesh-fresh-debian "$root"; fi
  if [[ -f $tarball ]]; then
    tar -C "$root" --numeric-owner -xpf "$tarball"
    elapsed "fresh $suite root from $tarball" "$t"
    return
  fi
  debootstrap --variant=minbase "$suite" "$root" "$mirror" >"$base/debootstrap.log" 2>&1 ||
    fail "debootstrap failed: $(tail -5 "$base/debootstrap.log")"
  rm -f "$root"/var/cache/apt/archives/*.deb
  tar -C "$root" --numeric-owner -cf "$tarball.tmp" . && mv "$tarball.tmp" "$tarball"
  elapsed "debootstrap --variant=minbase $suite ($(grep -c '^I: Retrieving' "$base/debootstrap.log") packages, $(du -sh "$tarball" | cut -f1))" "$t"
}

prepare_root() {
  local root=$base/root
  printf 'deb %s %s main\ndeb %s %s-updates main\ndeb %s-security %s-security main\n' \
    "$mirror" "$suite" "$mirror" "$suite" "$mirror" "$suite" >"$root/etc/apt/sources.list"
  cp -L /etc/resolv.conf "$root/etc/resolv.conf"
  echo force-unsafe-io >"$root/etc/dpkg/dpkg.cfg.d/unsafe-io"  # no fsync per file: the system is thrown away
  mkdir -p "$root/root/check" "$base/cache/archives/partial"
  cp "$base"/debs/*.deb "$source/cad-samples/$sample_name" "$0" "$root/root/check/"
  cp -r "$source/examples" "$root/root/check/"
  mount -t proc proc "$root/proc"
  mount --bind "$base/cache/archives" "$root/var/cache/apt/archives"  # apt's downloads, kept between runs
}

main() {
  build=$(realpath "$1") cpack=${2:-cpack}
  source=$(realpath "$(dirname "$0")/..")
  mirror=${CURVEMESH_DEBIAN_MIRROR:-http://deb.debian.org/debian}
  base=$build/fresh-debian
  [[ $(id -u) -eq 0 ]] || skip "not root (debootstrap, chroot and mount need root)"
  command -v debootstrap >/dev/null || skip "no debootstrap (apt-get install debootstrap)"
  mirror_reachable "$mirror" || skip "no network: $mirror is unreachable"
  mkdir -p "$base/cache"
  exec 9>"$base/lock"
  flock -n 9 || fail "another fresh-debian check runs in $base"
  unmount_under "$base"  # what a killed run (SIGKILL: no trap) left mounted, before anything is deleted
  trap cleanup EXIT
  trap 'exit 130' INT TERM  # so that the EXIT trap unmounts
  local t=$(date +%s)
  make_debs
  make_root
  prepare_root
  chroot "$base/root" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root LANG=C.UTF-8 \
    DEBIAN_FRONTEND=noninteractive bash "/root/check/$(basename "$0")" --inside
  elapsed "passed, in all" "$t"
}

if [[ ${1:-} == --inside ]]; then inside; exit; fi
[[ $# -ge 1 && $# -le 2 ]] || { echo "usage: $0 BUILD_DIR [CPACK]" >&2; exit 2; }
main "$@"

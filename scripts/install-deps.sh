#!/usr/bin/env bash
# Installs the Debian 12 packages that curvemesh needs and that are missing on this machine.
#   scripts/install-deps.sh          build and run dependencies
#   scripts/install-deps.sh --test   also the independent readers the test suite checks against
# Needs root (or sudo). Does nothing when everything is already installed.
set -euo pipefail

build_packages=(
  build-essential cmake pkg-config
  libocct-foundation-dev libocct-modeling-data-dev libocct-modeling-algorithms-dev
  libocct-data-exchange-dev libocct-ocaf-dev libocct-visualization-dev libtbb-dev
  libtet1.5-dev libeigen3-dev libcgal-dev libsuitesparse-dev libmetis-dev
  libcli11-dev nlohmann-json3-dev libgtest-dev
  python3-dev pybind11-dev  # the Python module (python/)
  dpkg-dev file  # cpack -G DEB: dpkg-shlibdeps finds the runtime packages of the binaries
)
test_packages=(gmsh python3-gmsh python3-meshio python3-numpy python3-vtk9 calculix-ccx freecad-python3 xvfb xauth librsvg2-bin time
               debootstrap)  # ctest -L fresh-debian: a bookworm chroot installs the packages

wanted=("${build_packages[@]}")
if [[ "${1:-}" == "--test" ]]; then
  wanted+=("${test_packages[@]}")
fi

missing=()
for package in "${wanted[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$package")
  fi
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#wanted[@]} packages present"
  exit 0
fi

sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
echo "install-deps: installing ${missing[*]}"
"${sudo_cmd[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"

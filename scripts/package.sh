#!/usr/bin/env bash
# Builds the Debian packages in build-deb/ (installed under /usr, without the tests):
#   curvemesh_<version>_<arch>.deb      the tools (curvemesh, curvemesh-check, the TetGen helper)
#   curvemesh-dev_<version>_<arch>.deb  headers, static libraries, find_package(curvemesh)
# and prints what each one depends on.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build-deb -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX=/usr -DCURVEMESH_BUILD_TESTS=OFF >/dev/null
cmake --build build-deb -j "$jobs"
(cd build-deb && cpack -G DEB)
for deb in build-deb/*.deb; do
  echo "$deb"
  dpkg-deb -f "$deb" Package Version Depends
done

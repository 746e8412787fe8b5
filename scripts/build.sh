#!/usr/bin/env bash
# Configures and builds curvemesh in build/ (Release). The CLI ends up at build/bin/curvemesh.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$jobs"

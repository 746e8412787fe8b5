#!/usr/bin/env bash
# One command: install what is missing, build, and mesh the default bundled sample.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
mkdir -p build/out
sample=cad-samples/bracket.step
build/bin/curvemesh "$sample" -o build/out/bracket.msh --report build/out/bracket.json
echo "run-sample: mesh written to $(pwd)/build/out/bracket.msh, report to $(pwd)/build/out/bracket.json"

#!/usr/bin/env bash
# scripts/check-stage-order.sh on scratch trees: it passes a downward include and fails each kind of
# upward include (public, private, from a header) and a folder that is not a stage.
set -euo pipefail
check="$(dirname "$0")/../scripts/check-stage-order.sh"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

tree() {  # tree NAME FILE LINE: a scratch repo root with one source file holding LINE
  mkdir -p "$work/$1/$(dirname "$2")"
  printf '%s\n' "$3" > "$work/$1/$2"
  echo "$work/$1"
}
expect() {  # expect PASS|FAIL ROOT
  if bash "$check" "$2" > "$work/out" 2>&1; then got=PASS; else got=FAIL; fi
  if [[ "$got" != "$1" ]]; then
    echo "expected $1, got $got on $2:"; cat "$work/out"; exit 1
  fi
}

expect PASS "$(tree down src/quality/a.cpp '#include "curvemesh/bezier/bezier.h"')"
expect PASS "$(tree own include/curvemesh/curving/a.h '#include "curvemesh/curving/b.h"')"
expect FAIL "$(tree public src/curving/a.cpp '#include "curvemesh/quality/certify.h"')"
expect FAIL "$(tree private src/bezier/a.cpp '#include "quality/parallel.h"')"
expect FAIL "$(tree header include/curvemesh/core/a.h '  #  include "curvemesh/pipeline/pipeline.h"')"
expect FAIL "$(tree unknown src/extras/a.cpp '#include "curvemesh/core/mesh.h"')"
echo "check-stage-order: 6 scratch trees as expected"

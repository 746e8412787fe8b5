#!/usr/bin/env bash
# Checks the stage graph: a file of src/<stage>/ or include/curvemesh/<stage>/ may include only its
# own stage and the stages before it in STAGES, as "curvemesh/<stage>/..." (public) or
# "<stage>/..." (private). Every folder of src/ and include/curvemesh/ must be a stage of the list.
# Usage: scripts/check-stage-order.sh [REPO_ROOT]. Exit 0: in order; 1: prints each upward include.
set -euo pipefail
root="${1:-$(dirname "$0")/..}"
STAGES=(core bezier cad surface volume curving quality optimize io pipeline)

rank() {
  local i
  for i in "${!STAGES[@]}"; do
    if [[ "${STAGES[$i]}" == "$1" ]]; then echo "$i"; return; fi
  done
  echo -1
}

bad=0
for dir in "$root"/src/*/ "$root"/include/curvemesh/*/; do
  [[ -d "$dir" ]] || continue
  stage="$(basename "$dir")"
  own="$(rank "$stage")"
  if [[ "$own" -lt 0 ]]; then
    echo "${dir#"$root"/}: not a stage of the order (${STAGES[*]})"
    bad=1
    continue
  fi
  while IFS=: read -r file line target; do
    [[ -n "$file" ]] || continue
    other="$(rank "$target")"
    if [[ "$other" -gt "$own" ]]; then
      echo "${file#"$root"/}:$line: $stage includes $target (a later stage)"
      bad=1
    fi
  done < <(grep -rnoE '^[[:space:]]*#[[:space:]]*include[[:space:]]*"(curvemesh/)?[a-z_]+/' "$dir" |
           sed -E 's#^([^:]*):([0-9]+):.*"(curvemesh/)?([a-z_]+)/$#\1:\2:\4#')
done
if [[ "$bad" -ne 0 ]]; then
  echo "stage order: ${STAGES[*]}"
  exit 1
fi
echo "stage order respected: ${STAGES[*]}"

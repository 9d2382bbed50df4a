#!/usr/bin/env bash
# Shows that a change leaves every example's plan file the same: plans each problem in
# examples/ with two `snapplan` binaries (e.g. one built from main, one from a branch) and
# compares the plan files with the wall-clock fields removed (solve_time_s and the obstacle
# search's time_s, time_to_first_s, time_to_optimal_s). Everything else — coefficients to
# the last digit, costs, counts, reports — must be equal.
#
#   scripts/compare-example-plans.sh OLD_SNAPPLAN NEW_SNAPPLAN
#
# Exit status 0 when every plan is identical, 1 otherwise (the differing lines are shown).
set -euo pipefail
if [ $# -ne 2 ]; then
  echo "usage: $0 OLD_SNAPPLAN NEW_SNAPPLAN" >&2
  exit 2
fi
root="$(cd "$(dirname "$0")/.." && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

strip_clock() {
  python3 - "$1" "$2" <<'PY'
import json, sys
clock = {"solve_time_s", "time_s", "time_to_first_s", "time_to_optimal_s"}
def strip(value):
    if isinstance(value, dict):
        return {k: strip(v) for k, v in value.items() if k not in clock}
    if isinstance(value, list):
        return [strip(v) for v in value]
    return value
with open(sys.argv[1]) as f:
    plan = json.load(f)
with open(sys.argv[2], "w") as f:
    json.dump(strip(plan), f, indent=1, sort_keys=True)
    f.write("\n")
PY
}

status=0
for problem in "$root"/examples/*.json; do
  stem="$(basename "$problem" .json)"
  for side in old new; do
    binary="$1"; [ "$side" = new ] && binary="$2"
    mkdir -p "$work/$side"
    # Exit codes other than 0 (e.g. 3 for a collision) are part of what is compared.
    code=0
    "$binary" plan "$problem" -o "$work/$side/$stem.raw.json" > /dev/null 2>&1 || code=$?
    echo "exit $code" > "$work/$side/$stem.exit"
    if [ -f "$work/$side/$stem.raw.json" ]; then
      strip_clock "$work/$side/$stem.raw.json" "$work/$side/$stem.plan.json"
    else
      echo "no plan file written" > "$work/$side/$stem.plan.json"
    fi
  done
  if diff -u "$work/old/$stem.exit" "$work/new/$stem.exit" && diff -u "$work/old/$stem.plan.json" "$work/new/$stem.plan.json"; then
    echo "same      $stem"
  else
    echo "DIFFERENT $stem"
    status=1
  fi
done
exit $status

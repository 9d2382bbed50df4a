#!/usr/bin/env bash
# Runs one fuzz target (tests/fuzz/, docs/fuzzing.md) for a number of inputs.
#   scripts/fuzz.sh [--no-build] TARGET RUNS [libFuzzer options...]
#   scripts/fuzz.sh build        (only configures and builds)
# TARGET: fuzz_problem_file, fuzz_plan_file or fuzz_plan_request. The `fuzz` preset (clang,
# libFuzzer, ASan, UBSan) is configured and built first unless --no-build. Inputs that add
# coverage are kept in build/fuzz/corpus/TARGET (kept between runs: it grows); a crash, a hang
# (an input over 20 s) or an input over 4 GB leaves its reproducer in build/fuzz/artifacts/
# and fails the run. A reproducer is made a regression input by copying it into
# tests/fuzz/regressions/TARGET/ once the defect is fixed.
set -euo pipefail
cd "$(dirname "$0")/.."
build=1
if [ "${1:-}" = "--no-build" ]; then build=0; shift; fi
target=${1:?target}
if [ $build = 1 ] || [ "$target" = build ]; then
  cmake --preset fuzz >/dev/null
  cmake --build --preset fuzz
fi
if [ "$target" = build ]; then exit 0; fi
runs=${2:?number of inputs}
shift 2
bin=build/fuzz/tests/fuzz
seeds=()
dictionary=()
case "$target" in
  fuzz_problem_file)
    seeds=(examples tests/support/problems tests/support/bad_problems)
    dictionary=(-dict=$bin/json.dict) ;;
  fuzz_plan_file)
    seeds=(tests/fuzz/seeds/fuzz_plan_file tests/support/bad_plans)
    dictionary=(-dict=$bin/json.dict) ;;
  fuzz_plan_request)
    seeds=($bin/seeds/fuzz_plan_request) ;;
  *) echo "unknown fuzz target: $target" >&2; exit 2 ;;
esac
corpus=build/fuzz/corpus/$target
regressions=tests/fuzz/regressions/$target
if [ -d "$regressions" ]; then seeds+=("$regressions"); fi
mkdir -p "$corpus" build/fuzz/artifacts
# Seeds are whole files (the examples are up to ~10 kB): inputs may be as long as 64 kB.
exec "$bin/$target" -runs="$runs" -max_len=65536 -timeout=20 -rss_limit_mb=4096 -malloc_limit_mb=4096 \
  -print_final_stats=1 -artifact_prefix="build/fuzz/artifacts/$target-" "${dictionary[@]}" "$@" \
  "$corpus" "${seeds[@]}"

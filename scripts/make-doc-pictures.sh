#!/usr/bin/env bash
# Redraws docs/images/examples/<example>.svg from a release build: every example planned and
# plotted with its problem (snapplan plot). Run after a change to the planner or the plots.
set -euo pipefail
cd "$(dirname "$0")/.."
snapplan=build/release/client/cli/snapplan
out=docs/images/examples
mkdir -p "$out"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
for problem in examples/*.json; do
  stem=$(basename "$problem" .json)
  "$snapplan" plan "$problem" -o "$scratch/$stem.plan.json" -q
  "$snapplan" plot "$scratch/$stem.plan.json" --problem "$problem" -o "$out/$stem.svg"
  echo "$out/$stem.svg"
done

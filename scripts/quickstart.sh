#!/usr/bin/env bash
# The README's first command: install the dependencies, build (release preset), and plan
# the built-in example, printing a summary and writing the plan file.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset release
cmake --build --preset release
build/release/client/snapplan plan examples/three_keyframes.json -o three_keyframes.plan.json

#!/usr/bin/env bash
# The README's first command: install the dependencies, build (release preset), then plan
# the built-in example through a real planning service — a snapplan-server started here on
# loopback-only DDS (its default), `snapplan call` as its client — and stop the server.
# Prints the plan's summary and writes three_keyframes.plan.json.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset release
cmake --build --preset release

domain=$((100 + RANDOM % 100))  # not another user's service on this machine
build/release/server/snapplan-server --domain "$domain" --server-id quickstart 2>quickstart-server.log &
server=$!
trap 'kill -TERM "$server" 2>/dev/null || true; wait "$server" 2>/dev/null || true' EXIT
build/release/client/cli/snapplan call examples/three_keyframes.json -d "$domain" -o three_keyframes.plan.json
echo "planned through snapplan-server (domain $domain; its request log: quickstart-server.log)"

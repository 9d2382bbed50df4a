#!/usr/bin/env bash
# Checks that every C++ file in the repository is formatted as .clang-format says
# (Google style, 110 columns); CI runs it. Fix a tree with:
#   git ls-files '*.cpp' '*.h' | xargs clang-format -i
set -euo pipefail
cd "$(dirname "$0")/.."
git ls-files '*.cpp' '*.h' | xargs clang-format --dry-run -Werror
echo "snapplan: every C++ file is formatted"

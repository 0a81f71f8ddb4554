#!/usr/bin/env bash
# Every C++ file of the tree is formatted as .clang-format says. usage: format_check.sh SOURCE_DIR
# To fix: git ls-files '*.cpp' '*.hpp' | xargs clang-format -i
set -euo pipefail
cd "$1"
find cli interpreter policy runtime sim tests \( -name '*.cpp' -o -name '*.hpp' \) -print0 |
  xargs -0 clang-format --dry-run -Werror

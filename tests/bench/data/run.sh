#!/usr/bin/env bash
# Prints the dataset benchmark's figures; builds nothing. Usage: run.sh BUILD_DIR [demos]
set -euo pipefail
build="${1:?usage: run.sh BUILD_DIR [demos]}"
"$build/tests/bench/data/data_bench" "${2:-8}"

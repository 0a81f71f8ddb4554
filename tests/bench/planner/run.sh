#!/usr/bin/env bash
# Prints the planner benchmark's figures on one core; builds nothing. Usage: run.sh BUILD_DIR
# One BLAS thread: MUMPS's tiny blocks only lose from OpenBLAS's threads.
set -euo pipefail
build="${1:?usage: run.sh BUILD_DIR}"
OPENBLAS_NUM_THREADS=1 exec taskset -c 0 "$build/tests/bench/planner/planner_bench" "${@:2}"

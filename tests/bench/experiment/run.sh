#!/bin/sh
# Prints the evaluation benchmark: episodes per second with 1 and 2 workers and the time split
# between simulation, policy inference and rendering. Builds nothing.
# Usage: tests/bench/experiment/run.sh <build dir>
set -e
build="${1:?usage: run.sh <build dir>}"
bench="$build/tests/bench/experiment/experiment_bench"
[ -x "$bench" ] || { echo "run.sh: $bench not built (cmake --build $build --target experiment_bench)" >&2; exit 1; }
err="$(mktemp)"
trap 'rm -f "$err"' EXIT
echo "# load average before the run: $(cut -d' ' -f1-3 /proc/loadavg)"
OMP_NUM_THREADS=1 TESS_NO_PROGRESS=1 "$bench" 2>"$err"
# ODE reports LCP trouble of the random policies' flailing contacts on stderr; count, not flood.
odes="$(grep -c '^ODE Message' "$err" || true)"
[ "$odes" -eq 0 ] || echo "# ODE printed $odes messages, e.g.: $(grep -m1 '^ODE Message' "$err")"
grep -v '^ODE Message' "$err" | grep -v '^$' >&2 || true

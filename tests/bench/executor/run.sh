#!/usr/bin/env bash
# Wall time of Q1's stage graph (q1_mini.tess) run one stage at a time (--executor inline) and
# with stages at the same time (the local executor), back to back, with training threads 2 (as
# Q1) and 1; the printed results must be equal. Then `tessera plan --calibrate`'s estimate of
# the same run on 2 cores, against the measured time. Minutes on 2 cores.
# usage: tests/bench/executor/run.sh BUILD_DIR
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
tessera="$(cd "${1:-build}" && pwd)/tessera"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
echo "# load average before the run: $(cut -d' ' -f1-3 /proc/loadavg)"
seconds() {  # runs tessera with the arguments; prints its wall time in seconds
  local start end
  start=$(date +%s.%N)
  TESS_NO_PROGRESS=1 "$tessera" "$@" > "$work/out.txt" 2> /dev/null
  end=$(date +%s.%N)
  awk -v a="$start" -v b="$end" 'BEGIN { printf "%.0f", b - a }'
}
for threads in 2 1; do
  inline=$(seconds run "$here/q1_mini.tess" --out "$work/inline$threads" --jobs 2 --executor inline --set threads=$threads)
  cp "$work/out.txt" "$work/inline.txt"
  local_s=$(seconds run "$here/q1_mini.tess" --out "$work/local$threads" --jobs 2 --set threads=$threads)
  cmp -s "$work/inline.txt" "$work/out.txt" || { echo "results differ between the executors"; exit 1; }
  echo "threads $threads: one stage at a time ${inline} s, stages at the same time ${local_s} s ($(awk -v a="$inline" -v b="$local_s" 'BEGIN { printf "%.2f", a / b }')x)"
  [ "$threads" = 2 ] && measured="$local_s (stages at the same time), $inline (one at a time)"
done
"$tessera" plan "$here/q1_mini.tess" --out "$work/plan" --calibrate --cores 2 --set threads=2 2> /dev/null |
  grep -E "^(CPU time|wall time)" | sed 's/^/plan --calibrate: /'
echo "measured, threads 2: $measured s"

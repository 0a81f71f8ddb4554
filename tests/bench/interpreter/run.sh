#!/usr/bin/env bash
# tessera vs Lua 5.4 vs Python 3 on the same small programs, in one run.
# usage: tests/bench/interpreter/run.sh BUILD_DIR   (prints the best of 5 CPU times, in ms)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="$(cd "${1:-build}" && pwd)"
tessera="$build/tests/bench/interpreter/tess_lang_bench"  # the language without the simulator's libraries
python=/usr/bin/python3
# CPU time (user + system) of the children so far, in ms: steadier than wall time when other
# work shares the machine.
cpu_file=$(mktemp)
trap 'rm -f "$cpu_file" "$cpu_file.before" "$cpu_file.after"' EXIT
children_cpu_ms() {
  local line
  times > "$cpu_file"  # in this shell, not a subshell: its second line is the children's
  line=$(tail -n 1 "$cpu_file")  # "0m1.234s 0m0.056s"
  awk -v l="$line" 'BEGIN {
    split(l, p, " "); total = 0
    for (i = 1; i <= 2; i++) { split(p[i], q, "m"); sub("s", "", q[2]); total += q[1] * 60 + q[2] }
    printf "%d", total * 1000 }'
}
best_ms() {  # best of 5 runs of a command: CPU ms
  local best=""
  for _ in 1 2 3 4 5; do
    local before after ms
    children_cpu_ms > "$cpu_file.before"
    "$@" > /dev/null
    children_cpu_ms > "$cpu_file.after"
    before=$(cat "$cpu_file.before"); after=$(cat "$cpu_file.after")
    ms=$(( after - before ))
    if [ -z "$best" ] || [ "$ms" -lt "$best" ]; then best=$ms; fi
  done
  echo "$best"
}
# Start-up: tessera opens its heavy module (OpenCV, OSMesa, ODE, Ipopt, HDF5...) only when a
# script first calls one of its builtins; the second row pays for that once.
empty=$(best_ms "$build/tessera" -e 'nil')
heavy=$(best_ms "$build/tessera" -e 'pick("o1")')
lua_empty=$(best_ms lua5.4 -e '')
python_empty=$(best_ms $python -c pass)
echo "start-up, CPU ms (best of 5):"
printf "  %-44s %6s ms  (%s x python3)\n" "tessera -e 'nil'" "$empty" "$(awk "BEGIN{printf \"%.2f\", $empty/$python_empty}")"
printf "  %-44s %6s ms\n" "tessera -e 'pick(\"o1\")' (opens the heavy module)" "$heavy"
printf "  %-44s %6s ms\n" "lua5.4 -e ''" "$lua_empty"
printf "  %-44s %6s ms\n" "python3 -c pass" "$python_empty"
printf "%-8s %10s %10s %10s %12s %12s\n" program tessera lua5.4 python3 tess/python tess/lua
for p in fib loop list string; do
  # the programs must agree before their times mean anything
  out_t=$("$tessera" "$here/$p.tess"); out_l=$(lua5.4 "$here/$p.lua"); out_p=$($python "$here/$p.py")
  if [ "$out_t" != "$out_p" ] || [ "$out_t" != "$out_l" ]; then
    echo "$p: outputs differ: tessera=$out_t lua=$out_l python=$out_p" >&2; exit 1
  fi
  t=$(best_ms "$tessera" "$here/$p.tess")
  l=$(best_ms lua5.4 "$here/$p.lua")
  y=$(best_ms $python "$here/$p.py")
  printf "%-8s %8s ms %8s ms %8s ms %12s %12s\n" "$p" "$t" "$l" "$y" \
    "$(awk "BEGIN{printf \"%.2f\", $t/$y}")" "$(awk "BEGIN{printf \"%.2f\", $t/$l}")"
done

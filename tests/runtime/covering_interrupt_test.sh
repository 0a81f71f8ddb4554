#!/usr/bin/env bash
# Ctrl-C (SIGINT) stops a long covering() search as it stops a loop: an `interrupted` error,
# exit 1, within seconds rather than after the search.
# usage: covering_interrupt_test.sh TESSERA
set -euo pipefail
tessera="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
{
  echo "space Big {"
  for i in $(seq 1 16); do echo "  f$i: 1..8"; done
  echo "}"
  echo "print(covering(Big, strength: 4, time_limit: 600))"
} > "$dir/big.tess"
"$tessera" run "$dir/big.tess" --out "$dir/out" > "$dir/stdout" 2> "$dir/err" &
pid=$!
# Interrupt once the search runs: 1.5 s of CPU time, however loaded the machine.
for _ in $(seq 1 1200); do
  [ "$(awk '{print $14 + $15}' "/proc/$pid/stat")" -gt "$(( $(getconf CLK_TCK) * 3 / 2 ))" ] && break
  sleep 0.05
done
kill -INT "$pid"
start=$(date +%s)
status=0
wait "$pid" || status=$?
took=$(( $(date +%s) - start ))
[ "$status" -eq 1 ] || { echo "exit status $status, expected 1"; cat "$dir/err"; exit 1; }
grep -q "error: covering(): interrupted" "$dir/err" || { echo "no 'interrupted' error"; cat "$dir/err"; exit 1; }
[ "$took" -lt 30 ] || { echo "took $took s to stop"; exit 1; }
echo "interrupted covering() after the signal in $took s"

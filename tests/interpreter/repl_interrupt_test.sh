#!/usr/bin/env bash
# Ctrl-C (SIGINT) stops a runaway loop in the REPL and the session goes on.
# usage: repl_interrupt_test.sh TESSERA
set -euo pipefail
tessera="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
mkfifo "$dir/in"
"$tessera" repl < "$dir/in" > "$dir/out" 2> "$dir/err" &
pid=$!
exec 3> "$dir/in"
echo 'let before = 41' >&3
echo 'var i = 0' >&3
echo 'while true { i = i + 1 }' >&3
# Interrupt only once the loop runs: a Ctrl-C at the prompt would drop a line instead. The REPL
# never waits for input before the loop (every line is already written), and starting takes well
# under a second of CPU, so 1.5 s of CPU time means it is looping, however loaded the machine.
for _ in $(seq 1 1200); do
  [ "$(awk '{print $14 + $15}' "/proc/$pid/stat")" -gt "$(( $(getconf CLK_TCK) * 3 / 2 ))" ] && break
  sleep 0.05
done
kill -INT "$pid"
sleep 0.5
echo 'before + 1' >&3
echo 'i > 0' >&3
exec 3>&-
wait "$pid"
grep -q "error: interrupted" "$dir/err" || { echo "no 'interrupted' error"; cat "$dir/err"; exit 1; }
[ "$(cat "$dir/out")" = "$(printf '42\ntrue')" ] || { echo "session lost:"; cat "$dir/out"; exit 1; }
echo "interrupted the loop and kept the session"

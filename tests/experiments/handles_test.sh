#!/usr/bin/env bash
# Stages as handles under the local executor (the default): handles.tess gives the same printed
# results and the same policy and result files, bit for bit, as --executor inline (one stage at
# a time, in this process); its two training runs run at the same time with --jobs 2; a worker
# killed with kill -9 runs again, and a driver killed with kill -9 leaves a cache that a rerun
# finishes with the same bytes. On a terminal the driver shows the stages done, running and
# queued.
# usage: handles_test.sh TESSERA
set -euo pipefail
tessera="$1"
here="$(cd "$(dirname "$0")" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
script="$here/handles.tess"

same_as_inline() {  # $1: the run's --out; $2: what it printed
  cmp "$work/inline.txt" "$2" || { echo "FAIL: $1 printed other results"; exit 1; }
  for f in "$work"/inline/cache/*.tpol "$work"/inline/cache/*.tpol.json "$work"/inline/cache/result-*.json; do
    cmp "$f" "$1/cache/$(basename "$f")" || { echo "FAIL: $1 made another $(basename "$f")"; exit 1; }
  done
}

# The training runs' workers, children of the driver $1 that log a training run.
trainers() { for p in $(pgrep -P "$1"); do ls -l "/proc/$p/fd/2" 2> /dev/null | grep -q "train_policy.log" && echo "$p"; done; true; }

"$tessera" run "$script" --out "$work/inline" --executor inline > "$work/inline.txt"

"$tessera" run "$script" --out "$work/local" --jobs 2 > "$work/local.txt" 2> "$work/local.err" &
driver=$!
both=0
for _ in $(seq 1 600); do
  [ "$(trainers "$driver" | wc -l)" = 2 ] && { both=1; break; }
  kill -0 "$driver" 2> /dev/null || break
  sleep 0.05
done
wait "$driver" || { echo "FAIL: the local run failed"; cat "$work/local.err"; exit 1; }
[ "$both" = 1 ] || { echo "FAIL: the two training runs did not run at the same time"; exit 1; }
same_as_inline "$work/local" "$work/local.txt"
[ "$(ls "$work"/local/logs/*.log | wc -l)" = 4 ] || { echo "FAIL: expected 4 worker logs"; ls "$work/local/logs"; exit 1; }

# kill -9 of one training worker: it runs again, and the results are the same.
"$tessera" run "$script" --out "$work/worker" --jobs 2 > "$work/worker.txt" 2> "$work/worker.err" &
driver=$!
victim=""
for _ in $(seq 1 600); do
  victim="$(trainers "$driver" | sed -n 1p)"  # not head: SIGPIPE under pipefail
  [ -n "$victim" ] && break
  sleep 0.05
done
[ -n "$victim" ] || { echo "FAIL: no training worker started"; exit 1; }
sleep 0.5
kill -9 "$victim"
wait "$driver" || { echo "FAIL: the run failed after its worker was killed"; cat "$work/worker.err"; exit 1; }
grep -q "^warning: train_policy() at .*handles.tess:[0-9]*:[0-9]*: its worker $victim was killed by signal 9 (Killed); it runs again in a new worker$" "$work/worker.err" ||
  { echo "FAIL: no warning that worker $victim runs again"; cat "$work/worker.err"; exit 1; }
same_as_inline "$work/worker" "$work/worker.txt"

# kill -9 of the driver while its workers train: they stop with it, and a rerun finishes.
"$tessera" run "$script" --out "$work/driver" --jobs 2 > /dev/null 2>&1 &
driver=$!
for _ in $(seq 1 600); do
  [ -n "$(trainers "$driver")" ] && break
  sleep 0.05
done
workers="$(pgrep -P "$driver" || true)"
[ -n "$workers" ] || { echo "FAIL: no worker started"; exit 1; }
sleep 0.5
kill -9 "$driver"
wait "$driver" 2> /dev/null || true
for _ in $(seq 1 40); do
  alive=""
  for p in $workers; do kill -0 "$p" 2> /dev/null && alive="$alive $p"; done
  [ -z "$alive" ] && break
  sleep 0.05
done
[ -z "$alive" ] || { echo "FAIL: workers$alive outlived their driver"; exit 1; }
"$tessera" run "$script" --out "$work/driver" --jobs 2 > "$work/driver.txt" 2> "$work/driver.err" ||
  { echo "FAIL: the rerun after the killed driver failed"; cat "$work/driver.err"; exit 1; }
same_as_inline "$work/driver" "$work/driver.txt"
if ls "$work"/driver/cache/*.lock "$work"/driver/cache/*.tmp* > /dev/null 2>&1; then
  echo "FAIL: a lock or temporary remains"; ls "$work/driver/cache"; exit 1
fi

# On a terminal (script(1) gives it one): the status line of the stages, with the rate and the
# time left once one is made. The demos come from the cache.
mkdir -p "$work/tty/cache"
cp "$work"/inline/cache/demos-*.hdf5 "$work/tty/cache/"
script -qefc "'$tessera' run '$script' --out '$work/tty' --jobs 2" /dev/null > "$work/tty.txt" ||
  { echo "FAIL: the run on a terminal failed"; cat "$work/tty.txt"; exit 1; }
grep -aEq "stages: 1 done, 2 running \(train_policy, train_policy\), 1 queued, [0-9]+ s" "$work/tty.txt" ||
  { echo "FAIL: no status line of the two training runs"; cat -v "$work/tty.txt" | tail -5; exit 1; }
grep -aEq "stages: 3 done, 1 running \(evaluate\), 0 queued, [0-9]+ s, [0-9.]+ made/min, about [0-9]+ s left" "$work/tty.txt" ||
  { echo "FAIL: no status line with the rate and the time left"; cat -v "$work/tty.txt" | tail -5; exit 1; }
echo "PASS"

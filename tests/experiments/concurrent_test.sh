#!/usr/bin/env bash
# Two runs of one script on one --out at once share its cache: both succeed, each stage (demos,
# training, evaluation) is made once, by whichever run takes its lock, while the other waits and
# then finds it cached, and both print what a single run prints. No lock or temporary remains,
# not even one a killed run left. Ctrl-C ends a run's wait for another.
# usage: concurrent_test.sh TESSERA
set -euo pipefail
tessera="$1"
here="$(cd "$(dirname "$0")" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
script="$here/concurrent_demos.tess"

"$tessera" run "$script" --out "$work/ref" --jobs 1 > "$work/ref.txt"

# A temporary a killed run left (a training checkpoint's): the owner of the entry removes it.
mkdir -p "$work/shared/cache"
policy="$(basename "$(ls "$work"/ref/cache/policy-*.tpol)")"
echo stray > "$work/shared/cache/$policy.partial.tmp99999"

"$tessera" run "$script" --out "$work/shared" --jobs 1 > "$work/a.txt" 2> "$work/a.err" &
a=$!
"$tessera" run "$script" --out "$work/shared" --jobs 1 > "$work/b.txt" 2> "$work/b.err" &
b=$!
status=0
wait "$a" || { echo "FAIL: the first run exited $?"; cat "$work/a.err"; status=1; }
wait "$b" || { echo "FAIL: the second run exited $?"; cat "$work/b.err"; status=1; }
[ "$status" -eq 0 ] || exit 1
cmp "$work/ref.txt" "$work/a.txt" || { echo "FAIL: the first run's output differs from a single run's"; exit 1; }
cmp "$work/ref.txt" "$work/b.txt" || { echo "FAIL: the second run's output differs from a single run's"; exit 1; }
cat "$work/a.err" "$work/b.err" | grep -q "demos demos-.*\.hdf5: waiting for another run that is making it" ||
  { echo "FAIL: neither run waited for the other's demos"; cat "$work/a.err" "$work/b.err"; exit 1; }

# stages.csv: each stage made once and found cached once.
log="$work/shared/stages.csv"
for stage in demos train evaluate; do
  made="$(grep -c "^$stage,.*,made," "$log" || true)"
  cached="$(grep -c "^$stage,.*,cached," "$log" || true)"
  [ "$made" = 1 ] && [ "$cached" = 1 ] ||
    { echo "FAIL: $stage made $made times and found cached $cached times, not once each"; cat "$log"; exit 1; }
done
grep -q "^demos,.*,made,32,demos," "$log" || { echo "FAIL: the demos were not all made by one run"; cat "$log"; exit 1; }

leftover="$(cd "$work/shared/cache" && ls -a | grep -E '\.lock|\.tmp|\.parts|\.partial' || true)"
[ -z "$leftover" ] || { echo "FAIL: left in the cache: $leftover"; exit 1; }

# Ctrl-C ends a wait: the waiting run stops with an error naming the lock; the owner finishes.
"$tessera" run "$script" --out "$work/int" --jobs 1 --set per_tuple=24 > /dev/null 2> "$work/owner.err" &
a=$!
for _ in $(seq 1 400); do ls "$work"/int/cache/demos-*.lock > /dev/null 2>&1 && break; sleep 0.02; done
"$tessera" run "$script" --out "$work/int" --jobs 1 --set per_tuple=24 > /dev/null 2> "$work/waiter.err" &
b=$!
for _ in $(seq 1 400); do grep -q "waiting for another run" "$work/waiter.err" && break; sleep 0.02; done
grep -q "waiting for another run" "$work/waiter.err" || { echo "FAIL: the second run did not wait"; cat "$work/waiter.err"; exit 1; }
kill -INT "$b"
status=0
wait "$b" || status=$?
[ "$status" = 1 ] || { echo "FAIL: the interrupted waiter exited $status, not 1"; cat "$work/waiter.err"; exit 1; }
# The lock's holder is the owner's stage worker (a child of the run $a).
grep -Eq "error: demos\(\): interrupted while waiting for '.*demos-.*\.hdf5\.lock' \(held by .* pid [0-9]+ since " "$work/waiter.err" ||
  { echo "FAIL: the interrupted waiter did not say what it waited for"; cat "$work/waiter.err"; exit 1; }
wait "$a" || { echo "FAIL: the owner failed after its waiter was interrupted"; cat "$work/owner.err"; exit 1; }
echo "PASS"

#!/usr/bin/env bash
# A run killed with SIGKILL during demo generation and during training resumes: finished demo
# shards are reused, training continues from its last checkpoint, the results equal an
# uninterrupted run's bit for bit, and no half-written file remains. An evaluation one of whose
# workers is killed completes, with the same results as an undisturbed one.
# usage: resume_test.sh TESSERA
set -euo pipefail
tessera="$1"
here="$(cd "$(dirname "$0")" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# Reference: an uninterrupted run.
"$tessera" run "$here/kill_demos.tess" --out "$work/ref" --jobs 2 > "$work/ref.txt"

# Kill demo generation once some shards are complete, then rerun.
"$tessera" run "$here/kill_demos.tess" --out "$work/run" --jobs 2 > /dev/null 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  if ls "$work"/run/cache/*.parts/shard-*.hdf5 > /dev/null 2>&1; then break; fi
  sleep 0.05
done
kill -9 "$pid" 2>/dev/null || { echo "FAIL: generation finished before it could be killed"; exit 1; }
wait "$pid" 2>/dev/null || true
pkill -9 -P "$pid" 2>/dev/null || true
sleep 0.2
if ls "$work"/run/cache/demos-*.hdf5 > /dev/null 2>&1; then echo "FAIL: a dataset appeared though generation was killed"; exit 1; fi
"$tessera" run "$here/kill_demos.tess" --out "$work/run" --jobs 2 > "$work/run.txt" 2> "$work/run.err"
grep -q "demos found from an interrupted run" "$work/run.err" || { echo "FAIL: the rerun did not reuse finished shards"; cat "$work/run.err"; exit 1; }
cmp "$work/ref.txt" "$work/run.txt" || { echo "FAIL: the resumed dataset differs from an uninterrupted run's"; exit 1; }

# Kill training after its first checkpoint, then rerun: the dataset is reused, training resumes
# mid-way from the checkpoint, and the policy's bytes equal an uninterrupted run's.
"$tessera" run "$here/kill_train.tess" --out "$work/train" --set steps=20 > /dev/null
dataset="$(ls "$work"/train/cache/demos-*.hdf5)"
before="$(stat -c %Y.%i "$dataset")"
"$tessera" run "$here/kill_train.tess" --out "$work/train" > /dev/null 2>&1 &
pid=$!
for _ in $(seq 1 2400); do  # the first checkpoint is at step 1000 of 6000 (about 15 s in all)
  if ls "$work"/train/cache/policy-*.tpol.partial > /dev/null 2>&1; then break; fi
  sleep 0.05
done
kill -9 "$pid" 2>/dev/null || { echo "FAIL: training finished before it could be killed"; exit 1; }
wait "$pid" 2>/dev/null || true
partial="$(ls "$work"/train/cache/policy-*.tpol.partial 2>/dev/null)" || { echo "FAIL: no training checkpoint was written"; exit 1; }
cp "$partial" "$work/partial"
for f in "$work"/train/cache/policy-*.tpol; do
  [ -e "$f" ] || continue
  "$tessera" -e "print(load(\"$f\").steps)" | grep -qx 20 || { echo "FAIL: a policy file other than the finished 20-step one exists: $f"; exit 1; }
done
out="$("$tessera" run "$here/kill_train.tess" --out "$work/train" 2> "$work/train.err")"
[ "$out" = "6000" ] || { echo "FAIL: the rerun printed '$out', not 6000"; cat "$work/train.err"; exit 1; }
grep -Eq "^train policy-[0-9a-f]+: resuming from step [1-5]000 of 6000 " "$work/train.err" ||
  { echo "FAIL: the rerun did not resume from the training checkpoint"; cat "$work/train.err"; exit 1; }
[ ! -e "$partial" ] || { echo "FAIL: the training checkpoint remains after training finished: $partial"; exit 1; }
[ "$(stat -c %Y.%i "$dataset")" = "$before" ] || { echo "FAIL: the dataset was made again"; exit 1; }
# The stage log says so too: the last run found its dataset cached and finished all 6000 steps.
tail -n 2 "$work/train/stages.csv" | grep -q '^demos,demos-.*,cached,0,,' || { echo "FAIL: stages.csv lacks the cached dataset"; cat "$work/train/stages.csv"; exit 1; }
tail -n 1 "$work/train/stages.csv" | grep -q '^train,policy-.*,made,6000,steps,' || { echo "FAIL: stages.csv lacks the training run"; cat "$work/train/stages.csv"; exit 1; }

# Reference: the same training uninterrupted, from step 0, since the checkpoint it finds is
# truncated: it is named in a warning and replaced.
policy="${partial%.partial}"
mv "$policy" "$work/resumed.tpol"
mv "$policy.json" "$work/resumed.tpol.json"
head -c 5000 "$work/partial" > "$partial"
"$tessera" run "$here/kill_train.tess" --out "$work/train" > /dev/null 2> "$work/ref_train.err"
if grep -q "resuming" "$work/ref_train.err"; then echo "FAIL: the reference run resumed"; exit 1; fi
grep -q "^warning: checkpoint '$partial': payload size .* (truncated or padded); training starts again from step 0$" "$work/ref_train.err" ||
  { echo "FAIL: the truncated checkpoint was not named"; cat "$work/ref_train.err"; exit 1; }
[ ! -e "$partial" ] || { echo "FAIL: the truncated checkpoint remains"; exit 1; }
cmp "$work/resumed.tpol" "$policy" || { echo "FAIL: the resumed policy differs from an uninterrupted run's"; exit 1; }
cmp "$work/resumed.tpol.json" "$policy.json" || { echo "FAIL: the resumed policy's description differs"; exit 1; }

# Kill one worker of an evaluation part way: its episodes run again in a new worker.
"$tessera" run "$here/kill_evaluate.tess" --out "$work/eval_ref" --jobs 2 > "$work/eval_ref.txt"
"$tessera" run "$here/kill_evaluate.tess" --out "$work/eval" --jobs 2 > "$work/eval.txt" 2> "$work/eval.err" &
pid=$!
worker=""
for _ in $(seq 1 600); do
  # The evaluation's worker processes are children of the stage's worker, the driver's child.
  worker="$(for stage in $(pgrep -P "$pid"); do pgrep -P "$stage"; done | sed -n 1p)" && [ -n "$worker" ] && break
  sleep 0.05
done
[ -n "$worker" ] || { echo "FAIL: the evaluation started no worker"; exit 1; }
sleep 1
kill -9 "$worker" || { echo "FAIL: the worker $worker was gone before it could be killed"; exit 1; }
wait "$pid" || { echo "FAIL: the evaluation failed after its worker was killed"; cat "$work/eval.err"; exit 1; }
grep -q "^warning: parallel_map: item [0-9]*: worker $worker killed by signal 9 (Killed); it runs again in a new worker$" "$work/eval.err" ||
  { echo "FAIL: no warning that worker $worker was replaced"; cat "$work/eval.err"; exit 1; }
cmp "$work/eval_ref.txt" "$work/eval.txt" || { echo "FAIL: the evaluation differs from an undisturbed one"; exit 1; }

grep -h "resuming" "$work/train.err"
grep -h "^warning: parallel_map" "$work/eval.err"
grep -h "^warning: checkpoint" "$work/ref_train.err"
echo "PASS"

#!/usr/bin/env bash
# The Slurm executor on a real one-node cluster that this test starts (slurm_cluster.sh):
# - toy.tess run with --executor slurm gives the same printed results, policies and result files,
#   bit for bit, as with --executor inline (in this process, one stage at a time) and with the
#   default local executor (forked workers, stages at the same time);
# - the trainings are queued behind the demos' merge job and the evaluation behind the trainings
#   (sbatch --dependency=afterok), before the demos are made;
# - a camera training's pose encoder is pretrained by a job of its own, queued behind the merge,
#   and gives the same encoder, policy and result as inline;
# - a second run submits nothing and prints the same;
# - without sbatch on PATH, with a cancelled job, with the controller down and with a truncated
#   output, the run stops with an error naming the stage (and the job's log), and a rerun
#   resumes;
# - under a MaxArraySize of 1 the shards of one call go as several arrays, and on two nodes with
#   --slurm "--exclusive" the jobs run on both, with the same results;
# - a failed demo shard cancels the jobs queued behind it, and the error names the shard's stage.
# The cluster is stopped however the test ends; the test ends by itself within 400 s.
# usage: slurm_experiment_test.sh TESSERA
set -euo pipefail
[ -n "${SLURM_EXPERIMENT_TEST_TIMED:-}" ] || SLURM_EXPERIMENT_TEST_TIMED=1 exec timeout 400 bash "$0" "$@"
tessera="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
here="$(cd "$(dirname "$0")" && pwd)"
work="$(mktemp -d)"
trap '"$here/slurm_cluster.sh" stop "$work/cluster"; rm -rf "$work"' EXIT
trap 'exit 1' INT TERM # so that timeout's SIGTERM still runs the EXIT trap
cd "$work"

env="$("$here/slurm_cluster.sh" start "$work/cluster")"
eval "$env"
# sbatch through a wrapper that logs when it was called, and with what.
mkdir bin
cat > bin/sbatch << EOF
#!/bin/sh
echo "\$(date +%s.%N) \$*" >> "$work/sbatch.log"
exec "$(command -v sbatch)" "\$@"
EOF
chmod +x bin/sbatch
export PATH="$work/bin:$PATH"

"$tessera" run "$here/toy.tess" --out inline --executor inline > inline.txt
"$tessera" run "$here/toy.tess" --out local > local.txt
"$tessera" run "$here/toy.tess" --out slurm --executor slurm > slurm.txt 2> slurm.err ||
  { echo "FAIL: the slurm run failed"; cat slurm.err; exit 1; }
for run in local slurm; do
  cmp inline.txt $run.txt || { echo "FAIL: --executor $run printed other results"; exit 1; }
  for f in inline/cache/*.tpol inline/cache/*.tpol.json inline/cache/result-*.json; do
    cmp "$f" "$run/cache/$(basename "$f")" ||
      { echo "FAIL: --executor $run made another $(basename "$f")"; exit 1; }
  done
done
logs="$(ls slurm/cache/slurm/logs | wc -l)"
[ "$logs" = 6 ] || { echo "FAIL: expected 6 job logs (2 shards, their merge, 2 trainings, 1 evaluation), got $logs"; exit 1; }
# Each call was queued behind the jobs of the values it reads, before those were made.
grep -c -- "--job-name=tessera-merge .*--dependency=afterok:[0-9]* " sbatch.log | grep -qx 1 ||
  { echo "FAIL: the merge was not queued behind the shards"; cat sbatch.log; exit 1; }
grep -c -- "--job-name=tessera-train .*--dependency=afterok:[0-9]* " sbatch.log | grep -qx 2 ||
  { echo "FAIL: the trainings were not queued behind the merge"; cat sbatch.log; exit 1; }
grep -c -- "--job-name=tessera-evaluate .*--dependency=afterok:[0-9]*:[0-9]* " sbatch.log | grep -qx 1 ||
  { echo "FAIL: the evaluation was not queued behind both trainings"; cat sbatch.log; exit 1; }
made="$(date -r slurm/cache/demos-*.hdf5 +%s.%N)"
last_train="$(grep -- "--job-name=tessera-train " sbatch.log | tail -n 1 | cut -d' ' -f1)"
awk -v a="$last_train" -v b="$made" 'BEGIN { exit !(a < b) }' ||
  { echo "FAIL: the trainings were submitted after the demos were made"; exit 1; }
grep -c ",made," slurm/stages.csv | grep -qx 4 || { echo "FAIL: stages.csv lacks the made stages"; cat slurm/stages.csv; exit 1; }

"$tessera" run "$here/toy_pose.tess" --out pose_inline --executor inline > pose_inline.txt
: > sbatch.log
"$tessera" run "$here/toy_pose.tess" --out pose --executor slurm > pose.txt 2> pose.err ||
  { echo "FAIL: the camera run failed"; cat pose.err; exit 1; }
cmp pose_inline.txt pose.txt || { echo "FAIL: the camera run printed other results"; exit 1; }
for f in pose_inline/cache/encoder-*.tenc pose_inline/cache/*.tpol pose_inline/cache/result-*.json; do
  cmp "$f" "pose/cache/$(basename "$f")" || { echo "FAIL: the camera run made another $(basename "$f")"; exit 1; }
done
grep -q -- "--job-name=tessera-pretrain .*--dependency=afterok:[0-9]* " sbatch.log ||
  { echo "FAIL: the pretraining was not a job queued behind the merge"; cat sbatch.log; exit 1; }

"$tessera" run "$here/toy.tess" --out slurm --executor slurm > again.txt
cmp inline.txt again.txt || { echo "FAIL: the rerun printed other results"; exit 1; }
[ "$(ls slurm/cache/slurm/logs | wc -l)" = "$logs" ] || { echo "FAIL: the rerun submitted jobs"; exit 1; }

# No sbatch on PATH: the run stops before anything runs.
if env PATH=/nonexistent "$tessera" run "$here/toy.tess" --out nosbatch --executor slurm > /dev/null 2> nosbatch.err; then
  echo "FAIL: the run without sbatch succeeded"; exit 1
fi
grep -q "error: demos(): --executor slurm: sbatch is not on PATH" nosbatch.err ||
  { echo "FAIL: no error naming the missing sbatch"; cat nosbatch.err; exit 1; }

# A training job cancelled while it runs: the error names the stage, the job's state and its log.
"$tessera" run "$here/toy.tess" --out cancel --executor slurm --set steps=100000 > /dev/null 2> cancel.err &
driver=$!
job=""
for _ in $(seq 1 300); do
  job="$(squeue -h -n tessera-train -t R -o %i | head -n 1)"
  [ -n "$job" ] && break
  sleep 0.2
done
[ -n "$job" ] || { echo "FAIL: no training job ran"; cat cancel.err; exit 1; }
scancel "$job"
if wait "$driver"; then echo "FAIL: the run with a cancelled job succeeded"; exit 1; fi
scancel -n tessera-train 2> /dev/null || true # the other training run
grep -Eq "error: train_policy\(\): slurm: train stage [0-9a-f]+ \(job ${job}, CANCELLED[^)]*\): it wrote no .*policy-.*\.tpol; log: .*/train-${job}\.log" cancel.err ||
  { echo "FAIL: the cancelled job's error does not name its stage, state and log"; cat cancel.err; exit 1; }
grep -q "^demos,.*,made," cancel/stages.csv || { echo "FAIL: the demos were not made"; exit 1; }

# The controller down: sbatch cannot submit, and the error names the stage.
"$tessera" run "$here/toy.tess" --out slurm --executor slurm --set steps=150 > /dev/null 2> down_ok.err
kill -9 "$(cat cluster/slurmctld.pid)"
if "$tessera" run "$here/toy.tess" --out slurm --executor slurm --set steps=300 > /dev/null 2> down.err; then
  echo "FAIL: the run without a controller succeeded"; exit 1
fi
grep -Eq "error: train_policy\(\): slurm: sbatch did not take the 1 train stage\(s\), first train stage [0-9a-f]+: .*(contact|connect)" down.err ||
  { echo "FAIL: no error naming the stage sbatch could not submit"; cat down.err; exit 1; }

# The controller stops answering (SIGSTOP) while a training job runs: after
# TESSERA_SLURM_PATIENCE seconds the run stops with an error naming the stage, and that the jobs
# may still run. The controller then goes on, and the job is cancelled.
"$here/slurm_cluster.sh" stop "$work/cluster"
eval "$("$here/slurm_cluster.sh" start "$work/cluster")"
# Its demos made first, on this machine: with 3 s of patience, a controller merely slow on a
# loaded machine while the demo jobs ran would end the run before the training job is queued.
"$tessera" run "$here/toy.tess" --out silent --set steps=1 > /dev/null 2>&1
TESSERA_SLURM_PATIENCE=3 "$tessera" run "$here/toy.tess" --out silent --executor slurm --set steps=100000 > /dev/null 2> silent.err &
driver=$!
# Waits for the training job to run.
for _ in $(seq 1 900); do
  [ -n "$(squeue -h -n tessera-train -t R -o %i)" ] && break
  sleep 0.2
done
[ -n "$(squeue -h -n tessera-train -t R -o %i)" ] ||
  { echo "FAIL: no training job ran within 180 s"; cat silent.err; exit 1; }
kill -STOP "$(cat cluster/slurmctld.pid)"
if wait "$driver"; then echo "FAIL: the run with a silent controller succeeded"; exit 1; fi
kill -CONT "$(cat cluster/slurmctld.pid)"
scancel -n tessera-train
grep -Eq "error: train_policy\(\): slurm: the controller has not answered for 3 s while job [0-9]+ \(train stage [0-9a-f]+, \.\.\.\) was queued: .*the jobs may still run: run the script again to resume" silent.err ||
  { echo "FAIL: no error naming the silent controller and the stage"; cat silent.err; exit 1; }

# Resumes: a rerun of the cancelled run with the controller back reuses the demos. The new
# cluster has two nodes and a MaxArraySize of 1: the two demo shards of a new run go as two
# arrays, and its jobs, each taking a whole node, run on both nodes.
"$here/slurm_cluster.sh" stop "$work/cluster"
eval "$(SLURM_MAX_ARRAY_SIZE=1 "$here/slurm_cluster.sh" start "$work/cluster" 2)"
"$tessera" run "$here/toy.tess" --out cancel --executor slurm > resumed.txt 2> resumed.err ||
  { echo "FAIL: the rerun after the cancelled job failed"; cat resumed.err; exit 1; }
grep -q "^demos,.*,cached," cancel/stages.csv || { echo "FAIL: the rerun made the demos again"; exit 1; }
"$tessera" run "$here/toy.tess" --out split --executor slurm --slurm "--exclusive" > split.txt
cmp inline.txt split.txt || { echo "FAIL: the run with split arrays on two nodes printed other results"; exit 1; }
nodes="$(scontrol -o show jobs | grep -o " NodeList=n[12] " | sort -u | wc -l)"
[ "$nodes" = 2 ] || { echo "FAIL: the jobs did not run on both nodes"; scontrol -o show jobs; exit 1; }
[ "$(ls split/cache/slurm/logs/demos-*_0.log | wc -l)" = 2 ] ||
  { echo "FAIL: the demo shards did not go as two arrays of one"; ls split/cache/slurm/logs; exit 1; }

# A node whose output arrives truncated: the error names the stage and the file, which is moved
# aside; a rerun makes it again. The jobs run a wrapper (TESSERA_WORKER) that cuts the
# evaluation's result short.
cat > truncating.sh << EOF
#!/bin/sh
"$tessera" "\$@" || exit
grep -q '"kind": "evaluate"' "\$2" || exit 0
truncate -s 100 "\$(sed -n 's/^ "output": "\(.*\)",\{0,1\}\$/\1/p' "\$2")"
EOF
chmod +x truncating.sh
if TESSERA_WORKER="$work/truncating.sh" "$tessera" run "$here/toy.tess" --out truncated --executor slurm > /dev/null 2> truncated.err; then
  echo "FAIL: the run with a truncated result succeeded"; exit 1
fi
grep -Eq "error: evaluate\(\): slurm: evaluate stage [0-9a-f]+ \(job [0-9_]+, COMPLETED[^)]*\): its output is damaged: .*result-.*\.json.*\(moved aside to .*\.bad\)" truncated.err ||
  { echo "FAIL: the truncated result was not named"; cat truncated.err; exit 1; }
"$tessera" run "$here/toy.tess" --out truncated --executor slurm > truncated.txt
cmp inline.txt truncated.txt || { echo "FAIL: the rerun after the truncated result printed other results"; exit 1; }

# A demo shard that fails: the jobs queued behind it are cancelled, not left pending, and the
# error is the shard's, at the demos() call. A rerun resumes.
cat > failing.sh << EOF
#!/bin/sh
! grep -q '"kind": "demos"' "\$2" || { echo "shard planner crashed" >&2; exit 3; }
exec "$tessera" "\$@"
EOF
chmod +x failing.sh
if TESSERA_WORKER="$work/failing.sh" "$tessera" run "$here/toy.tess" --out failing --executor slurm > /dev/null 2> failing.err; then
  echo "FAIL: the run with a failing shard succeeded"; exit 1
fi
grep -Eq "toy.tess:6:[0-9]+: error: demos\(\): slurm: demos stage [0-9a-f]+ \(job [0-9_]+, FAILED, exit code 3:0\): it wrote no .*shard-0\.hdf5; log: " failing.err ||
  { echo "FAIL: the failed shard's error is not the demos call's"; cat failing.err; exit 1; }
for _ in $(seq 1 150); do [ -z "$(squeue -h -o %i)" ] && break; sleep 0.2; done
[ -z "$(squeue -h -o %i)" ] || { echo "FAIL: jobs are left in the queue"; squeue; exit 1; }
"$tessera" run "$here/toy.tess" --out failing --executor slurm > failing.txt
cmp inline.txt failing.txt || { echo "FAIL: the rerun after the failed shard printed other results"; exit 1; }
echo "PASS"

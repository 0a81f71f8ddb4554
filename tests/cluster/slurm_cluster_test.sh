#!/usr/bin/env bash
# slurm_cluster.sh starts a working cluster: a job array runs, a job depending on it (afterok) runs
# after it, a job that exits 1 is FAILED and a job depending on that one never runs. The cluster is
# stopped and its folder removed however the test ends; the whole test ends by itself within 120 s.
# usage: slurm_cluster_test.sh [NODES]   (NODES 1, the default, or 2)
set -euo pipefail
[ -n "${SLURM_CLUSTER_TEST_TIMED:-}" ] || SLURM_CLUSTER_TEST_TIMED=1 exec timeout 120 bash "$0" "$@"
nodes="${1:-1}"
here="$(cd "$(dirname "$0")" && pwd)"
work="$(mktemp -d)"
trap '"$here/slurm_cluster.sh" stop "$work/cluster"; rm -rf "$work"' EXIT
trap 'exit 1' INT TERM # so that timeout's SIGTERM still runs the EXIT trap

# Not eval "$(...)" directly: eval of an empty string succeeds, hiding a failed start.
env="$("$here/slurm_cluster.sh" start "$work/cluster" "$nodes")"
eval "$env"

# Waits until job $1 has left the queue (squeue lists pending and running jobs only).
wait_gone() {
  for _ in $(seq 1 300); do
    [ -n "$(squeue -h -j "$1" -o %i 2> /dev/null)" ] || return 0
    sleep 0.2
  done
  echo "FAIL: job $1 still queued after 60 s"; squeue; exit 1
}

array="$(sbatch --parsable --array=0-2 --output=/dev/null \
  --wrap "echo \$SLURM_ARRAY_TASK_ID > $work/out.\$SLURM_ARRAY_TASK_ID")"
cat="$(sbatch --parsable --dependency=afterok:"$array" --output=/dev/null \
  --wrap "cat $work/out.0 $work/out.1 $work/out.2 > $work/all")"
wait_gone "$cat"
[ "$(cat "$work/all" 2> /dev/null)" = "$(printf '0\n1\n2')" ] ||
  { echo "FAIL: the dependent job did not concatenate the array's outputs"; cat "$work/all"; exit 1; }
scontrol show job "$cat" | grep -q "JobState=COMPLETED" ||
  { echo "FAIL: the dependent job is not COMPLETED"; scontrol show job "$cat"; exit 1; }

# sacct does not work (no slurmdbd): a finished job's state comes from `scontrol show job`.
failed="$(sbatch --parsable --output=/dev/null --wrap 'exit 1')"
never="$(sbatch --parsable --dependency=afterok:"$failed" --output=/dev/null --wrap "touch $work/never")"
wait_gone "$failed"
scontrol show job "$failed" | grep -q "JobState=FAILED .*" ||
  { echo "FAIL: the job that exited 1 is not FAILED"; scontrol show job "$failed"; exit 1; }
scontrol show job "$failed" | grep -q "ExitCode=1:0" ||
  { echo "FAIL: the job that exited 1 has not exit code 1"; scontrol show job "$failed"; exit 1; }
for _ in $(seq 1 50); do
  [ "$(squeue -h -j "$never" -o %r)" = DependencyNeverSatisfied ] && break
  sleep 0.2
done
[ "$(squeue -h -j "$never" -o '%T %r')" = "PENDING DependencyNeverSatisfied" ] ||
  { echo "FAIL: the job depending on a failed one is not pending forever"; squeue -j "$never"; exit 1; }
scancel "$never"
wait_gone "$never"
[ ! -e "$work/never" ] || { echo "FAIL: the job depending on a failed one ran"; exit 1; }
echo PASS

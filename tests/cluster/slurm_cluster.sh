#!/usr/bin/env bash
# A real, self-contained Slurm cluster (munged, slurmctld, one or two slurmd) in one folder, for tests.
# Everything it makes (key, sockets, state, spool, logs, pids) stays inside DIR; nothing in /etc is
# read but the system's user and host tables. Only SLURM_CONF is needed by the client commands.
# usage: slurm_cluster.sh start DIR [NODES]   (NODES 1 or 2; prints `export SLURM_CONF=...` when ready;
#                                           SLURM_MAX_ARRAY_SIZE sets MaxArraySize, default 1001)
#        slurm_cluster.sh stop DIR            (idempotent; kills only what DIR/pids names)
set -euo pipefail

# Whether process $1 is alive and ours: its command line names $dir (a zombie's is empty).
ours() { { tr '\0' ' ' < "/proc/$1/cmdline"; } 2> /dev/null | grep -qF -- "$dir/"; }

# Cancel the cluster's jobs (killing slurmd leaves each running job's slurmstepd and processes
# behind), then kill the daemons DIR/pids names: SIGTERM, up to 3 s, then SIGKILL (a slurmd whose
# controller died ignores SIGTERM). A PID is only signalled while its command line still names DIR,
# so a PID the system has reused since is left alone.
stop() {
  local dir="$1" pid live
  [ -f "$dir/pids" ] || return 0
  if ours "$(cat "$dir/slurmctld.pid" 2> /dev/null)"; then
    # timeout: a client waits MessageTimeout (10 s) for a controller that does not answer.
    SLURM_CONF="$dir/slurm.conf" timeout 2 scancel --partition=debug 2> /dev/null || true
    for _ in $(seq 1 30); do
      [ -z "$(SLURM_CONF="$dir/slurm.conf" timeout 2 squeue -h -t R,CG -o %i 2> /dev/null)" ] && break
      sleep 0.1
    done
  fi
  while read -r pid; do if ours "$pid"; then kill -TERM "$pid" 2> /dev/null || true; fi; done < "$dir/pids"
  for _ in $(seq 1 30); do
    live=0
    while read -r pid; do ours "$pid" && live=1; done < "$dir/pids"
    [ "$live" = 1 ] || break
    sleep 0.1
  done
  while read -r pid; do if ours "$pid"; then kill -KILL "$pid" 2> /dev/null || true; fi; done < "$dir/pids"
  # The daemons' parent is gone, so init reaps them; wait a moment so none lingers as a zombie.
  for _ in $(seq 1 20); do
    live=0
    while read -r pid; do [ -e "/proc/$pid" ] && live=1; done < "$dir/pids"
    [ "$live" = 1 ] || break
    sleep 0.1
  done
  rm -f "$dir/pids"
}

# A random port nothing listens on and not one of the arguments, so two test runs rarely collide.
free_port() {
  local port
  while :; do
    port=$((20000 + RANDOM % 40000))
    [[ " $* " != *" $port "* ]] && [ -z "$(ss -Hltn "sport = :$port" 2> /dev/null)" ] && { echo "$port"; return; }
  done
}

fail() {
  echo "slurm_cluster.sh: $1" >&2
  # NAME.out, a daemon's stderr, copies NAME.log once that is open; it matters when there is none.
  for log in "$dir"/log/*.log "$dir"/log/*.out; do
    [ -s "$log" ] && [ ! -e "${log%.out}.log" ] && { echo "--- $log" >&2; tail -n 15 "$log" >&2; }
  done
  stop "$dir"
  exit 1
}

# Start a daemon in the background with no tie to the caller's terminal or pipes (a daemon holding
# stdout would keep `$(slurm_cluster.sh start DIR)` waiting forever) and record its PID.
daemon() {
  local name="$1"
  shift
  "$@" < /dev/null > "$dir/log/$name.out" 2>&1 &
  echo $! >> "$dir/pids"
}

start() {
  local nodes="${2:-1}" cpus ctld_port port1 port2 i
  [ "$nodes" = 1 ] || [ "$nodes" = 2 ] || { echo "slurm_cluster.sh: NODES must be 1 or 2" >&2; exit 2; }
  mkdir -p "$1"
  dir="$(cd "$1" && pwd)"
  [ ! -s "$dir/pids" ] || { echo "slurm_cluster.sh: $dir/pids exists; stop that cluster first" >&2; exit 2; }
  # A fresh start: a DIR used before keeps no jobs, nodes or logs of the last cluster.
  rm -rf "$dir"/{munge,state,spool,log}
  mkdir -p "$dir"/{munge,state,spool,log}
  # munged wants every folder on its socket's path to let others through (711); mktemp's folders
  # are 700, which --force turns from an error into a warning. Root may run it without --force.
  chmod 711 "$dir/munge"
  mungekey --create --keyfile "$dir/munge/munge.key" --force 2> "$dir/log/mungekey.log" || fail "mungekey failed"
  # Its other files are moved into DIR so that none is in /run or /var (it logs to stderr anyway).
  daemon munged munged --foreground --force --socket "$dir/munge/munge.socket.2" \
    --key-file "$dir/munge/munge.key" --pid-file "$dir/munge/munged.pid" \
    --seed-file "$dir/munge/munged.seed" --log-file "$dir/log/munged.log"
  for _ in $(seq 1 50); do [ -S "$dir/munge/munge.socket.2" ] && break; sleep 0.1; done
  [ -S "$dir/munge/munge.socket.2" ] || fail "munged did not make its socket"

  cpus="$(nproc)"
  ctld_port="$(free_port)"
  port1="$(free_port "$ctld_port")"
  port2="$(free_port "$ctld_port" "$port1")"
  : > "$dir/plugstack.conf" # so /etc/slurm/plugstack.conf is not read
  cat > "$dir/slurm.conf" << EOF
ClusterName=tessera
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$port1
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket.2
CredType=cred/munge
# The default cgroup tracker drains the node here (no systemd, no cgroup freezer).
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$dir/log/jobcomp.txt
MpiDefault=none
SwitchType=switch/none
PlugStackConfig=$dir/plugstack.conf
# select/linear hands out whole nodes and runs array tasks one by one.
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MaxArraySize=${SLURM_MAX_ARRAY_SIZE:-1001}
# Finished jobs stay visible to \`scontrol show job\` for 5 minutes.
MinJobAge=300
SchedulerParameters=batch_sched_delay=0
ReturnToService=2
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool/%n
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.%n.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.%n.log
EOF
  if [ "$nodes" = 1 ]; then
    echo "NodeName=localhost CPUs=$cpus State=UNKNOWN" >> "$dir/slurm.conf"
    names=(localhost)
  else
    # Two virtual nodes on this host, told apart by their ports.
    echo "NodeName=n1 NodeHostname=localhost Port=$port1 CPUs=$cpus State=UNKNOWN" >> "$dir/slurm.conf"
    echo "NodeName=n2 NodeHostname=localhost Port=$port2 CPUs=$cpus State=UNKNOWN" >> "$dir/slurm.conf"
    names=(n1 n2)
  fi
  echo "PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP" >> "$dir/slurm.conf"
  export SLURM_CONF="$dir/slurm.conf"

  daemon slurmctld slurmctld -D -f "$dir/slurm.conf"
  for i in "${names[@]}"; do
    mkdir -p "$dir/spool/$i"
    daemon "slurmd.$i" slurmd -D -f "$dir/slurm.conf" -N "$i"
  done
  while [ "$(sinfo -h -N -o '%T' 2> /dev/null | sort | uniq -c | tr -s ' ')" != " $nodes idle" ]; do
    while read -r pid; do ours "$pid" || fail "a daemon (pid $pid) exited"; done < "$dir/pids"
    [ "$SECONDS" -lt 30 ] || fail "the node(s) are not idle after 30 s: $(sinfo -h -N -o '%N %T %E' 2>&1 | tr '\n' ';')"
    sleep 0.1
  done
  echo "export SLURM_CONF=$dir/slurm.conf"
}

case "${1:-}" in
  start) [ $# -ge 2 ] || { echo "usage: $0 start DIR [NODES]" >&2; exit 2; }; start "$2" "${3:-1}" ;;
  stop) [ $# -eq 2 ] || { echo "usage: $0 stop DIR" >&2; exit 2; }; if [ -d "$2" ]; then stop "$(cd "$2" && pwd)"; fi ;;
  *) echo "usage: $0 start DIR [NODES] | stop DIR" >&2; exit 2 ;;
esac

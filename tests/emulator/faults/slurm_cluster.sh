# SPDX-License-Identifier: MIT
# A throwaway single-node Slurm cluster on this machine (sourced by slurm_campaign_test.sh
# and slurm_population_test.sh): munged, slurmctld and slurmd from Debian's packages,
# configured in a temporary folder, listening on localhost ports of their own, run as root
# without cgroups. StartCluster DIR; StopCluster stops every daemon it started, by its pid.
# The tests' common steps: fail MESSAGE; StartTestCluster DIR (root only, stopped on exit);
# WaitIdle LIMIT_S [POLL_S].

CLUSTER_PIDS=()
CLUSTER_SOCKET_DIR=""

# a TCP port nobody listens on
FreePort() {
  /usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'
}

StopCluster() {
  local pid
  for pid in "${CLUSTER_PIDS[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${CLUSTER_PIDS[@]}"; do
    for _ in $(seq 1 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$pid" 2>/dev/null || true
  done
  CLUSTER_PIDS=()
  [ -z "$CLUSTER_SOCKET_DIR" ] || rm -rf "$CLUSTER_SOCKET_DIR"
  CLUSTER_SOCKET_DIR=""
}

# StartCluster DIR: writes DIR/slurm.conf and a munge key, starts the three daemons, waits
# until the node is idle; exports SLURM_CONF.
StartCluster() {
  local d=$1 host cpus
  host=$(hostname -s)
  cpus=$(nproc)
  mkdir -p "$d/munge" "$d/state" "$d/spool" "$d/log"
  chmod 0700 "$d/munge"
  # munge: a fresh key, owner-only, the daemon on its own socket
  dd if=/dev/urandom of="$d/munge/munge.key" bs=1024 count=1 status=none
  chmod 0400 "$d/munge/munge.key"
  # the socket in a short folder of its own: a unix socket path has at most 107 bytes
  CLUSTER_SOCKET_DIR=$(mktemp -d /tmp/halemu-munge.XXXXXX)
  local socket=$CLUSTER_SOCKET_DIR/munge.socket
  munged --foreground --force --key-file="$d/munge/munge.key" --socket="$socket" \
    --pid-file="$d/munge/munged.pid" --log-file="$d/log/munged.log" \
    --seed-file="$d/munge/munged.seed" >"$d/log/munged.out" 2>&1 &
  CLUSTER_PIDS+=($!)
  for _ in $(seq 1 100); do [ -S "$socket" ] && break; sleep 0.1; done
  [ -S "$socket" ] || { echo "cluster: munged did not start:"; cat "$d/log/munged.out" "$d/log/munged.log"; return 1; }
  # slurmd's spool holds the job scripts (executed) and the steps' unix sockets (short
  # paths): the short /tmp folder, unless /tmp is mounted noexec
  local spool=$CLUSTER_SOCKET_DIR/spool
  if findmnt -no OPTIONS -T /tmp 2>/dev/null | grep -q noexec; then spool=$d/spool; fi
  mkdir -p "$spool"
  local ctld_port node_port
  ctld_port=$(FreePort)
  node_port=$(FreePort)
  cat >"$d/slurm.conf" <<CONF
ClusterName=halemutest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$node_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$d/state
SlurmdSpoolDir=$spool
SlurmctldPidFile=$d/slurmctld.pid
SlurmdPidFile=$d/slurmd.pid
SlurmctldLogFile=$d/log/slurmctld.log
SlurmdLogFile=$d/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
ReturnToService=2
MpiDefault=none
SwitchType=switch/none
MinJobAge=3600
SlurmctldTimeout=30
SlurmdTimeout=60
InactiveLimit=0
KillWait=10
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF=$d/slurm.conf
  slurmctld -D -i -f "$d/slurm.conf" >"$d/log/slurmctld.out" 2>&1 &
  CLUSTER_PIDS+=($!)
  slurmd -D -f "$d/slurm.conf" -N "$host" >"$d/log/slurmd.out" 2>&1 &
  CLUSTER_PIDS+=($!)
  # the node idle: the cluster takes jobs
  local state=""
  for _ in $(seq 1 120); do
    state=$(sinfo -h -N -o '%T' 2>/dev/null | head -1)
    [ "$state" = idle ] && return 0
    sleep 0.5
  done
  echo "cluster: the node is '$state' after 60 s, not idle"
  tail -n 30 "$d/log/slurmctld.log" "$d/log/slurmd.log" "$d/log/slurmctld.out" "$d/log/slurmd.out"
  return 1
}

# fail MESSAGE: the test fails, saying why
fail() { echo "FAIL: $*"; exit 1; }

# StartTestCluster DIR: the cluster of a test in DIR, stopped when the test's shell exits
# (its EXIT trap); the test fails if not root (slurmd starts the jobs as their user,
# SlurmUser=root) or if the cluster does not start.
StartTestCluster() {
  [ "$(id -u)" -eq 0 ] || fail "needs root (slurmd starts the jobs as their user; SlurmUser=root)"
  trap 'StopCluster' EXIT
  StartCluster "$1" || fail "the cluster did not start"
  echo "cluster up: $(sinfo -h -o '%P %D %T %c CPUs')"
}

# WaitIdle LIMIT_S [POLL_S]: waits until no job of the cluster is queued or running, polling
# every POLL_S seconds (default 2; generous: the machine is shared); fails after LIMIT_S.
WaitIdle() {
  local limit=$1 poll=${2:-2} t=0
  while [ -n "$(squeue -h -o %i)" ]; do
    sleep "$poll"
    t=$((t + poll))
    [ "$t" -lt "$limit" ] || { squeue; fail "jobs still queued after $limit s"; }
  done
}

#!/usr/bin/env bash
# A one-node Slurm cluster on this machine (slurmctld + slurmd on localhost, munge for auth),
# for testing `couette campaign --slurm` against a real Slurm. Needs root and Debian's slurm-wlm
# and munge packages.
#   scripts/slurm-local.sh up     # prints: export SLURM_CONF=...
#   scripts/slurm-local.sh down
# State, spool, logs and slurm.conf live under $COUETTE_SLURM_DIR (default /tmp/couette-slurm).
# Exit 0 when the cluster answers, non-zero with a one-line reason on stderr otherwise.
set -euo pipefail
dir=${COUETTE_SLURM_DIR:-/tmp/couette-slurm}
conf=$dir/slurm.conf
die() { echo "slurm-local: $*" >&2; exit 1; }

up() {
  [ "$(id -u)" -eq 0 ] || die "needs root (slurmd runs jobs as their user)"
  for b in slurmctld slurmd munged sbatch sinfo scontrol; do
    command -v "$b" >/dev/null || die "$b not found: apt-get install slurm-wlm munge"
  done
  [ -r /etc/munge/munge.key ] || die "/etc/munge/munge.key missing (the munge package creates it)"
  mkdir -p "$dir/state" "$dir/spool" /run/munge /var/log/munge /var/lib/munge
  chown munge:munge /run/munge /var/log/munge /var/lib/munge 2>/dev/null || true
  if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    runuser -u munge -- /usr/sbin/munged || die "munged does not start"
    for _ in $(seq 50); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.1; done
    munge -n | unmunge >/dev/null 2>&1 || die "munge does not answer"
  fi
  host=$(hostname -s)
  # The node line as slurmd sees this machine (real CPUs, sockets, cores, memory).
  node=$(slurmd -C | head -1 | sed "s/^NodeName=[^ ]*/NodeName=$host/")
  cat >"$conf" <<CONF
ClusterName=couette
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SlurmctldTimeout=30
SlurmdTimeout=30
$node State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF=$conf
  slurmctld -f "$conf" || die "slurmctld does not start (see $dir/slurmctld.log)"
  slurmd -f "$conf" || die "slurmd does not start (see $dir/slurmd.log)"
  for _ in $(seq 100); do
    state=$(sinfo -h -o %T 2>/dev/null | head -1 || true)
    case "$state" in idle*|mixed*|alloc*) echo "export SLURM_CONF=$conf"; return 0 ;; esac
    sleep 0.2
  done
  die "the node does not come up (state '${state:-none}'; see $dir/slurmd.log, $dir/slurmctld.log)"
}

down() {
  export SLURM_CONF=$conf
  for p in slurmd slurmctld; do
    if [ -f "$dir/$p.pid" ]; then
      pid=$(cat "$dir/$p.pid")
      kill "$pid" 2>/dev/null || true
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      rm -f "$dir/$p.pid"
    fi
  done
  rm -rf "$dir/state" "$dir/spool"
}

case "${1:-}" in
  up) up ;;
  down) down ;;
  *) echo "usage: $0 up|down" >&2; exit 2 ;;
esac

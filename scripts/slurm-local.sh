#!/usr/bin/env bash
# A real one-node Slurm cluster on this machine, for the sweep's cluster test
# (scripts/slurm-test.sh). Needs root and Debian's packages, nothing else:
#   scripts/slurm-local.sh start   install if missing, configure, start, wait for the node
#   scripts/slurm-local.sh stop    stop the daemons it started
# It exits non-zero, saying why, when Slurm does not come up.
set -euo pipefail

conf_dir=/etc/slurm
state=/var/lib/formica-slurm
log=/var/log/formica-slurm

die() { echo "slurm-local: $*" >&2; exit 1; }

stop() {
  for d in slurmd slurmctld; do
    pkill -x "$d" 2>/dev/null || true
  done
  # munged is left running only if it was running before; ours has a pid file.
  if [[ -f "$state/munged.pid" ]]; then
    kill "$(cat "$state/munged.pid")" 2>/dev/null || true
    rm -f "$state/munged.pid"
  fi
  for _ in $(seq 50); do
    pgrep -x slurmctld >/dev/null || pgrep -x slurmd >/dev/null || return 0
    sleep 0.1
  done
}

start() {
  [[ $(id -u) == 0 ]] || die "needs root (it installs packages and starts daemons)"
  if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null \
      || ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurmctld slurmd slurm-client munge >/dev/null
  fi
  stop
  mkdir -p "$state/ctld" "$state/d" "$log" "$conf_dir" /run/munge /var/log/munge /var/lib/munge /etc/munge
  # munge: a key of its own, and the daemon, as root (the test's user).
  if [[ ! -s /etc/munge/munge.key ]]; then
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none
  fi
  chmod 0400 /etc/munge/munge.key
  chown -R root:root /etc/munge /run/munge /var/log/munge /var/lib/munge
  chmod 0700 /etc/munge /var/log/munge /var/lib/munge
  chmod 0755 /run/munge
  if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    munged --force --pid-file="$state/munged.pid" 2>/dev/null \
      || munged --force 2>/dev/null || die "munged does not start"
    for _ in $(seq 50); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.1; done
    munge -n | unmunge >/dev/null || die "munge does not authenticate"
  fi
  local host cpus mem_mb
  host=$(hostname -s)
  cpus=$(nproc)
  mem_mb=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 512 ))
  cat > "$conf_dir/slurm.conf" <<EOF
# One node on this machine, for formica's sweep test (scripts/slurm-local.sh).
ClusterName=formica
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/d
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$log/slurmctld.log
SlurmdLogFile=$log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
ReturnToService=2
MpiDefault=none
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$host CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=main Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  # A cluster of its own each time: no job or node state carried over.
  rm -rf "${state:?}/ctld/"* "${state:?}/d/"*
  slurmctld -c || die "slurmctld does not start (see $log/slurmctld.log)"
  slurmd || die "slurmd does not start (see $log/slurmd.log)"
  for _ in $(seq 150); do
    if sinfo -h -N -o '%T' 2>/dev/null | grep -qE '^(idle|mixed)'; then
      echo "slurm-local: node $host up ($cpus CPUs, $mem_mb MB)"
      return 0
    fi
    sleep 0.2
  done
  sinfo -N >&2 || true
  tail -n 20 "$log/slurmctld.log" "$log/slurmd.log" >&2 || true
  die "the node did not become idle within 30 s"
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  *) die "usage: $0 start|stop" ;;
esac

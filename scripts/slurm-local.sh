#!/usr/bin/env bash
# A real one-node Slurm cluster on this machine, for the sweep's cluster test
# (scripts/slurm-test.sh). Needs root and Debian's packages, nothing else:
#   scripts/slurm-local.sh start   install if missing, configure, start, wait for the node
#   scripts/slurm-local.sh stop    stop the daemons it started
# Everything it makes lives in /var/lib/formica-slurm — its own munge key and
# socket, its own slurm.conf on its own ports — so a Slurm or munge already on
# the machine is left alone. Clients find it through SLURM_CONF:
#   export SLURM_CONF=/var/lib/formica-slurm/slurm.conf
# It exits non-zero, saying why, when Slurm does not come up.
set -euo pipefail

state=/var/lib/formica-slurm
conf=$state/slurm.conf
munge_dir=$state/munge
socket=$munge_dir/munge.socket

die() { echo "slurm-local: $*" >&2; exit 1; }

stop_pid() {
  local file=$1
  [[ -f $file ]] || return 0
  local pid
  pid=$(cat "$file")
  kill "$pid" 2>/dev/null || true
  for _ in $(seq 50); do
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.1
  done
  rm -f "$file"
}

stop() {
  stop_pid "$state/slurmd.pid"
  stop_pid "$state/slurmctld.pid"
  stop_pid "$munge_dir/munged.pid"
}

start() {
  [[ $(id -u) == 0 ]] || die "needs root (it installs packages and starts daemons)"
  if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null \
      || ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurmctld slurmd slurm-client munge >/dev/null
  fi
  stop
  # A cluster of its own each time: no job or node state carried over.
  rm -rf "${state:?}/ctld" "${state:?}/d"
  mkdir -p "$state/ctld" "$state/d" "$munge_dir"
  chmod 0700 "$munge_dir"
  if [[ ! -s $munge_dir/munge.key ]]; then
    dd if=/dev/urandom of="$munge_dir/munge.key" bs=1 count=1024 status=none
  fi
  chmod 0400 "$munge_dir/munge.key"
  munged --force --key-file="$munge_dir/munge.key" --socket="$socket" \
    --pid-file="$munge_dir/munged.pid" --log-file="$munge_dir/munged.log" \
    --seed-file="$munge_dir/munged.seed" || die "munged does not start (see $munge_dir/munged.log)"
  for _ in $(seq 50); do
    munge -n --socket="$socket" 2>/dev/null | unmunge --socket="$socket" >/dev/null 2>&1 && break
    sleep 0.1
  done
  munge -n --socket="$socket" | unmunge --socket="$socket" >/dev/null || die "munge does not authenticate"
  local host cpus mem_mb
  host=$(hostname -s)
  cpus=$(nproc)
  mem_mb=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 512 ))
  cat > "$conf" <<EOF
# One node on this machine, for formica's sweep test (scripts/slurm-local.sh).
ClusterName=formica
SlurmctldHost=$host
SlurmctldPort=6917
SlurmdPort=6918
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/d
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/slurmctld.log
SlurmdLogFile=$state/slurmd.log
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
  export SLURM_CONF=$conf
  slurmctld -c -f "$conf" || die "slurmctld does not start (see $state/slurmctld.log)"
  slurmd -f "$conf" || die "slurmd does not start (see $state/slurmd.log)"
  for _ in $(seq 150); do
    if sinfo -h -N -o '%T' 2>/dev/null | grep -qE '^(idle|mixed)'; then
      echo "slurm-local: node $host up ($cpus CPUs, $mem_mb MB; SLURM_CONF=$conf)"
      return 0
    fi
    sleep 0.2
  done
  sinfo -N >&2 || true
  tail -n 20 "$state/slurmctld.log" "$state/slurmd.log" >&2 || true
  die "the node did not become idle within 30 s"
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  *) die "usage: $0 start|stop" ;;
esac

#!/usr/bin/env bash
# A single-node Slurm on this machine, for testing validation/run_matrix.sh --slurm: Debian's
# munge, slurmctld and slurmd run as plain daemons as root (no systemd), with every
# configuration, state, spool, log and pid file in one folder.
#
#   tools/local-slurm.sh start|stop|status [--dir DIR]      (default DIR: build/local-slurm)
#
# start installs the packages when they are missing (apt-get, as root), writes DIR/slurm.conf,
# starts the daemons that are not running and waits until the node takes jobs; run again, it
# changes nothing. The node offers the machine's CPUs (nproc), one job per CPU: a job gets one
# CPU unless it asks for more, so at most nproc jobs run at once. stop ends the daemons of DIR
# and keeps the folder (its job state survives a restart); status says what runs.
# The Slurm commands find this cluster through SLURM_CONF: `export SLURM_CONF=DIR/slurm.conf`
# (status prints the line). Ports: LOCAL_SLURM_PORT (slurmctld, default 6817) and the next one
# (slurmd).
set -euo pipefail

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
DIR=$REPO/build/local-slurm
ACTION=""
die() { echo "local-slurm.sh: $*" >&2; exit 2; }
usage() { sed -n '2,14p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit "${1:-0}"; }

while (($#)); do
  case $1 in
    start|stop|status) ACTION=$1; shift ;;
    --dir) DIR=$2; shift 2 ;;
    -h|--help) usage 0 ;;
    *) echo "local-slurm.sh: unknown argument '$1'" >&2; usage 2 ;;
  esac
done
[[ -n $ACTION ]] || usage 2
DIR=$(realpath -m "$DIR")
CONF=$DIR/slurm.conf
PORT=${LOCAL_SLURM_PORT:-6817}
[[ $PORT =~ ^[0-9]+$ ]] || die "LOCAL_SLURM_PORT must be a port number, got '$PORT'"
export SLURM_CONF=$CONF

# The pid in DIR/run/NAME.pid when that process is alive.
pid_of() {
  local f=$DIR/run/$1.pid p
  [[ -f $f ]] || return 1
  p=$(cat "$f")
  [[ $p =~ ^[0-9]+$ ]] && kill -0 "$p" 2>/dev/null && echo "$p"
}

install_packages() {
  local missing=() p
  for p in munge slurmctld slurmd slurm-client; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  ((${#missing[@]})) || return 0
  [[ $(id -u) == 0 ]] || die "packages ${missing[*]} are missing: install them as root (apt-get install ${missing[*]})"
  echo "local-slurm.sh: installing ${missing[*]}"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" > /dev/null
}

write_config() {
  mkdir -p "$DIR"/{run,log,state,spool,munge}
  chmod 0700 "$DIR/munge"  # munged refuses a key or socket folder that others can write
  if [[ ! -f $DIR/munge/munge.key ]]; then
    dd if=/dev/urandom of="$DIR/munge/munge.key" bs=1024 count=1 status=none
    chmod 0400 "$DIR/munge/munge.key"
  fi
  local host cpus mem
  host=$(hostname -s)
  cpus=$(nproc)
  # Memory Slurm may hand out (MB): what the kernel reports, less 1 GB for everything else.
  mem=$(awk '/^MemTotal:/ {m = int($2 / 1024) - 1024; print (m > 512 ? m : 512)}' /proc/meminfo)
  cat > "$CONF.new" <<EOF
# Written by tools/local-slurm.sh: one node, $cpus CPUs, one CPU per job unless it asks for more.
ClusterName=local
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$DIR/munge/munge.socket
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/run/slurmctld.pid
SlurmdPidFile=$DIR/run/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
JobRequeue=1
# Finished jobs stay visible to scontrol for 10 minutes (their exit codes).
MinJobAge=600
SlurmdTimeout=300
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  if [[ -f $CONF ]] && cmp -s "$CONF" "$CONF.new"; then rm "$CONF.new"; else mv "$CONF.new" "$CONF"; fi
}

node_ready() { sinfo -h -N -o '%T' 2>/dev/null | grep -Eq '^(idle|mixed|allocated)'; }

start() {
  install_packages
  write_config
  if ! pid_of munged > /dev/null; then
    munged --force --key-file="$DIR/munge/munge.key" --socket="$DIR/munge/munge.socket" \
      --pid-file="$DIR/run/munged.pid" --log-file="$DIR/log/munged.log" --seed-file="$DIR/munge/munged.seed" ||
      die "munged did not start: see $DIR/log/munged.log"
  fi
  pid_of slurmctld > /dev/null || slurmctld || die "slurmctld did not start: see $DIR/log/slurmctld.log"
  pid_of slurmd > /dev/null || slurmd || die "slurmd did not start: see $DIR/log/slurmd.log"
  local n=0
  until node_ready; do
    ((n++ < 60)) || die "the node is not up after 60 s ($(sinfo -h -N -o '%T %E' 2>&1)): see $DIR/log/"
    # A node left down or drained by an earlier run of these daemons is put back.
    if sinfo -h -N -o '%T' 2>/dev/null | grep -Eq '^(down|drain)'; then
      scontrol update nodename="$(hostname -s)" state=resume 2>/dev/null || true
    fi
    sleep 1
  done
  status
}

stop() {
  local name p n
  for name in slurmd slurmctld munged; do
    p=$(pid_of "$name") || continue
    kill -TERM "$p"
    n=0
    while kill -0 "$p" 2>/dev/null; do
      ((n++ < 300)) || { echo "local-slurm.sh: $name (pid $p) still running after 30 s" >&2; break; }
      sleep 0.1
    done
  done
  status
}

status() {
  local name p
  for name in munged slurmctld slurmd; do
    if p=$(pid_of "$name"); then echo "$name: running (pid $p)"; else echo "$name: stopped"; fi
  done
  if pid_of slurmctld > /dev/null; then
    sinfo -h -N -o '  node %N: %T, %c CPUs, %m MB' 2>&1
    echo "export SLURM_CONF=$CONF"
  fi
}

"$ACTION"

#!/usr/bin/env bash
# A real one-node SLURM cluster on this machine, for socnav's sweep tests and for trying
# `socnav slurm` before a university cluster:
#   scripts/slurm-local.sh up     # install slurm-wlm and munge when missing, start munged, slurmctld, slurmd
#   scripts/slurm-local.sh down   # stop them
#   scripts/slurm-local.sh env    # print `export SLURM_CONF=…` for the clients (sbatch, squeue, sinfo)
# State, logs and slurm.conf live in $SOCNAV_SLURM_DIR (default /tmp/socnav-slurm). Needs root
# (it installs packages and runs the daemons as root), as on this project's CI machines.
set -euo pipefail

DIR="${SOCNAV_SLURM_DIR:-/tmp/socnav-slurm}"
CONF="$DIR/slurm.conf"
HOST="$(hostname -s)"

say() { echo "==> slurm-local: $*" >&2; }

install_missing() {
    if command -v slurmctld >/dev/null && command -v slurmd >/dev/null && command -v munged >/dev/null; then
        return
    fi
    say "installing Debian's slurm-wlm and munge (once)"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge >"$DIR/apt.log" 2>&1 \
        || { cat "$DIR/apt.log" >&2; say "apt-get install slurm-wlm munge failed"; exit 1; }
}

write_conf() {
    local cpus mem
    cpus="$(nproc)"
    mem="$(awk '/MemTotal/ { print int($2 / 1024 * 0.8) }' /proc/meminfo)"
    mkdir -p "$DIR/state" "$DIR/spool" "$DIR/log"
    cat >"$CONF" <<CONF
# One-node cluster written by scripts/slurm-local.sh.
ClusterName=socnav
SlurmctldHost=$HOST
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
MaxArraySize=1001
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$HOST CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF
}

start_munge() {
    if pgrep -x munged >/dev/null; then
        return
    fi
    if [ ! -s /etc/munge/munge.key ]; then
        say "creating a munge key"
        mkdir -p /etc/munge
        dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
        chmod 400 /etc/munge/munge.key
    fi
    mkdir -p /run/munge /var/log/munge /var/lib/munge
    munged --force
}

up() {
    mkdir -p "$DIR"
    install_missing
    write_conf
    start_munge
    pkill -x slurmctld 2>/dev/null || true
    pkill -x slurmd 2>/dev/null || true
    slurmctld -f "$CONF"
    slurmd -f "$CONF"
    export SLURM_CONF="$CONF"
    for _ in $(seq 1 60); do
        state="$(sinfo -h -o %t 2>/dev/null || true)"
        if [ "$state" = "idle" ]; then
            say "node $HOST idle ($(nproc) CPUs); export SLURM_CONF=$CONF"
            return
        fi
        sleep 1
    done
    say "the node did not become idle in 60 s (state: ${state:-none}); logs in $DIR/log"
    tail -n 20 "$DIR/log/slurmctld.log" "$DIR/log/slurmd.log" >&2 || true
    exit 1
}

down() {
    pkill -x slurmd 2>/dev/null || true
    pkill -x slurmctld 2>/dev/null || true
    pkill -x munged 2>/dev/null || true
    say "stopped"
}

case "${1:-}" in
    up) up ;;
    down) down ;;
    env) echo "export SLURM_CONF=$CONF" ;;
    *) echo "usage: $0 up|down|env" >&2; exit 2 ;;
esac

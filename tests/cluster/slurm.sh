#!/usr/bin/env bash
# A single-node SLURM on this machine, for the cluster tests and benchmarks.
#   tests/cluster/slurm.sh up      install (Debian) if absent, configure, start, wait until idle
#   tests/cluster/slurm.sh down    stop the daemons this script started, by their pids
# `up` prints "reused" when a SLURM already answers (it then starts and stops nothing),
# "started" when it started the daemons; it exits 3 when SLURM cannot be set up here
# (not root, no apt-get, another slurmctld, slurmd or munged running that does not answer),
# with the reason on stderr.
set -euo pipefail

STATE=${VBISHM_SLURM_STATE:-/tmp/vbishm-slurm}
CONF=/etc/slurm/slurm.conf   # the plugin's job step clears SLURM_CONF: only the default path works
MARK="# written by vbishm tests/cluster/slurm.sh"

cannot() { echo "cannot set up SLURM here: $*" >&2; exit 3; }

answers() { timeout 10 sinfo -h -o %t 2>/dev/null | grep -Eq '^(idle|mix|alloc)'; }

install_packages() {
    command -v slurmctld >/dev/null && command -v munged >/dev/null && return
    [ -z "${VBISHM_NO_SYSTEM_INSTALL:-}" ] || cannot "slurm-wlm and munge are not installed and VBISHM_NO_SYSTEM_INSTALL is set"
    [ "$(id -u)" = 0 ] || cannot "slurm-wlm and munge are not installed and this is not root"
    command -v apt-get >/dev/null || cannot "slurm-wlm and munge are not installed and there is no apt-get"
    echo "installing slurm-wlm and munge from Debian" >&2
    # the cluster tests run beside others (pytest-xdist): one apt at a time (chromium.sh too)
    flock /var/lock/vbishm-apt.lock sh -c 'apt-get update -qq && DEBIAN_FRONTEND=noninteractive \
        apt-get install -y -qq -o DPkg::Lock::Timeout=600 slurm-wlm munge' >&2
}

write_conf() {
    if [ -e "$CONF" ] && ! grep -qF "$MARK" "$CONF"; then
        cannot "$CONF exists and is not ours; refusing to overwrite a site's SLURM configuration"
    fi
    local node
    node=$(slurmd -C | head -n1)   # NodeName=<host> CPUs=.. RealMemory=..: this machine as it is
    mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
    cat > "$CONF" <<CONF
$MARK
ClusterName=vbishm
SlurmctldHost=$(hostname -s)
SlurmUser=root
AuthType=auth/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
# no cgroups in a container: track processes by their parent and bind no tasks
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
# no accounting database: the workflow's profile asks squeue, which sees a finished job
# for MinJobAge seconds; the plugin needs at least three polling intervals (300 s is safe)
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MinJobAge=300
ReturnToService=2
MpiDefault=none
$node
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
}

start_munge() {
    if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then return; fi  # a munge that works: use it
    pids=$(foreign munged)
    [ -z "$pids" ] || cannot "another munged runs here (pid $pids) and does not answer; stop it first"
    # munged refuses a socket directory of mode 0700; it needs 0755, owned by munge
    install -d -o munge -g munge -m 0755 /run/munge
    install -d -o munge -g munge -m 0700 /var/lib/munge /var/log/munge /etc/munge
    if [ ! -s /etc/munge/munge.key ]; then
        dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none
    fi
    chown munge:munge /etc/munge/munge.key && chmod 0400 /etc/munge/munge.key
    runuser -u munge -- /usr/sbin/munged --pid-file=/run/munge/munged.pid
    cp /run/munge/munged.pid "$STATE/munged.pid"
}

# a daemon of that name running that this script did not start (its pid file names another pid)
foreign() {
    local name=$1 pid
    for pid in $(pgrep -x "$name" || true); do
        [ -s "$STATE/$name.pid" ] && [ "$(cat "$STATE/$name.pid")" = "$pid" ] && continue
        echo "$pid"
    done
}

up() {
    mkdir -p "$STATE"
    if answers; then echo reused; return; fi
    # another SLURM on this machine that does not answer: starting ours beside it would fight it
    # for its ports and spool (and a plugin that asks it would wait on it), so refuse, naming it
    for name in slurmctld slurmd; do
        pids=$(foreign "$name")
        [ -z "$pids" ] || cannot "another $name runs here (pid $pids) and does not answer sinfo; stop it first"
    done
    install_packages
    [ "$(id -u)" = 0 ] || cannot "starting slurmctld and slurmd needs root"
    write_conf
    start_munge
    /usr/sbin/slurmctld -i
    /usr/sbin/slurmd
    for _ in $(seq 60); do
        if answers; then echo started; return; fi
        sleep 1
    done
    echo "SLURM did not come up; its logs:" >&2
    tail -n 20 /var/log/slurm/slurmctld.log /var/log/slurm/slurmd.log >&2 || true
    down
    exit 1
}

down() {
    # the daemons this script started, by the pids it recorded; nothing else
    for name in slurmd slurmctld munged; do
        local file="$STATE/$name.pid"
        [ -s "$file" ] || continue
        kill "$(cat "$file")" 2>/dev/null || true
        rm -f "$file"
    done
}

case "${1:-}" in
    up) up ;;
    down) down ;;
    *) echo "usage: $0 up|down" >&2; exit 2 ;;
esac

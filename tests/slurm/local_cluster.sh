#!/usr/bin/env bash
# A single-node SLURM cluster on this machine, for tests/test_slurm.py (pytest -m slurm) and for trying
# profiles/slurm by hand. Debian's slurm-wlm (22.05) and munge, installed with apt when missing; the
# daemons are started by hand (no systemd). Run as root. Adapted from ../shared/tools/start_local_slurm.sh.
#
#   bash tests/slurm/local_cluster.sh start                # slurmctld + slurmd, no accounting (sacct fails)
#   bash tests/slurm/local_cluster.sh start --accounting   # + MariaDB + slurmdbd: sacct, sacctmgr work,
#                                                          #   account "actvh" (the user's default) exists
#   bash tests/slurm/local_cluster.sh stop                 # stop slurmd, slurmctld, slurmdbd (pid files)
#   bash tests/slurm/local_cluster.sh status               # sinfo, and the accounting mode in use
#
# The node offers ACTVH_SLURM_CPUS CPUs (default 2) and ACTVH_SLURM_MEM_MB MB (default 8000), and one
# GPU that exists only in the scheduler's books (gres "gpu", no device): a job that asks for a GPU is
# granted one, so a test can see that the profile requests it; nothing runs on a GPU.
# slurmd runs under `nice -n ACTVH_SLURM_NICE` (default 5), and every job inherits that niceness. A
# job also gets its own scheduler autogroup (slurmstepd starts a session), at nice 0 whatever the process
# niceness, so on a kernel with autogroups (/proc/sys/kernel/sched_autogroup_enabled) a job would take
# an equal share of the CPUs from the machine's other work; `start` therefore also starts a small
# watcher that sets every job's autogroup to ACTVH_SLURM_NICE too (pid file /run/actvh-slurm-nice.pid).
# `start` writes /etc/slurm/slurm.conf and (re)starts slurmctld and slurmd with it; munge and MariaDB
# are kept when running. Daemon logs: /var/log/slurm/.
set -euo pipefail
CMD=${1:-start}; MODE=${2:-}
CPUS=${ACTVH_SLURM_CPUS:-2}; MEM_MB=${ACTVH_SLURM_MEM_MB:-8000}; NICE=${ACTVH_SLURM_NICE:-5}
ACCOUNT=actvh
H=$(hostname)

renice_jobs() {  # the watcher: every second, each job's autogroup (the session of slurmstepd) niced
  echo "$NICE" > /proc/self/autogroup 2>/dev/null || true
  while true; do
    for s in $(pgrep -x slurmstepd); do
      grep -q " nice $NICE\$" "/proc/$s/autogroup" 2>/dev/null || echo "$NICE" > "/proc/$s/autogroup" 2>/dev/null || true
    done
    sleep 1
  done
}

stop_pid() {  # stop the daemon of pid file $1 and wait until it is gone
  local f=$1 p
  [[ -f $f ]] || return 0
  p=$(cat "$f")
  if kill "$p" 2>/dev/null; then
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.2; done
    echo "stopped $(basename "$f" .pid) (pid $p)"
  fi
  rm -f "$f"
}

case $CMD in
  _renice_jobs) renice_jobs ;;
  stop)
    stop_pid /run/actvh-slurm-nice.pid; stop_pid /run/slurmd.pid; stop_pid /run/slurmctld.pid; stop_pid /run/slurmdbd.pid
    exit 0 ;;
  status)
    sinfo
    scontrol show config | grep -E "^(AccountingStorageType|MinJobAge|GresTypes) "
    exit 0 ;;
  start) ;;
  *) echo "usage: $0 start [--accounting] | stop | status" >&2; exit 2 ;;
esac
[[ $(id -u) -eq 0 ]] || { echo "$0: run as root (it installs packages and starts daemons)" >&2; exit 1; }
ACCT=0; [[ $MODE == --accounting ]] && ACCT=1

PKGS="slurm-wlm munge"; ((ACCT)) && PKGS+=" slurmdbd mariadb-server"
export DEBIAN_FRONTEND=noninteractive
if ! dpkg -s $PKGS >/dev/null 2>&1; then
  apt-get update -qq
  apt-get install -y -qq $PKGS >/dev/null
fi

if ((ACCT)); then AST=accounting_storage/slurmdbd; JAG=jobacct_gather/linux; TRES="AccountingStorageTRES=gres/gpu"
else AST=accounting_storage/none; JAG=jobacct_gather/none; TRES="# AccountingStorageTRES needs slurmdbd"; fi
mkdir -p /etc/slurm
cat > /etc/slurm/slurm.conf <<EOF
# Written by Act-VH's tests/slurm/local_cluster.sh ($( ((ACCT)) && echo accounting || echo "no accounting"))
ClusterName=local
SlurmctldHost=$H
SlurmUser=slurm
AuthType=auth/munge
StateSaveLocation=/var/lib/slurm/slurmctld
SlurmdSpoolDir=/var/lib/slurm/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
MpiDefault=none
DefMemPerCPU=1000
# Finished jobs stay visible to squeue for 60 min (the executor's squeue status needs >= 120 s; the test reads
# every job's state after the run, which on a shared machine has taken 50 min).
MinJobAge=3600
# Jobs ask for their rules' runtime (sbatch --time) but are not killed past it: on a test machine shared
# with other work a job can take many times its runtime (seen: reconstruct_episode killed at 60 min).
OverTimeLimit=UNLIMITED
GresTypes=gpu
AccountingStorageType=$AST
AccountingStorageHost=localhost
$TRES
JobAcctGatherType=$JAG
JobCompType=jobcomp/none
NodeName=$H CPUs=$CPUS RealMemory=$MEM_MB Gres=gpu:1 State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
echo "NodeName=$H Name=gpu File=/dev/null Count=1" > /etc/slurm/gres.conf
mkdir -p /var/lib/slurm/slurmctld /var/lib/slurm/slurmd /var/log/slurm /run/munge
chown slurm:slurm /var/lib/slurm/slurmctld /var/log/slurm
chown munge:munge /run/munge

[[ -f /etc/munge/munge.key ]] || runuser -u munge -- mungekey -c
pgrep -x munged >/dev/null || runuser -u munge -- /usr/sbin/munged
munge -n | unmunge >/dev/null

stop_pid /run/actvh-slurm-nice.pid; stop_pid /run/slurmd.pid; stop_pid /run/slurmctld.pid
if ((ACCT)); then
  mkdir -p /run/mysqld; chown mysql:mysql /run/mysqld
  mysqladmin ping >/dev/null 2>&1 || (mysqld_safe --nowatch >/dev/null 2>&1)
  for _ in $(seq 30); do mysqladmin ping >/dev/null 2>&1 && break; sleep 1; done
  mysql -e "CREATE USER IF NOT EXISTS 'slurm'@'localhost' IDENTIFIED BY 'slurmpw';
            GRANT ALL ON slurm_acct_db.* TO 'slurm'@'localhost'; FLUSH PRIVILEGES;"
  printf '%s\n' AuthType=auth/munge DbdHost=localhost SlurmUser=slurm \
    LogFile=/var/log/slurm/slurmdbd.log PidFile=/run/slurmdbd.pid \
    StorageType=accounting_storage/mysql StorageHost=localhost StorageUser=slurm \
    StoragePass=slurmpw StorageLoc=slurm_acct_db > /etc/slurm/slurmdbd.conf
  chown slurm:slurm /etc/slurm/slurmdbd.conf; chmod 600 /etc/slurm/slurmdbd.conf
  [[ -f /run/slurmdbd.pid ]] && kill -0 "$(cat /run/slurmdbd.pid)" 2>/dev/null || slurmdbd
  for _ in $(seq 30); do sacctmgr -n list cluster >/dev/null 2>&1 && break; sleep 1; done
  sacctmgr -i add cluster local >/dev/null || true
  sacctmgr -i add account "$ACCOUNT" Description="Act-VH tests" Organization=local >/dev/null || true
  sacctmgr -i add user "${SUDO_USER:-$(id -un)}" Account="$ACCOUNT" DefaultAccount="$ACCOUNT" >/dev/null || true
else
  stop_pid /run/slurmdbd.pid
fi

slurmctld
nice -n "$NICE" slurmd
if [[ -f /proc/self/autogroup ]]; then
  setsid bash "$(readlink -f "$0")" _renice_jobs </dev/null >/dev/null 2>&1 &
  echo $! > /run/actvh-slurm-nice.pid
fi
for _ in $(seq 30); do sinfo -h -o %t 2>/dev/null | grep -qE "^(idle|mix|alloc)" && break; sleep 1; done
scontrol update nodename="$H" state=resume >/dev/null 2>&1 || true
sinfo
J=$(timeout 120 sbatch --parsable --wait -o /tmp/actvh-slurm-smoke-%j.out --wrap "sleep 2; nice; cat /proc/self/autogroup 2>/dev/null; echo ok")
echo "smoke job $J: niceness $(head -1 /tmp/actvh-slurm-smoke-$J.out), $(sed -n 2p /tmp/actvh-slurm-smoke-$J.out), $(tail -1 /tmp/actvh-slurm-smoke-$J.out)"
rm -f "/tmp/actvh-slurm-smoke-$J.out"
echo "SLURM up: $CPUS CPUs, $MEM_MB MB, 1 book-keeping GPU, $( ((ACCT)) && echo "accounting (account $ACCOUNT)" || echo "no accounting")"

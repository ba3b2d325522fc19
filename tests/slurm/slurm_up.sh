#!/usr/bin/env bash
# Starts a single-node Slurm cluster for the tests (issue #18), configured in the folder DIR:
# munged (shared, started as user munge once a key exists), slurmctld and slurmd as root with
# their state, spool, logs and pid files in DIR, on ports of their own (two test processes may
# each run a cluster). Prints the line `export SLURM_CONF=DIR/slurm.conf` when the node is idle.
# Usage: tests/slurm/slurm_up.sh DIR    (stop it with tests/slurm/slurm_down.sh DIR)
set -euo pipefail
DIR=$(mkdir -p "$1" && cd "$1" && pwd)
for tool in munged mungekey slurmctld slurmd sbatch squeue scancel sinfo; do
  command -v $tool > /dev/null || { echo "slurm_up: $tool missing (bash scripts/install-deps.sh installs munge, slurmctld, slurmd, slurm-client)" >&2; exit 1; }
done
# The daemons run as root (SlurmUser=root); a user with password-less sudo starts them through it.
if [ "$(id -u)" -ne 0 ]; then
  sudo -n true 2> /dev/null || { echo "slurm_up: the daemons run as root (SlurmUser=root): run as root or with password-less sudo" >&2; exit 1; }
  exec sudo -n bash "$0" "$@"
fi

# munge: one daemon for the machine, its key made once.
if [ ! -s /etc/munge/munge.key ]; then mungekey -c -f > /dev/null 2>&1 || mungekey -c; chown munge:munge /etc/munge/munge.key; chmod 400 /etc/munge/munge.key; fi
mkdir -p /run/munge /var/log/munge /var/lib/munge; chown munge:munge /run/munge /var/log/munge /var/lib/munge
if ! munge -n < /dev/null > /dev/null 2>&1; then
  runuser -u munge -- /usr/sbin/munged --force
  for _ in $(seq 50); do munge -n < /dev/null > /dev/null 2>&1 && break; sleep 0.1; done
fi

HOST=$(hostname)
CPUS=$(nproc)
MEM=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 * 8 / 10 ))
PORT=$(( 20000 + ($$ % 2000) * 2 ))
mkdir -p "$DIR/state" "$DIR/spool"
cat > "$DIR/slurm.conf" <<CONF
ClusterName=dibbletest
SlurmctldHost=$HOST
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/slurmctld.log
SlurmdLogFile=$DIR/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/backfill
# A test cluster answers in about a second (the defaults wait up to a minute for a begin time).
SchedulerParameters=sched_interval=1,bf_interval=1,sched_min_interval=100000
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MinJobAge=600
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$HOST CPUs=$CPUS RealMemory=$MEM State=UNKNOWN
PartitionName=debug Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF
cat > "$DIR/cgroup.conf" <<CONF
CgroupPlugin=cgroup/v1
IgnoreSystemd=yes
CONF
export SLURM_CONF=$DIR/slurm.conf
slurmctld -f "$SLURM_CONF" -i
slurmd -f "$SLURM_CONF"
for _ in $(seq 150); do
  state=$(sinfo -h -n "$HOST" -o %t 2>/dev/null || true)
  case $state in idle|mix|alloc) echo "export SLURM_CONF=$SLURM_CONF"; exit 0 ;; esac
  sleep 0.2
done
echo "slurm_up: the node did not come up (state '${state:-none}'); logs: $DIR/slurmctld.log $DIR/slurmd.log" >&2
tail -5 "$DIR/slurmctld.log" "$DIR/slurmd.log" >&2 || true
exit 1

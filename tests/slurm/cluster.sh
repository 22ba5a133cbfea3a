#!/usr/bin/env bash
# Starts a single-node Slurm cluster on this machine (munged, slurmctld, slurmd), as root,
# for the batch sharding check (tests/slurm/check.sh). Needs Debian's slurm-wlm and munge.
# Usage: tests/slurm/cluster.sh start|stop
set -euo pipefail
state=/tmp/agripath-slurm
case "${1:-start}" in
  stop)
    for d in slurmd slurmctld munged; do
      pkill -x "$d" 2>/dev/null || true
      for _ in $(seq 1 50); do pgrep -x "$d" >/dev/null || break; sleep 0.2; done
    done
    exit 0 ;;
esac
host=$(hostname -s)
cpus=$(nproc)
mkdir -p "$state"/{ctld,d,log} /etc/slurm /etc/munge /var/log/munge /run/munge /var/lib/munge
if [ ! -s /etc/munge/munge.key ]; then
  dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null
fi
chown -R munge:munge /etc/munge /var/log/munge /run/munge /var/lib/munge 2>/dev/null || true
chmod 0400 /etc/munge/munge.key
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=agripath
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/d
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/log/slurmctld.log
SlurmdLogFile=$state/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=batch Nodes=$host Default=YES MaxTime=INFINITE State=UP OverSubscribe=FORCE:4
CONF
# Slurm 22.05 loads no cgroup plugin without a cgroup.conf (proctrack/linuxproc, task/none).
rm -f /etc/slurm/cgroup.conf
pgrep -x munged >/dev/null || su -s /bin/sh munge -c "munged" 2>/dev/null || munged --force
pgrep -x slurmctld >/dev/null || slurmctld
pgrep -x slurmd >/dev/null || slurmd
start=$SECONDS
while [ $((SECONDS - start)) -lt 60 ]; do
  if timeout 5 sinfo -h -o '%T' 2>/dev/null | grep -qE 'idle|mix|alloc'; then
    echo "slurm: node $host up ($cpus CPUs)"
    exit 0
  fi
  sleep 1
done
echo "slurm: the node did not come up" >&2
tail -20 "$state/log/slurmctld.log" "$state/log/slurmd.log" >&2 || true
exit 1

#!/usr/bin/env bash
# A one-node Slurm cluster on localhost for the slurm tests (ctest -L slurm), no systemd:
#   slurm_cluster.sh start DIR   writes DIR/slurm.conf (free ports, state and spool in DIR),
#                                starts slurmctld and slurmd, records their PIDs, waits (bounded)
#                                until the node is idle
#   slurm_cluster.sh stop DIR    cancels every job of this cluster, waits (bounded) for them to
#                                end, stops the two daemons by their recorded PIDs
# The tests find the cluster through SLURM_CONF=DIR/slurm.conf.
set -uo pipefail
action="${1:?start|stop}"
dir="${2:?DIR}"
export SLURM_CONF="$dir/slurm.conf"

free_port() {
  python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()'
}

stop_pid() {  # stop_pid NAME FILE: SIGTERM, then SIGKILL after 10 s
  local name="$1" file="$2" pid
  [ -f "$file" ] || return 0
  pid=$(cat "$file")
  if kill -0 "$pid" 2>/dev/null; then
    kill -TERM "$pid" 2>/dev/null
    for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$pid" 2>/dev/null && { echo "$name ($pid) ignored SIGTERM; SIGKILL"; kill -KILL "$pid" 2>/dev/null; }
  fi
  rm -f "$file"
}

case "$action" in
  start)
    for p in slurmctld slurmd sbatch squeue scontrol scancel; do
      command -v "$p" >/dev/null || { echo "slurm_cluster: $p not found (scripts/install-deps.sh test installs slurm-wlm)"; exit 1; }
    done
    rm -rf "$dir"
    mkdir -p "$dir/state" "$dir/spool" "$dir/log"
    user=$(id -un)
    cat > "$SLURM_CONF" <<CONF
ClusterName=dilatancy-test
SlurmctldHost=localhost
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/none
CredType=cred/none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid.slurm
SlurmdPidFile=$dir/slurmd.pid.slurm
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
# Pilots that get SIGTERM (scancel, time limit) have this long to release their job.
KillWait=10
MinJobAge=600
SchedulerParameters=sched_min_interval=200000
NodeName=localhost CPUs=2 State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
    slurmctld -D -i -f "$SLURM_CONF" >"$dir/log/slurmctld.out" 2>&1 &
    echo $! > "$dir/slurmctld.pid"
    slurmd -D -N localhost -f "$SLURM_CONF" >"$dir/log/slurmd.out" 2>&1 &
    echo $! > "$dir/slurmd.pid"
    for _ in $(seq 150); do  # 15 s
      state=$(sinfo -h -N -o '%T' 2>/dev/null | head -1)
      if [ "$state" = idle ]; then echo "slurm_cluster: up in $dir (node idle)"; exit 0; fi
      sleep 0.1
    done
    echo "slurm_cluster: the node did not become idle within 15 s (state '${state:-none}')"
    tail -n 20 "$dir/log/slurmctld.out" "$dir/log/slurmd.out" "$dir/log/"*.log 2>/dev/null
    # slurmd refuses to start without a cgroup filesystem (a plain chroot has none): say so.
    cg=$(stat -f -c %T /sys/fs/cgroup 2>/dev/null)
    case "$cg" in
      cgroup2fs | tmpfs) ;;
      *) echo "slurm_cluster: no cgroup filesystem at /sys/fs/cgroup (found '${cg:-nothing}'): slurmd does not start without one; in a chroot, mount --rbind /sys ROOT/sys (scripts/check-deps.sh test checks this)" ;;
    esac
    "$0" stop "$dir"
    exit 1
    ;;
  stop)
    if [ -f "$dir/slurmctld.pid" ] && kill -0 "$(cat "$dir/slurmctld.pid")" 2>/dev/null; then
      scancel --user="$(id -un)" 2>/dev/null
      for _ in $(seq 200); do  # 20 s: KillWait is 10
        [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
        sleep 0.1
      done
      left=$(squeue -h -o %i 2>/dev/null | tr '\n' ' ')
      [ -n "$left" ] && echo "slurm_cluster: jobs still listed at stop: $left"
    fi
    stop_pid slurmd "$dir/slurmd.pid"
    stop_pid slurmctld "$dir/slurmctld.pid"
    echo "slurm_cluster: stopped"
    exit 0
    ;;
  *)
    echo "usage: slurm_cluster.sh start|stop DIR"; exit 2 ;;
esac

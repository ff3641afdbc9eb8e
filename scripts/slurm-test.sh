#!/usr/bin/env bash
# A sharded sweep on a real one-node Slurm cluster started on this machine (as root), compared
# byte for byte with an unsharded run of the same sweep. Installs Debian's slurm-wlm and munge if
# they are missing, starts munged, slurmctld and slurmd, and stops what it started on exit.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN="$PWD/target/release/ethical-layer"
SHARDS=${SHARDS:-4}
WORK=$(mktemp -d /tmp/ethical-layer-slurm.XXXXXX)
STATE=$WORK/slurm
[ -x "$BIN" ] || cargo build --release --locked

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi

started=()
stop() { # stop a daemon by pid and wait for it to exit
  local pid=$1
  kill "$pid" 2>/dev/null || return 0
  for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.2; done
  kill -9 "$pid" 2>/dev/null || true
}
cleanup() {
  local code=$?
  for pidfile in "${started[@]}"; do
    [ -f "$pidfile" ] && stop "$(cat "$pidfile")"
  done
  pkill -f "slurmscriptd" 2>/dev/null || true
  if [ -n "${MUNGE_STARTED:-}" ]; then
    for pid in $(pgrep -x munged); do stop "$pid"; done
  fi
  rm -rf "$WORK" || true
  exit "$code"
}
trap cleanup EXIT

mkdir -p /etc/munge /run/munge /var/lib/munge /var/log/munge "$STATE"/{state,spool,log} /etc/slurm
[ -f /etc/munge/munge.key ] || dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key status=none
chown -R munge:munge /etc/munge /run/munge /var/lib/munge /var/log/munge
chmod 400 /etc/munge/munge.key
if ! pgrep -x munged >/dev/null; then
  munged --force
  MUNGE_STARTED=1
fi

H=$(hostname -s)
CONF=$WORK/slurm.conf
cat > "$CONF" <<CONF
ClusterName=local
SlurmctldHost=$H
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$STATE/state
SlurmdSpoolDir=$STATE/spool
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
NodeName=$H CPUs=$(nproc) RealMemory=1000 State=UNKNOWN
PartitionName=debug Nodes=$H Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$CONF
slurmctld -f "$CONF" && started+=("$STATE/slurmctld.pid")
slurmd -f "$CONF" && started+=("$STATE/slurmd.pid")
for _ in $(seq 60); do
  sinfo -h -o %T 2>/dev/null | grep -qx idle && break
  sleep 1
done
sinfo

SWEEP=(scenarios/exp3_human_safety.toml --set layer.beta=5,10,20 --set human.H.speed=0.03,0.06,0.08 --trials 50)
cat > "$WORK/job.sh" <<JOB
#!/usr/bin/env bash
# A 1-based array: --shard slurm numbers the shards from SLURM_ARRAY_TASK_MIN.
#SBATCH --array=1-$SHARDS
#SBATCH --output=$WORK/job-%a.log
#SBATCH --chdir=$PWD
"$BIN" sweep ${SWEEP[*]} --shard slurm --out "$WORK/shard-\$SLURM_ARRAY_TASK_ID.csv" --quiet
JOB
sbatch --wait "$WORK/job.sh"
shards=()
for k in $(seq 1 "$SHARDS"); do shards+=("$WORK/shard-$k.csv"); done
"$BIN" merge "${shards[@]}" --out "$WORK/merged.csv"
"$BIN" sweep "${SWEEP[@]}" --out "$WORK/whole.csv" --quiet
cmp "$WORK/merged.csv" "$WORK/whole.csv"
echo "slurm-test: $SHARDS array tasks, merged shards identical to the unsharded sweep ($(($(wc -l < "$WORK/whole.csv") - 1)) cells)"

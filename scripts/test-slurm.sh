#!/usr/bin/env bash
# `make test-slurm` (issue 18, docs/CLUSTER.md): a real single-node Slurm cluster in a
# temporary folder runs a routes file as an array job, one `--shard K/N` per task, then an
# assembly job; every plan must be byte-identical to the one-process batch.
#
# Installs Debian's slurm-wlm and munge when missing (needs root, as CI has). Starts its
# own munged (own key and socket), slurmctld and slurmd, all in the foreground of
# background jobs on private ports, and stops each by its PID on exit, whatever happens.
# What configuration works on these machines: ../shared/CLUSTER-NOTES.md.
set -euo pipefail
cd "$(dirname "$0")/.."
MPS=${MPS:-$PWD/target/release/mps}
TASKS=${TASKS:-4}
t_start=$(date +%s)

need=()
command -v munged >/dev/null || need+=(munge)
command -v slurmctld >/dev/null && command -v slurmd >/dev/null && command -v sbatch >/dev/null || need+=(slurm-wlm)
if [ ${#need[@]} -gt 0 ]; then
  echo "test-slurm: installing ${need[*]}"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}" >/dev/null
fi

tmp=$(mktemp -d /tmp/mps-slurm.XXXXXX)
started=()
stop_daemons() {
  local pid i
  for pid in "${started[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${started[@]}"; do
    for i in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
    kill -0 "$pid" 2>/dev/null && kill -9 "$pid" 2>/dev/null || true
  done
  started=()
}
fail() {
  echo "test-slurm: FAILED: $*" >&2
  for f in "$tmp"/*.log "$tmp"/logs/*; do [ -f "$f" ] && { echo "--- $f" >&2; tail -20 "$f" >&2; }; done
  exit 1
}
trap 'stop_daemons; rm -rf "$tmp"' EXIT

# Munge: a private key and socket, so that no system munged is touched.
dd if=/dev/urandom of="$tmp/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge.key"
mkdir -m 700 "$tmp/munge"
munged --foreground --force --key-file="$tmp/munge.key" --socket="$tmp/munge/munge.socket" \
  --pid-file="$tmp/munge/munged.pid" --log-file="$tmp/munged.log" --seed-file="$tmp/munge/seed" \
  2>>"$tmp/munged.log" &
started+=($!)
for i in $(seq 50); do [ -S "$tmp/munge/munge.socket" ] && break; sleep 0.1; done
munge -S "$tmp/munge/munge.socket" -n | unmunge -S "$tmp/munge/munge.socket" >/dev/null || fail "munge does not work"

# Slurm: one node with every core, private ports, everything in $tmp.
host=$(hostname)
port=$((20000 + $$ % 20000))
mkdir -p "$tmp/state" "$tmp/spool" "$tmp/logs"
cat > "$tmp/slurm.conf" <<CONF
ClusterName=mpstest
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/munge/munge.socket
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ReturnToService=2
MpiDefault=none
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$tmp/slurm.conf"
slurmctld -D -f "$SLURM_CONF" >>"$tmp/slurmctld.log" 2>&1 &
started+=($!)
slurmd -D -f "$SLURM_CONF" >>"$tmp/slurmd.log" 2>&1 &
started+=($!)
for i in $(seq 100); do
  state=$(sinfo -h -o %T 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.2
done
[ "$state" = idle ] || fail "the node is not idle (sinfo: ${state:-nothing})"

# The data: the fixture library's graph and ten routes (one a JSON file beside the list).
work="$tmp/work"
mkdir -p "$work"
"$MPS" -q extract fixtures/walks -o "$work/walks.mpslib"
"$MPS" -q graph "$work/walks.mpslib" -o "$work/walks.mpsgraph"
printf '{"points": [[0, 0], [0, 4], [3, 7]], "closed": false}\n' > "$work/bend.json"
cat > "$work/routes.txt" <<ROUTES
# name route
line-6 line:length=6
line-9 line:length=9
circle-2 circle:radius=2
circle-2cw circle:radius=2,direction=cw
sine-12 sine:amplitude=0.6,wavelength=6,length=12

zigzag polyline:0,0;0,4;2,7;2,10
ell polyline:0,0;0,5;4,5
bend bend.json
sine-8 sine:amplitude=0.4,wavelength=8,length=8
line-4 line:length=4
ROUTES
"$MPS" -q plan "$work/walks.mpsgraph" --routes "$work/routes.txt" -o "$work/batch"

# The array job: the graph on the (here: local) shared filesystem, one shard a task.
cat > "$work/plan-shard.sh" <<JOB
#!/usr/bin/env bash
set -euo pipefail
"$MPS" -q plan "$work/walks.mpsgraph" --routes "$work/routes.txt" -o "$work/slurm" \\
  --shard "\$SLURM_ARRAY_TASK_ID/\$SLURM_ARRAY_TASK_COUNT" --jobs "\${SLURM_CPUS_PER_TASK:-1}"
echo "task \$SLURM_ARRAY_TASK_ID of \$SLURM_ARRAY_TASK_COUNT on \$(hostname): done"
JOB
cat > "$work/assemble.sh" <<JOB
#!/usr/bin/env bash
set -euo pipefail
"$MPS" -q assemble "$work"/slurm/*.mpsplan --graph "$work/walks.mpsgraph" --out-dir "$work/motions" --format bvh,svg
JOB
chmod +x "$work/plan-shard.sh" "$work/assemble.sh"
out=$(sbatch --parsable --array=0-$((TASKS - 1)) --cpus-per-task=1 --wait -o "$tmp/logs/%A_%a.out" "$work/plan-shard.sh") \
  || fail "the array job failed"
job=${out%%;*}
sbatch --parsable --wait -o "$tmp/logs/assemble.out" "$work/assemble.sh" >/dev/null || fail "the assembly job failed"
stop_daemons

# Every task ran, every plan is the batch's, every motion is there.
tasks=$(grep -l "done" "$tmp"/logs/"${job}"_*.out | wc -l)
[ "$tasks" -eq "$TASKS" ] || fail "$tasks of $TASKS array tasks reported done"
routes=$(grep -cv '^\s*\(#\|$\)' "$work/routes.txt")
[ "$(ls "$work/slurm" | wc -l)" -eq "$routes" ] || fail "the array job wrote $(ls "$work/slurm" | wc -l) plans, expected $routes"
for p in "$work"/batch/*.mpsplan; do
  cmp -s "$p" "$work/slurm/$(basename "$p")" || fail "$(basename "$p"): the array job's plan differs from the batch's"
done
[ "$(ls "$work"/motions/*.bvh | wc -l)" -eq "$routes" ] || fail "the assembly job wrote $(ls "$work"/motions/*.bvh | wc -l) BVH files, expected $routes"
echo "test-slurm: OK: $TASKS-task array job (job $job) wrote $routes plans, byte-identical to the one-process batch; assembly job wrote $routes BVH + SVG; daemons stopped; $(( $(date +%s) - t_start )) s"

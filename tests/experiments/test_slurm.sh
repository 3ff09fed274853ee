#!/bin/bash
# The array job of experiments/slurm/ on a real single-node Slurm (issue 40): this test
# writes a slurm.conf for this host (its CPUs and memory from `slurmd -C`,
# proctrack/linuxproc, task/none, no accounting), starts munged, slurmctld and slurmd
# itself (no systemd here), submits a 2-task array job over PLAN and the merge with
# experiments/slurm/submit.sh, waits for them, and checks that the merged records equal a
# local run's, record for record (wall-clock fields aside), and that the merged tables
# equal the local run's. It stops every daemon it started, also when it fails.
#
# usage: test_slurm.sh RUNNER PLAN WORKDIR REPO_ROOT
# Not root: skipped (exit 77) with a message that says so. Debian's slurmctld, slurmd,
# munge and slurm-client are installed by tools/bootstrap.sh.
set -uo pipefail

runner=$1 plan=$2 work=$3 root=$4
readonly kSkip=77
readonly kWaitS=600  # the two 2 s trials take ~10 s; a slow or loaded host far more

if [ "$(id -u)" -ne 0 ]; then
  echo "SKIPPED: test_slurm needs root (it starts munged, slurmctld and slurmd as root); run it as root"
  exit $kSkip
fi
for p in munged slurmctld slurmd sbatch squeue scontrol; do
  if ! command -v "$p" >/dev/null; then
    echo "FAIL: $p is not installed; run tools/bootstrap.sh (Debian's munge, slurmctld, slurmd, slurm-client)"
    exit 1
  fi
done

# Daemons a killed earlier run of this test left (its pid files, their own command names
# checked, so that no other process is touched).
for f in "$work/slurmctld.pid" "$work/slurmd.pid" "$work/munge/munged.pid"; do
  [ -f "$f" ] || continue
  pid=$(cat "$f")
  case $(cat "/proc/$pid/comm" 2>/dev/null) in
    slurmctld* | slurmd* | munged) echo "stopping pid $pid left by an earlier run"; kill "$pid" ;;
  esac
done
rm -rf "$work"
mkdir -p "$work"/{munge,state,spool,log,job}
chmod 700 "$work/munge"
work=$(cd "$work" && pwd)
export SLURM_CONF=$work/slurm.conf
# Ports of our own, so that a Slurm of the host (if any) is not disturbed.
ctld_port=$((20000 + $$ % 20000))
slurmd_port=$((ctld_port + 1))
host=$(hostname -s)
pids=()

fail() {
  echo "FAIL: $*"
  for f in "$work"/log/*.log "$work"/job/slurm-*.out; do
    [ -f "$f" ] && { echo "--- $f (last lines)"; tail -n 25 "$f"; }
  done
  exit 1
}

stop_daemons() {
  # slurmctld and slurmd by their pid files, then munged on its socket; each checked.
  scontrol shutdown >/dev/null 2>&1
  for f in "$work/slurmctld.pid" "$work/slurmd.pid" "$work/munge/munged.pid"; do
    [ -f "$f" ] || continue
    pid=$(cat "$f")
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    if kill -0 "$pid" 2>/dev/null; then
      [ "$f" = "$work/munge/munged.pid" ] && munged -s --socket="$work/munge/munge.socket" >/dev/null 2>&1
      kill "$pid" 2>/dev/null
    fi
  done
}
trap stop_daemons EXIT

# munge: a key of this test's own, on a socket of its own.
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 600 "$work/munge/munge.key"
munged --force --key-file="$work/munge/munge.key" --socket="$work/munge/munge.socket" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/log/munged.log" \
  --seed-file="$work/munge/munged.seed" || fail "munged did not start"

node=$(slurmd -C | head -n 1)  # NodeName=<host> CPUs=... RealMemory=...
case $node in NodeName=*) ;; *) fail "slurmd -C said '$node'" ;; esac
node_name=${node%% *}
node_name=${node_name#NodeName=}
cat >"$SLURM_CONF" <<CONF
ClusterName=ctcrtest
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge/munge.socket
CredType=cred/munge
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
MinJobAge=600
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=test Nodes=$node_name Default=YES MaxTime=INFINITE State=UP
CONF

slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start"
slurmd -f "$SLURM_CONF" || fail "slurmd did not start"
for _ in $(seq 100); do
  state=$(sinfo -h -n "$node_name" -o %T 2>/dev/null)
  [ "$state" = idle ] && break
  sleep 0.2
done
[ "$state" = idle ] || fail "node $node_name is '$state', not idle"
echo "slurm up: $node_name ($node)"

# The array job and its merge, as a user submits them: from the repository root.
t0=$(date +%s)
ids=$(cd "$work/job" && CTCR_BIN=$runner "$root/experiments/slurm/submit.sh" "$plan" \
  "$work/slurm_out" 2 --cpus-per-task=1 --chdir="$work/job") || fail "submit.sh failed"
echo "$ids"
array=$(sed -n 's/^array job \([0-9]*\) .*/\1/p' <<<"$ids")
merge=$(sed -n 's/.*merge job \([0-9]*\)$/\1/p' <<<"$ids")
[ -n "$array" ] && [ -n "$merge" ] || fail "no job ids in '$ids'"
while [ -n "$(squeue -h -j "$array,$merge" 2>/dev/null)" ]; do
  [ $(($(date +%s) - t0)) -lt $kWaitS ] || fail "jobs still queued or running after $kWaitS s"
  sleep 1
done
echo "array job and merge done in $(($(date +%s) - t0)) s"
for j in "$array" "$merge"; do
  states=$(scontrol show job "$j" | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | sort -u | tr '\n' ' ')
  [ "$states" = "COMPLETED " ] || fail "job $j ended $states"
done

# The same plan run locally, and the two compared.
(cd "$work/job" && "$runner" run "$plan" --out "$work/local" --progress quiet >/dev/null) ||
  fail "the local run failed"
/usr/bin/python3 - "$work/local" "$work/slurm_out/merged" <<'PY' || fail "merged results differ from the local run's"
import json, pathlib, sys
WALL_CLOCK_KEYS = ("wall_s", "controller_rate_hz")  # measured, not simulated
STATE_WALL_CLOCK_KEYS = ("world_step_wall_s",)
def records(d):
    out = {}
    for f in sorted(pathlib.Path(d, "trials").glob("*.json")):
        r = json.loads(f.read_text())
        for k in WALL_CLOCK_KEYS:
            r.pop(k, None)
        for w in r.get("state_work", {}).values():
            for k in STATE_WALL_CLOCK_KEYS:
                w.pop(k, None)
        out[f.name] = r
    return out
local, merged = records(sys.argv[1]), records(sys.argv[2])
if not local or sorted(local) != sorted(merged):
    sys.exit(f"trials: local {sorted(local)}, merged {sorted(merged)}")
for name in local:
    if local[name] != merged[name]:
        diff = [k for k in local[name] if local[name][k] != merged[name].get(k)]
        sys.exit(f"{name} differs in {diff}")
def table(d, name, drop=()):
    lines = pathlib.Path(d, name).read_text().splitlines()
    head = lines[0].split(",")
    keep = [i for i, h in enumerate(head) if h not in drop]
    return [[row.split(",")[i] if i < len(row.split(",")) else "" for i in keep] for row in lines]
# trials.csv's controller rate is measured; collisions.csv is all simulated.
if table(sys.argv[1], "trials.csv", ("controller_rate_hz",)) != table(sys.argv[2], "trials.csv", ("controller_rate_hz",)):
    sys.exit("trials.csv differs")
if table(sys.argv[1], "collisions.csv") != table(sys.argv[2], "collisions.csv"):
    sys.exit("collisions.csv differs")
run = json.loads(pathlib.Path(sys.argv[2], "run.json").read_text())
shards = sorted(i["shard"] for i in run["invocations"].values())
if shards != ["0/2", "1/2"]:
    sys.exit(f"run.json keeps the invocations of shards {shards}, not 0/2 and 1/2")
print(f"{len(local)} merged records equal the local run's (wall-clock fields aside); "
      f"run.json keeps shards {shards}")
PY
echo "1 passed, 0 failed"

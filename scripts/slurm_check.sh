#!/usr/bin/env bash
# A real one-node Slurm on this machine runs scripts/sweep.sbatch as a job array of 4
# tasks; `safetrack sweep merge` joins the shards, and the merged table must equal a local
# sweep of the same file, row for row, wall times aside. Installs Debian's slurm-wlm and
# munge if missing; writes its own munge key and slurm.conf in a temporary folder; starts
# munged, slurmctld and slurmd and stops them (only those it started) on exit. Where Slurm
# cannot start here it prints why and exits 77, which scripts/test.sh lists as not run
# (never as passed); every other failure exits 1.
set -euo pipefail
cd "$(dirname "$0")/.."
repo="$(pwd)"
SPEC="${SLURM_CHECK_SPEC:-sweeps/seed_grid.toml}"
TASKS=4

skip() {
  echo "slurm check NOT RUN: $*"
  exit 77
}

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
if ! command -v slurmctld >/dev/null 2>&1 || ! command -v slurmd >/dev/null 2>&1 ||
  ! command -v munged >/dev/null 2>&1 || ! command -v sbatch >/dev/null 2>&1; then
  echo "== installing slurm-wlm and munge"
  if ! { $SUDO apt-get update -qq &&
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq slurm-wlm munge >/dev/null; }; then
    skip "apt-get could not install slurm-wlm and munge"
  fi
fi

# The binary: SAFETRACK_BIN, else the debug build of this checkout (the one test.sh builds).
if [ -z "${SAFETRACK_BIN:-}" ]; then
  cargo build -q -p safetrack
  source scripts/steps.sh
  SAFETRACK_BIN="$(target_dir)/debug/safetrack"
fi
[ -x "$SAFETRACK_BIN" ] || { echo "no safetrack binary at $SAFETRACK_BIN"; exit 1; }

tmp="$(mktemp -d /tmp/safetrack-slurm.XXXXXX)"
chmod 755 "$tmp"
pids=()
cleanup() {
  local rc=$?
  if command -v scancel >/dev/null 2>&1 && [ -f "$tmp/slurm.conf" ]; then
    SLURM_CONF="$tmp/slurm.conf" timeout 10 scancel --user="$(id -un)" >/dev/null 2>&1 || true
  fi
  # Stop the daemons this script started, newest first, by their process ids.
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    kill "${pids[i]}" 2>/dev/null || true
  done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  if [ $rc -ne 0 ] && [ -d "$tmp" ]; then
    for log in "$tmp"/*.log "$tmp"/jobs/*.log; do
      [ -f "$log" ] && { echo "--- $log"; tail -n 20 "$log"; }
    done
  fi
  rm -rf "$tmp"
  exit $rc
}
trap cleanup EXIT
trap 'exit 1' INT TERM

# A free TCP port from the kernel (bound and released), for each daemon.
free_port() {
  python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()'
}

# munge: a key of our own and its own socket, so nothing of the machine's is touched.
mkdir -p "$tmp/munge" "$tmp/state" "$tmp/spool" "$tmp/jobs"
chmod 700 "$tmp/munge"
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge/munge.key"
sock="$tmp/munge/munge.socket"
munged --foreground --force --key-file="$tmp/munge/munge.key" --socket="$sock" \
  --pid-file="$tmp/munge/munged.pid" --log-file="$tmp/munged.log" \
  --seed-file="$tmp/munge/munge.seed" >>"$tmp/munged.log" 2>&1 &
pids+=($!)
for _ in $(seq 50); do [ -S "$sock" ] && break; sleep 0.1; done
[ -S "$sock" ] || skip "munged did not start ($(tail -n 1 "$tmp/munged.log" 2>/dev/null))"
if ! munge --socket="$sock" -n </dev/null | unmunge --socket="$sock" >/dev/null 2>&1; then
  skip "munge cannot encode and decode a credential here"
fi

host="$(hostname -s)"
node_line="$(slurmd -C 2>/dev/null | head -n 1 || true)"
case "$node_line" in
  NodeName=*) ;;
  *) skip "slurmd -C does not describe this machine ($node_line)" ;;
esac
# slurmd -C names the host as it sees it; the controller must be reachable by that name.
node="$(sed -E 's/^NodeName=([^ ]+).*/\1/' <<<"$node_line")"
cat >"$tmp/slurm.conf" <<CONF
ClusterName=safetrack-check
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$sock
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
$node_line NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=check Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
# slurmd initialises a cgroup plugin even when no plugin above uses it; in a container
# without systemd it must not ask systemd for a scope.
printf 'CgroupPlugin=autodetect\nIgnoreSystemd=yes\n' >"$tmp/cgroup.conf"
export SLURM_CONF="$tmp/slurm.conf"

slurmctld -D -i -f "$SLURM_CONF" >>"$tmp/slurmctld.log" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >>"$tmp/slurmd.log" 2>&1 &
pids+=($!)
ready=""
for _ in $(seq 100); do
  state="$(sinfo -h -n "$node" -o %T 2>/dev/null || true)"
  case "$state" in
    idle*) ready=1; break ;;
    down*|drain*) scontrol update nodename="$node" state=resume >/dev/null 2>&1 || true ;;
  esac
  for pid in "${pids[@]}"; do
    kill -0 "$pid" 2>/dev/null || skip "a Slurm daemon exited at start: $(tail -n 3 "$tmp"/slurm*.log 2>/dev/null | tr '\n' ' ')"
  done
  sleep 0.3
done
[ -n "$ready" ] || skip "the node did not come up idle within 30 s (state: ${state:-none}): $(tail -n 2 "$tmp/slurmd.log" 2>/dev/null | tr '\n' ' ')"
echo "slurm is up: $(sinfo -h -o '%P %D %T %c CPUs')"

out="$tmp/cluster"
local_out="$tmp/local"
echo "== sbatch --wait --array=1-$TASKS scripts/sweep.sbatch $SPEC"
SAFETRACK="$SAFETRACK_BIN" sbatch --wait --array=1-$TASKS --chdir="$repo" \
  --output="$tmp/jobs/%A_%a.log" --export=ALL,SAFETRACK="$SAFETRACK_BIN" \
  scripts/sweep.sbatch "$repo/$SPEC" "$out"
for log in "$tmp"/jobs/*.log; do sed 's/^/  task: /' "$log"; done
"$SAFETRACK_BIN" sweep merge "$out"
"$SAFETRACK_BIN" --quiet sweep --spec "$SPEC" --out "$local_out"

# Row for row, every column but the loops' wall times.
python3 - "$out/results.csv" "$local_out/results.csv" <<'PY'
import csv, sys
def rows(path):
    with open(path, newline="") as f:
        r = list(csv.DictReader(f))
    for row in r:
        row.pop("wall_time_s", None)
    return r
merged, local = rows(sys.argv[1]), rows(sys.argv[2])
if len(merged) != len(local):
    sys.exit(f"merged table has {len(merged)} rows, the local one {len(local)}")
for a, b in zip(merged, local):
    if a != b:
        diff = [k for k in a if a.get(k) != b.get(k)]
        sys.exit(f"case {a.get('case_id')}: differs in {diff[:5]}")
print(f"merged shards equal the local sweep: {len(local)} rows, {len(local[0])} columns compared")
PY

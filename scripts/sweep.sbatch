#!/usr/bin/env bash
# One shard of a sweep per task of a Slurm job array; merge when all are done:
#
#   sbatch --array=1-4 scripts/sweep.sbatch sweeps/thresholds.toml /shared/thresholds
#   safetrack sweep merge /shared/thresholds
#
# Each task runs `safetrack sweep --shard auto`, which maps the array's task onto shard K
# of N (SLURM_ARRAY_TASK_ID counted from SLURM_ARRAY_TASK_MIN, N = SLURM_ARRAY_TASK_COUNT)
# and writes OUT/shards/K-of-N.parquet; OUT must be on a filesystem every node sees. A task
# run again (requeued, or resubmitted after a node was lost) does only the cases its shard
# has not finished. SAFETRACK names the binary (default: safetrack on the PATH).
#SBATCH --job-name=safetrack-sweep
#SBATCH --array=1-4
#SBATCH --cpus-per-task=1
#SBATCH --output=safetrack-sweep-%A_%a.log
set -euo pipefail
if [ $# -ne 2 ]; then
  echo "usage: sbatch [--array=1-N] $0 SWEEP_FILE OUT_DIR" >&2
  exit 2
fi
exec "${SAFETRACK:-safetrack}" sweep --spec "$1" --out "$2" --shard auto \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" --quiet

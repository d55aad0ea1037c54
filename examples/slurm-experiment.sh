#!/bin/bash
# A paired experiment as a Slurm job array: each array task flies one shard, then
# `skystop report` merges the parts (docs/cli.md, "Scaling out"). Submit from the repo:
#   OUT=runs/slurm sbatch --wait --array=0-3 examples/slurm-experiment.sh
#   build/bin/skystop report runs/slurm/part-* --out runs/slurm/merged
#SBATCH --job-name=skystop
#SBATCH --cpus-per-task=1
set -euo pipefail
: "${OUT:?set OUT to the directory of the campaign}"
: "${SKYSTOP:=build/bin/skystop}"
exec "$SKYSTOP" experiment --worlds "${WORLDS:-forest,warehouse}" --safety "${SAFETY:-off,on}" \
  --trials "${TRIALS:-10}" --seed "${SEED:-1}" --jobs "${SLURM_CPUS_PER_TASK:-1}" --quiet \
  --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" --out "$OUT/part-$SLURM_ARRAY_TASK_ID"

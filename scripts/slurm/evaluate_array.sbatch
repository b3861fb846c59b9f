#!/usr/bin/env bash
# A carmen evaluation as a Slurm job array: task I of the array computes shard I of N of every
# case's test frames (carmen evaluate --shard I/N); merge.sbatch, run after every task has
# succeeded, puts the shards together into the results one run would write (the same numbers).
#
# Submit the array, then the merge as a job that depends on all of it:
#   jobid=$(sbatch --parsable --export=ALL,CONFIG=configs/eval/table2.yaml,OUT=eval-table2 \
#           scripts/slurm/evaluate_array.sbatch)
#   sbatch --dependency=afterok:$jobid --export=ALL,OUT=eval-table2 scripts/slurm/merge.sbatch
# N is the array's size: change --array below (or give `sbatch --array=1-32 ...`), nothing else.
# Variables (environment, as --export gives them): CARMEN (the executable, default carmen on
# PATH), CONFIG (the evaluation file), OUT (the folder of the run: OUT/shard_I, OUT/results),
# FRAMES (optional: --frames), EXTRA (optional: more carmen evaluate options, e.g. --weights W).
#SBATCH --job-name=carmen-evaluate
#SBATCH --array=1-8
#SBATCH --cpus-per-task=4
#SBATCH --time=02:00:00
#SBATCH --output=carmen-evaluate-%A_%a.log
set -euo pipefail

CARMEN="${CARMEN:-carmen}"
CONFIG="${CONFIG:?give CONFIG, the evaluation file (configs/eval/...)}"
OUT="${OUT:?give OUT, the output folder of the run}"
: "${SLURM_ARRAY_TASK_ID:?run as a job array (sbatch --array=1-N), or set SLURM_ARRAY_TASK_ID}"
N="${SLURM_ARRAY_TASK_COUNT:?run as a job array, or set SLURM_ARRAY_TASK_COUNT}"

mkdir -p "$OUT"
"$CARMEN" evaluate --config "$CONFIG" ${FRAMES:+--frames "$FRAMES"} ${EXTRA:-} \
  --threads "${SLURM_CPUS_PER_TASK:-0}" --quiet \
  --shard "$SLURM_ARRAY_TASK_ID/$N" --out "$OUT/shard_$SLURM_ARRAY_TASK_ID"

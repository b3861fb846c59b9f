#!/usr/bin/env bash
# The merge of evaluate_array.sbatch's shards: OUT/shard_* -> OUT/results (results.json, .csv,
# .md, the PSF FITS and plots, as one run writes them). Submit it depending on the array:
#   sbatch --dependency=afterok:$jobid --export=ALL,OUT=eval-table2 scripts/slurm/merge.sbatch
# carmen merge refuses (exit 2) a shard missing, given twice, or of another config, seed or
# source revision, so a partial or mixed set never becomes results.
#SBATCH --job-name=carmen-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output=carmen-merge-%j.log
set -euo pipefail

CARMEN="${CARMEN:-carmen}"
OUT="${OUT:?give OUT, the output folder of the run}"

"$CARMEN" merge --quiet --out "$OUT/results" "$OUT"/shard_*

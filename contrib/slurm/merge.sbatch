#!/bin/bash
# Joins the shards of a sweep array into DIR/sweep.csv, byte-identical to the
# unsharded sweep's table; submitted after the array with
# --dependency=afterok:ARRAY_JOB (contrib/slurm/submit.sh does):
#
#   sbatch --dependency=afterok:JOBID contrib/slurm/merge.sbatch DIR
#
# `hil sweep merge` fails (exit 1, naming them) if points are missing.
#SBATCH --job-name=hil-sweep-merge
#SBATCH --output=hil-sweep-merge-%j.out
set -euo pipefail
dir=${1:?usage: merge.sbatch DIR (the --out of the sweep array)}
shopt -s nullglob
tables=("$dir"/shard-*-of-*/sweep.csv)
if [ ${#tables[@]} -eq 0 ]; then
    echo "merge.sbatch: no $dir/shard-*-of-*/sweep.csv: did the array run with --out $dir?" >&2
    exit 1
fi
exec "${HIL:-hil}" sweep merge "${tables[@]}" -o "$dir/sweep.csv"

#!/bin/bash
# Runs a sweep as a Slurm job array of N tasks, then merges it:
#
#   contrib/slurm/submit.sh N DIR [SWEEP-FLAGS...]
#   e.g. contrib/slurm/submit.sh 4 sweeps/kp --range 'controller.kp[0]=1000:2000:40' --duration 1
#
# Submits sweep-array.sbatch with --array=0-(N-1) (each task: `hil sweep
# --shard auto --out DIR ...`, into DIR/shard-i-of-N/) and merge.sbatch with
# --dependency=afterok on the array (DIR/sweep.csv), and prints the two job
# ids: "ARRAY_JOB MERGE_JOB". Extra sbatch options for both jobs: SBATCH_OPTS
# (e.g. SBATCH_OPTS="--partition=short --cpus-per-task=4"). HIL (the hil
# binary) is passed on to the jobs in their environment.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
if [ $# -lt 2 ] || ! [[ $1 =~ ^[1-9][0-9]*$ ]]; then
    echo "usage: $0 N DIR [hil sweep flags...]  (N >= 1 tasks; DIR: the sweep's --out)" >&2
    exit 2
fi
n=$1 dir=$2
shift 2
read -r -a opts <<<"${SBATCH_OPTS:-}"
array=$(sbatch --parsable "${opts[@]}" --array="0-$((n - 1))" "$here/sweep-array.sbatch" --out "$dir" "$@")
array=${array%%;*}
merge=$(sbatch --parsable "${opts[@]}" --dependency="afterok:$array" "$here/merge.sbatch" "$dir")
merge=${merge%%;*}
echo "$array $merge"

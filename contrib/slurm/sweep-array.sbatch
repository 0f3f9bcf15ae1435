#!/bin/bash
# One shard of a sweep, as one task of a Slurm job array:
#
#   sbatch --array=0-3 contrib/slurm/sweep-array.sbatch --out DIR SWEEP-FLAGS...
#
# Each task runs `hil sweep --shard auto`, which takes its shard i/N from
# SLURM_ARRAY_TASK_ID, _MIN and _COUNT (any --array=A-B or A-B:S; a list such
# as 1,4,9 is refused) and writes DIR/shard-i-of-N/. The arguments after the
# script are `hil sweep`'s (--out first; see docs/SLURM.md). Threads per task:
# the task's CPUs (--cpus-per-task), 1 if not given. HIL: the hil binary
# (default: hil on PATH). contrib/slurm/submit.sh submits this and the merge.
#SBATCH --job-name=hil-sweep
#SBATCH --output=hil-sweep-%A_%a.out
set -euo pipefail
exec "${HIL:-hil}" sweep --shard auto --quiet --jobs "${SLURM_CPUS_PER_TASK:-1}" "$@"

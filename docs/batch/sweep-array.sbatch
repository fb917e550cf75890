#!/bin/bash
# A `hydrac sweep` as a Slurm job array: one shard per array task.
#
#   sbatch docs/batch/sweep-array.sbatch                 # the shards
#   sbatch --dependency=afterok:<jobid> --wrap \
#     'hydrac sweep merge sweep-shards > sweep-report.txt'   # the report
#
# or, in one go from a login node:
#
#   jobid=$(sbatch --parsable docs/batch/sweep-array.sbatch)
#   sbatch --dependency=afterok:$jobid --wrap 'hydrac sweep merge sweep-shards > sweep-report.txt'
#
# K is SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN (so --array=1-8 works as
# well as 0-7) and N is SLURM_ARRAY_TASK_COUNT: the array's range is the
# shard count, nothing else to keep in step. Run it from the directory that
# holds the spec (or give SPEC an absolute path); OUT must be on a file
# system every node and the merge job see. Every task must get the same
# spec file and options (the merge refuses a shard of another sweep).
#
#SBATCH --job-name=hydrac-sweep
#SBATCH --array=0-7
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=hydrac-sweep-%A_%a.log

set -euo pipefail

SPEC=${SPEC:-spec/manipulators/rig4.yaml}
RUNS=${RUNS:-200}
SEED=${SEED:-1}
OUT=${OUT:-sweep-shards}
HYDRAC=${HYDRAC:-hydrac}

# rayon uses the CPUs Slurm gave the task, not every core of the node.
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}

exec "$HYDRAC" sweep "$SPEC" --runs "$RUNS" --seed "$SEED" --out "$OUT"

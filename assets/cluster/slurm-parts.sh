#!/bin/sh
# One part of a Suspension Workbench run as a task of a Slurm job array: task K of the
# array computes part K of N of PROJECT into parts/K, in the folder the job was submitted
# from. slurm-submit.sh submits the whole array and the merge; a part that failed is
# submitted again on its own, e.g. part 5 of 16:
#   sbatch --array=5 slurm-parts.sh PROJECT 16
#SBATCH --job-name=workbench-part
#SBATCH --cpus-per-task=2
#SBATCH --output=logs/part-%a.log
set -eu
# Every CPU the task was given.
export RAYON_NUM_THREADS="${SLURM_CPUS_PER_TASK:-1}"
exec suspension-workbench run "$1" --shard "$SLURM_ARRAY_TASK_ID/$2" --out "parts/$SLURM_ARRAY_TASK_ID"

#!/bin/sh
# Run PROJECT in N parts as a Slurm job array (slurm-parts.sh, beside this script), then
# merge them into OUT once every part has succeeded (afterok). Run it in the folder the
# parts (parts/K), their logs (logs/) and OUT go to, with suspension-workbench on the PATH
# of every node; it prints the merge job's id.
#   usage: slurm-submit.sh PROJECT N OUT
set -eu
here=$(dirname "$0")
mkdir -p logs
parts=$(sbatch --parsable --array=1-"$2" "$here/slurm-parts.sh" "$1" "$2")
sbatch --parsable --dependency=afterok:"${parts%%;*}" --job-name=workbench-merge \
    --output=logs/merge.log --wrap "suspension-workbench merge parts/* --out '$3'"

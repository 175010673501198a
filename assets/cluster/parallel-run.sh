#!/bin/sh
# Run PROJECT in N parts with GNU parallel, one part at a time on each machine (each part
# uses every core), then merge them into OUT. This machine by default; with
# PARALLEL_HOSTS=host1,host2 the parts run over ssh on those (the same folder, project and
# program on each). parts.log records every part: run the same line again after a failure
# and only the parts that failed run again (--resume-failed) before the merge.
#   usage: parallel-run.sh PROJECT N OUT
set -eu
parallel -j1 --joblog parts.log --resume-failed ${PARALLEL_HOSTS:+-S "$PARALLEL_HOSTS" --wd .} \
    suspension-workbench run "$1" --shard {}/"$2" --out parts/{} ::: $(seq "$2")
suspension-workbench merge parts/* --out "$3"

#!/usr/bin/env bash
# The robustness campaign (`amcgen campaign`, issue 12 item 6) as a Slurm array job: array task i of n
# flies shard k/n, k = i - SLURM_ARRAY_TASK_MIN + 1, into OUT/shard-k-of-n.jsonl; join the shards
# afterwards with `amcgen campaign-merge OUT`. The tasks are independent: no scheduler of ours.
#   sbatch --array=1-n [--wait] tools/campaign_slurm.sh AMCGEN SPEC RUNS SEED OUT [campaign options]
# e.g. sbatch --array=1-16 --wait tools/campaign_slurm.sh build/ci/amcgen design/specs/ducted_fan_am.yaml \
#        1000 1 out/campaign --duration 10 && build/ci/amcgen campaign-merge out/campaign
# AMCGEN, SPEC, OUT (and a --controller package) must be visible to every node (a shared file system).
#SBATCH --job-name=amcgen-campaign
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -euo pipefail
if [ $# -lt 5 ]; then
  echo "usage: sbatch --array=1-n $0 AMCGEN SPEC RUNS SEED OUT [campaign options]" >&2
  exit 2
fi
amcgen=$1 spec=$2 runs=$3 seed=$4 out=$5
shift 5
if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  echo "$0: not a Slurm array task (SLURM_ARRAY_TASK_ID unset): submit it with sbatch --array=1-n" >&2
  exit 2
fi
# The shard is the task's place in a contiguous array: --array=1-n (or 0-(n-1)), not a sparse list.
min=$SLURM_ARRAY_TASK_MIN max=$SLURM_ARRAY_TASK_MAX n=$SLURM_ARRAY_TASK_COUNT
if [ $((max - min + 1)) -ne "$n" ]; then
  echo "$0: the array $min-$max has $n tasks: use a contiguous range (--array=1-n) so that task i is shard i" >&2
  exit 2
fi
k=$((SLURM_ARRAY_TASK_ID - min + 1))
exec "$amcgen" campaign "$spec" --runs "$runs" --seed "$seed" --shard "$k/$n" --out "$out" "$@"

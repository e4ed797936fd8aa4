#!/usr/bin/env bash
# A grail sweep as a Slurm job array: every array task runs its own shard of
# the (selector, seed) pairs into its own folder, and `grail report` merges
# them afterwards:
#
#   sbatch deploy/slurm/sweep.sbatch                       # 4 tasks, experiment 2, seeds 1..20
#   SCENARIO=contextual SEEDS=1..50 sbatch --array=0-9 deploy/slurm/sweep.sbatch
#   grail report sweeps/interdependent/shard-* --out sweeps/interdependent/report
#
# `--shard auto` reads SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_MIN and
# SLURM_ARRAY_TASK_COUNT, so the array's size is the shard count: change it
# with --array and nothing else. A task that is requeued or run again goes on
# from what its folder holds. `grail` must be on the PATH of the compute nodes
# (`cargo install --path .`, or set GRAIL to its path).
#SBATCH --job-name=grail-sweep
#SBATCH --array=0-3
#SBATCH --cpus-per-task=2
#SBATCH --time=04:00:00
#SBATCH --output=grail-sweep-%A_%a.log
set -euo pipefail
GRAIL=${GRAIL:-grail}
SCENARIO=${SCENARIO:-interdependent}
SELECTORS=${SELECTORS:-random,grail,c-grail,m-grail}
SEEDS=${SEEDS:-1..20}
OUT=${OUT:-sweeps/$(basename "$SCENARIO" .toml)}
EXTRA=${EXTRA:-}
# shellcheck disable=SC2086  # EXTRA is a list of flags
exec "$GRAIL" sweep --scenario "$SCENARIO" --selectors "$SELECTORS" --seeds "$SEEDS" \
  --jobs "${SLURM_CPUS_PER_TASK:-2}" --shard auto \
  --out "$OUT/shard-${SLURM_ARRAY_TASK_ID:?not a Slurm array task}" $EXTRA

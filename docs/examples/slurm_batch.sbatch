#!/bin/bash
# A dataset rendered by a Slurm job array (docs/robotics.md): array task I
# renders shard I/SHARDS of the sweep into one shared folder; a task that is
# cancelled or preempted and submitted again resumes its own shard.
#
#   sbatch --array=1-16 --gres=gpu:1 --export=ALL,SHARDS=16,OUT=/shared/dataset docs/examples/slurm_batch.sbatch
#
# SHARDS must equal the array's size. python/tests/test_slurm.py submits this
# very file to a single-node cluster (3 shards, no GPU resource there).
#SBATCH --job-name=undersea-dataset
#SBATCH --array=1-16
#SBATCH --output=undersea-%A_%a.log
set -euo pipefail
SWEEP=${SWEEP:-scenes/sweeps/chlorophyll_by_depth.toml}
OUT=${OUT:-dataset}
SHARDS=${SHARDS:-16}
UNDERSEA=${UNDERSEA:-undersea}
exec "$UNDERSEA" batch "$SWEEP" --out "$OUT" --shard "${SLURM_ARRAY_TASK_ID}/${SHARDS}"

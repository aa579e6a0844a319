#!/usr/bin/env bash
# Run a waggle sweep as a Slurm job array: one array task per shard.
#
#   waggle sweep scenarios/studies/loss.ini --out /shared/loss --plan >/dev/null   # writes the manifest once
#   sbatch --array=0-31 scenarios/slurm.sbatch scenarios/studies/loss.ini /shared/loss
#   waggle collate /shared/loss --plot loss                                        # when every task is done
#
# Task I runs every run whose index in the manifest is I modulo the array
# size; finished runs are skipped, so resubmitting the array (or a failed
# task: sbatch --array=7 ...) completes the sweep. The sweep folder must be on
# a file system every node sees.
#SBATCH --job-name=waggle-sweep
#SBATCH --cpus-per-task=1
#SBATCH --time=04:00:00
#SBATCH --output=waggle-sweep-%A_%a.out
set -euo pipefail
sweep_file=${1:?usage: sbatch --array=0-(N-1) slurm.sbatch SWEEP_FILE SWEEP_DIR}
sweep_dir=${2:?usage: sbatch --array=0-(N-1) slurm.sbatch SWEEP_FILE SWEEP_DIR}
waggle=${WAGGLE:-waggle}
count=${SLURM_ARRAY_TASK_COUNT:?run this script with sbatch --array}
index=$(( SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0} ))
exec "$waggle" sweep "$sweep_file" --out "$sweep_dir" --shard "$index/$count" --jobs "${SLURM_CPUS_PER_TASK:-1}" --quiet

#!/usr/bin/env bash
# One policy trained data-parallel on K ranks (docs/cluster.md). Each rank steps `task.worlds` worlds on
# one core; rank 0 writes the run directory (on a file system every node sees). Submit from the
# repository root after `bash scripts/setup_mpi.sh` (or the cluster's own Open MPI module) and
# `cargo build --release --features mpi --bin duet-train`:
#   sbatch --ntasks 64 scripts/slurm/train_mpi.sbatch runs/progressive-64 --arch progressive
# Resume after a time limit or a preemption with the same --ntasks and `--resume` added.
#SBATCH --job-name=duet-train
#SBATCH --ntasks=8
#SBATCH --cpus-per-task=1
#SBATCH --time=24:00:00
#SBATCH --output=%x-%j.out
set -euo pipefail
OUT="${1:?run directory}"
shift
export RAYON_NUM_THREADS="${SLURM_CPUS_PER_TASK:-1}"
# Many ranks: give a config (--config) whose ppo.minibatch_size is 512 x ranks, so an update keeps 16
# optimiser steps however many ranks share it (docs/cluster.md, the model). `srun --mpi=pmix` needs a
# Slurm built with PMIx; `mpirun` inside the allocation works too.
srun --mpi=pmix target/release/duet-train train --out "$OUT" "$@"

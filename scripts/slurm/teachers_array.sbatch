#!/usr/bin/env bash
# One teacher per training pair as a Slurm job array (docs/learning.md, distillation; docs/cluster.md):
# task i trains the i-th clip of CLIPS into OUT/<clip>, resuming it when its checkpoints exist.
#   sbatch --array=0-5 scripts/slurm/teachers_array.sbatch experiments/teachers
# The same without Slurm: `mpirun -n 6 duet-train train-each --clips <the six> --out OUT ...`.
#SBATCH --job-name=duet-teachers
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=4
#SBATCH --time=12:00:00
#SBATCH --output=%x-%A_%a.out
set -euo pipefail
OUT="${1:?folder of the runs}"
CLIPS=(cmu_18_01_19_01_handshake cmu_18_04_19_04_pull cmu_18_07_19_07_lead
       cmu_20_02_21_02_link_arms cmu_20_11_21_11_high_five cmu_22_12_23_12_stumble)
CLIP="${CLIPS[$SLURM_ARRAY_TASK_ID]}"
export RAYON_NUM_THREADS="${SLURM_CPUS_PER_TASK:-1}"
RESUME=()
ls "$OUT/$CLIP/checkpoints"/ckpt-*.safetensors >/dev/null 2>&1 && RESUME=(--resume)
target/release/duet-train train --config params/levers/termination-any-body.yaml --arch mlp \
  --samples 8000000 --clips "$CLIP" --out "$OUT/$CLIP" "${RESUME[@]}"

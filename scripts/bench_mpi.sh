#!/usr/bin/env bash
# Data-parallel throughput (docs/cluster.md): the same training (64 worlds, 4096 samples per update, the
# six training pairs) as 1 process x 2 threads and as `mpirun -n 2` ranks x 1 thread x 32 worlds, side
# by side, plus 1 process x 1 thread x 32 worlds (one rank's own rate, the scaling model's input).
# Checkpoints (and their evaluations) are off, so only training is timed. Run it on an idle machine.
# Usage: scripts/bench_mpi.sh [SAMPLES per run, default 204800 = 50 updates]
set -euo pipefail
cd "$(dirname "$0")/.."
SAMPLES="${1:-204800}"
CLIPS=cmu_18_01_19_01_handshake,cmu_18_04_19_04_pull,cmu_18_07_19_07_lead,cmu_20_02_21_02_link_arms,cmu_20_11_21_11_high_five,cmu_22_12_23_12_stumble
bash scripts/setup_mpi.sh
cargo build --release --features mpi --bin duet-train 2>&1 | tail -1
BIN="$PWD/target/release/duet-train"
OUT="$(mktemp -d)"
sed 's/every_updates: 25/every_updates: 1000000000/' params/train.yaml > "$OUT/train.yaml"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
run() { "$@" 2>/dev/null | tail -1; }
one_by_two=$(RAYON_NUM_THREADS=2 run "$BIN" train --config "$OUT/train.yaml" --clips "$CLIPS" --worlds 64 --samples "$SAMPLES" --out "$OUT/one_by_two")
two_by_one=$(run mpirun --oversubscribe -n 2 -x RAYON_NUM_THREADS=1 "$BIN" train --config "$OUT/train.yaml" --clips "$CLIPS" --worlds 32 --samples "$SAMPLES" --out "$OUT/two_by_one")
one_by_one=$(RAYON_NUM_THREADS=1 run "$BIN" train --config "$OUT/train.yaml" --clips "$CLIPS" --worlds 32 --samples "$((SAMPLES / 2))" --out "$OUT/one_by_one")
python3 - "$one_by_two" "$two_by_one" "$one_by_one" <<'PY'
import json, sys
a, b, c = (json.loads(x) for x in sys.argv[1:])
col = b["collective_per_update"]
print(json.dumps({
    "one_process_2_threads_samples_per_s": round(a["samples_per_s"], 1),
    "two_ranks_1_thread_samples_per_s": round(b["samples_per_s"], 1),
    "ratio_two_ranks_to_one_process": round(b["samples_per_s"] / a["samples_per_s"], 3),
    "one_rank_alone_1_thread_32_worlds_samples_per_s": round(c["samples_per_s"], 1),
    "collective_calls_per_update": round(col["calls"], 1),
    "collective_bytes_per_update_rank0": round(col["bytes"]),
    "collective_seconds_per_update_rank0": round(col["seconds"], 4),
    "update_s_two_ranks": round(4096 / b["samples_per_s"], 4),
}))
PY
rm -rf "$OUT"

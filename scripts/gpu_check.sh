#!/usr/bin/env bash
# The GPU update path, measured (docs/cluster.md "GPU"): on a machine with CUDA (nvcc on PATH, a GPU,
# crates reachable or vendored), builds `--features cuda` and prints one JSON line per measurement:
#  1. `bench update` on cpu and cuda for actor/critic [256, 256] and [1024, 512] at minibatch 4096 and
#     16384 (16,384 samples per update, 5 epochs): update samples/s and the GPU/CPU ratio;
#  2. a short training run (1 update of 4,096 samples on the hand-shake) on cpu and on cuda from the same
#     seed: the first rollout's figures and the largest weight difference after the update.
# Nothing here runs in CI (no GPU there). Usage: scripts/gpu_check.sh [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
OUT="${1:-$(mktemp -d)}"
mkdir -p "$OUT"
command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader
cargo build --release --features cuda --bin duet-train 2>&1 | tail -1
BIN=target/release/duet-train
for hidden in 256,256 1024,512; do
  for mb in 4096 16384; do
    cpu=$("$BIN" bench update --hidden "$hidden" --minibatch "$mb" --rows 512 --updates 3 --device cpu | tail -1)
    gpu=$("$BIN" bench update --hidden "$hidden" --minibatch "$mb" --rows 512 --updates 3 --device cuda | tail -1)
    python3 -c 'import json,sys; c,g=(json.loads(a) for a in sys.argv[1:]); print(json.dumps({"hidden":c["hidden"],"minibatch":c["minibatch"],"cpu_update_samples_per_s":round(c["update_samples_per_s"]),"cuda_update_samples_per_s":round(g["update_samples_per_s"]),"ratio":round(g["update_samples_per_s"]/c["update_samples_per_s"],2),"cpu_threads":c["threads"]}))' "$cpu" "$gpu"
  done
done
for dev in cpu cuda; do
  "$BIN" train --device "$dev" --clips cmu_18_01_19_01_handshake --samples 4096 --out "$OUT/train-$dev" >/dev/null 2>&1
done
python3 - "$OUT/train-cpu" "$OUT/train-cuda" <<'PY'
import json, struct, sys
def weights(d):
    b = open(f"{d}/policy/policy.safetensors", "rb").read()
    n = struct.unpack("<Q", b[:8])[0]; h = json.loads(b[8:8 + n]); data = b[8 + n:]
    out = {}
    for k, v in h.items():
        if k == "__metadata__": continue
        s, e = v["data_offsets"]; fmt = "d" if v["dtype"] == "F64" else "f"
        out[k] = struct.unpack(f"<{(e - s) // struct.calcsize(fmt)}{fmt}", data[s:e])
    return out
a, b = weights(sys.argv[1]), weights(sys.argv[2])
worst = max((abs(x - y) / (1 + abs(x)), k) for k in a for x, y in zip(a[k], b[k]))
rows = [open(f"{d}/metrics.csv").read().splitlines()[1].split(",")[:8] for d in sys.argv[1:]]
print(json.dumps({"first_rollout_cpu": rows[0], "first_rollout_cuda": rows[1], "max_rel_weight_diff_after_update": worst[0], "in": worst[1]}))
PY

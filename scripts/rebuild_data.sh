#!/usr/bin/env bash
# Rebuild every processed clip in data/ and data/manifest.yaml from the raw mocap in ../shared/data
# (or the folder given as $1) and the trials the repository carries in data/raw. Deterministic: an
# unchanged input gives byte-identical files.
set -euo pipefail
cd "$(dirname "$0")/.."
RAW="${1:-../shared/data}"
cargo build --release --quiet --bin duet-train
./target/release/duet-train data rebuild --shared "$RAW,data/raw" --out data
for clip in data/*.safetensors; do
  printf '%s ' "$clip"
  ./target/release/duet-train inspect "$clip" | tail -n 1
done

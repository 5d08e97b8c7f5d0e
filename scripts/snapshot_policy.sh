#!/usr/bin/env bash
# Evaluates the newest checkpoint of a training run that is still going (or was stopped) without
# touching the run: copies its checkpoints, resumes the copy with a budget already spent (so it only
# writes policy/), and runs `duet-train eval` on that.
# Usage: scripts/snapshot_policy.sh RUN_DIR OUT_DIR [train args, e.g. --clips NAME --config FILE]
set -euo pipefail
run=$1 out=$2
shift 2
bin=${DUET_TRAIN:-target/release/duet-train}
rm -rf "$out"
mkdir -p "$out"
cp -r "$run/checkpoints" "$out/checkpoints"
"$bin" train --out "$out" --resume --samples 1 "$@" >/dev/null
"$bin" eval --policy "$out/policy"

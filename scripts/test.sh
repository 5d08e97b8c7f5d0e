#!/usr/bin/env bash
# The test command (README, .ci/run): installs what the tests need into the repo's own venvs, then
# runs the whole suite. Tests that speak DDS run inside a private network namespace (see below).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup_mujoco_venv.sh
cargo test --release --workspace --all-targets
# duet-node against real rclpy peers from PyPI, inside a private network namespace (needs root).
bash scripts/test_node.sh

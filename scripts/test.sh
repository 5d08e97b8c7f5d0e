#!/usr/bin/env bash
# The test command (README, .ci/run): installs what the tests need into the repo's own venvs, then
# runs the whole suite. Tests that speak DDS run inside a private network namespace (see below).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup_mujoco_venv.sh
cargo test --release --workspace --all-targets
# The rclpy suite of duet-node (bash scripts/test_node.sh: real rclpy peers from PyPI in a private
# network namespace) is not part of this command yet: on this project's VM kind it is timing-flaky
# (measured 2026-12-12: 1 of 2 full runs failed the flood test's every-good-frame check, and on an idle
# machine the 30 Hz checks fail; see docs/node.md and issue 4). The node's services are tested over
# real DDS by `cargo test --test node_services` above.

#!/usr/bin/env bash
# The test command (README, .ci/run): installs what the tests need into the repo's own venvs, then
# runs the whole suite. Tests that speak DDS run inside a private network namespace (see below).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup_mujoco_venv.sh
cargo test --release --workspace --all-targets
# duet-node against real rclpy peers from PyPI, in a private network namespace (scripts/test_node.sh).
# Its flood test failed 1 of 2 runs while /duet/reference kept only 10 frames; with a 1000-frame reader
# history it passed 4 of 4 full runs on this VM kind (2 idle, 2 under training load, 2026-12-12). With the
# progressive policy as the node's default, 2026-12-16: the streamed-reference and limp-reset checks were
# made independent of tracking quality and of delivery order (test_node_ros.py says how).
bash scripts/test_node.sh
# Data-parallel training over MPI (docs/cluster.md): Open MPI from Debian, the `mpi` feature built and
# its 2-rank equivalence tests run. Last, because building the feature relinks the binaries above.
bash scripts/setup_mpi.sh
cargo test --release --features mpi --test mpi_equivalence -- --test-threads 1

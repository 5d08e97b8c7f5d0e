#!/usr/bin/env bash
# duet-node latency and load benchmark (issue 4): release build, private network namespace, own domain.
# Last line of output: {"control_rate_hz", "tick_jitter_p99_ms", "ref_to_state_p50_ms",
# "ref_to_state_p99_ms", "fast_mode_realtime_factor"}. Arguments go to tests/python/bench_node.py.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash scripts/setup_ros_venv.sh >/dev/null
cargo build --release --bin duet-node
export DUET_NODE_BIN="$ROOT/target/release/duet-node"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( (RANDOM % 100) + 100 ))}"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_LOG_DIR="${ROS_LOG_DIR:-$ROOT/.venv-ros/ros_log}"
export PYTHONPATH="$ROOT/tests/python"
exec unshare -n bash -c 'ip link set lo up && exec "$0" "$@"' \
  "$ROOT/.venv-ros/bin/python" "$ROOT/tests/python/bench_node.py" "$@"

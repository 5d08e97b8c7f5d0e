# Sourced by the node's test, bench and soak scripts: the rclpy venv, a release-built node, and a DDS
# environment confined to this machine (own ROS_DOMAIN_ID, localhost discovery) for `unshare -n` runs.
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash scripts/setup_ros_venv.sh >/dev/null
cargo build --release --bin duet-node
export DUET_NODE_BIN="$ROOT/target/release/duet-node"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( (RANDOM % 100) + 100 ))}"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_LOG_DIR="${ROS_LOG_DIR:-$ROOT/.venv-ros/ros_log}"
export PYTHONPATH="$ROOT/tests/python${PYTHONPATH:+:$PYTHONPATH}"

#!/usr/bin/env bash
# duet-node against real rclpy clients, inside a private network namespace (only `lo`), with its own
# ROS_DOMAIN_ID, so no DDS packet leaves the test and parallel runs do not see each other.
# Builds the node, installs the rclpy venv (scripts/setup_ros_venv.sh), builds duet_msgs and tf2_msgs for
# it (scripts/setup_ros_interfaces.sh; skipped when nothing changed), runs tests/python with pytest.
# Needs root (or user namespaces) for `unshare -n`. Extra arguments go to pytest (e.g. -k graph).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

bash scripts/setup_ros_venv.sh
bash scripts/setup_ros_interfaces.sh
# shellcheck disable=SC1091
. .venv-ros/interfaces/env.sh
# Release by default: the project's test command builds everything with --release, so this reuses it.
# DUET_NODE_PROFILE=debug tests a debug build instead.
if [[ "${DUET_NODE_PROFILE:-release}" == debug ]]; then
  cargo build --bin duet-node --bin duet-train
  export DUET_NODE_BIN="$ROOT/target/debug/duet-node" DUET_TRAIN_BIN="$ROOT/target/debug/duet-train"
else
  cargo build --release --bin duet-node --bin duet-train
  export DUET_NODE_BIN="$ROOT/target/release/duet-node" DUET_TRAIN_BIN="$ROOT/target/release/duet-train"
fi
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( (RANDOM % 100) + 100 ))}"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_LOG_DIR="${ROS_LOG_DIR:-$ROOT/.venv-ros/ros_log}"
export PYTHONPATH="$ROOT/tests/python${PYTHONPATH:+:$PYTHONPATH}"
echo "duet-node tests: ROS_DOMAIN_ID=$ROS_DOMAIN_ID, private network namespace"

# shellcheck disable=SC2016
unshare -n bash -c 'ip link set lo up && exec "$0" -m pytest -q -p no:cacheprovider "$@"' \
  "$ROOT/.venv-ros/bin/python" "$ROOT/tests/python" "$@"

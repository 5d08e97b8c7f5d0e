#!/usr/bin/env bash
# Without a ROS installation: start duet-node, stream a reference into it from rclpy, and record what it
# publishes into a rosbag2 bag with an rclpy recorder (rosbags). Uses the venv of scripts/setup_ros_venv.sh
# and the interfaces scripts/setup_ros_interfaces.sh builds for it (duet_msgs, tf2_msgs).
#
#   launch_scripts/run_demo_no_ros.sh [OUT_DIR] [SECONDS] [--clip FILE.safetensors]
#
# Leaves in OUT_DIR (default out/demo): bag/ (rosbag2, MCAP storage, rclpy recorder), node.mcap (the
# node's own recording), node.log, and the JSON lines of all three. Score either with
# `duet-train eval --bag OUT_DIR/bag` (or OUT_DIR/node.mcap).
# DDS stays on this machine (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST); set ROS_DOMAIN_ID to taste.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="${1:-$ROOT/out/demo}"
SECONDS_TO_RUN="${2:-10}"
shift $(( $# > 2 ? 2 : $# )) || true
CLIP_ARGS=("$@")

bash "$ROOT/scripts/setup_ros_venv.sh" >/dev/null
bash "$ROOT/scripts/setup_ros_interfaces.sh" >/dev/null
# shellcheck disable=SC1091
. "$ROOT/.venv-ros/interfaces/env.sh"
NODE="${DUET_NODE_BIN:-$ROOT/target/release/duet-node}"
[[ -x "$NODE" ]] || { (cd "$ROOT" && cargo build --release --bin duet-node); }
PY="$ROOT/.venv-ros/bin/python"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
export ROS_LOG_DIR="${ROS_LOG_DIR:-$ROOT/.venv-ros/ros_log}"
rm -rf "$OUT/bag" "$OUT/node.mcap"
mkdir -p "$OUT"

(cd "$ROOT" && exec "$NODE" --record "$OUT/node.mcap") >"$OUT/node.json" 2>"$OUT/node.log" &
NODE_PID=$!
"$PY" "$ROOT/launch_scripts/record_bag.py" "$OUT/bag" >"$OUT/recorder.json" &
REC_PID=$!
trap 'kill -INT $NODE_PID $REC_PID 2>/dev/null || true' EXIT
"$PY" "$ROOT/launch_scripts/stream_reference.py" --subscribers 2 --reset --duration "$SECONDS_TO_RUN" "${CLIP_ARGS[@]}" >"$OUT/streamer.json"
sleep 1
kill -INT "$REC_PID"; wait "$REC_PID" || true
kill -INT "$NODE_PID"; wait "$NODE_PID" || true
trap - EXIT
echo "streamer: $(tail -n1 "$OUT/streamer.json")"
echo "recorder: $(tail -n1 "$OUT/recorder.json")"
echo "node:     $(tail -n1 "$OUT/node.json")"
echo "bag: $OUT/bag   node recording: $OUT/node.mcap"

#!/usr/bin/env python3
"""rclpy recorder: writes what duet-node publishes into a rosbag2 bag (rosbags), no ROS install needed.

    record_bag.py OUT_DIR [--storage mcap|sqlite3] [--duration S]

Subscribes raw (CDR bytes are written as received) to every topic the node publishes, and to
/duet/reference (what clients stream to it), so that `duet-train eval --bag OUT_DIR` can score the
streamed frames. /duet/status (duet_msgs) and /tf (tf2_msgs) need the interfaces built for rclpy:
`bash scripts/setup_ros_interfaces.sh`, then `. .venv-ros/interfaces/env.sh` (docs/node.md, "Interfaces
for rclpy"). Stops on SIGINT/SIGTERM or after --duration and prints a JSON line {"bag": ...,
"counts": {topic: n}}.
"""

import argparse
import json
import signal
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))

import rclpy  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.signals import SignalHandlerOptions  # noqa: E402
from rosbags.rosbag2 import StoragePlugin, Writer  # noqa: E402
from rosbags.typesys import Stores, get_types_from_msg, get_typestore  # noqa: E402

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import JointState, MultiDOFJointState  # noqa: E402
from std_msgs.msg import String  # noqa: E402
from visualization_msgs.msg import MarkerArray  # noqa: E402

try:
    from duet_msgs.msg import TrackingStatus  # noqa: E402
    from tf2_msgs.msg import TFMessage  # noqa: E402
except ImportError as e:
    sys.exit(f"record_bag.py: {e}: build the interfaces (bash scripts/setup_ros_interfaces.sh) and source "
             ".venv-ros/interfaces/env.sh first")

from duet_ros import BEST_EFFORT, RELIABLE_1000, TRANSIENT_LOCAL  # noqa: E402

TOPICS = [
    ("/duet/a/joint_states", JointState, "sensor_msgs/msg/JointState", RELIABLE_1000),
    ("/duet/b/joint_states", JointState, "sensor_msgs/msg/JointState", RELIABLE_1000),
    ("/duet/state", MultiDOFJointState, "sensor_msgs/msg/MultiDOFJointState", RELIABLE_1000),
    ("/duet/markers", MarkerArray, "visualization_msgs/msg/MarkerArray", RELIABLE_1000),
    ("/diagnostics", DiagnosticArray, "diagnostic_msgs/msg/DiagnosticArray", RELIABLE_1000),
    ("/duet/robot_description", String, "std_msgs/msg/String", TRANSIENT_LOCAL),
    ("/clock", Clock, "rosgraph_msgs/msg/Clock", BEST_EFFORT),
    ("/duet/status", TrackingStatus, "duet_msgs/msg/TrackingStatus", RELIABLE_1000),
    ("/tf", TFMessage, "tf2_msgs/msg/TFMessage", RELIABLE_1000),
    ("/duet/reference", MultiDOFJointState, "sensor_msgs/msg/MultiDOFJointState", RELIABLE_1000),
]
MSG_DIR = Path(__file__).resolve().parents[1] / "msg" / "msg"


def typestore_with_duet_msgs():
    """rosbags' Jazzy types plus duet_msgs from msg/ (the bag then carries their definitions)."""
    store = get_typestore(Stores.ROS2_JAZZY)
    for name in ("CharacterStatus", "TrackingStatus"):
        store.register(get_types_from_msg((MSG_DIR / f"{name}.msg").read_text(), f"duet_msgs/msg/{name}"))
    return store


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--storage", choices=["mcap", "sqlite3"], default="mcap")
    ap.add_argument("--duration", type=float, default=None)
    args = ap.parse_args()

    typestore = typestore_with_duet_msgs()
    plugin = StoragePlugin.MCAP if args.storage == "mcap" else StoragePlugin.SQLITE3
    writer = Writer(args.out, version=9, storage_plugin=plugin)
    writer.open()
    lock = threading.Lock()
    counts = {}
    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())

    # Our own SIGINT/SIGTERM handling, so the bag and the summary line are always written.
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = Node("duet_bag_recorder")
    subs = []
    for topic, cls, msgtype, qos in TOPICS:
        conn = writer.add_connection(topic, msgtype, typestore=typestore)
        counts[topic] = 0

        def cb(data, conn=conn, topic=topic):
            with lock:
                if not stop.is_set():
                    writer.write(conn, time.time_ns(), data)
                    counts[topic] += 1

        subs.append(node.create_subscription(cls, topic, cb, qos, raw=True))
    start = time.time()
    print(json.dumps({"recording": args.out}), flush=True)
    while not stop.is_set():
        rclpy.spin_once(node, timeout_sec=0.05)
        if args.duration is not None and time.time() - start >= args.duration:
            stop.set()
    with lock:
        writer.close()
    node.destroy_node()
    rclpy.shutdown()
    print(json.dumps({"bag": args.out, "counts": counts}), flush=True)


if __name__ == "__main__":
    main()

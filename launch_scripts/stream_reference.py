#!/usr/bin/env python3
"""rclpy publisher: streams a two-character reference as /duet/reference (sensor_msgs/MultiDOFJointState).

    stream_reference.py [--clip FILE.safetensors] [--duration S] [--rate HZ] [--loop]

With --clip, plays a motion clip in the docs/design.md section 7 layout (`a.root_pos [T,3]`, `a.local_rot
[T,24,4]` x,y,z,w; the same for `b`; fps in the metadata) at its own frame rate. Without it, streams a
generated pair: both characters standing face to face, `a` waving its right arm. header.stamp is the
wall-clock time of each frame. Prints a JSON line {"published": n} at the end.
"""

import argparse
import json
import signal
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))

import rclpy  # noqa: E402
from rclpy.duration import Duration  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.signals import SignalHandlerOptions  # noqa: E402
from sensor_msgs.msg import MultiDOFJointState  # noqa: E402

from duet_ros import BODY_NAMES, RELIABLE_10, reference_msg, waving_pair  # noqa: E402


def load_clip(path):
    """Frames of a clip as lists of {joint: (t, q)}, and its fps."""
    import json as _json
    import struct

    from safetensors.numpy import load_file

    tensors = load_file(path)
    with open(path, "rb") as f:
        header = _json.loads(f.read(struct.unpack("<Q", f.read(8))[0]))
    meta = header.get("__metadata__", {})
    fps = float(meta.get("fps", 30))
    chars = [c for c in ("a", "b") if f"{c}.root_pos" in tensors]
    n = min(tensors[f"{c}.root_pos"].shape[0] for c in chars)
    frames = []
    for i in range(n):
        joints = {}
        for c in chars:
            rot = tensors[f"{c}.local_rot"][i]
            root = tensors[f"{c}.root_pos"][i]
            for k, body in enumerate(BODY_NAMES):
                t = tuple(float(v) for v in root) if k == 0 else (0.0, 0.0, 0.0)
                joints[f"{c}/{body}"] = (t, tuple(float(v) for v in rot[k]))
        frames.append(joints)
    return frames, fps


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--clip")
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--rate", type=float, default=None, help="frames per second (default: the clip's, or 30)")
    ap.add_argument("--loop", action="store_true")
    args = ap.parse_args()

    frames, fps = load_clip(args.clip) if args.clip else (None, 30.0)
    rate = args.rate or fps
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    # Our own SIGINT/SIGTERM handling, so the bag and the summary line are always written.
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = Node("duet_reference_streamer")
    pub = node.create_publisher(MultiDOFJointState, "/duet/reference", RELIABLE_10)
    # Wait for the node's reader and give discovery time to settle (docs/node.md, "The rclpy peer").
    end = time.time() + 30
    while pub.get_subscription_count() == 0 and time.time() < end:
        rclpy.spin_once(node, timeout_sec=0.1)
    for _ in range(5):
        rclpy.spin_once(node, timeout_sec=0.1)
    start = time.time()
    n = 0
    while not stop and time.time() - start < args.duration:
        t = n / rate
        if frames is not None:
            i = int(t * fps)
            if i >= len(frames):
                if not args.loop:
                    break
                i %= len(frames)
            joints = frames[i]
        else:
            joints = waving_pair(t)
        pub.publish(reference_msg(time.time(), joints))
        n += 1
        target = start + n / rate
        while time.time() < target:
            rclpy.spin_once(node, timeout_sec=max(0.0, min(0.01, target - time.time())))
    # Stay until the node's reader has acknowledged every frame (a frame still unacknowledged when the
    # publisher goes away is lost), then a moment more.
    pub.wait_for_all_acked(Duration(seconds=5))
    for _ in range(5):
        rclpy.spin_once(node, timeout_sec=0.1)
    print(json.dumps({"published": n, "rate_hz": rate}), flush=True)
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()

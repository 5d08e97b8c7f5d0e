#!/usr/bin/env python3
"""rclpy publisher: streams a two-character reference as /duet/reference (sensor_msgs/MultiDOFJointState).

    stream_reference.py [--clip FILE.safetensors] [--duration S] [--rate HZ] [--loop] [--subscribers N]
                        [--reset] [--wait-tracked]

With --clip, plays a motion clip in the docs/design.md section 7 layout (`a.root_pos [T,3]`, `a.local_rot
[T,24,4]` x,y,z,w; the same for `b`; fps in the metadata) at its own frame rate. Without it, streams a
generated pair: both characters standing face to face, `a` waving its right arm. header.stamp is the
wall-clock time of each frame. Prints a JSON line {"published": n, ...} at the end.

--reset publishes the first frame and calls /duet/reset (std_srvs/Trigger) until both characters stand
on it, then streams. --wait-tracked waits, after the last frame, until /duet/status names
it, and adds to the JSON line how the node tracked the streamed frames (per character the mean and worst
MPJPE and the falls over the statuses that name one of them). Both read duet_msgs/TrackingStatus: build the
interfaces first (bash scripts/setup_ros_interfaces.sh; . .venv-ros/interfaces/env.sh).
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

from duet_ros import BODY_NAMES, RELIABLE_10, RELIABLE_1000, reference_msg, waving_pair  # noqa: E402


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
    ap.add_argument("--subscribers", type=int, default=1,
                    help="wait for this many /duet/reference subscribers first (2: the node and a recorder)")
    ap.add_argument("--reset", action="store_true", help="start both characters on the first frame (/duet/reset)")
    ap.add_argument("--wait-tracked", action="store_true", help="wait for the node to track the last frame; report")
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
    statuses = []
    if args.reset or args.wait_tracked:
        from duet_msgs.msg import TrackingStatus
        node.create_subscription(TrackingStatus, "/duet/status", statuses.append, RELIABLE_1000)
    # Wait for the node's reader (and a recorder's, with --subscribers 2: DDS discovery of a new publisher
    # can take seconds, and frames sent before a reader matched never reach it), then let discovery settle
    # (docs/node.md, "The rclpy peer").
    end = time.time() + 30
    while pub.get_subscription_count() < args.subscribers and time.time() < end:
        rclpy.spin_once(node, timeout_sec=0.1)
    if pub.get_subscription_count() < args.subscribers:
        sys.exit(f"stream_reference.py: {pub.get_subscription_count()} of {args.subscribers} subscribers of "
                 "/duet/reference after 30 s")
    for _ in range(5):
        rclpy.spin_once(node, timeout_sec=0.1)

    sent = set()  # (sec, nanosec) of every frame published

    def publish(joints):
        msg = reference_msg(time.time(), joints)
        pub.publish(msg)
        sent.add((msg.header.stamp.sec, msg.header.stamp.nanosec))
        return msg.header.stamp

    def frame_at(t):
        if frames is None:
            return waving_pair(t)
        i = int(t * fps)
        if i >= len(frames):
            if not args.loop:
                return None
            i %= len(frames)
        return frames[i]

    def key(stamp):
        return (stamp.sec, stamp.nanosec)

    def names(stamps):
        """Whether a status names one of `stamps` as the frame its step tracked."""
        return any(key(s.reference_stamp) in stamps for s in statuses)

    if args.reset:
        # Publish the first frame (fresh stamps at the stream's rate, so the node never times out on it) and
        # reset until the answer says the characters were put on it: the node resets onto the frame it is
        # about to track, so a reset served before the first frame arrived puts them on the demo instead (and
        # the jump to the stream then counts as a fall). Stream as soon as it is done: the characters stand on
        # the first frame at rest, and a walking pose held longer is one a policy cannot balance on.
        from std_srvs.srv import Trigger
        reset = node.create_client(Trigger, "/duet/reset")
        if not reset.wait_for_service(timeout_sec=30):
            sys.exit("stream_reference.py: /duet/reset not available")
        answer, done, end = None, False, time.time() + 30
        while not stop and not done:
            if time.time() > end:
                sys.exit("stream_reference.py: the node did not reset the characters onto the first frame in 30 s")
            publish(frame_at(0.0))
            if answer is None:
                answer = reset.call_async(Trigger.Request())
            target = time.time() + 1 / rate
            while time.time() < target and not answer.done():
                rclpy.spin_once(node, timeout_sec=max(0.0, min(0.01, target - time.time())))
            if answer.done():
                r = answer.result()
                if not r.success:
                    sys.exit(f"stream_reference.py: reset refused: {r.message}")
                done = "to the stream frame" in r.message
                answer = None
        statuses.clear()
        sent.clear()

    start = time.time()
    n = 0
    first = last = None
    while not stop and time.time() - start < args.duration:
        joints = frame_at(n / rate)
        if joints is None:
            break
        last = publish(joints)
        first = first or last
        n += 1
        target = start + n / rate
        while time.time() < target:
            rclpy.spin_once(node, timeout_sec=max(0.0, min(0.01, target - time.time())))
    # Stay until the node's reader has acknowledged every frame (a frame still unacknowledged when the
    # publisher goes away is lost), then a moment more.
    pub.wait_for_all_acked(Duration(seconds=5))
    for _ in range(5):
        rclpy.spin_once(node, timeout_sec=0.1)
    # The first frame of the clip, after any --reset phase: `duet-train eval --bag B --from-stamp S` scores
    # the clip from there (a fall at the switch from the demo, before the reset, is not the clip's).
    summary = {"published": n, "rate_hz": rate,
               "first_stamp_s": first.sec + first.nanosec * 1e-9 if first is not None else None}
    if args.wait_tracked and last is not None:
        end = time.time() + 10
        while not names({key(last)}) and time.time() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
        mine = [s for s in statuses if key(s.reference_stamp) in sent]
        summary["tracked"] = {
            "last_frame": names({key(last)}),
            "frames": len({key(s.reference_stamp) for s in mine}),
            "statuses": len(mine),
            **{c.name: {"mpjpe_mm": sum(s.characters[k].mpjpe_mm for s in mine) / max(1, len(mine)),
                        "worst_mpjpe_mm": max((s.characters[k].mpjpe_mm for s in mine), default=0.0),
                        "falls": sum(s.characters[k].fallen for s in mine)}
               for k, c in enumerate(mine[0].characters if mine else [])},
        }
    print(json.dumps(summary), flush=True)
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""rclpy client: reset both characters onto the current reference (/duet/reset, std_srvs/Trigger), then throw
a ball at one of them (/duet/throw, duet_msgs/Throw) and wait until /duet/status shows it hit.

    reset_and_throw.py [--mass KG] [--speed M_S] [--character a|b] [--body BODY] [--no-reset] [--timeout S]

The node throws from 2 m beside the named body (docs/design.md section 4). Prints one JSON line: the reset's
and the throw's answers, and the first step whose status shows an object contact impulse on the target
(its stamp, the impulse in N s, whether the character fell). Exits 1 when a service refuses or no hit shows
within --timeout s. Needs the interfaces built for rclpy (bash scripts/setup_ros_interfaces.sh; then
. .venv-ros/interfaces/env.sh).
"""

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))

import rclpy  # noqa: E402
from rclpy.node import Node  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402

from duet_msgs.msg import TrackingStatus  # noqa: E402
from duet_msgs.srv import Throw  # noqa: E402

from duet_ros import RELIABLE_1000, secs  # noqa: E402


def call(node, client, request, timeout):
    """Calls a service and spins until it answers (None on time-out)."""
    future = client.call_async(request)
    rclpy.spin_until_future_complete(node, future, timeout_sec=timeout)
    return future.result() if future.done() else None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mass", type=float, default=5.0)
    ap.add_argument("--speed", type=float, default=8.0)
    ap.add_argument("--character", default="b")
    ap.add_argument("--body", default="Chest")
    ap.add_argument("--no-reset", action="store_true")
    ap.add_argument("--timeout", type=float, default=10.0)
    args = ap.parse_args()

    rclpy.init()
    node = Node("duet_reset_and_throw")
    statuses = []
    node.create_subscription(TrackingStatus, "/duet/status", statuses.append, RELIABLE_1000)
    reset = node.create_client(Trigger, "/duet/reset")
    throw = node.create_client(Throw, "/duet/throw")
    for name, client in (("/duet/reset", reset), ("/duet/throw", throw)):
        if not client.wait_for_service(timeout_sec=30):
            sys.exit(f"reset_and_throw.py: {name} not available")
    # A moment for the node to match this client's response readers (an answer sent before that is lost).
    end = time.time() + 1.0
    while time.time() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
    out = {}
    ok = True
    if not args.no_reset:
        r = call(node, reset, Trigger.Request(), args.timeout)
        out["reset"] = {"success": bool(r and r.success), "message": r.message if r else "no answer"}
        ok &= out["reset"]["success"]
    if ok:
        statuses.clear()
        req = Throw.Request(mass=args.mass, speed=args.speed, character=args.character, body=args.body)
        r = call(node, throw, req, args.timeout)
        out["throw"] = {"success": bool(r and r.success), "message": r.message if r else "no answer",
                        "object_id": r.object_id if r else -1}
        ok &= out["throw"]["success"]
    if ok:
        end = time.time() + args.timeout
        hit = None
        while hit is None and time.time() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
            hit = next((s for s in statuses for c in s.characters
                        if c.name == args.character and c.object_contact_impulse > 0.0), None)
        if hit is None:
            out["hit"] = None
            ok = False
        else:
            c = next(c for c in hit.characters if c.name == args.character)
            out["hit"] = {"stamp": secs(hit.header.stamp), "character": c.name,
                          "object_impulse_ns": c.object_contact_impulse, "fallen": c.fallen}
    print(json.dumps(out), flush=True)
    node.destroy_node()
    rclpy.shutdown()
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()

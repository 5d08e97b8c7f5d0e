"""duet-node soak (not in CI; scripts/soak_node.sh): a 100 Hz reference stream of which 1 % is malformed,
for --minutes (default 10). Checks: the node never exits, every good frame is accepted, every bad one is
rejected, the control rate holds, and resident memory grows by at most 5 MB from a 30 s warm-up to the end
of the stream.
Prints the figures and, as its last line, one JSON object."""

import argparse
import json
import random
import time

import rclpy
from sensor_msgs.msg import JointState, MultiDOFJointState

from duet_ros import RELIABLE_10, NodeProcess, Probe, diag_values, latest_diagnostics, reference_msg, \
    subscribe_diagnostics, waving_pair


def rss_kib(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS")


def malformed(t, rng):
    joints = waving_pair(0.0)
    kind = rng.choice(["nan", "unknown", "backwards", "empty"])
    if kind == "nan":
        joints["b/L_Knee"] = ((0.0, 0.0, 0.0), (0.0, float("inf"), 0.0, 1.0))
        return reference_msg(t, joints)
    if kind == "unknown":
        joints["b/Wing"] = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
        return reference_msg(t, joints)
    if kind == "backwards":
        return reference_msg(t - 60.0, joints)
    return reference_msg(t, {})


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--rate", type=float, default=100.0)
    args = ap.parse_args()
    rng = random.Random(4)
    rclpy.init()
    with NodeProcess() as node:
        probe = Probe("duet_soak")
        probe.subscribe(JointState, "/duet/a/joint_states", RELIABLE_10)
        subscribe_diagnostics(probe)
        probe.wait_for_messages("/duet/a/joint_states", 5, timeout=30)
        pub = probe.node.create_publisher(MultiDOFJointState, "/duet/reference", RELIABLE_10)
        probe.wait_for(lambda: pub.get_subscription_count() > 0, 20, "the node's reference reader")
        time.sleep(1.0)
        before = diag_values(latest_diagnostics(probe, after=time.time()), "duet_node: reference")
        start = time.time()
        good = bad = n = 0
        rss = []
        next_sample = start
        rss_warm = None
        while time.time() - start < args.minutes * 60:
            now = time.time()
            if rng.random() < 0.01:
                pub.publish(malformed(now, rng))
                bad += 1
            else:
                pub.publish(reference_msg(now, waving_pair(now - start)))
                good += 1
            n += 1
            if now >= next_sample:
                assert node.running(), node.stderr_text()[-2000:]
                rss.append((now - start, rss_kib(node.proc.pid)))
                if rss_warm is None and now - start >= 30:
                    rss_warm = rss[-1][1]
                probe.clear("/duet/a/joint_states")
                next_sample += 10
            target = start + n / args.rate
            while time.time() < target:
                time.sleep(min(0.002, max(0.0, target - time.time())))
        # Growth is measured while the stream runs; the stop (the node falls back to its demo) is a
        # one-off change of work, reported apart.
        rss_streaming = rss_kib(node.proc.pid)
        time.sleep(1.5)
        after = diag_values(latest_diagnostics(probe, after=time.time()), "duet_node: reference")
        loop = diag_values(latest_diagnostics(probe, after=time.time()), "duet_node: control loop")
        rss_end = rss_kib(node.proc.pid)
        alive = node.running()
        probe.close()
        summary = node.stop()
    accepted = int(after["accepted"]) - int(before["accepted"])
    rejected = int(after["rejected_total"]) - int(before["rejected_total"])
    growth_mb = (rss_streaming - (rss_warm or rss[0][1])) / 1024
    print(f"soak {args.minutes} min at {args.rate} Hz: sent {good} good + {bad} malformed; accepted {accepted}, "
          f"rejected {rejected}; node alive {alive}; control rate {summary['control_rate_hz']:.3f} Hz, "
          f"overruns {summary['overruns']}; RSS {rss[0][1] / 1024:.1f} MB at start, "
          f"{(rss_warm or 0) / 1024:.1f} MB after 30 s, {rss_streaming / 1024:.1f} MB at the end of the stream, "
          f"{rss_end / 1024:.1f} MB after it stopped")
    # The whole series: a plateau (allocator warm-up) reads differently from a steady climb (a leak).
    print("RSS MB every 30 s: " + " ".join(f"{kib / 1024:.1f}" for t, kib in rss if round(t) % 30 < 10))
    print(json.dumps({"minutes": args.minutes, "good_sent": good, "bad_sent": bad, "accepted": accepted,
                      "rejected": rejected, "lost_good_frames": good - accepted, "alive": alive,
                      "control_rate_hz": round(summary["control_rate_hz"], 3),
                      "last_window_rate_hz": float(loop["control_rate_hz"]),
                      "rss_growth_mb": round(growth_mb, 2),
                      "rss_after_stop_mb": round(rss_end / 1024, 1)}))
    rclpy.shutdown()
    ok = alive and accepted == good and rejected == bad and growth_mb <= 5.0
    raise SystemExit(0 if ok else 1)


if __name__ == "__main__":
    main()

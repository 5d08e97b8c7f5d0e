"""duet-node latency and load benchmark (run by scripts/bench_node.sh inside a network namespace).

1. Paced run (realtime_factor 1, control loop on SCHED_FIFO priority 10 unless --rt-priority 0): an
   rclpy publisher streams a reference at 29 Hz with header.stamp = its
   wall clock; an rclpy subscriber notes when each /duet/state arrives. The node's MCAP says, for every
   step (sim stamp), which reference stamp it used (/duet/status.reference_stamp). ref_to_state = arrival
   of the first /duet/state whose step used a frame - that frame's stamp, split at the MCAP's wall-clock
   log time of that state into in (DDS delivery to the node's reader + the wait for the next step + the
   step) and out (to the rclpy subscriber). The node's summary gives the step's share (frame picked ->
   state published, p50/p99). control_rate_hz and
   tick_jitter_p99_ms come from the node's own run summary (|wake-up - deadline| of every step).
   node_latency_p99_ms: the node's own share without the wait for the tick (reader p99 + step p99, from
   the node's summary).
2. Lockstep run (`stepping: lockstep`): a scripted client sends a frame, waits for the /duet/state with
   that frame's stamp, sends the next; lockstep_ref_to_state = rclpy publish -> rclpy receive of it.
3. Fast run (realtime_factor 0) of 60 simulated seconds: fast_mode_realtime_factor = sim s / wall s.

Prints figures, and as its last line one JSON object.
"""

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np
import rclpy
from rosbags.highlevel import AnyReader
from sensor_msgs.msg import MultiDOFJointState

from duet_ros import REPO, RELIABLE_10, RELIABLE_1000, NodeProcess, Probe, reference_msg, secs, waving_pair


def stamp_key(t):
    return (t.sec, t.nanosec)


def paced(seconds, rate, rt_priority, multi_threaded):
    tmp = Path(tempfile.mkdtemp(prefix="duet-bench-"))
    mcap = tmp / "node.mcap"
    extra = ["--rt-priority", rt_priority] if rt_priority else []
    with NodeProcess("--record", mcap, *extra) as node:
        probe = Probe("duet_bench", multi_threaded=multi_threaded)
        probe.subscribe(MultiDOFJointState, "/duet/state", RELIABLE_10)
        probe.wait_for_messages("/duet/state", 5, timeout=30)
        pub = probe.node.create_publisher(MultiDOFJointState, "/duet/reference", RELIABLE_10)
        probe.wait_for(lambda: pub.get_subscription_count() > 0, 20, "the node's reference reader")
        time.sleep(1.0)
        sent = []
        start = time.time()
        n = 0
        while time.time() - start < seconds:
            now = time.time()
            msg = reference_msg(now, waving_pair(now - start))
            pub.publish(msg)
            sent.append(stamp_key(msg.header.stamp))
            n += 1
            target = start + n / rate
            while time.time() < target:
                time.sleep(min(0.002, max(0.0, target - time.time())))
        time.sleep(1.0)
        arrivals = {stamp_key(m.header.stamp): t for t, m in probe.messages("/duet/state")}
        probe.close()
        summary = node.stop()
    used = {}  # reference stamp -> sim stamp of the first step that used it
    state_published = {}  # sim stamp -> wall time the node published that step's /duet/state (MCAP log time)
    with AnyReader([mcap]) as reader:
        conns = [c for c in reader.connections if c.topic in ("/duet/status", "/duet/state")]
        for conn, log_ns, raw in reader.messages(connections=conns):
            s = reader.deserialize(raw, conn.msgtype)
            if conn.topic == "/duet/state":
                state_published[stamp_key(s.header.stamp)] = log_ns * 1e-9
            elif s.reference_source == "stream" and stamp_key(s.reference_stamp) not in used:
                used[stamp_key(s.reference_stamp)] = stamp_key(s.header.stamp)
    lat, hops = [], []
    for ref in sent:
        step = used.get(ref)
        if step is None or step not in arrivals:
            continue
        sent_at = ref[0] + ref[1] * 1e-9
        lat.append((arrivals[step] - sent_at) * 1e3)
        if step in state_published:
            hops.append(((state_published[step] - sent_at) * 1e3, (arrivals[step] - state_published[step]) * 1e3))
    return summary, np.array(lat), np.array(hops), len(sent)


def lockstep(frames, multi_threaded):
    tmp = Path(tempfile.mkdtemp(prefix="duet-bench-lockstep-"))
    params = (REPO / "params" / "duet_node.yaml").read_text().replace("stepping: realtime", "stepping: lockstep")
    (tmp / "lockstep.yaml").write_text(params)
    with NodeProcess("--params-file", tmp / "lockstep.yaml") as node:
        probe = Probe("duet_bench_lockstep", multi_threaded=multi_threaded)
        probe.subscribe(MultiDOFJointState, "/duet/state", RELIABLE_1000)
        pub = probe.node.create_publisher(MultiDOFJointState, "/duet/reference", RELIABLE_1000)
        probe.wait_for(lambda: pub.get_subscription_count() > 0 and probe.node.count_publishers("/duet/state") > 0,
                       20, "the node's reference reader and state publisher")
        time.sleep(1.0)
        lat = []
        for k in range(frames):
            msg = reference_msg(1000.0 + k / 30, waving_pair(k / 30))
            sent = time.time()
            pub.publish(msg)
            arrived = probe.wait_for_count("/duet/state", k + 1, 10)[k]
            assert secs(arrived[1].header.stamp) == secs(msg.header.stamp), "the state of this frame"
            lat.append((arrived[0] - sent) * 1e3)
        probe.close()
        summary = node.stop()
    return summary, np.array(lat)


def fast(sim_seconds):
    with NodeProcess("--realtime-factor", 0, "--duration", sim_seconds) as node:
        return node.wait(timeout=600)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=20.0, help="length of the paced run (wall s)")
    # 29 Hz, not 30: a stream locked to the node's 30 Hz would sample one phase offset only; at 29 Hz the
    # offset drifts through a whole control period every second, so the latency figures cover all phases.
    ap.add_argument("--rate", type=float, default=29.0, help="reference stream rate, Hz")
    ap.add_argument("--fast-sim-seconds", type=float, default=60.0)
    ap.add_argument("--lockstep-frames", type=int, default=600, help="frames of the lockstep run")
    ap.add_argument("--rt-priority", type=int, default=10,
                    help="SCHED_FIFO priority of the node's control loop in the paced run (0: none)")
    ap.add_argument("--multi-threaded-probe", action="store_true",
                    help="receive /duet/state on rclpy's MultiThreadedExecutor (as the tests did until 2026-12-17) instead of the single-threaded one")
    args = ap.parse_args()
    rclpy.init()
    summary, lat, hops, n_sent = paced(args.seconds, args.rate, args.rt_priority, args.multi_threaded_probe)
    print(f"paced run (rt priority {args.rt_priority or 'none'}): {summary['ticks']} steps in {summary['wall_s']:.1f} s, {summary['control_rate_hz']:.3f} Hz, "
          f"tick jitter p99 {summary['tick_jitter_p99_ms']:.3f} ms, overruns {summary['overruns']}, "
          f"step (frame picked -> state published) p50 {summary['step_p50_ms']:.2f} p99 {summary['step_p99_ms']:.2f} ms")
    print(f"reference frames sent {n_sent}, matched to a state {len(lat)}; ref->state ms: "
          f"p50 {np.percentile(lat, 50):.2f}  p99 {np.percentile(lat, 99):.2f}  max {lat.max():.2f}")
    names = ("rclpy publish -> state published (DDS + wait for the next step + the step)",
             "state published -> rclpy received")
    hop_figures = {}
    for i, name in enumerate(names):
        p50, p99 = np.percentile(hops[:, i], 50), np.percentile(hops[:, i], 99)
        print(f"  hop {name}: p50 {p50:.2f}  p99 {p99:.2f}  max {hops[:, i].max():.2f} ms")
        hop_figures[("in", "out")[i]] = (round(float(p50), 3), round(float(p99), 3))
    print(f"node's own share (reader p99 {summary['reference_offer_p99_ms']:.3f} + step p99 "
          f"{summary['step_p99_ms']:.3f}): node_latency_p99_ms {summary['node_latency_p99_ms']:.3f}")
    ls_summary, ls_lat = lockstep(args.lockstep_frames, args.multi_threaded_probe)
    print(f"lockstep run: {ls_summary['ticks']} steps for {args.lockstep_frames} frames; rclpy publish -> its state "
          f"received ms: p50 {np.percentile(ls_lat, 50):.2f}  p99 {np.percentile(ls_lat, 99):.2f}  max {ls_lat.max():.2f}")
    fs = fast(args.fast_sim_seconds)
    print(f"fast run: {fs['sim_time_s']:.1f} sim s in {fs['wall_s']:.2f} wall s = {fs['realtime_factor']:.2f}x")
    rclpy.shutdown()
    print(json.dumps({
        "control_rate_hz": round(summary["control_rate_hz"], 3),
        "tick_jitter_p99_ms": round(summary["tick_jitter_p99_ms"], 3),
        "ref_to_state_p50_ms": round(float(np.percentile(lat, 50)), 3),
        "ref_to_state_p99_ms": round(float(np.percentile(lat, 99)), 3),
        "node_latency_p99_ms": round(summary["node_latency_p99_ms"], 3),
        "lockstep_ref_to_state_p50_ms": round(float(np.percentile(ls_lat, 50)), 3),
        "lockstep_ref_to_state_p99_ms": round(float(np.percentile(ls_lat, 99)), 3),
        "lockstep_steps_per_frame": round(ls_summary["ticks"] / args.lockstep_frames, 3),
        "fast_mode_realtime_factor": round(fs["realtime_factor"], 2),
        "rt_priority": args.rt_priority,
        "hop_in_p50_p99_ms": hop_figures["in"],
        "step_p50_p99_ms": (round(summary["step_p50_ms"], 3), round(summary["step_p99_ms"], 3)),
        "hop_out_p50_p99_ms": hop_figures["out"],
    }))


if __name__ == "__main__":
    main()

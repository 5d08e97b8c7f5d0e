"""Bags: the node's own MCAP recording and a rosbag2 bag from the rclpy recorder, both read back with
rosbags (issue 4 "Done when": every topic present, message counts matching what was published)."""

import json
import signal
import subprocess
import sys
import time

from rosbags.highlevel import AnyReader

from duet_ros import REPO, NodeProcess, secs

NODE_TOPICS = {
    "/clock", "/duet/a/joint_states", "/duet/b/joint_states", "/duet/state", "/duet/status", "/diagnostics",
    "/duet/markers", "/tf", "/duet/robot_description",
}
# The recorder also records the stream it sees on /duet/reference (what `duet-train eval --bag` scores
# against); /tf and /duet/status with the interfaces scripts/setup_ros_interfaces.sh builds for rclpy.
RECORDER_TOPICS = NODE_TOPICS | {"/duet/reference"}
PER_STEP = {"/clock", "/duet/a/joint_states", "/duet/b/joint_states", "/duet/state", "/duet/status", "/tf",
            "/duet/markers"}


def read_all(path):
    """{topic: [(log_time_ns, decoded message)]} and {topic: msgtype} of a bag or MCAP file."""
    out, types = {}, {}
    with AnyReader([path]) as reader:
        for conn in reader.connections:
            types[conn.topic] = conn.msgtype
        for conn, timestamp, raw in reader.messages():
            out.setdefault(conn.topic, []).append((timestamp, reader.deserialize(raw, conn.msgtype)))
    return out, types


def test_node_mcap_and_rclpy_bag_read_back_with_every_topic_and_matching_counts(tmp_path):
    urdf = tmp_path / "duet.urdf"
    urdf.write_text('<robot name="duet_bag_test"/>')
    bag = tmp_path / "bag"
    mcap = tmp_path / "node.mcap"
    py = sys.executable
    recorder = subprocess.Popen([py, str(REPO / "launch_scripts" / "record_bag.py"), str(bag)],
                                stdout=subprocess.PIPE, text=True)
    assert json.loads(recorder.stdout.readline())["recording"] == str(bag)
    # The node runs at wall-clock pace while a streamer drives it from rclpy for 3 s, then a little longer
    # (so the demo comes back) and is stopped with SIGINT, which finishes the MCAP file.
    with NodeProcess("--record", mcap, "--urdf", urdf) as node:
        streamer = subprocess.run([py, str(REPO / "launch_scripts" / "stream_reference.py"), "--duration", "3"],
                                  capture_output=True, text=True, timeout=180)
        assert streamer.returncode == 0, streamer.stderr
        assert streamer.stdout.strip(), f"streamer printed nothing: {streamer.stderr}"
        published = json.loads(streamer.stdout.strip().splitlines()[-1])["published"]
        time.sleep(1.5)
        summary = node.stop()
    time.sleep(0.5)
    recorder.send_signal(signal.SIGINT)
    out, _ = recorder.communicate(timeout=30)
    rec_counts = json.loads(out.strip().splitlines()[-1])["counts"]

    # The node's MCAP: every topic, decodable (duet_msgs from the schema embedded from msg/), counts equal
    # to what the node published: one per control step for the per-step topics.
    msgs, types = read_all(mcap)
    assert set(msgs) == NODE_TOPICS, set(msgs) ^ NODE_TOPICS
    assert types["/duet/status"] == "duet_msgs/msg/TrackingStatus"
    assert types["/tf"] == "tf2_msgs/msg/TFMessage"
    ticks = summary["ticks"]
    assert ticks > 90, summary
    for topic in PER_STEP:
        assert len(msgs[topic]) == ticks, f"{topic}: {len(msgs[topic])} in the MCAP, {ticks} steps"
    assert summary["recorded"] == {t: len(m) for t, m in msgs.items()}
    assert len(msgs["/duet/robot_description"]) == 1
    assert msgs["/duet/robot_description"][0][1].data.startswith("<robot")
    status = [m for _, m in msgs["/duet/status"]]
    assert [c.name for c in status[0].characters] == ["a", "b"]
    assert {s.reference_source for s in status} == {"demo", "stream"}
    assert summary["reference_accepted"] == published, (summary, published)
    clock = [secs(m.clock) for _, m in msgs["/clock"]]
    assert all(abs((b - a) - 1 / 30) < 1e-6 for a, b in zip(clock, clock[1:])), "one /clock per step, no gap"

    # The rclpy recorder's bag: every topic it subscribed to, counts equal to what it received, and for the
    # per-step topics no gap between the first and last message it got (so nothing published was lost).
    bag_msgs, _ = read_all(bag)
    assert set(bag_msgs) == RECORDER_TOPICS, set(bag_msgs) ^ RECORDER_TOPICS
    for topic, n in rec_counts.items():
        assert len(bag_msgs[topic]) == n, f"{topic}: bag {len(bag_msgs[topic])}, recorder received {n}"
    js = [secs(m.header.stamp) for _, m in bag_msgs["/duet/a/joint_states"]]
    # At least the 3 s the streamer ran (the recorder's discovery of the node takes a variable part of the
    # rest); that none in its span was lost is the check below.
    assert len(js) > 90, len(js)
    assert len(js) == round((js[-1] - js[0]) * 30) + 1, "consecutive steps, none lost"
    assert bag_msgs["/duet/robot_description"][0][1].data.startswith("<robot")

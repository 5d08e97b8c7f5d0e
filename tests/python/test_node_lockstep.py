"""Lockstep stepping (`stepping: lockstep`, docs/node.md "Lockstep"): one control step per accepted
/duet/reference frame, its state stamped with the frame's stamp; no frame, no step; the same frames give
bit-identical states after a reset and in a fresh node process."""

import time

from rclpy.qos import QoSDurabilityPolicy, QoSHistoryPolicy, QoSProfile, QoSReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState, MultiDOFJointState
from std_srvs.srv import Trigger

from duet_ros import (BEST_EFFORT, RELIABLE_1000, REPO, NodeProcess, Probe, call_service, reference_msg, secs,
                      set_parameter, step_gaps, waving_pair)

import pytest

FRAMES = 45  # 1.5 s of a 30 Hz stream
STAMP0 = 100.0


def frames():
    return [(STAMP0 + k / 30, waving_pair(k / 30)) for k in range(FRAMES)]


def subscribe(probe, ns):
    for c in ("a", "b"):
        probe.subscribe(JointState, f"{ns}/{c}/joint_states", RELIABLE_1000)
    probe.subscribe(MultiDOFJointState, f"{ns}/state", RELIABLE_1000)


def publisher(probe, ns):
    pub = probe.node.create_publisher(MultiDOFJointState, f"{ns}/reference", RELIABLE_1000)
    probe.wait_for(lambda: pub.get_subscription_count() > 0, 10, f"the node to match {ns}/reference")
    time.sleep(0.5)
    return pub


def drive(probe, pub, ns):
    """Streams the frames as a scripted client does (each after the previous one's state); returns the
    (stamp, position, velocity, effort) of both characters' joint states, in order."""
    topic_b = f"{ns}/b/joint_states"
    for c in ("a", "b"):
        probe.clear(f"{ns}/{c}/joint_states")
    for k, (stamp, joints) in enumerate(frames()):
        pub.publish(reference_msg(stamp, joints))
        probe.wait_for_count(topic_b, k + 1, 10)
    time.sleep(0.2)
    out = {}
    for c in ("a", "b"):
        out[c] = [(secs(m.header.stamp), tuple(m.position), tuple(m.velocity), tuple(m.effort))
                  for _, m in probe.messages(f"{ns}/{c}/joint_states")]
    return out


@pytest.fixture(scope="module")
def node():
    with NodeProcess() as n:
        yield n
        assert n.running(), "the node must still be running after every test:\n" + n.stderr_text()[-3000:]


@pytest.fixture(scope="module")
def probe(node):
    p = Probe("duet_lockstep_probe")
    subscribe(p, "/duet")
    p.subscribe(Clock, "/clock", BEST_EFFORT)
    p.wait_for_messages("/duet/a/joint_states", 10, 20)
    yield p
    p.close()


def test_every_frame_gets_one_state_with_its_stamp_and_a_gap_stops_the_clock(node, probe):
    assert set_parameter(probe, "stepping", "lockstep").successful
    time.sleep(0.5)
    for topic in ("/clock", "/duet/a/joint_states", "/duet/b/joint_states", "/duet/state"):
        probe.clear(topic)
    time.sleep(1.0)
    assert probe.messages("/clock") == [] and probe.messages("/duet/state") == [], "no frame, no step"

    # A burst: every frame queued by the node, each stepped once, in order, stamped with its own stamp.
    pub = publisher(probe, "/duet")
    sent = frames()
    for stamp, joints in sent:
        pub.publish(reference_msg(stamp, joints))
    for topic in ("/duet/a/joint_states", "/duet/b/joint_states", "/duet/state"):
        got = probe.wait_for_count(topic, FRAMES, 20)
        stamps = [secs(m.header.stamp) for _, m in got]
        assert stamps == pytest.approx([s for s, _ in sent], abs=1e-9), f"{topic}: one state per frame, in order"
    time.sleep(1.0)
    assert len(probe.messages("/duet/state")) == FRAMES, "the gap after the stream stops the clock"
    # /clock is best effort (a sample may be lost), so: only frame stamps, in order, and some of them.
    clock = [secs(m.clock) for _, m in probe.messages("/clock")]
    sent_stamps = [s for s, _ in sent]
    assert clock and all(any(abs(c - s) < 1e-9 for s in sent_stamps) for c in clock), "/clock shows frame stamps"
    assert clock == sorted(clock), "/clock never runs back"

    # Back to realtime: the node steps on its own clock again.
    assert set_parameter(probe, "stepping", "realtime").successful
    probe.clear("/duet/state")
    states = probe.wait_for_count("/duet/state", 15, 10)
    stamps = [secs(m.header.stamp) for _, m in states]
    assert not step_gaps(stamps), f"realtime steps of 1/30 s: {step_gaps(stamps)[:5]}"
    probe.destroy_publisher(pub)


def test_the_same_frames_give_bit_identical_states_after_a_reset_and_in_a_fresh_node(node, probe, tmp_path):
    assert set_parameter(probe, "stepping", "lockstep").successful
    pub = publisher(probe, "/duet")
    runs = []
    for _ in range(2):
        answer = call_service(probe, Trigger, "/duet/reset", Trigger.Request())
        assert answer.success and "fresh world" in answer.message, answer.message
        runs.append(drive(probe, pub, "/duet"))
    probe.destroy_publisher(pub)

    # A second node, started in lockstep from its parameter file, in a namespace of its own.
    params = (REPO / "params" / "duet_node.yaml").read_text().replace("stepping: realtime", "stepping: lockstep")
    assert "stepping: lockstep" in params
    (tmp_path / "lockstep.yaml").write_text(params)
    with NodeProcess("--params-file", tmp_path / "lockstep.yaml", "--namespace", "/duet2") as fresh:
        subscribe(probe, "/duet2")
        pub2 = publisher(probe, "/duet2")
        runs.append(drive(probe, pub2, "/duet2"))
        probe.destroy_publisher(pub2)
        assert fresh.running(), fresh.stderr_text()[-3000:]

    for c in ("a", "b"):
        first = runs[0][c]
        assert len(first) == FRAMES and [s for s, *_ in first] == pytest.approx([s for s, _ in frames()], abs=1e-9)
        # The characters move (a policy tracking a waving arm), so equality is not that of a still pose.
        assert first[0][1] != first[-1][1] and any(e != 0.0 for e in first[-1][3])
        for i, run in enumerate(runs[1:], 1):
            assert run[c] == first, f"character {c}: run {i} differs from run 0 (exact comparison of floats)"
    assert set_parameter(probe, "stepping", "realtime").successful

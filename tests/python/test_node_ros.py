"""duet-node against real rclpy clients (docs/design.md section 8 and 9, issue 4 "Done when").

Run by scripts/test_node.sh inside `unshare -n` with its own ROS_DOMAIN_ID; never on the open network.
One node process serves the tests of this module, in file order; counters are compared as deltas.
"""

import math
import subprocess
import time

import pytest
import rclpy
from rcl_interfaces.msg import ParameterType
from rcl_interfaces.srv import GetParameters
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState, MultiDOFJointState
from std_msgs.msg import String
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from duet_ros import (BEST_EFFORT, RELIABLE_10, RELIABLE_1000, REPO, TRAIN_BIN, TRANSIENT_LOCAL, NodeProcess, Probe, call_service,
                      diag_values, latest_diagnostics, reference_msg, secs, set_parameter, step_gaps, subscribe_diagnostics,
                      waving_pair)

EXPECTED_TOPICS = {
    "/duet/reference": "sensor_msgs/msg/MultiDOFJointState",
    "/duet/a/joint_states": "sensor_msgs/msg/JointState",
    "/duet/b/joint_states": "sensor_msgs/msg/JointState",
    "/duet/state": "sensor_msgs/msg/MultiDOFJointState",
    "/duet/status": "duet_msgs/msg/TrackingStatus",
    "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
    "/duet/markers": "visualization_msgs/msg/MarkerArray",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/duet/robot_description": "std_msgs/msg/String",
    "/clock": "rosgraph_msgs/msg/Clock",
}
EXPECTED_SERVICES = {
    "/duet/reset": "std_srvs/srv/Trigger",
    "/duet/throw": "duet_msgs/srv/Throw",
    "/duet/duet_node/get_parameters": "rcl_interfaces/srv/GetParameters",
    "/duet/duet_node/set_parameters": "rcl_interfaces/srv/SetParameters",
    "/duet/duet_node/list_parameters": "rcl_interfaces/srv/ListParameters",
}


@pytest.fixture(scope="module")
def node(tmp_path_factory):
    urdf = tmp_path_factory.mktemp("urdf") / "duet.urdf"
    urdf.write_text('<robot name="duet_test"><link name="Pelvis"/></robot>')
    with NodeProcess("--urdf", urdf, "--status") as n:
        yield n
        assert n.running(), "the node must still be running after every test:\n" + n.stderr_text()[-3000:]


@pytest.fixture(scope="module")
def probe(node):
    p = Probe()
    # Deep reader history: while a test thread floods /duet/reference the probe's callbacks wait for the
    # GIL, and a keep-last-10 reader would drop joint states on our side.
    p.subscribe(JointState, "/duet/a/joint_states", RELIABLE_1000)
    p.subscribe(JointState, "/duet/b/joint_states", RELIABLE_10)
    p.subscribe(MultiDOFJointState, "/duet/state", RELIABLE_10)
    p.subscribe(Clock, "/clock", BEST_EFFORT)
    p.subscribe(MarkerArray, "/duet/markers", RELIABLE_10)
    p.subscribe(String, "/duet/robot_description", TRANSIENT_LOCAL)
    subscribe_diagnostics(p)
    p.wait_for_messages("/duet/a/joint_states", 5, timeout=30)
    yield p
    p.close()


def state_pelvis(msg, character):
    i = msg.joint_names.index(f"{character}/Pelvis")
    t = msg.transforms[i].translation
    return (t.x, t.y, t.z)


def test_graph_has_every_topic_and_service_of_the_design_table(node, probe):
    def complete():
        topics = dict(probe.node.get_topic_names_and_types())
        services = dict(probe.node.get_service_names_and_types())
        return all(t in topics for t in EXPECTED_TOPICS) and all(s in services for s in EXPECTED_SERVICES) \
            and (topics, services)
    topics, services = probe.wait_for(complete, 20, "every topic and service in the graph")
    for name, ty in EXPECTED_TOPICS.items():
        # The graph's type list may hold more than ours on /clock: ros2-client 0.12's spinner always adds
        # a builtin_interfaces/msg/Time reader there (its own sim-time hook). What the node publishes (or,
        # for the reference, reads) must be exactly the type of docs/design.md section 8.
        assert ty in topics[name], f"{name}: {topics[name]}"
        info = (probe.node.get_subscriptions_info_by_topic(name) if name == "/duet/reference"
                else probe.node.get_publishers_info_by_topic(name))
        ours = [i for i in info if i.node_name == "duet_node" and i.node_namespace == "/duet"]
        assert [i.topic_type for i in ours] == [ty], f"{name}: {[(i.node_name, i.topic_type) for i in info]}"
        if name != "/clock":
            assert topics[name] == [ty], f"{name}: {topics[name]}"
    for name, ty in EXPECTED_SERVICES.items():
        assert services[name] == [ty], f"{name}: {services[name]}"
    nodes = probe.node.get_node_names_and_namespaces()
    assert ("duet_node", "/duet") in nodes, nodes
    # The node subscribes to the reference and publishes the rest.
    assert probe.node.count_subscribers("/duet/reference") == 1
    assert probe.node.count_publishers("/duet/state") == 1


def test_joint_states_arrive_at_30_hz_with_69_names_and_torque(node, probe):
    probe.clear("/duet/a/joint_states")
    time.sleep(3.0)
    msgs = probe.messages("/duet/a/joint_states")
    times = [t for t, _ in msgs]
    rate = (len(times) - 1) / (times[-1] - times[0])
    assert abs(rate - 30.0) <= 1.5, f"joint_states at {rate:.2f} Hz"
    stamps = [secs(m.header.stamp) for _, m in msgs]
    steps = [b - a for a, b in zip(stamps, stamps[1:])]
    assert all(abs(s - 1 / 30) < 1e-6 for s in steps), "consecutive sim-time stamps 1/30 s apart"
    for _, m in msgs:
        assert len(m.name) == 69 and len(m.position) == 69 and len(m.velocity) == 69 and len(m.effort) == 69
    assert msgs[0][1].name[0] == "L_Hip_x" and msgs[0][1].name[-1] == "R_Hand_z"
    assert any(abs(e) > 1e-3 for _, m in msgs for e in m.effort), "effort (applied torque) non-zero while tracking"
    b = probe.messages("/duet/b/joint_states")
    assert len(b) > 60


def test_a_slow_subscriber_and_graph_queries_leave_the_node_and_the_probe_at_30_hz(node, probe):
    # What the suite does to the node besides its subscriptions: a second rclpy node in this process with a
    # slow reliable reader on the largest topics (deep history, a callback that sleeps 0.2 s), graph queries
    # and parameter service calls. Run on an idle machine (scripts/test_node.sh has no busy loop): the node
    # must keep its 30 Hz and never wait in `publish`, and the probe must still get every step. (With
    # rclpy's multi-threaded executor the probe itself fell to 18-21 Hz here while the node kept 30 Hz.)
    loop = "duet_node: control loop"
    slow = Probe("slow_probe")
    slow_calls = []

    def slow_cb(msg):
        slow_calls.append(time.time())
        time.sleep(0.2)
    for ty, topic in ((JointState, "/duet/a/joint_states"), (MultiDOFJointState, "/duet/state"),
                      (MarkerArray, "/duet/markers")):
        slow.node.create_subscription(ty, topic, slow_cb, RELIABLE_1000)
    try:
        probe.wait_for(lambda: len(slow_calls) >= 2, 15, "the slow subscriber's first messages")
        before = diag_values(latest_diagnostics(probe, after=time.time()), loop)
        probe.clear("/duet/a/joint_states")
        start = time.time()
        while time.time() - start < 5.0:
            probe.node.get_topic_names_and_types()
            probe.node.get_service_names_and_types()
            probe.node.get_publishers_info_by_topic("/duet/state")
            assert _get(probe, "realtime_factor").double_value == 1.0
            time.sleep(0.1)
        stop = time.time()
        after = diag_values(latest_diagnostics(probe, after=stop), loop)
        during = [diag_values(m, loop) for t, m in probe.messages("/diagnostics") if start + 1.0 < t < stop]
    finally:
        slow.close()
    assert len(slow_calls) < 0.5 * 30 * (stop - start), f"the slow subscriber took {len(slow_calls)} messages"
    # The node's own figures, per wall second.
    assert during, "/diagnostics while the slow subscriber ran"
    for d in during:
        assert abs(float(d["control_rate_hz"]) - 30.0) <= 1.5, d
    # No step spent a period handing its messages to DDS, and DDS refused none.
    assert all(float(d["publish_tick_max_ms"]) < 1000 / 30 for d in during), [d["publish_tick_max_ms"] for d in during]
    assert int(after["publish_errors"]) == int(before["publish_errors"]), (before, after)
    # What the probe received: every step, at 30 Hz.
    js = [(t, secs(m.header.stamp)) for t, m in probe.messages("/duet/a/joint_states") if t < stop]
    rate = (len(js) - 1) / (js[-1][0] - js[0][0])
    assert abs(rate - 30.0) <= 1.5, f"the probe got joint states at {rate:.2f} Hz"
    gaps = step_gaps([s for _, s in js])
    assert not gaps, f"no control step lost: (index, gap s) {gaps[:5]} of {len(js)} states"


def test_clock_is_simulation_time_and_robot_description_is_latched(node, probe):
    clocks = [secs(m.clock) for _, m in probe.messages("/clock")]
    assert len(clocks) > 30 and all(b > a for a, b in zip(clocks, clocks[1:]))
    # A late subscriber still gets the URDF (transient local).
    late = Probe("late_probe")
    late.subscribe(String, "/duet/robot_description", TRANSIENT_LOCAL)
    got = late.wait_for_messages("/duet/robot_description", 1, timeout=15)
    assert got[0][1].data.startswith('<robot name="duet_test">')
    late.close()
    markers = probe.wait_for_messages("/duet/markers", 1, timeout=5)[-1][1]
    namespaces = {m.ns for m in markers.markers}
    assert {"a/bodies", "b/bodies", "a/reference", "b/reference", "a/contact", "b/contact"} <= namespaces


def test_demo_loop_restarts_are_counted_apart_from_falls(node, probe):
    loop = "duet_node: control loop"
    before = diag_values(latest_diagnostics(probe, after=time.time()), loop)
    assert diag_values(latest_diagnostics(probe, after=time.time()), "duet_node: reference")["source"] == "demo"
    # The embedded hand-shake loops every 2.53 s: 3.5 s of simulated time holds at least one restart.
    start_sim = float(before["sim_time_s"])
    probe.wait_for(lambda: float(diag_values(latest_diagnostics(probe, after=time.time()), loop)["sim_time_s"]) > start_sim + 3.5,
                   20, "3.5 s of simulated time")
    after = diag_values(latest_diagnostics(probe, after=time.time()), loop)
    restarts = int(after["demo_loop_restarts"]) - int(before["demo_loop_restarts"])
    sim_s = float(after["sim_time_s"]) - start_sim
    assert 1 <= restarts <= math.ceil(sim_s / 2.5), f"{restarts} loop restarts in {sim_s:.1f} s"


def test_streamed_reference_is_the_one_tracked(node, probe):
    demo = diag_values(latest_diagnostics(probe, after=time.time()), "duet_node: reference")
    assert demo["source"] == "demo"
    # A 2 s timeout so a stall of this Python publisher on a loaded machine does not end the stream.
    assert _set(probe, "reference_timeout_s", 2.0).successful
    # A deep writer history: with keep-last 10 the rclpy side itself may overwrite flood frames that the
    # node has not acknowledged yet, and "every good frame" would test the publisher, not the node.
    pub = probe.node.create_publisher(MultiDOFJointState, "/duet/reference", RELIABLE_1000)
    probe.wait_for(lambda: pub.get_subscription_count() > 0, 10, "the node to match the reference publisher")
    time.sleep(0.5)
    # Both characters 3 m to the left (y = 3; the demo's pelvises stay within y 0.48-0.79): the node must
    # follow the stream. The offset is large so that "which reference" is decided with a wide margin
    # (1 m) whatever the policy's tracking quality on this synthetic wave: the default policy drifted
    # 0.3-0.4 m from it in 4 s, which is tracking error, not the wrong reference.
    start = time.time()
    sent = 0
    while time.time() - start < 4.0:
        t = time.time() - start
        pub.publish(reference_msg(time.time(), waving_pair(t, a_root=(-0.5, 3.0, 0.96), b_root=(0.5, 3.0, 0.96))))
        sent += 1
        time.sleep(0.02)
    stop = time.time()
    during = [m for t, m in probe.messages("/diagnostics") if start + 1.0 < t < stop]
    assert during, "a /diagnostics message while streaming"
    ref = diag_values(during[-1], "duet_node: reference")
    assert ref["source"] == "stream", ref
    streamed = [m for t, m in probe.messages("/duet/state") if t < stop][-1]
    assert abs(state_pelvis(streamed, "a")[1] - 3.0) < 1.0, state_pelvis(streamed, "a")
    assert abs(state_pelvis(streamed, "b")[1] - 3.0) < 1.0, state_pelvis(streamed, "b")
    # After the stream stops the node goes back to the demo (on_reference_loss: demo, after the timeout).
    probe.destroy_publisher(pub)
    assert _set(probe, "reference_timeout_s", 0.5).successful
    time.sleep(1.0)
    back = diag_values(latest_diagnostics(probe, after=time.time()), "duet_node: reference")
    assert back["source"] == "demo"
    assert int(back["accepted"]) - int(demo["accepted"]) == sent, "every streamed frame accepted"


_set = set_parameter


def _get(probe, name):
    req = GetParameters.Request()
    req.names = [name]
    return call_service(probe, GetParameters, "/duet/duet_node/get_parameters", req).values[0]


def test_parameter_get_and_set_take_effect(node, probe):
    v = _get(probe, "realtime_factor")
    assert v.type == ParameterType.PARAMETER_DOUBLE and v.double_value == 1.0
    assert _get(probe, "on_reference_loss").string_value == "demo"
    # realtime_factor 0: simulated time must run much faster than the wall clock.
    r = _set(probe, "realtime_factor", 0.0)
    assert r.successful, r.reason
    time.sleep(0.5)
    probe.clear("/clock")
    t0 = time.time()
    time.sleep(1.5)
    clocks = probe.messages("/clock")
    sim_rate = (secs(clocks[-1][1].clock) - secs(clocks[0][1].clock)) / (clocks[-1][0] - clocks[0][0])
    assert sim_rate > 3.0, f"fast mode ran at {sim_rate:.2f}x"
    assert _get(probe, "realtime_factor").double_value == 0.0
    assert _set(probe, "realtime_factor", 1.0).successful
    time.sleep(1.0)
    probe.clear("/clock")
    time.sleep(1.5)
    clocks = probe.messages("/clock")
    sim_rate = (secs(clocks[-1][1].clock) - secs(clocks[0][1].clock)) / (clocks[-1][0] - clocks[0][0])
    assert abs(sim_rate - 1.0) < 0.1, f"back at wall clock: {sim_rate:.2f}x"
    # Bad values are refused with the reason and change nothing.
    bad = _set(probe, "control_rate_hz", 45.0)
    assert not bad.successful and "control_rate_hz" in bad.reason
    bad = _set(probe, "on_reference_loss", "drop")
    assert not bad.successful and "hold | demo | limp" in bad.reason
    assert _get(probe, "on_reference_loss").string_value == "demo"
    del t0


def test_policy_parameter_loads_a_trained_policy_and_refuses_a_missing_one(node, probe, tmp_path):
    # A real policy: one PPO update of duet-train on a shipped walking clip (seconds).
    run = tmp_path / "run"
    subprocess.run([str(TRAIN_BIN), "train", "--clips", "cmu_16_11_walk", "--worlds", "8", "--samples", "512",
                    "--out", str(run)], cwd=REPO, check=True, capture_output=True, timeout=300)
    loop = "duet_node: control loop"
    # The shipped parameter file starts the node on the shipped progressive policy.
    default = diag_values(latest_diagnostics(probe, after=time.time()), loop)["controller"]
    assert default.startswith("policy policies/progressive") and "(progressive)" in default, default
    bad = _set(probe, "policy", str(tmp_path / "no-such-policy"))
    assert not bad.successful and "no-such-policy" in bad.reason, bad.reason
    assert diag_values(latest_diagnostics(probe, after=time.time()), loop)["controller"] == default
    r = _set(probe, "policy", str(run / "policy"))
    assert r.successful, r.reason
    time.sleep(0.5)
    probe.clear("/duet/a/joint_states")
    d = diag_values(latest_diagnostics(probe, after=time.time()), loop)
    assert d["controller"].startswith("policy ") and "(mlp)" in d["controller"], d["controller"]
    time.sleep(1.0)
    js = probe.messages("/duet/a/joint_states")
    # The rate itself is checked by the 30 Hz test; here the policy must keep the loop going, one state
    # per control step (a loaded CI machine once delivered only 19 in this second).
    assert len(js) >= 15, f"{len(js)} joint states in the second after loading the policy"
    stamps = [secs(m.header.stamp) for _, m in js]
    gaps = step_gaps(stamps)
    assert not gaps, f"no control step lost: (index, gap s) {gaps[:5]} of {len(stamps)} states"
    assert all(math.isfinite(x) for _, m in js for x in m.position + m.effort)
    assert _get(probe, "policy").string_value == str(run / "policy")
    assert _set(probe, "policy", "").successful
    time.sleep(0.5)
    assert diag_values(latest_diagnostics(probe, after=time.time()), loop)["controller"] == "reference-pose"
    assert _set(probe, "policy", "policies/progressive").successful


def ghost_pelvis(markers, character):
    """The reference pelvis position drawn in /duet/markers (first point of the ghost)."""
    ghost = [m for m in markers.markers if m.ns == f"{character}/reference"][0]
    return (ghost.points[0].x, ghost.points[0].y, ghost.points[0].z)


def test_limp_then_reset_puts_the_characters_back_on_the_reference(node, probe):
    # on_reference_loss limp (nothing streams now): zero gains, the characters collapse.
    assert _set(probe, "on_reference_loss", "limp").successful
    time.sleep(2.5)
    m = probe.messages("/duet/state")[-1][1]
    ghost = ghost_pelvis(probe.messages("/duet/markers")[-1][1], "a")
    assert ghost[2] - state_pelvis(m, "a")[2] > 0.3, (ghost, state_pelvis(m, "a"))
    r = call_service(probe, Trigger, "/duet/reset", Trigger.Request())
    assert r.success and "limp" in r.message, r.message
    after = time.time()
    # The answer names the simulated time of the reset; the states stamped later followed it (a state of
    # a tick before may still be on its way: topics and services are delivered independently).
    reset_at = float(r.message.split("simulated time ")[1].split(" s")[0])
    first = probe.wait_for(lambda: [m for t, m in probe.messages("/duet/state") if secs(m.header.stamp) > reset_at + 1e-6], 5,
                           "a state after the reset")[0]
    markers = probe.wait_for(lambda: [m for t, m in probe.messages("/duet/markers") if t > after], 5,
                             "markers after the reset")[0]
    for c in ("a", "b"):
        s, g = state_pelvis(first, c), ghost_pelvis(markers, c)
        assert math.dist(s, g) < 0.1, (c, s, g)
    assert _set(probe, "on_reference_loss", "demo").successful


def test_bad_reference_input_is_counted_by_reason_and_good_frames_are_all_used(node, probe):
    before = diag_values(latest_diagnostics(probe, after=time.time()), "duet_node: reference")
    # A deep writer history: with keep-last 10 the rclpy side itself may overwrite flood frames that the
    # node has not acknowledged yet, and "every good frame" would test the publisher, not the node.
    pub = probe.node.create_publisher(MultiDOFJointState, "/duet/reference", RELIABLE_1000)
    probe.wait_for(lambda: pub.get_subscription_count() > 0, 10, "the node to match the reference publisher")
    time.sleep(0.5)
    base = time.time()
    good = 0
    bad = {"non_finite": 0, "unknown_joint": 0, "timestamp_backwards": 0, "empty": 0}

    def send_good(t):
        nonlocal good
        pub.publish(reference_msg(t, waving_pair(t - base)))
        good += 1

    for i in range(20):
        t = base + i * 0.05
        send_good(t)
        joints = waving_pair(0.0)
        kind = ("non_finite", "unknown_joint", "timestamp_backwards", "empty")[i % 4]
        if kind == "non_finite":
            joints["a/Head"] = ((0.0, 0.0, 0.0), (float("nan"), 0.0, 0.0, 1.0))
            pub.publish(reference_msg(t + 0.01, joints))
        elif kind == "unknown_joint":
            joints["a/Tail"] = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
            pub.publish(reference_msg(t + 0.01, joints))
        elif kind == "timestamp_backwards":
            pub.publish(reference_msg(t - 10.0, joints))
        else:
            pub.publish(reference_msg(t + 0.01, {}))
        bad[kind] += 1
        time.sleep(0.05)

    # A flood: 1,000 good frames in one second, while joint states must keep coming at 30 Hz.
    # (Messages are built first: building them in Python is slower than 1 ms each on a loaded machine.)
    # The flood frames name two joints (any subset is a valid frame) so rclpy can serialise 1,000 of them in
    # a second even on a loaded machine.
    def partial(i):
        full = waving_pair(i * 0.001)
        return {k: full[k] for k in ("a/Pelvis", "a/R_Shoulder")}
    flood = [reference_msg(base + 2.0 + i * 0.001, partial(i)) for i in range(1000)]
    probe.clear("/duet/a/joint_states")
    time.sleep(0.5)
    # Paced by sleeping, not by spinning on the clock: a spinning publisher fights the probe's callbacks for
    # the GIL. (On CI the spinning flood once took 2.24 s; here it takes 1.00 s either way, even with both
    # cores loaded, so that cause is a guess: slowest_publish tells the next time.)
    flood_start = time.time()
    slowest_publish = 0.0  # one long publish would be DDS flow control (the node acking late), not CPU
    for i, m in enumerate(flood):
        sent = time.time()
        pub.publish(m)
        slowest_publish = max(slowest_publish, time.time() - sent)
        good += 1
        ahead = flood_start + (i + 1) * 0.001 - time.time()
        if ahead > 0:
            time.sleep(ahead)
    flood_s = time.time() - flood_start
    print(f"flood: {len(flood)} frames sent in {flood_s:.3f} s, slowest publish {slowest_publish * 1e3:.1f} ms")
    time.sleep(1.5)
    # Rate over the flood and the 1.5 s after it, from arrival times; simulated time must keep pace too.
    # The window runs from the last state that arrived before the flood to the last one of all: both arrive
    # while this process is quiet. Arrival times stamped during the flood are late by however long the
    # publishing loop held the GIL (one such late first arrival once read as a 1.34x pace), so they
    # bound nothing; every state in the window still counts for the no-step-lost check.
    received = [(t, secs(m.header.stamp)) for t, m in probe.messages("/duet/a/joint_states")]
    before_flood = [i for i, (t, _) in enumerate(received) if t < flood_start]
    assert before_flood, "joint states arrived in the 0.5 s before the flood"
    js = received[before_flood[-1]:]
    rate = (len(js) - 1) / (js[-1][0] - js[0][0])
    sim_pace = (js[-1][1] - js[0][1]) / (js[-1][0] - js[0][0])
    gaps = step_gaps([s for _, s in js])
    assert not gaps, f"no control step lost: (index, gap s) {gaps[:5]} of {len(js)} states"
    assert abs(sim_pace - 1.0) < 0.05, f"simulated time ran at {sim_pace:.3f}x during the flood"
    time.sleep(0.5)
    after = diag_values(latest_diagnostics(probe, after=time.time()), "duet_node: reference")
    probe.destroy_publisher(pub)
    # The test's own precondition, not a property of the node: a flood is many reference frames per control
    # step. Ten per step (300 Hz against the 30 Hz control loop) is what the node must absorb without a
    # step lost; how fast this Python process manages to send is the machine's business.
    frames_per_step = len(flood) / (flood_s * 30.0)
    assert frames_per_step >= 10, (
        f"not a flood: {len(flood)} frames in {flood_s:.2f} s, {frames_per_step:.1f} per step "
        f"(slowest publish {slowest_publish * 1e3:.1f} ms)")
    assert abs(rate - 30.0) <= 1.5, f"control rate during the flood: {rate:.2f} Hz"
    for kind, n in bad.items():
        delta = int(after[f"rejected_{kind}"]) - int(before[f"rejected_{kind}"])
        assert delta == n, f"rejected_{kind}: {delta}, sent {n}"
    assert int(after["accepted"]) - int(before["accepted"]) == good, "every good frame accepted"
    assert node.running()

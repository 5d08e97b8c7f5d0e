"""duet-node's own interfaces from rclpy (issue 16): /duet/status as duet_msgs/TrackingStatus, /duet/throw as
duet_msgs/Throw, /tf as tf2_msgs/TFMessage and /duet/robot_description as URDF, each checked against what
else the node publishes.

The two interface packages are built from msg/ and tests/ros_interfaces/tf2_msgs by
scripts/setup_ros_interfaces.sh (colcon, rosidl from the ros-jazzy-* wheels); scripts/test_node.sh sources
their environment. Run inside `unshare -n` with its own ROS_DOMAIN_ID, like test_node_ros.py. One node
process (the shipped parameter file, the built-in URDF) serves the tests of this module, in file order: the
throw comes last because it changes what the characters do.
"""

import math
import time
import xml.etree.ElementTree as ET

import pytest
from rclpy.qos import QoSDurabilityPolicy, QoSHistoryPolicy, QoSProfile, QoSReliabilityPolicy
from sensor_msgs.msg import JointState, MultiDOFJointState
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from duet_msgs.msg import TrackingStatus
from duet_msgs.srv import Throw
from tf2_msgs.msg import TFMessage

from std_srvs.srv import Trigger

from duet_ros import (BODY_NAMES, RELIABLE_10, RELIABLE_1000, TRANSIENT_LOCAL, NodeProcess, Probe, call_service,
                      compose, diag_values, latest_diagnostics, quat_angle, quat_axis_angle, quat_mul, quat_rotate,
                      reference_msg, secs, set_parameter, stamp_of, subscribe_diagnostics, transform_tuple,
                      waving_pair, world_poses)

# What tf2_ros's TransformListener asks for on /tf (and what the node offers).
TF_QOS = QoSProfile(reliability=QoSReliabilityPolicy.RELIABLE, durability=QoSDurabilityPolicy.VOLATILE,
                    history=QoSHistoryPolicy.KEEP_LAST, depth=100)
FIXED_FRAME = "world"
FRAMES = {f"{c}/{b}" for c in "ab" for b in BODY_NAMES}
TOPICS = ("/duet/status", "/duet/state", "/tf", "/duet/markers", "/duet/a/joint_states", "/duet/b/joint_states")


@pytest.fixture(scope="module")
def node():
    with NodeProcess("--status") as n:
        yield n
        assert n.running(), "the node must still be running after every test:\n" + n.stderr_text()[-3000:]


@pytest.fixture(scope="module")
def probe(node):
    p = Probe("interfaces_probe")
    # Deep reader histories: the tests pair messages of several topics by stamp over whole seconds.
    p.subscribe(TrackingStatus, "/duet/status", RELIABLE_1000)
    p.subscribe(MultiDOFJointState, "/duet/state", RELIABLE_1000)
    p.subscribe(TFMessage, "/tf", TF_QOS)
    p.subscribe(MarkerArray, "/duet/markers", RELIABLE_1000)
    p.subscribe(JointState, "/duet/a/joint_states", RELIABLE_1000)
    p.subscribe(JointState, "/duet/b/joint_states", RELIABLE_1000)
    p.subscribe(String, "/duet/robot_description", TRANSIENT_LOCAL)
    subscribe_diagnostics(p)
    p.wait_for_messages("/duet/status", 30, timeout=30)
    p.wait_for_messages("/tf", 30, timeout=10)
    yield p
    p.close()


def record(probe, seconds):
    """Clears the per-step topics, waits, and returns {topic: {stamp: message}} of what arrived."""
    for t in TOPICS:
        probe.clear(t)
    time.sleep(seconds)
    return {t: by_stamp(probe.messages(t)) for t in TOPICS}


def stamp_key(msg):
    if isinstance(msg, TFMessage):
        stamps = {secs(t.header.stamp) for t in msg.transforms}
        assert len(stamps) == 1, f"one /tf message, several stamps: {stamps}"
        return stamps.pop()
    if isinstance(msg, MarkerArray):
        return secs(msg.markers[0].header.stamp)
    return secs(msg.header.stamp)


def by_stamp(received):
    return {round(stamp_key(m), 6): m for _, m in received}


def tf_tree(msg):
    """({child: parent}, {child: local pose}) of one /tf message."""
    return ({t.child_frame_id: t.header.frame_id for t in msg.transforms},
            {t.child_frame_id: transform_tuple(t.transform) for t in msg.transforms})


def state_poses(state, parents):
    """World pose of every body of a /duet/state message (its transforms are the /duet/reference layout: the
    pelvis in the world, every other body in its parent), composed along the tree `parents`."""
    local = {n: transform_tuple(tr) for n, tr in zip(state.joint_names, state.transforms)}
    return world_poses({n: parents[n] for n in local}, local)


def body_inertials(urdf):
    """{body link: (mass kg, centre of mass in the body frame)} of a URDF's links with geometry."""
    out = {}
    for link in ET.fromstring(urdf).findall("link"):
        inertial = link.find("inertial")
        if inertial is not None and link.find("visual") is not None:
            com = tuple(float(v) for v in inertial.find("origin").get("xyz").split())
            out[link.get("name")] = (float(inertial.find("mass").get("value")), com)
    return out


def linear_momentum(state, character, parents, inertials):
    """A character's linear momentum (N s) from /duet/state: each body's twist is the velocity of its joint
    origin, so its centre of mass moves at v + w x (R com)."""
    poses = state_poses(state, parents)
    total = [0.0, 0.0, 0.0]
    for body, (mass, com) in inertials.items():
        i = state.joint_names.index(f"{character}/{body}")
        v, w = state.twist[i].linear, state.twist[i].angular
        r = quat_rotate(poses[f"{character}/{body}"][1], com)
        vc = (v.x + w.y * r[2] - w.z * r[1], v.y + w.z * r[0] - w.x * r[2], v.z + w.x * r[1] - w.y * r[0])
        for k in range(3):
            total[k] += mass * vc[k]
    return total


def test_status_is_a_duet_msgs_tracking_status_that_agrees_with_the_state(node, probe):
    got = record(probe, 3.0)
    statuses = [got["/duet/status"][t] for t in sorted(got["/duet/status"])]
    assert len(statuses) >= 60, f"{len(statuses)} statuses in 3 s"
    stamps = [secs(s.header.stamp) for s in statuses]
    assert all(abs((b - a) - 1 / 30) < 1e-6 for a, b in zip(stamps, stamps[1:])), "one status per control step"
    controller = diag_values(latest_diagnostics(probe, after=time.time()), "duet_node: control loop")["controller"]
    for s in statuses:
        assert s.header.frame_id == FIXED_FRAME
        # Nothing has streamed /duet/reference to this node: the embedded demo, no reference stamp, no age.
        assert s.reference_source == "demo", s.reference_source
        assert (s.reference_stamp.sec, s.reference_stamp.nanosec) == (0, 0)
        assert s.reference_age_s == -1.0
        assert s.controller == controller, (s.controller, controller)
        assert [c.name for c in s.characters] == ["a", "b"]
        # One contact between the two characters is counted for both.
        assert s.characters[0].partner_contact_impulse == s.characters[1].partner_contact_impulse
        for c in s.characters:
            assert math.isfinite(c.mpjpe_mm) and c.mpjpe_mm >= 0.0
            assert 0.0 <= c.tracking_reward <= 1.0, c.tracking_reward
            assert c.partner_contact_impulse >= 0.0
            assert c.object_contact_impulse == 0.0, "nothing has been thrown yet"
            # fallen: the mean body distance (MPJPE) above 0.5 m.
            assert c.fallen == (c.mpjpe_mm > 500.0), (c.name, c.mpjpe_mm, c.fallen)
            if controller == "reference-pose":
                assert c.routed_expert == -1 and len(c.expert_predicted_reward) == 0
            else:
                assert c.routed_expert >= 0
                assert len(c.expert_predicted_reward) == 0 or c.routed_expert < len(c.expert_predicted_reward)
    rtf = sorted(s.realtime_factor for s in statuses)[len(statuses) // 2]
    assert abs(rtf - 1.0) < 0.1, f"median realtime_factor {rtf:.3f} at wall-clock pace"

    # MPJPE recomputed from outside: the bodies' world positions from /duet/state (composed along the /tf
    # tree) against the reference the node drew in /duet/markers at the same step (the ghost's points are
    # the reference bodies in canonical order). The two differ by the simulation's joint gaps only (the
    # state carries nominal joint offsets): within 2 mm (0.6 mm measured).
    compared = 0
    for t, s in got["/duet/status"].items():
        state, tf, markers = got["/duet/state"].get(t), got["/tf"].get(t), got["/duet/markers"].get(t)
        if state is None or tf is None or markers is None or any(c.fallen for c in s.characters):
            continue  # a fall resets the characters after the figures were taken
        assert state.header.frame_id == s.header.frame_id
        poses = state_poses(state, tf_tree(tf)[0])
        for c in s.characters:
            ghost = [m for m in markers.markers if m.ns == f"{c.name}/reference"][0].points
            assert len(ghost) == len(BODY_NAMES)
            mpjpe = 1000.0 * sum(math.dist(poses[f"{c.name}/{b}"][0], (g.x, g.y, g.z))
                                 for b, g in zip(BODY_NAMES, ghost)) / len(BODY_NAMES)
            assert abs(mpjpe - c.mpjpe_mm) < 2.0, (t, c.name, mpjpe, c.mpjpe_mm)
        compared += 1
    assert compared >= 60, f"only {compared} steps with status, state, /tf and markers all received"


def test_tf_is_a_tree_rooted_in_world_with_rep103_axes_that_reproduces_the_state(node, probe):
    got = record(probe, 2.0)
    tfs, states, statuses = got["/tf"], got["/duet/state"], got["/duet/status"]
    assert len(tfs) >= 40, f"{len(tfs)} /tf messages in 2 s"
    paired = [t for t in tfs if t in states]
    assert len(paired) >= len(tfs) - 2, "every /tf message has the /duet/state of its step"
    upright = 0
    for t in paired:
        tf, state = tfs[t], states[t]
        children = [x.child_frame_id for x in tf.transforms]
        assert len(children) == len(FRAMES) and set(children) == FRAMES, sorted(set(children) ^ FRAMES)
        parents, local = tf_tree(tf)
        for child, parent in parents.items():
            c, body = child.split("/")
            # tf2 frame ids: no leading slash; each character's frames under its own prefix, the two trees
            # joined in the fixed frame.
            assert parent and not parent.startswith("/") and not child.startswith("/"), (parent, child)
            if body == "Pelvis":
                assert parent == FIXED_FRAME, (child, parent)
            else:
                assert parent.startswith(f"{c}/") and parent in FRAMES, (child, parent)
        poses = world_poses(parents, local)  # raises on a cycle; every chain ends in the fixed frame
        # The same transforms as /duet/state's at that step, number for number.
        for name, tr in zip(state.joint_names, state.transforms):
            (tp, tq), (sp, sq) = local[name], transform_tuple(tr)
            assert max(abs(a - b) for a, b in zip(tp + tq, sp + sq)) < 1e-12, name
            assert abs(math.sqrt(sum(x * x for x in tq)) - 1.0) < 1e-6, f"{name}: quaternion not unit"
        # REP-103: metres, right-handed, x forward, y left, z up. In each body frame: the left hip on +y, the
        # right one on -y, the toes ahead (+x) of the ankles, the torso above (+z) the pelvis.
        for c in "ab":
            assert local[f"{c}/L_Hip"][0][1] > 0.05 and local[f"{c}/R_Hip"][0][1] < -0.05
            assert local[f"{c}/L_Toe"][0][0] > 0.05 and local[f"{c}/R_Toe"][0][0] > 0.05
            assert local[f"{c}/Torso"][0][2] > 0.05
        # In the fixed frame, a character tracking the upright demo closely stands on the ground with z up.
        status = statuses.get(t)
        if status is None or any(ch.mpjpe_mm > 200.0 for ch in status.characters):
            continue
        upright += 1
        for c in "ab":
            z = {b: poses[f"{c}/{b}"][0][2] for b in ("Pelvis", "Head", "L_Toe", "R_Toe")}
            assert 0.6 < z["Pelvis"] < 1.2 and z["Head"] > z["Pelvis"] + 0.3, (c, z)
            assert -0.05 < min(z["L_Toe"], z["R_Toe"]) < 0.3, (c, z)
    assert upright >= 30, f"only {upright} steps tracked within 200 mm to check heights on"


def urdf_chain(joints_by_child, body_links, body):
    """The URDF joints from the body's parent body down to the body (through the intermediate links)."""
    chain, link = [], body
    while True:
        joint = joints_by_child[link]
        chain.append(joint)
        link = joint.find("parent").get("link")
        if link in body_links:
            return link, chain[::-1]


def joint_transform(joint, angle):
    """Pose of a revolute joint's child link in its parent link: origin (xyz, rpy), then the rotation about
    the joint axis."""
    origin = joint.find("origin")
    xyz = tuple(float(v) for v in origin.get("xyz", "0 0 0").split())
    r, p, y = (float(v) for v in origin.get("rpy", "0 0 0").split())
    rpy = quat_mul(quat_axis_angle((0, 0, 1), y),
                   quat_mul(quat_axis_angle((0, 1, 0), p), quat_axis_angle((1, 0, 0), r)))
    axis = tuple(float(v) for v in joint.find("axis").get("xyz").split())
    return compose((xyz, rpy), ((0.0, 0.0, 0.0), quat_axis_angle(axis, angle)))


def test_robot_description_is_a_urdf_whose_links_are_the_tf_frames(node, probe):
    urdf = probe.wait_for_messages("/duet/robot_description", 1, timeout=15)[-1][1].data
    robot = ET.fromstring(urdf)
    assert robot.tag == "robot" and robot.get("name")
    links = {link.get("name"): link for link in robot.findall("link")}
    joints = robot.findall("joint")
    joints_by_child = {j.find("child").get("link"): j for j in joints}
    assert len(joints_by_child) == len(joints), "a URDF link has at most one parent joint"
    assert all(j.find("parent").get("link") in links and j.find("child").get("link") in links for j in joints)
    assert [n for n in links if n not in joints_by_child] == ["Pelvis"], "one root link, the pelvis"

    got = record(probe, 1.0)
    stamp = max(t for t in got["/tf"] if t in got["/duet/a/joint_states"] and t in got["/duet/b/joint_states"])
    parents, local = tf_tree(got["/tf"][stamp])
    # The links with geometry are the bodies, and they are exactly each character's /tf frames (RViz's
    # RobotModel with TF prefix `a` or `b`).
    body_links = {n for n, link in links.items() if link.find("visual") is not None}
    for c in "ab":
        assert {f"{c}/{n}" for n in body_links} == {f for f in parents if f.startswith(f"{c}/")}
    # The other links are the joint chains' intermediate links (three revolute joints per ball joint): no
    # geometry, no mass, and no /tf frame (see docs/node.md, "Interfaces for rclpy").
    intermediate = set(links) - body_links
    assert len(intermediate) == 2 * (len(body_links) - 1)
    for n in intermediate:
        assert all(links[n].find(tag) is None for tag in ("visual", "collision", "inertial")), n
    # The joints are the joint states' names, all revolute.
    for c in "ab":
        js = got[f"/duet/{c}/joint_states"][stamp]
        assert sorted(j.get("name") for j in joints) == sorted(js.name)
    assert {j.get("type") for j in joints} == {"revolute"}

    # Each body hangs from the same parent in the URDF (through its joint chain) as in /tf, and the URDF's
    # forward kinematics at the joint states of that step gives the node's /tf transform: what
    # robot_state_publisher would publish from the URDF and the joint states.
    for c in "ab":
        assert parents[f"{c}/Pelvis"] == FIXED_FRAME
        angles = dict(zip(got[f"/duet/{c}/joint_states"][stamp].name, got[f"/duet/{c}/joint_states"][stamp].position))
        for body in sorted(body_links - {"Pelvis"}):
            parent, chain = urdf_chain(joints_by_child, body_links, body)
            assert parents[f"{c}/{body}"] == f"{c}/{parent}", (body, parent, parents[f"{c}/{body}"])
            pose = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
            for joint in chain:
                pose = compose(pose, joint_transform(joint, angles[joint.get("name")]))
            (tp, tq) = local[f"{c}/{body}"]
            assert math.dist(pose[0], tp) < 1e-6, (c, body, pose[0], tp)
            assert quat_angle(pose[1], tq) < 1e-4, (c, body, quat_angle(pose[1], tq))


def test_throw_from_rclpy_hits_the_target_character_and_pushes_it(node, probe):
    # Refused requests name the wrong field.
    for req, field in ((Throw.Request(mass=-1.0, speed=8.0, character="b", body="Chest"), "mass"),
                       (Throw.Request(mass=5.0, speed=0.0, character="b", body="Chest"), "speed"),
                       (Throw.Request(mass=5.0, speed=8.0, character="c", body="Chest"), "character"),
                       (Throw.Request(mass=5.0, speed=8.0, character="b", body="Tail"), "body")):
        r = call_service(probe, Throw, "/duet/throw", req)
        assert not r.success and r.message.startswith(field) and r.object_id == -1, (field, r)

    # Hold one frame of both characters standing face to face (on_reference_loss hold), reset onto it, so
    # that they stand still on both feet and a push stands out of their motion; the status names that frame.
    # (Holding whatever pose the demo was in left b on one foot or swaying: the ball then missed, or a's
    # momentum moved 4.4 N s by itself over the contact step.)
    assert set_parameter(probe, "on_reference_loss", "hold").successful
    pub = probe.node.create_publisher(MultiDOFJointState, "/duet/reference", RELIABLE_10)
    try:
        probe.wait_for(lambda: pub.get_subscription_count() > 0, 10, "the node to match the reference publisher")
        time.sleep(0.5)
        standing = waving_pair(0.0)
        sent = []
        for _ in range(5):
            frame = reference_msg(time.time(), standing)
            sent.append((frame.header.stamp.sec, frame.header.stamp.nanosec))
            pub.publish(frame)
            time.sleep(0.05)
        answer = call_service(probe, Trigger, "/duet/reset", Trigger.Request())
        assert answer.success and ("stream frame" in answer.message or "hold frame" in answer.message), answer.message
        held = probe.wait_for(lambda: [m for _, m in probe.messages("/duet/status") if m.reference_source == "hold"],
                              5, "a status holding the streamed frame")[0]
        streamed = [m for _, m in probe.messages("/duet/status") if m.reference_source == "stream"]
        assert streamed, "statuses while the frames streamed"
        assert all((m.reference_stamp.sec, m.reference_stamp.nanosec) in sent for m in streamed)
        assert all(0.0 <= m.reference_age_s < 0.5 for m in streamed), [m.reference_age_s for m in streamed]
        assert (held.reference_stamp.sec, held.reference_stamp.nanosec) == sent[-1]
        assert held.reference_age_s >= 0.5, "held after reference_timeout_s (0.5 s) without a frame"

        time.sleep(1.5)  # the characters settle onto the held pose
        before = record(probe, 0.7)
        quiet = [before["/duet/status"][t] for t in sorted(before["/duet/status"])]
        assert quiet and all(m.reference_source == "hold" for m in quiet)
        assert all(c.object_contact_impulse == 0.0 for m in quiet for c in m.characters)
        last_before = max(before["/duet/status"])
        # The node throws from 2 m on the target's left (World::throw_object): the ball flies along the
        # target's right, horizontally.
        pelvis = before["/duet/state"][max(before["/duet/state"])]
        q = transform_tuple(pelvis.transforms[pelvis.joint_names.index("b/Pelvis")])[1]
        left = quat_rotate(q, (0.0, 1.0, 0.0))
        norm = math.hypot(left[0], left[1])
        along = (-left[0] / norm, -left[1] / norm)

        r = call_service(probe, Throw, "/duet/throw", Throw.Request(mass=5.0, speed=8.0, character="b", body="Chest"))
        assert r.success and r.object_id >= 0 and "b/Chest" in r.message, r
        probe.wait_for(lambda: any(m.characters[1].object_contact_impulse > 0.0
                                   for _, m in probe.messages("/duet/status")), 5, "an object contact impulse on b")
        time.sleep(0.5)
        statuses = by_stamp(probe.messages("/duet/status"))
        states = by_stamp(probe.messages("/duet/state"))
    finally:
        probe.destroy_publisher(pub)
        assert set_parameter(probe, "on_reference_loss", "demo").successful

    steps = sorted(t for t in statuses if t > last_before)
    hit = next(t for t in steps if statuses[t].characters[1].object_contact_impulse > 0.0)
    # 2 m at 8 m/s: a quarter second of flight, plus the service's way to the next control step.
    assert hit - last_before < 1.0, f"first contact {hit - last_before:.2f} s after the last quiet step"
    assert all(statuses[t].characters[0].object_contact_impulse == 0.0 for t in steps if t <= hit), \
        "the ball came from b's side and met b first"
    impulse = statuses[hit].characters[1].object_contact_impulse
    assert impulse > 1.0, statuses[hit].characters[1]

    # Pushed: over the contact step, b's linear momentum (bodies' masses from the URDF, velocities from
    # /duet/state) grows along the ball's way by about the impulse the status reports, while a's momentum
    # hardly changes (measured on the standing pair, 4 runs 12-17: 18.7 N s for a normal impulse of 15.7,
    # a 0.01-0.02 N s). The status reports the normal contact impulse (rapier's per-point `impulse`); the
    # ball's friction (params/sim.yaml friction 1.0) adds a tangential one of up to as much, so a glancing
    # hit can push b by up to sqrt(2) times the reported figure (seen: 13.6 N s for 10.4, 12-17); the
    # feet's friction only takes away.
    inertials = body_inertials(probe.messages("/duet/robot_description")[-1][1].data)
    parents = tf_tree(probe.messages("/tf")[-1][1])[0]

    def momentum_change(t, c):
        prev = max(s for s in states if s < t - 1e-6)
        assert t - prev < 1.5 / 30, f"no state of the step before {t}"
        now = linear_momentum(states[t], c, parents, inertials)
        then = linear_momentum(states[prev], c, parents, inertials)
        return tuple(x - y for x, y in zip(now, then))

    assert hit in states, "the state of the contact step"
    gained = momentum_change(hit, "b")
    pushed = gained[0] * along[0] + gained[1] * along[1]
    assert 0.5 * impulse <= pushed <= math.sqrt(2.0) * impulse + 1.0, \
        f"b gained {pushed:+.1f} N s along the ball's way for an impulse of {impulse:.1f} N s"
    other = momentum_change(hit, "a")
    print(f"throw: normal impulse {impulse:.1f} N s, b pushed {pushed:+.1f} N s along, a moved {math.hypot(*other):.2f} N s")
    assert math.hypot(*other) < 3.0, f"a's momentum changed by {other} N s at b's contact"
    quiet_step = momentum_change(max(t for t in states if t < hit - 1e-6), "b")
    assert math.hypot(*quiet_step) < 3.0, f"b's momentum changed by {quiet_step} N s the step before"

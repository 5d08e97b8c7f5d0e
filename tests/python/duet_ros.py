"""Helpers shared by the rclpy tests, the no-ROS demo script and the node benchmark.

Everything here talks to a real duet-node process over real DDS (rclpy from PyPI on Fast DDS, the node
on RustDDS). Run inside a private network namespace with a per-run ROS_DOMAIN_ID (scripts/test_node.sh).
"""

import json
import math
import os
import queue
import signal
import subprocess
import threading
import time
from pathlib import Path

import rclpy
from rclpy.executors import MultiThreadedExecutor, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSDurabilityPolicy, QoSHistoryPolicy, QoSProfile, QoSReliabilityPolicy

from builtin_interfaces.msg import Time
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Transform, Twist
from sensor_msgs.msg import MultiDOFJointState

REPO = Path(__file__).resolve().parents[2]
NODE_BIN = Path(os.environ.get("DUET_NODE_BIN", REPO / "target" / "release" / "duet-node"))
TRAIN_BIN = Path(os.environ.get("DUET_TRAIN_BIN", REPO / "target" / "release" / "duet-train"))

BODY_NAMES = [
    "Pelvis", "L_Hip", "L_Knee", "L_Ankle", "L_Toe", "R_Hip", "R_Knee", "R_Ankle", "R_Toe", "Torso", "Spine",
    "Chest", "Neck", "Head", "L_Thorax", "L_Shoulder", "L_Elbow", "L_Wrist", "L_Hand", "R_Thorax", "R_Shoulder",
    "R_Elbow", "R_Wrist", "R_Hand",
]

RELIABLE_10 = QoSProfile(reliability=QoSReliabilityPolicy.RELIABLE, durability=QoSDurabilityPolicy.VOLATILE,
                         history=QoSHistoryPolicy.KEEP_LAST, depth=10)
RELIABLE_1000 = QoSProfile(reliability=QoSReliabilityPolicy.RELIABLE, durability=QoSDurabilityPolicy.VOLATILE,
                           history=QoSHistoryPolicy.KEEP_LAST, depth=1000)
BEST_EFFORT = QoSProfile(reliability=QoSReliabilityPolicy.BEST_EFFORT, durability=QoSDurabilityPolicy.VOLATILE,
                         history=QoSHistoryPolicy.KEEP_LAST, depth=1)
TRANSIENT_LOCAL = QoSProfile(reliability=QoSReliabilityPolicy.RELIABLE,
                             durability=QoSDurabilityPolicy.TRANSIENT_LOCAL,
                             history=QoSHistoryPolicy.KEEP_LAST, depth=1)


def stamp_of(seconds):
    t = Time()
    t.sec = int(seconds)
    t.nanosec = int(round((seconds - int(seconds)) * 1e9)) % 1_000_000_000
    return t


def secs(t):
    return t.sec + t.nanosec * 1e-9


def step_gaps(stamps, period=1 / 30):
    """(index, gap in s) wherever consecutive state stamps are not one control period apart."""
    return [(i, round(b - a, 6)) for i, (a, b) in enumerate(zip(stamps, stamps[1:])) if abs((b - a) - period) >= 1e-6]


def quat_axis_angle(axis, angle):
    """(x, y, z, w) of a rotation about a unit axis."""
    s = math.sin(angle / 2)
    return (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2))


def quat_mul(a, b):
    """Hamilton product a * b of two (x, y, z, w) quaternions."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


def quat_rotate(q, v):
    """The vector v rotated by the unit quaternion q (x, y, z, w)."""
    x, y, z, w = q
    tx, ty, tz = 2 * (y * v[2] - z * v[1]), 2 * (z * v[0] - x * v[2]), 2 * (x * v[1] - y * v[0])
    return (v[0] + w * tx + (y * tz - z * ty), v[1] + w * ty + (z * tx - x * tz), v[2] + w * tz + (x * ty - y * tx))


def quat_angle(a, b):
    """Angle (rad) of the rotation between two unit quaternions."""
    return 2 * math.acos(min(1.0, abs(sum(x * y for x, y in zip(a, b)))))


def transform_tuple(tr):
    """((x, y, z), (qx, qy, qz, qw)) of a geometry_msgs/Transform."""
    t, r = tr.translation, tr.rotation
    return (t.x, t.y, t.z), (r.x, r.y, r.z, r.w)


def compose(parent, child):
    """Pose of `child` (given in the parent's frame) in the frame `parent` is given in; poses as
    ((x, y, z), (qx, qy, qz, qw))."""
    (pp, pq), (cp, cq) = parent, child
    off = quat_rotate(pq, cp)
    return (pp[0] + off[0], pp[1] + off[1], pp[2] + off[2]), quat_mul(pq, cq)


def world_poses(parents, local):
    """Every frame's pose in its tree's root frame: `parents` {frame: parent frame}, `local` {frame: pose in
    the parent}. A frame whose chain does not reach a root within len(parents) steps raises (a cycle)."""
    out = {}

    def pose(frame, depth=0):
        if frame not in parents:
            return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)
        if frame not in out:
            assert depth <= len(parents), f"a cycle through {frame}"
            out[frame] = compose(pose(parents[frame], depth + 1), local[frame])
        return out[frame]

    for f in parents:
        pose(f)
    return out


def reference_msg(stamp_s, joints):
    """MultiDOFJointState from {joint_name: ((tx, ty, tz), (qx, qy, qz, qw))}."""
    m = MultiDOFJointState()
    m.header.stamp = stamp_of(stamp_s)
    m.header.frame_id = "world"
    for name, (t, q) in joints.items():
        m.joint_names.append(name)
        tr = Transform()
        tr.translation.x, tr.translation.y, tr.translation.z = (float(v) for v in t)
        tr.rotation.x, tr.rotation.y, tr.rotation.z, tr.rotation.w = (float(v) for v in q)
        m.transforms.append(tr)
    return m


def waving_pair(t, a_root=(-0.5, 0.0, 0.96), b_root=(0.5, 0.0, 0.96)):
    """A two-character reference: both stand facing each other, a waves its right arm (1 Hz)."""
    joints = {}
    yaw_b = quat_axis_angle((0, 0, 1), math.pi)
    for ch, root, yaw in (("a", a_root, (0.0, 0.0, 0.0, 1.0)), ("b", b_root, yaw_b)):
        joints[f"{ch}/Pelvis"] = (root, yaw)
        for body in BODY_NAMES[1:]:
            joints[f"{ch}/{body}"] = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
    joints["a/R_Shoulder"] = ((0, 0, 0), quat_axis_angle((1, 0, 0), 0.8 + 0.5 * math.sin(2 * math.pi * t)))
    return joints


class NodeProcess:
    """A duet-node child process; stops with SIGINT and parses the JSON summary it prints at exit."""

    def __init__(self, *args, log_path=None):
        self.args = [str(NODE_BIN), *map(str, args)]
        self.log_path = Path(log_path or f"/tmp/duet-node-{os.getpid()}-{time.time_ns()}.log")
        self.proc = None
        self.summary = None

    def __enter__(self):
        env = dict(os.environ)
        env.setdefault("RUST_LOG", "info,rustdds=error,ros2_client=error")
        self.log = open(self.log_path, "w")
        self.proc = subprocess.Popen(self.args, cwd=REPO, stdout=subprocess.PIPE, stderr=self.log, text=True,
                                     env=env)
        self.lines = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        return self

    def _read(self):
        for line in self.proc.stdout:
            self.lines.append(line.rstrip("\n"))

    def running(self):
        return self.proc.poll() is None

    def stop(self, timeout=20):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
        self.proc.wait(timeout=timeout)
        self._reader.join(timeout=5)
        for line in reversed(self.lines):
            if line.startswith("{"):
                self.summary = json.loads(line)
                break
        return self.summary

    def wait(self, timeout):
        self.proc.wait(timeout=timeout)
        return self.stop()

    def __exit__(self, *exc):
        try:
            self.stop()
        finally:
            if self.proc.poll() is None:
                self.proc.kill()
            self.log.close()

    def stderr_text(self):
        self.log.flush()
        return self.log_path.read_text()


class Probe:
    """An rclpy node spun in a background thread, collecting (receive wall time, message) per topic."""

    def __init__(self, name="duet_probe", multi_threaded=False):
        if not rclpy.ok():
            rclpy.init()
        self.node = Node(name)
        self.received = {}
        self.lock = threading.Lock()
        self.arrived = threading.Condition(self.lock)  # notified on every message, for wait_for_count
        # Single-threaded: the test thread's service calls only wait on a future, which this thread completes.
        # rclpy's multi-threaded executor cost about a whole core for the probe's subscriptions on an idle
        # 2-vCPU VM (0.67 core with a busy loop beside it, 0.42 single-threaded), fell behind the node's
        # 30 Hz and read as a slow node (docs/node.md, "Timing on an idle VM").
        self.executor = MultiThreadedExecutor(num_threads=2) if multi_threaded else SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self._stop = threading.Event()
        self._between_spins = queue.SimpleQueue()  # (function, done event) run by the spin thread
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self):
        # Our own loop rather than executor.spin(): close() can then stop it and join the thread before the
        # executor and node are destroyed. Shutting the executor down under a spinning thread destroyed the
        # guard condition that thread was about to trigger (rclpy InvalidHandle at every test's teardown).
        while not self._stop.is_set():
            self.executor.spin_once(timeout_sec=0.05)
            while not self._between_spins.empty():
                fn, done = self._between_spins.get()
                try:
                    fn()
                finally:
                    done.set()

    def destroy_publisher(self, pub):
        """Destroys a publisher of the probe's node on the spin thread, between two waits. Destroyed from the
        test thread, it raced the executor: the wait set took the publisher's event handler while its
        destruction was under way, rclpy raised InvalidHandle in the spin thread, the thread died and every
        later wait of the module timed out (the full suite's service calls after a stream, 12-17)."""
        done = threading.Event()
        self._between_spins.put((lambda: self.node.destroy_publisher(pub), done))
        assert done.wait(5.0), "the probe's spin thread did not destroy the publisher within 5 s"

    def subscribe(self, msg_type, topic, qos=RELIABLE_10):
        self.received.setdefault(topic, [])

        def cb(msg, topic=topic):
            with self.arrived:
                self.received[topic].append((time.time(), msg))
                self.arrived.notify_all()

        return self.node.create_subscription(msg_type, topic, cb, qos)

    def messages(self, topic):
        with self.lock:
            return list(self.received.get(topic, []))

    def clear(self, topic):
        with self.lock:
            self.received[topic] = []

    def wait_for(self, predicate, timeout, what):
        end = time.time() + timeout
        while time.time() < end:
            value = predicate()
            if value:
                return value
            time.sleep(0.05)
        raise AssertionError(f"timed out after {timeout} s waiting for {what}")

    def wait_for_count(self, topic, count, timeout):
        """Waits (woken by each arrival, no polling) until `topic` holds `count` messages; returns them."""
        with self.arrived:
            if not self.arrived.wait_for(lambda: len(self.received.get(topic, [])) >= count, timeout):
                raise AssertionError(f"timed out after {timeout} s waiting for {count} messages on {topic} "
                                     f"({len(self.received.get(topic, []))} arrived)")
            return list(self.received[topic])

    def wait_for_messages(self, topic, count, timeout):
        return self.wait_for(lambda: len(self.messages(topic)) >= count and self.messages(topic), timeout,
                             f"{count} messages on {topic}")

    def close(self):
        self._stop.set()
        self._thread.join(timeout=5)
        self.executor.shutdown()
        self.node.destroy_node()


_CLIENTS = {}


def call_service(probe, srv_type, name, request, timeout=10.0):
    """Calls a service of the node from the probe and waits for the answer."""
    # One client per service and probe. A fresh client per call raced DDS discovery: the node can receive
    # a request before it has matched the new client's response reader, and the answer is then never
    # delivered (volatile durability).
    key = (id(probe), name)
    if key not in _CLIENTS:
        client = probe.node.create_client(srv_type, name)
        assert client.wait_for_service(timeout_sec=timeout), f"service {name} not available"
        time.sleep(1.0)  # let the node match the client's response reader too
        _CLIENTS[key] = client
    future = _CLIENTS[key].call_async(request)
    probe.wait_for(future.done, timeout, f"answer from {name}")
    return future.result()


def set_parameter(probe, name, value, node="/duet/duet_node"):
    """Sets one parameter of the node (a float or a string); returns its SetParametersResult."""
    p = Parameter()
    p.name = name
    if isinstance(value, float):
        p.value = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value)
    else:
        p.value = ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=value)
    req = SetParameters.Request()
    req.parameters = [p]
    return call_service(probe, SetParameters, f"{node}/set_parameters", req).results[0]


def diag_values(array, status_name):
    """Key/values of one DiagnosticStatus of a DiagnosticArray, or None."""
    for s in array.status:
        if s.name == status_name:
            return {kv.key: kv.value for kv in s.values}
    return None


def latest_diagnostics(probe, after=0.0, timeout=5.0):
    """The first /diagnostics message received after wall time `after`."""
    def find():
        for t, m in probe.messages("/diagnostics"):
            if t > after:
                return m
        return None
    return probe.wait_for(find, timeout, "/diagnostics")


def subscribe_diagnostics(probe):
    return probe.subscribe(DiagnosticArray, "/diagnostics", RELIABLE_10)

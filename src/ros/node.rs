//! duet-node's run loop: a ROS 2 node (ros2-client on RustDDS, spun on tokio) around the tracker.
//!
//! Threads: tokio runs the node's spinner (discovery, parameter services) and the `/duet/reference`
//! reader, which validates every message the moment it arrives (so a burst never overflows the DDS
//! history, and a frame is counted even if its publisher goes away right after sending it) into the
//! shared [`ReferenceBuffer`]. The control loop (`ControlLoop`) runs on its own thread: inputs
//! (parameter changes, services, the frame to track) -> one step -> its publications -> the wait.
//! `stepping: realtime` waits on a fixed rate in simulated time (`Pacer`, scaled by `realtime_factor`:
//! 1 = wall clock, 0 = as fast as possible) and tracks the latest frame; `stepping: lockstep` steps once
//! per accepted frame, which the reader also queues (`LockstepQueue`), and waits for the next one.

use std::io::Write;
use std::net::{IpAddr, Ipv4Addr};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use futures::StreamExt;
use ros2_client::dds::rustdds::DomainParticipantBuilder;
use ros2_client::qos::{Durability, History, Reliability, WhenFull};
use ros2_client::{
    Context, MessageTypeName, Name, Node, NodeName, NodeOptions, ParameterValue, Publisher,
    QosProfile, Server, ServiceMapping, ServiceTypeName,
};

use super::demo::DemoClip;
use super::diagnostics::{
    diagnostics, quantile, DiagnosticsInput, DurationHistogram, LoopFigures, PublishFigures,
};
use super::msgs::*;
use super::outputs::Outputs;
use super::params::{NodeParams, OnReferenceLoss, Stepping, NODE_NAME};
use super::record::Recorder;
use super::reference::ReferenceBuffer;
use super::topics::Topics;
use super::tracker::{CharacterReport, Drive, Tracker};
use crate::humanoid::{BodyId, Humanoid};
use crate::sim::{Character, Pose3d, SimConfig};
use crate::task::step::Goals;
use crate::task::Agent;
use crate::{Error, Result};

/// How the node is started (the binary fills this from its command line and the environment).
#[derive(Clone, Debug)]
pub struct RunOptions {
    pub params: NodeParams,
    /// Namespace of the node and of its `/duet/...` topics.
    pub namespace: String,
    /// DDS domain (ROS_DOMAIN_ID).
    pub domain_id: u16,
    /// Keep DDS traffic on 127.0.0.1 (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST).
    pub localhost_only: bool,
    /// Stop after this much simulated time (tests and benchmarks); None: until SIGINT/SIGTERM.
    pub duration_s: Option<f64>,
    /// URDF published on `/duet/robot_description` (transient local); None: not published.
    pub robot_description: Option<String>,
    /// Print a status line about once a second.
    pub status_line: bool,
    /// Run the node on SCHED_FIFO at this priority (1..=99; needs root or CAP_SYS_NICE): every thread,
    /// and the control loop only while realtime_factor > 0 (stepping as fast as possible on FIFO would
    /// starve the rest).
    pub rt_priority: Option<i32>,
    pub sim: SimConfig,
}

/// Figures of a whole run, printed by the binary as one JSON line at exit.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RunSummary {
    pub ticks: u64,
    pub sim_time_s: f64,
    pub wall_s: f64,
    /// Simulated seconds per wall second over the whole run.
    pub realtime_factor: f64,
    /// Control steps per wall second over the whole run.
    pub control_rate_hz: f64,
    /// p99 of |wake-up - deadline| over every paced step, ms (0 when never paced).
    pub tick_jitter_p99_ms: f64,
    /// From picking the reference frame to publishing the step's `/duet/state`, ms: p50 and p99.
    pub step_p50_ms: f64,
    pub step_p99_ms: f64,
    /// The reader's share: taking a `/duet/reference` sample -> validated into the buffer, lock waits
    /// included, ms p99.
    pub reference_offer_p99_ms: f64,
    /// The node's own share of a frame's way to its state, excluding the wait for the next tick: the
    /// reader's p99 plus the step's p99 (an upper bound of the p99 of their sum), ms.
    pub node_latency_p99_ms: f64,
    /// Time one step spends in `publish` (all its topics together), ms: p50, p99, max.
    pub publish_tick_p50_ms: f64,
    pub publish_tick_p99_ms: f64,
    pub publish_tick_max_ms: f64,
    /// Per topic: calls, calls over 1 ms, longest and total time in `publish`, refused samples.
    pub publish: std::collections::BTreeMap<String, PublishFigures>,
    pub overruns: u64,
    pub reference_accepted: u64,
    pub reference_rejected: u64,
    pub fall_resets: u64,
    pub demo_loop_restarts: u64,
    pub recorded: std::collections::BTreeMap<String, u64>,
}

/// ROS_DOMAIN_ID, validated (0..=232 as in ROS 2); 0 when unset. ros2-client's `Context::new` ignores it.
pub fn domain_id_from_env() -> Result<u16> {
    match std::env::var("ROS_DOMAIN_ID") {
        Err(_) => Ok(0),
        Ok(s) if s.trim().is_empty() => Ok(0),
        Ok(s) => match s.trim().parse::<u16>() {
            Ok(d) if d <= 232 => Ok(d),
            _ => Err(Error::Invalid {
                file: "environment".into(),
                field: "ROS_DOMAIN_ID".into(),
                msg: format!("expected an integer 0..=232, got `{s}`"),
            }),
        },
    }
}

/// True when ROS 2's discovery range is LOCALHOST (or the older ROS_LOCALHOST_ONLY=1).
pub fn localhost_only_from_env() -> bool {
    std::env::var("ROS_AUTOMATIC_DISCOVERY_RANGE")
        .is_ok_and(|v| v.eq_ignore_ascii_case("LOCALHOST"))
        || std::env::var("ROS_LOCALHOST_ONLY").is_ok_and(|v| v == "1")
}

fn ros_err(what: &str, e: impl std::fmt::Debug) -> Error {
    Error::Ros(format!("{what}: {e:?}"))
}

/// Reader history of `/duet/reference`, frames.
const REFERENCE_HISTORY: usize = 1000;

/// QoS of the table in docs/design.md section 8: reliable, volatile, keep last `depth` (10 in the table).
/// A publication never waits: RustDDS 0.15 refuses a sample only when 8,192 are unacknowledged or unsent
/// (its send window; the depth does not set it), i.e. a reader minutes behind, which no wait would cure.
/// The refused sample is counted (`publish_errors`) and the step goes on.
fn reliable(depth: usize) -> QosProfile {
    QosProfile::publisher_default()
        .reliability(Reliability::Reliable {
            when_full: WhenFull::Fail,
        })
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
}

fn transient_local() -> QosProfile {
    reliable(1).durability(Durability::TransientLocal)
}

fn best_effort() -> QosProfile {
    QosProfile::subscription_default().history(History::KeepLast { depth: 1 })
}

/// Puts the calling thread on SCHED_FIFO at `priority`, or back on SCHED_OTHER for `None`.
fn set_realtime(priority: Option<i32>) -> std::io::Result<()> {
    let (policy, prio) = match priority {
        Some(p) => (libc::SCHED_FIFO, p),
        None => (libc::SCHED_OTHER, 0),
    };
    let param = libc::sched_param {
        sched_priority: prio,
    };
    // SAFETY: sched_setscheduler only reads `param`; pid 0 is the calling thread.
    let rc = unsafe { libc::sched_setscheduler(0, policy, &param) };
    if rc == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

fn wall_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64)
}

/// The node's publishers, one per topic of docs/design.md section 8.
struct Pubs {
    clock: Publisher<Clock>,
    joint_states: [Publisher<JointState>; 2],
    state: Publisher<MultiDOFJointState>,
    status: Publisher<TrackingStatus>,
    diagnostics: Publisher<DiagnosticArray>,
    markers: Publisher<MarkerArray>,
    tf: Publisher<TFMessage>,
    robot_description: Publisher<StringMsg>,
}

fn publisher<M: serde::Serialize>(
    node: &mut Node,
    ns: &str,
    name: &str,
    pkg: &str,
    ty: &str,
    qos: QosProfile,
) -> Result<Publisher<M>> {
    let n = Name::new(ns, name).map_err(|e| ros_err(name, e))?;
    let topic = node
        .create_topic(&n, MessageTypeName::new(pkg, ty), &qos)
        .map_err(|e| ros_err(name, e))?;
    node.create_publisher(&topic, Some(qos))
        .map_err(|e| ros_err(name, e))
}

impl Pubs {
    fn new(node: &mut Node, ns: &str) -> Result<Pubs> {
        let ch = |c: &str| format!("{ns}/{c}");
        Ok(Pubs {
            clock: publisher(node, "/", "clock", "rosgraph_msgs", "Clock", best_effort())?,
            joint_states: [
                publisher(
                    node,
                    &ch("a"),
                    "joint_states",
                    "sensor_msgs",
                    "JointState",
                    reliable(10),
                )?,
                publisher(
                    node,
                    &ch("b"),
                    "joint_states",
                    "sensor_msgs",
                    "JointState",
                    reliable(10),
                )?,
            ],
            state: publisher(
                node,
                ns,
                "state",
                "sensor_msgs",
                "MultiDOFJointState",
                reliable(10),
            )?,
            status: publisher(
                node,
                ns,
                "status",
                "duet_msgs",
                "TrackingStatus",
                reliable(10),
            )?,
            diagnostics: publisher(
                node,
                "/",
                "diagnostics",
                "diagnostic_msgs",
                "DiagnosticArray",
                reliable(10),
            )?,
            markers: publisher(
                node,
                ns,
                "markers",
                "visualization_msgs",
                "MarkerArray",
                reliable(10),
            )?,
            tf: publisher(node, "/", "tf", "tf2_msgs", "TFMessage", reliable(100))?,
            robot_description: publisher(
                node,
                ns,
                "robot_description",
                "std_msgs",
                "String",
                transient_local(),
            )?,
        })
    }
}

/// Publishes on ROS and, when recording, writes the same message to the MCAP file.
struct Sink {
    recorder: Option<Recorder>,
    /// Per topic, the time spent in `publish` and the samples DDS refused (counted, never fatal).
    published: std::collections::BTreeMap<String, PublishFigures>,
    /// Time spent in `publish` since the last `take_tick_ms`, ms.
    tick_ms: f64,
    record_errors: u64,
}

impl Sink {
    fn send<M: RosType + Clone>(
        &mut self,
        publisher: &Publisher<M>,
        topic: &str,
        msg: M,
        stamp: Time,
    ) {
        if let Some(rec) = self.recorder.as_mut() {
            let sim_ns = stamp.sec as u64 * 1_000_000_000 + stamp.nanosec as u64;
            if let Err(e) = rec.write(topic, &msg, wall_ns(), sim_ns) {
                self.record_errors += 1;
                if self.record_errors <= 3 {
                    log::error!("recording to {}: {e}", rec.path().display());
                }
            }
        }
        let start = Instant::now();
        let ok = publisher.publish(msg).is_ok();
        let ms = start.elapsed().as_secs_f64() * 1e3;
        self.tick_ms += ms;
        match self.published.get_mut(topic) {
            Some(f) => f.add(ms, ok),
            None => {
                let mut f = PublishFigures::default();
                f.add(ms, ok);
                self.published.insert(topic.to_string(), f);
            }
        }
    }

    /// Time spent in `publish` since the last call, ms.
    fn take_tick_ms(&mut self) -> f64 {
        std::mem::take(&mut self.tick_ms)
    }

    /// Publications over 1 ms and refused ones, over all topics.
    fn slow_and_refused(&self) -> (u64, u64) {
        self.published
            .values()
            .fold((0, 0), |(s, e), f| (s + f.over_1ms, e + f.errors))
    }

    fn recorded(&self) -> Option<u64> {
        self.recorder.as_ref().map(|r| r.counts.values().sum())
    }

    fn start(&mut self, path: &str) -> Result<()> {
        self.stop()?;
        if !path.is_empty() {
            self.recorder = Some(Recorder::create(std::path::Path::new(path))?);
            log::info!("recording the node's topics to {path}");
        }
        Ok(())
    }

    fn stop(&mut self) -> Result<std::collections::BTreeMap<String, u64>> {
        match self.recorder.take() {
            Some(r) => {
                let path = r.path().display().to_string();
                let counts = r.finish()?;
                log::info!("wrote {path}: {} messages", counts.values().sum::<u64>());
                Ok(counts)
            }
            None => Ok(Default::default()),
        }
    }
}

/// Parameters shared between the ROS parameter services (validator, set action) and the control loop.
struct SharedParams {
    current: Mutex<NodeParams>,
    changed: AtomicBool,
    /// What the validator loaded to accept a change of `policy` or `demo_motion`, for the loop to use
    /// instead of reading the same files again.
    validated: Mutex<Validated>,
}

/// The newest controller and demo a parameter change was validated with, by the value that named them.
#[derive(Default)]
struct Validated {
    controller: Option<(String, Agent)>,
    demo: Option<(String, DemoClip)>,
}

impl SharedParams {
    /// The validator's check of a change to `p` from the current parameters: only what changed is
    /// loaded (an unrelated parameter reads nothing from disk), and what loaded is kept for the loop.
    fn validate(&self, p: &NodeParams, sim: &SimConfig) -> std::result::Result<(), String> {
        let current = self.current.lock().unwrap().clone();
        if p.control_rate_hz != current.control_rate_hz {
            let cfg = SimConfig {
                control_hz: p.control_rate_hz,
                ..sim.clone()
            };
            cfg.validate("control_rate_hz")
                .map_err(|e| format!("control_rate_hz {}: {e}", p.control_rate_hz))?;
        }
        if p.policy != current.policy {
            let c = controller(p).map_err(|e| format!("policy `{}`: {e}", p.policy))?;
            rate_matches(p, c.control_hz())?;
            self.validated.lock().unwrap().controller = Some((p.policy.clone(), c));
        } else if p.control_rate_hz != current.control_rate_hz && !p.policy.is_empty() {
            // The running policy's rate, from its run.yaml (the weights are not read again).
            let trained = crate::train_config::policy_control_hz(std::path::Path::new(&p.policy))
                .map_err(|e| format!("policy `{}`: {e}", p.policy))?;
            rate_matches(p, trained)?;
        }
        if p.demo_motion != current.demo_motion {
            let d = demo_clip(p).map_err(|e| format!("demo_motion: {e}"))?;
            self.validated.lock().unwrap().demo = Some((p.demo_motion.clone(), d));
        }
        Ok(())
    }

    /// The controller the validator loaded for `policy`, else loaded now.
    fn take_controller(&self, p: &NodeParams) -> Result<Agent> {
        match self.validated.lock().unwrap().controller.take() {
            Some((name, c)) if name == p.policy => Ok(c),
            _ => controller(p),
        }
    }

    /// The demo the validator loaded for `demo_motion`, else loaded now.
    fn take_demo(&self, p: &NodeParams) -> Result<DemoClip> {
        match self.validated.lock().unwrap().demo.take() {
            Some((name, d)) if name == p.demo_motion => Ok(d),
            _ => demo_clip(p),
        }
    }
}

/// What the start-up parameters name, loaded: the simulation must accept the control rate, and the
/// policy and demo must load. Else the parameter at fault and why.
fn load_named(
    p: &NodeParams,
    sim: &SimConfig,
) -> std::result::Result<(Agent, DemoClip), (&'static str, String)> {
    let cfg = SimConfig {
        control_hz: p.control_rate_hz,
        ..sim.clone()
    };
    cfg.validate("control_rate_hz").map_err(|e| {
        (
            "control_rate_hz",
            format!("control_rate_hz {}: {e}", p.control_rate_hz),
        )
    })?;
    let c = controller(p).map_err(|e| ("policy", format!("policy `{}`: {e}", p.policy)))?;
    rate_matches(p, c.control_hz()).map_err(|msg| ("control_rate_hz", msg))?;
    let d = demo_clip(p).map_err(|e| ("demo_motion", format!("demo_motion: {e}")))?;
    Ok((c, d))
}

/// A policy runs at the control rate it was trained at: each observation and action spans one
/// control step, and at another rate it acts on states it never saw.
fn rate_matches(p: &NodeParams, trained_hz: Option<f64>) -> std::result::Result<(), String> {
    match trained_hz {
        Some(hz) if hz != p.control_rate_hz => Err(format!(
            "control_rate_hz {}: policy `{}` was trained at {hz} Hz (its run.yaml); set control_rate_hz to {hz} or name a policy trained at {}",
            p.control_rate_hz, p.policy, p.control_rate_hz
        )),
        _ => Ok(()),
    }
}

/// The controller the parameters name: the policy directory, or the reference pose when it is empty.
fn controller(p: &NodeParams) -> Result<Agent> {
    if p.policy.is_empty() {
        return Ok(Agent::reference_pose());
    }
    let h = Humanoid::default_description();
    crate::train_config::load_agent(std::path::Path::new(&p.policy), &h)
}

/// The demo the parameters name: the embedded hand-shake when `demo_motion` is empty.
fn demo_clip(p: &NodeParams) -> Result<DemoClip> {
    if p.demo_motion.is_empty() {
        Ok(DemoClip::embedded())
    } else {
        DemoClip::load(std::path::Path::new(&p.demo_motion))
    }
}

/// Runs the node until `stop` is set (or `duration_s` of simulated time passed).
///
/// Set-up (DDS, publishers, services, the reader task), then the control loop: inputs (parameter changes,
/// services, the frame to track) -> one step -> its publications -> the pacer (realtime) or the wait for
/// the next frame (lockstep).
pub fn run(opts: RunOptions, stop: Arc<AtomicBool>) -> Result<RunSummary> {
    let (start_controller, demo) =
        load_named(&opts.params, &opts.sim).map_err(|(field, msg)| Error::Invalid {
            file: "parameters".into(),
            field: field.into(),
            msg,
        })?;
    // Real-time priority first, so the DDS, tokio and reader threads created below inherit it: the
    // latency from a reference frame to the state that used it runs through them. The control loop
    // itself drops back to SCHED_OTHER whenever realtime_factor is 0.
    let mut realtime_on = false;
    if let Some(p) = opts.rt_priority {
        match set_realtime(Some(p)) {
            Ok(()) => realtime_on = true,
            Err(e) => log::warn!("--rt-priority {p}: {e}; running without real-time priority"),
        }
    }
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .thread_name("duet-ros")
        .build()
        .map_err(|e| Error::Ros(format!("tokio runtime: {e}")))?;

    // DDS participant on the requested domain (ros2-client's Context::new would always use 0).
    let mut dpb = DomainParticipantBuilder::new(opts.domain_id);
    if opts.localhost_only {
        dpb = dpb.with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)]);
    }
    let participant = dpb.build().map_err(|e| ros_err("DDS participant", e))?;
    let context =
        Context::from_domain_participant(participant).map_err(|e| ros_err("context", e))?;

    let shared = Arc::new(SharedParams {
        current: Mutex::new(opts.params.clone()),
        changed: AtomicBool::new(false),
        validated: Mutex::default(),
    });
    let mut node_options = NodeOptions::new()
        .enable_rosout(true)
        .start_parameter_services(true);
    for (name, value) in opts.params.to_ros() {
        node_options = node_options.declare_parameter(name, value);
    }
    let (vshared, vsim) = (shared.clone(), opts.sim.clone());
    let ashared = shared.clone();
    node_options = node_options
        .parameter_validator(Box::new(move |name: &str, value: &ParameterValue| {
            let p = vshared.current.lock().unwrap().with_change(name, value)?;
            vshared.validate(&p, &vsim)
        }))
        .parameter_set_action(Box::new(move |name: &str, value: &ParameterValue| {
            let mut cur = ashared.current.lock().unwrap();
            let p = cur.with_change(name, value)?;
            if *cur != p {
                *cur = p;
                ashared.changed.store(true, Ordering::Release);
            }
            Ok(())
        }));
    let ns = opts.namespace.trim_end_matches('/').to_string();
    let ns = if ns.is_empty() { "/".to_string() } else { ns };
    let mut node = context
        .new_node(
            NodeName::new(&ns, NODE_NAME).map_err(|e| ros_err("node name", e))?,
            node_options,
        )
        .map_err(|e| ros_err("node", e))?;

    let pubs = Pubs::new(&mut node, &ns)?;
    let service_qos = reliable(10);
    let reset_srv: Server<TriggerRequest, TriggerResponse> = node
        .create_server(
            ServiceMapping::Enhanced,
            &Name::new(&ns, "reset").map_err(|e| ros_err("reset", e))?,
            &ServiceTypeName::new("std_srvs", "Trigger"),
            service_qos.clone(),
            service_qos.clone(),
        )
        .map_err(|e| ros_err("reset service", e))?;
    let throw_srv: Server<ThrowRequest, ThrowResponse> = node
        .create_server(
            ServiceMapping::Enhanced,
            &Name::new(&ns, "throw").map_err(|e| ros_err("throw", e))?,
            &ServiceTypeName::new("duet_msgs", "Throw"),
            service_qos.clone(),
            service_qos,
        )
        .map_err(|e| ros_err("throw service", e))?;
    // Reliable like docs/design.md section 8, but a deep reader history (docs/design.md departure 8): history depth is not
    // part of QoS matching, and a burst (a 1 kHz flood, or a reader task woken late on an idle VM)
    // then waits in the cache instead of overwriting frames the publisher sent reliably.
    let ref_qos = reliable(REFERENCE_HISTORY);
    let ref_topic = node
        .create_topic(
            &Name::new(&ns, "reference").map_err(|e| ros_err("reference", e))?,
            MessageTypeName::new("sensor_msgs", "MultiDOFJointState"),
            &ref_qos,
        )
        .map_err(|e| ros_err("reference topic", e))?;
    let ref_sub = node
        .create_subscription::<MultiDOFJointState>(&ref_topic, Some(ref_qos))
        .map_err(|e| ros_err("reference subscription", e))?;

    let humanoid = Humanoid::default_description();
    let sim_cfg = SimConfig {
        control_hz: opts.params.control_rate_hz,
        ..opts.sim.clone()
    };
    let tracker = Tracker::new(&humanoid, &sim_cfg, start_controller);
    let buffer = Arc::new(Mutex::new(ReferenceBuffer::new(demo.frame_at(0.0))));
    let (frames_tx, mut frames_rx) = tokio::sync::mpsc::channel(REFERENCE_HISTORY);
    let queue = LockstepQueue {
        on: Arc::new(AtomicBool::new(false)),
        frames: frames_tx,
    };
    let offer_ms = Arc::new(Mutex::new(DurationHistogram::default()));

    let spinner = node.spinner().map_err(|e| ros_err("spinner", e))?;
    rt.spawn(async move {
        if let Err(e) = spinner.spin().await {
            log::error!("ROS spinner stopped: {e:?}");
        }
    });
    rt.spawn(read_references(
        ref_sub,
        buffer.clone(),
        queue.clone(),
        offer_ms.clone(),
    ));
    let sig_stop = stop.clone();
    rt.spawn(async move {
        let mut term = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()).ok();
        tokio::select! {
            _ = tokio::signal::ctrl_c() => {},
            _ = async { match term.as_mut() { Some(t) => { t.recv().await; }, None => std::future::pending().await } } => {},
        }
        sig_stop.store(true, Ordering::Release);
    });

    let topics = Topics::new(&ns);
    let mut sink = Sink {
        recorder: None,
        published: Default::default(),
        tick_ms: 0.0,
        record_errors: 0,
    };
    sink.start(&opts.params.record)?;
    if let Some(urdf) = &opts.robot_description {
        sink.send(
            &pubs.robot_description,
            &topics.robot_description,
            StringMsg { data: urdf.clone() },
            Time::default(),
        );
    } else {
        log::warn!("no URDF available: /duet/robot_description is not published");
    }
    sink.take_tick_ms(); // the URDF is no step's publication
                         // stdout may be a closed pipe (a parent that stopped reading): never fail the node over it.
    let mut out = std::io::stdout();
    let _ = writeln!(
        out,
        "duet-node: domain {} namespace {ns}; tracking \"{}\" with {}; topics {ns}/{{reference,state,status,a/joint_states,b/joint_states,markers,robot_description}}, /tf, /clock, /diagnostics; services {ns}/reset, {ns}/throw",
        opts.domain_id, demo.label, tracker.controller_name()
    );

    let mut cl = ControlLoop::new(
        opts.params.clone(),
        sim_cfg,
        tracker,
        demo,
        sink,
        pubs,
        topics,
        out,
        opts.status_line,
    );
    if cl.params.stepping == Stepping::Lockstep {
        cl.enter_lockstep(&queue, &mut frames_rx);
    }
    let run_start = Instant::now();
    while !stop.load(Ordering::Acquire) {
        let want_realtime = opts.rt_priority.is_some()
            && cl.params.realtime_factor > 0.0
            && cl.params.stepping == Stepping::Realtime;
        if want_realtime != realtime_on {
            match set_realtime(if want_realtime {
                opts.rt_priority
            } else {
                None
            }) {
                Ok(()) => log::info!(
                    "control loop scheduling: {}",
                    if want_realtime {
                        "SCHED_FIFO"
                    } else {
                        "SCHED_OTHER"
                    }
                ),
                Err(e) => log::warn!(
                    "control loop scheduling unchanged ({e}); running without real-time priority"
                ),
            }
            realtime_on = want_realtime;
        }
        if opts.duration_s.is_some_and(|d| cl.sim_time() >= d - 1e-9) {
            break;
        }
        // Parameter changes take effect at the next step.
        if shared.changed.swap(false, Ordering::AcqRel) {
            let new = shared.current.lock().unwrap().clone();
            cl.apply_parameters(new, &shared, &buffer, &queue, &mut frames_rx);
        }
        match cl.params.stepping {
            Stepping::Realtime => {
                let input = cl.realtime_input(&buffer.lock().unwrap());
                cl.serve_requests(&reset_srv, &throw_srv, Some(&input), &buffer);
                let input = cl.demo_loop(input);
                cl.step_and_publish(&input);
                cl.publish_window(&buffer, input.source);
                cl.pace();
            }
            Stepping::Lockstep => {
                cl.serve_requests(&reset_srv, &throw_srv, None, &buffer);
                // A short wait so services, parameters and the stop flag are looked at between frames.
                let frame = rt.block_on(async {
                    tokio::time::timeout(Duration::from_millis(20), frames_rx.recv())
                        .await
                        .ok()
                        .flatten()
                });
                if let Some(frame) = frame {
                    let input = cl.lockstep_input(frame);
                    cl.step_and_publish(&input);
                }
                cl.publish_window(&buffer, Source::Lockstep);
            }
        }
    }

    let recorded = cl.sink.stop()?;
    let wall_s = run_start.elapsed().as_secs_f64();
    let sim_time_s = cl.sim_time();
    let b = buffer.lock().unwrap();
    let reference_offer_p99_ms = offer_ms.lock().unwrap().quantile(0.99);
    let summary = RunSummary {
        ticks: cl.ticks,
        sim_time_s,
        wall_s,
        realtime_factor: sim_time_s / wall_s,
        control_rate_hz: cl.ticks as f64 / wall_s,
        tick_jitter_p99_ms: cl.run_jitter_ms.quantile(0.99),
        step_p50_ms: cl.step_ms.quantile(0.5),
        step_p99_ms: cl.step_ms.quantile(0.99),
        reference_offer_p99_ms,
        node_latency_p99_ms: reference_offer_p99_ms + cl.step_ms.quantile(0.99),
        publish_tick_p50_ms: cl.publish_tick_ms.quantile(0.5),
        publish_tick_p99_ms: cl.publish_tick_ms.quantile(0.99),
        publish_tick_max_ms: cl.publish_tick_ms.max(),
        publish: cl.sink.published.clone(),
        overruns: cl.overruns,
        reference_accepted: b.accepted,
        reference_rejected: b.rejected_total(),
        fall_resets: cl.tracker.fall_resets,
        demo_loop_restarts: cl.figures.loop_restarts,
        recorded,
    };
    drop(b);
    rt.shutdown_timeout(Duration::from_millis(200));
    Ok(summary)
}

/// What one control step tracks and how it is stamped.
/// Where a step's reference frame comes from (`/duet/status` `reference_source`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Source {
    /// The live `/duet/reference` stream.
    Stream,
    /// The last streamed frame, held after the stream went quiet (`on_reference_loss: hold`).
    Hold,
    /// The looping demo clip (`on_reference_loss: demo`, or `hold` before anything was streamed).
    Demo,
    /// No tracking: zero gains (`on_reference_loss: limp`).
    Limp,
    /// One step per streamed frame (`stepping: lockstep`).
    Lockstep,
}

impl Source {
    fn name(self) -> &'static str {
        match self {
            Source::Stream => "stream",
            Source::Hold => "hold",
            Source::Demo => "demo",
            Source::Limp => "limp",
            Source::Lockstep => "lockstep",
        }
    }
}

struct StepInput {
    source: Source,
    target: [Pose3d; 2],
    /// The demo's goals for `target`, from its clip as evaluation makes them (None: a stream's poses).
    clip_goals: Option<Goals>,
    /// header.stamp of the frame tracked (zero for the demo and limp).
    ref_stamp: Time,
    /// Seconds since the last accepted frame arrived; -1 if none ever did.
    age: f64,
    /// Stamp of the step's publications: the frame's own in lockstep, simulated time otherwise.
    publish_stamp: Option<Time>,
    /// When the frame was picked (realtime) or taken from the queue (lockstep): `step_ms` runs from here
    /// to the step's `/duet/state`.
    picked_at: Instant,
}

/// One accepted `/duet/reference` frame for lockstep: the reference pose it left behind (frames may name
/// any subset of joints, so the whole merged pose travels) and its stamp.
#[derive(Debug)]
struct LockstepFrame {
    pose: [Pose3d; 2],
    stamp: Time,
}

/// The reader's side of lockstep: while `on`, every accepted frame is also queued, in order. The queue is
/// bounded: a full queue holds the reader back, so DDS flow control slows the client instead of frames
/// being dropped.
#[derive(Clone)]
struct LockstepQueue {
    on: Arc<AtomicBool>,
    frames: tokio::sync::mpsc::Sender<LockstepFrame>,
}

/// Deadlines on simulated time: deadline k = start + k * period / realtime_factor. A step that starts late
/// is counted (jitter, overruns) and the loop catches up, so simulated time keeps pace with the wall clock;
/// only when it falls more than a second behind does it give up and re-base.
struct Pacer {
    start: Instant,
    ticks: u64,
}

impl Pacer {
    fn rebase(&mut self) {
        self.start = Instant::now();
        self.ticks = 0;
    }

    /// Sleeps until the next deadline; returns how late the step starts, ms.
    fn wait(&mut self, wall_period: f64) -> f64 {
        self.ticks += 1;
        let deadline = self.start + Duration::from_secs_f64(self.ticks as f64 * wall_period);
        let now = Instant::now();
        let late_ms = if deadline > now {
            std::thread::sleep(deadline - now);
            Instant::now()
                .saturating_duration_since(deadline)
                .as_secs_f64()
                * 1e3
        } else {
            (now - deadline).as_secs_f64() * 1e3
        };
        if late_ms > 1000.0 {
            self.rebase();
        }
        late_ms
    }
}

/// The control loop's state between steps: the simulation, what it tracks, and the figures it reports.
struct ControlLoop {
    params: NodeParams,
    sim_cfg: SimConfig,
    tracker: Tracker,
    demo: DemoClip,
    sink: Sink,
    pubs: Pubs,
    topics: Topics,
    outputs: Outputs,
    out: std::io::Stdout,
    status_line: bool,
    figures: LoopFigures,
    /// Simulated time of worlds replaced (a control-rate change, lockstep's fresh worlds).
    sim_offset: f64,
    demo_time: f64,
    /// The demo frame the last step aimed at: a smaller one next means the loop started over.
    last_demo_index: Option<usize>,
    last_source: Option<Source>,
    /// Lockstep: false until a frame has placed both characters in a fresh world.
    placed: bool,
    /// The last step's figures and publication stamp (what `/diagnostics` reports between steps).
    reports: [CharacterReport; 2],
    stamp: Time,
    ticks: u64,
    overruns: u64,
    run_jitter_ms: DurationHistogram,
    step_ms: DurationHistogram,
    publish_tick_ms: DurationHistogram,
    pacer: Pacer,
    window_start: Instant,
    window_sim: f64,
    window_ticks: u64,
    window_publish_max_ms: f64,
    window_jitter_ms: Vec<f64>,
}

impl ControlLoop {
    #[allow(clippy::too_many_arguments)]
    fn new(
        params: NodeParams,
        sim_cfg: SimConfig,
        mut tracker: Tracker,
        demo: DemoClip,
        sink: Sink,
        pubs: Pubs,
        topics: Topics,
        out: std::io::Stdout,
        status_line: bool,
    ) -> ControlLoop {
        // The node starts on the demo (nothing streamed yet), moving as it does.
        tracker.start_on_clip(&demo.goals_at(0.0), &demo.frame_at(0.0));
        let figures = LoopFigures {
            controller: tracker.controller_name().to_string(),
            ..Default::default()
        };
        let now = Instant::now();
        ControlLoop {
            params,
            sim_cfg,
            tracker,
            demo,
            sink,
            pubs,
            topics,
            outputs: Outputs::new(),
            out,
            status_line,
            figures,
            sim_offset: 0.0,
            demo_time: 0.0,
            last_demo_index: None,
            last_source: None,
            placed: true,
            reports: Default::default(),
            stamp: Time::default(),
            ticks: 0,
            overruns: 0,
            run_jitter_ms: DurationHistogram::default(),
            step_ms: DurationHistogram::default(),
            publish_tick_ms: DurationHistogram::default(),
            pacer: Pacer {
                start: now,
                ticks: 0,
            },
            window_start: now,
            window_sim: 0.0,
            window_ticks: 0,
            window_publish_max_ms: 0.0,
            window_jitter_ms: Vec::new(),
        }
    }

    fn sim_time(&self) -> f64 {
        self.sim_offset + self.tracker.world().time()
    }

    /// A fresh world (simulated time carries on), for a new control rate or a lockstep start.
    fn fresh_world(&mut self) {
        self.sim_offset += self.tracker.world().time();
        self.tracker.rebuild(&self.sim_cfg);
    }

    /// Lockstep starts from a fresh world that the next frame places both characters on, so the same
    /// frames give the same states whatever ran before. Frames queued earlier belong to no step.
    fn enter_lockstep(
        &mut self,
        queue: &LockstepQueue,
        frames: &mut tokio::sync::mpsc::Receiver<LockstepFrame>,
    ) {
        while frames.try_recv().is_ok() {}
        queue.on.store(true, Ordering::Release);
        self.fresh_world();
        self.placed = false;
    }

    fn leave_lockstep(
        &mut self,
        queue: &LockstepQueue,
        frames: &mut tokio::sync::mpsc::Receiver<LockstepFrame>,
    ) {
        queue.on.store(false, Ordering::Release);
        while frames.try_recv().is_ok() {}
        self.placed = true;
    }

    fn apply_parameters(
        &mut self,
        new: NodeParams,
        shared: &SharedParams,
        buffer: &Mutex<ReferenceBuffer>,
        queue: &LockstepQueue,
        frames: &mut tokio::sync::mpsc::Receiver<LockstepFrame>,
    ) {
        if new.control_rate_hz != self.params.control_rate_hz {
            self.sim_cfg.control_hz = new.control_rate_hz;
            self.fresh_world();
            self.tracker.reset(&buffer.lock().unwrap().pose);
        }
        if new.policy != self.params.policy {
            match shared.take_controller(&new) {
                Ok(c) => {
                    self.tracker.set_agent(c);
                    log::info!("controller now {}", self.tracker.controller_name());
                    self.figures.controller = self.tracker.controller_name().to_string();
                }
                Err(e) => log::error!("parameter policy: {e}"),
            }
        }
        if new.demo_motion != self.params.demo_motion {
            match shared.take_demo(&new) {
                Ok(d) => {
                    log::info!("demo now {} ({:.1} s)", d.label, d.duration_s());
                    self.demo = d;
                    self.demo_time = 0.0;
                }
                Err(e) => log::error!("parameter demo_motion: {e}"),
            }
        }
        if new.record != self.params.record {
            if let Err(e) = self.sink.start(&new.record) {
                log::error!("parameter record: {e}");
            }
        }
        if new.stepping != self.params.stepping {
            match new.stepping {
                Stepping::Lockstep => self.enter_lockstep(queue, frames),
                Stepping::Realtime => self.leave_lockstep(queue, frames),
            }
            log::info!("stepping now {}", new.stepping.as_str());
        }
        if new.realtime_factor != self.params.realtime_factor
            || new.control_rate_hz != self.params.control_rate_hz
            || new.stepping != self.params.stepping
        {
            self.pacer.rebase();
        }
        log::info!("parameters now {new:?}");
        self.params = new;
    }

    /// Realtime: the frame to track now, from the stream or `on_reference_loss`.
    fn realtime_input(&mut self, buffer: &ReferenceBuffer) -> StepInput {
        let picked_at = Instant::now();
        let (source, mut target, ref_stamp, age) =
            choose_reference(buffer, &self.params, &self.demo, self.demo_time, picked_at);
        if self.last_source != Some(source) {
            log::info!("reference source: {}", source.name());
            if source == Source::Demo {
                self.demo_time = 0.0;
                target = self.demo.frame_at(1.0 / self.params.control_rate_hz);
            }
            self.last_source = Some(source);
        }
        // The step aims one period ahead on the demo, as in training.
        let clip_goals = (source == Source::Demo).then(|| {
            self.demo
                .goals_at(self.demo_time + 1.0 / self.params.control_rate_hz)
        });
        StepInput {
            source,
            target,
            clip_goals,
            ref_stamp,
            age,
            publish_stamp: None,
            picked_at,
        }
    }

    /// Lockstep: the frame is the target, and the first one after a fresh world places the characters.
    fn lockstep_input(&mut self, frame: LockstepFrame) -> StepInput {
        let picked_at = Instant::now();
        if !self.placed {
            self.tracker.reset(&frame.pose);
            self.placed = true;
        }
        if self.last_source != Some(Source::Lockstep) {
            log::info!("reference source: lockstep");
            self.last_source = Some(Source::Lockstep);
        }
        StepInput {
            source: Source::Lockstep,
            target: frame.pose,
            clip_goals: None,
            ref_stamp: frame.stamp,
            age: 0.0,
            publish_stamp: Some(frame.stamp),
            picked_at,
        }
    }

    /// Reset and throw requests, applied before the next step. In realtime a reset teleports both
    /// characters onto `input`'s frame; in lockstep it starts a fresh world for the next frame.
    fn serve_requests(
        &mut self,
        reset_srv: &Server<TriggerRequest, TriggerResponse>,
        throw_srv: &Server<ThrowRequest, ThrowResponse>,
        input: Option<&StepInput>,
        buffer: &Mutex<ReferenceBuffer>,
    ) {
        while let Ok(Some((id, _))) = reset_srv.receive_request() {
            let message = match input {
                Some(input) => {
                    self.tracker.reset(&input.target);
                    buffer.lock().unwrap().forget_stamp();
                    // The simulated time says which /duet/state is the first after the reset (stamped later).
                    format!(
                        "reset both characters to the {} frame at simulated time {:.6} s",
                        input.source.name(),
                        self.sim_time()
                    )
                }
                None => {
                    self.fresh_world();
                    self.placed = false;
                    buffer.lock().unwrap().forget_stamp();
                    "lockstep: a fresh world; the next reference frame places both characters"
                        .to_string()
                }
            };
            if reset_srv
                .send_response(
                    id,
                    TriggerResponse {
                        success: true,
                        message,
                    },
                )
                .is_err()
            {
                log::warn!("could not answer a reset request");
            }
        }
        while let Ok(Some((id, req))) = throw_srv.receive_request() {
            let resp = match throw_request(&req) {
                Ok((c, body)) => {
                    let object = self.tracker.throw(req.mass, req.speed, c, body);
                    ThrowResponse {
                        success: true,
                        message: format!(
                            "threw {} kg at {} m/s at {}/{}",
                            req.mass, req.speed, req.character, req.body
                        ),
                        object_id: object as i32,
                    }
                }
                Err(message) => ThrowResponse {
                    success: false,
                    message,
                    object_id: -1,
                },
            };
            if throw_srv.send_response(id, resp).is_err() {
                log::warn!("could not answer a throw request");
            }
        }
    }

    /// The demo's loop jumps from its last frame back to its first: the characters restart on the first
    /// frame moving as the clip does, and this step aims at the second (a reset of its own, as an
    /// evaluation starts a clip; the jump would otherwise read as a fall).
    fn demo_loop(&mut self, mut input: StepInput) -> StepInput {
        let period = 1.0 / self.params.control_rate_hz;
        let mut demo_index =
            (input.source == Source::Demo).then(|| self.demo.index_at(self.demo_time + period));
        if let (Some(now), Some(before)) = (demo_index, self.last_demo_index) {
            if now < before {
                self.demo_time = 0.0;
                self.tracker
                    .start_on_clip(&self.demo.goals_at(0.0), &self.demo.frame_at(0.0));
                input.target = self.demo.frame_at(period);
                input.clip_goals = Some(self.demo.goals_at(period));
                demo_index = Some(self.demo.index_at(period));
                self.figures.loop_restarts += 1;
            }
        }
        self.last_demo_index = demo_index;
        input
    }

    /// One control step towards `input.target` and its publications.
    fn step_and_publish(&mut self, input: &StepInput) {
        let drive = if input.source == Source::Limp {
            Drive::Limp
        } else {
            Drive::Track
        };
        self.reports = self
            .tracker
            .step(&input.target, input.clip_goals.as_ref(), drive);
        self.ticks += 1;
        if input.source == Source::Demo {
            self.demo_time += 1.0 / self.params.control_rate_hz;
        }
        let stamp = input
            .publish_stamp
            .unwrap_or_else(|| Time::from_secs(self.sim_time()));
        self.stamp = stamp;
        self.figures.fall_resets = self.tracker.fall_resets;
        self.figures.nonfinite_resets = self.tracker.nonfinite_resets;
        self.figures.reference_source = input.source.name().to_string();

        let (sink, pubs, topics, outputs) =
            (&mut self.sink, &self.pubs, &self.topics, &self.outputs);
        let world = self.tracker.world();
        // The state first after the clock: it is what a tracking client waits on.
        sink.send(&pubs.clock, "/clock", Clock { clock: stamp }, stamp);
        sink.send(
            &pubs.state,
            &topics.state,
            outputs.state(stamp, world),
            stamp,
        );
        self.step_ms
            .add(input.picked_at.elapsed().as_secs_f64() * 1e3);
        for c in Character::ALL {
            sink.send(
                &pubs.joint_states[c.index()],
                &topics.joint_states[c.index()],
                outputs.joint_state(stamp, world.state(c)),
                stamp,
            );
        }
        let status = TrackingStatus {
            header: Header {
                stamp,
                frame_id: "world".into(),
            },
            reference_source: input.source.name().into(),
            reference_stamp: input.ref_stamp,
            reference_age_s: input.age,
            controller: self.tracker.controller_name().into(),
            realtime_factor: self.figures.realtime_factor,
            characters: Character::ALL
                .iter()
                .zip(&self.reports)
                .map(|(c, r)| CharacterStatus {
                    name: c.name().into(),
                    mpjpe_mm: r.mpjpe_mm,
                    tracking_reward: r.tracking_reward,
                    expert_predicted_reward: r.routing.expert_predicted_reward.clone(),
                    routed_expert: r.routing.expert_or_minus_one(),
                    partner_contact_impulse: r.partner_contact_impulse,
                    object_contact_impulse: r.object_contact_impulse,
                    fallen: r.fallen,
                })
                .collect(),
        };
        sink.send(&pubs.status, &topics.status, status, stamp);
        sink.send(&pubs.tf, "/tf", outputs.tf(stamp, world), stamp);
        sink.send(
            &pubs.markers,
            &topics.markers,
            outputs.markers(stamp, world, &input.target),
            stamp,
        );
        let tick_publish_ms = sink.take_tick_ms();
        self.publish_tick_ms.add(tick_publish_ms);
        self.window_publish_max_ms = self.window_publish_max_ms.max(tick_publish_ms);
    }

    /// Once a wall second: figures, /diagnostics and the status line.
    fn publish_window(&mut self, buffer: &Mutex<ReferenceBuffer>, source: Source) {
        let wall = self.window_start.elapsed().as_secs_f64();
        if wall < 1.0 {
            return;
        }
        let sim_time = self.sim_time();
        let f = &mut self.figures;
        f.sim_time_s = sim_time;
        f.ticks = self.ticks;
        f.rate_hz = (self.ticks - self.window_ticks) as f64 / wall;
        f.realtime_factor = (sim_time - self.window_sim) / wall;
        f.jitter_p99_ms = quantile(&self.window_jitter_ms, 0.99);
        f.jitter_max_ms = self.window_jitter_ms.iter().cloned().fold(0.0, f64::max);
        f.overruns = self.overruns;
        f.publish_tick_max_ms = std::mem::take(&mut self.window_publish_max_ms);
        (f.publish_over_1ms, f.publish_errors) = self.sink.slow_and_refused();
        self.window_jitter_ms.clear();
        (self.window_start, self.window_sim, self.window_ticks) =
            (Instant::now(), sim_time, self.ticks);
        let (reference, age) = {
            let b = buffer.lock().unwrap();
            (b.clone(), b.age_s(Instant::now()))
        };
        let d = diagnostics(&DiagnosticsInput {
            stamp: self.stamp,
            reference: &reference,
            reference_age_s: age,
            loop_figures: &self.figures,
            characters: &self.reports,
            recorded: self.sink.recorded(),
        });
        self.sink
            .send(&self.pubs.diagnostics, "/diagnostics", d, self.stamp);
        if self.status_line {
            let r = &self.reports;
            let _ = writeln!(
                self.out,
                "t {:8.2} s  rtf {:5.2}  {:5.1} Hz  [{}]  a: {:7.1} mm imp {:6.2}  b: {:7.1} mm imp {:6.2}  expert {}/{}  rejected {}",
                sim_time, self.figures.realtime_factor, self.figures.rate_hz, source.name(), r[0].mpjpe_mm,
                r[0].partner_contact_impulse, r[1].mpjpe_mm, r[1].partner_contact_impulse,
                r[0].routing.expert_or_minus_one(), r[1].routing.expert_or_minus_one(), reference.rejected_total()
            );
        }
    }

    /// Realtime: waits for the next deadline (or, at realtime_factor 0, only lets the other threads in).
    fn pace(&mut self) {
        if self.params.realtime_factor > 0.0 {
            let wall_period = 1.0 / self.params.control_rate_hz / self.params.realtime_factor;
            let late_ms = self.pacer.wait(wall_period);
            self.window_jitter_ms.push(late_ms);
            self.run_jitter_ms.add(late_ms);
            if late_ms > wall_period * 1e3 {
                self.overruns += 1;
            }
        } else {
            // As fast as possible, but let the reader and the DDS threads in.
            std::thread::yield_now();
        }
    }
}

/// Which frame a step tracks: the stream while it is live, else what `on_reference_loss` says (`hold`
/// falls back to the demo when nothing was ever streamed). Returns (source, frame, reference stamp, age).
fn choose_reference(
    b: &ReferenceBuffer,
    params: &NodeParams,
    demo: &DemoClip,
    demo_time: f64,
    now: Instant,
) -> (Source, [crate::sim::Pose3d; 2], Time, f64) {
    let age = b.age_s(now);
    if b.is_live(now, params.reference_timeout_s) {
        return (Source::Stream, b.pose.clone(), b.last_stamp_raw, age);
    }
    match params.on_reference_loss {
        OnReferenceLoss::Hold if b.accepted > 0 => {
            (Source::Hold, b.pose.clone(), b.last_stamp_raw, age)
        }
        OnReferenceLoss::Limp => (Source::Limp, b.pose.clone(), Time::default(), age),
        // The step aims at the frame one period ahead, as in training (a live stream has no look-ahead).
        _ => (
            Source::Demo,
            demo.frame_at(demo_time + 1.0 / params.control_rate_hz),
            Time::default(),
            age,
        ),
    }
}

/// Validates a throw request; names the field that is wrong.
fn throw_request(req: &ThrowRequest) -> std::result::Result<(Character, BodyId), String> {
    if !(req.mass > 0.0 && req.mass <= 1000.0) {
        return Err(format!("mass: expected 0 < kg <= 1000, got {}", req.mass));
    }
    if !(req.speed > 0.0 && req.speed <= 100.0) {
        return Err(format!("speed: expected 0 < m/s <= 100, got {}", req.speed));
    }
    let c = Character::from_name(&req.character).ok_or_else(|| {
        format!(
            "character: expected \"a\" or \"b\", got \"{}\"",
            req.character
        )
    })?;
    let body = BodyId::from_name(&req.body).ok_or_else(|| {
        format!(
            "body: expected a canonical body name such as \"Chest\", got \"{}\"",
            req.body
        )
    })?;
    Ok((c, body))
}

/// The `/duet/reference` reader: validates each message as it arrives; logs rejections sparingly. In
/// lockstep it also queues every accepted frame, waiting while the queue is full.
async fn read_references(
    sub: ros2_client::Subscription<MultiDOFJointState>,
    buffer: Arc<Mutex<ReferenceBuffer>>,
    queue: LockstepQueue,
    offer_ms: Arc<Mutex<DurationHistogram>>,
) {
    let mut stream = Box::pin(sub.async_stream());
    let mut logged: u64 = 0;
    while let Some(item) = stream.next().await {
        match item {
            Ok((msg, _info)) => {
                let taken = Instant::now();
                let (rejection, frame) = {
                    let mut b = buffer.lock().unwrap();
                    let rejection = b.offer(&msg, Instant::now());
                    let frame =
                        (rejection.is_none() && queue.on.load(Ordering::Acquire)).then(|| {
                            LockstepFrame {
                                pose: b.pose.clone(),
                                stamp: b.last_stamp_raw,
                            }
                        });
                    (rejection, frame)
                };
                offer_ms
                    .lock()
                    .unwrap()
                    .add(taken.elapsed().as_secs_f64() * 1e3);
                if let Some(frame) = frame {
                    // Waits while the queue is full (not counted above); closed only when the node stops.
                    let _ = queue.frames.send(frame).await;
                }
                if let Some(r) = rejection {
                    logged += 1;
                    if logged <= 20 || logged.is_power_of_two() {
                        log::warn!(
                            "/duet/reference rejected ({}): {} [{} rejected so far]",
                            r.reason.key(),
                            r.detail,
                            logged
                        );
                    }
                }
            }
            Err(e) => log::warn!("/duet/reference: {e:?}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn throw_requests_name_the_wrong_field() {
        let ok = ThrowRequest {
            mass: 3.0,
            speed: 5.0,
            character: "b".into(),
            body: "Chest".into(),
        };
        assert_eq!(throw_request(&ok).unwrap().0, Character::B);
        for (req, field) in [
            (
                ThrowRequest {
                    mass: f64::NAN,
                    ..ok.clone()
                },
                "mass",
            ),
            (
                ThrowRequest {
                    speed: 0.0,
                    ..ok.clone()
                },
                "speed",
            ),
            (
                ThrowRequest {
                    character: "c".into(),
                    ..ok.clone()
                },
                "character",
            ),
            (
                ThrowRequest {
                    body: "Tail".into(),
                    ..ok.clone()
                },
                "body",
            ),
        ] {
            assert!(throw_request(&req).unwrap_err().starts_with(field));
        }
    }

    #[test]
    fn reference_source_follows_the_stream_and_on_reference_loss() {
        use super::super::msgs::{Header, Transform};
        let demo = DemoClip::embedded();
        let mut b = ReferenceBuffer::new(demo.frame_at(0.0));
        let t0 = Instant::now();
        let mut p = NodeParams::default();
        assert_eq!(choose_reference(&b, &p, &demo, 1.0, t0).0, Source::Demo);
        // The demo step aims one control period ahead, as training does.
        assert_eq!(
            choose_reference(&b, &p, &demo, 1.0, t0).1,
            demo.frame_at(1.0 + 1.0 / p.control_rate_hz)
        );
        assert_ne!(
            demo.frame_at(1.0 + 1.0 / p.control_rate_hz),
            demo.frame_at(1.0)
        );
        p.on_reference_loss = OnReferenceLoss::Hold;
        assert_eq!(
            choose_reference(&b, &p, &demo, 0.0, t0).0,
            Source::Demo,
            "hold with nothing ever streamed"
        );
        let msg = MultiDOFJointState {
            header: Header {
                stamp: Time { sec: 5, nanosec: 0 },
                frame_id: String::new(),
            },
            joint_names: vec!["a/Pelvis".into()],
            transforms: vec![Transform {
                translation: Vector3 {
                    x: 0.0,
                    y: 2.0,
                    z: 0.9,
                },
                ..Default::default()
            }],
            ..Default::default()
        };
        assert!(b.offer(&msg, t0).is_none());
        let live = choose_reference(&b, &p, &demo, 0.0, t0 + Duration::from_millis(100));
        assert_eq!(
            (live.0, live.2),
            (Source::Stream, Time { sec: 5, nanosec: 0 })
        );
        let later = t0 + Duration::from_secs(1);
        let held = choose_reference(&b, &p, &demo, 0.0, later);
        assert_eq!(held.0, Source::Hold);
        assert_eq!(held.1[0].root_pos.y, 2.0);
        p.on_reference_loss = OnReferenceLoss::Limp;
        assert_eq!(choose_reference(&b, &p, &demo, 0.0, later).0, Source::Limp);
        p.on_reference_loss = OnReferenceLoss::Demo;
        assert_eq!(choose_reference(&b, &p, &demo, 0.0, later).0, Source::Demo);
    }

    fn shared(p: &NodeParams) -> SharedParams {
        SharedParams {
            current: Mutex::new(p.clone()),
            changed: AtomicBool::new(false),
            validated: Mutex::default(),
        }
    }

    #[test]
    fn missing_policies_and_demos_and_bad_rates_are_refused() {
        let sim = SimConfig::default();
        assert!(load_named(&NodeParams::default(), &sim).is_ok());
        let p = NodeParams {
            control_rate_hz: 45.0,
            ..Default::default()
        };
        assert_eq!(load_named(&p, &sim).err().unwrap().0, "control_rate_hz");
        let p = NodeParams {
            control_rate_hz: 60.0,
            ..Default::default()
        };
        assert!(load_named(&p, &sim).is_ok());
        let p = NodeParams {
            demo_motion: "no/such.safetensors".into(),
            ..Default::default()
        };
        let (field, msg) = load_named(&p, &sim).err().unwrap();
        assert!(
            field == "demo_motion" && msg.contains("no/such.safetensors"),
            "{field}: {msg}"
        );
        let p = NodeParams {
            policy: "policies/no-such-policy".into(),
            ..Default::default()
        };
        let (field, msg) = load_named(&p, &sim).err().unwrap();
        assert!(
            field == "policy" && msg.contains("policies/no-such-policy"),
            "{field}: {msg}"
        );
        // A change is checked by the validator the same way.
        let running = shared(&NodeParams::default());
        let e = running.validate(&p, &sim).unwrap_err();
        assert!(
            e.contains("policy") && e.contains("policies/no-such-policy"),
            "{e}"
        );
        let p = NodeParams {
            control_rate_hz: 45.0,
            ..Default::default()
        };
        assert!(running
            .validate(&p, &sim)
            .unwrap_err()
            .contains("control_rate_hz"));
    }

    /// A policy trained at 30 Hz does not run at 60 Hz: refused at start-up and as a change, naming
    /// both rates; the reference pose runs at any valid rate.
    #[test]
    fn a_policy_runs_at_the_rate_it_was_trained_at() {
        let sim = SimConfig::default();
        let policy = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("policies/mlp-handshake")
            .display()
            .to_string();
        let at_30 = NodeParams {
            policy: policy.clone(),
            control_rate_hz: 30.0,
            ..Default::default()
        };
        assert!(load_named(&at_30, &sim).is_ok());
        let at_60 = NodeParams {
            control_rate_hz: 60.0,
            ..at_30.clone()
        };
        let (field, msg) = load_named(&at_60, &sim).err().unwrap();
        assert!(
            field == "control_rate_hz" && msg.contains("trained at 30 Hz") && msg.contains("60"),
            "{field}: {msg}"
        );
        let running = shared(&at_30);
        let e = running.validate(&at_60, &sim).unwrap_err();
        assert!(e.contains("trained at 30 Hz"), "{e}");
        let reference_pose = shared(&NodeParams {
            control_rate_hz: 30.0,
            ..Default::default()
        });
        assert!(reference_pose
            .validate(
                &NodeParams {
                    control_rate_hz: 60.0,
                    ..Default::default()
                },
                &sim
            )
            .is_ok());
    }

    /// A change of an unrelated parameter loads nothing (a policy directory that has gone since the
    /// start does not make it fail); a change of `policy` is loaded once, by the validator, and the loop
    /// takes that controller.
    #[test]
    fn the_validator_loads_only_what_changed_and_hands_it_to_the_loop() {
        let sim = SimConfig::default();
        let gone = NodeParams {
            policy: "policies/removed-since-start".into(),
            ..Default::default()
        };
        let running = shared(&gone);
        let p = NodeParams {
            realtime_factor: 2.0,
            ..gone.clone()
        };
        assert!(
            running.validate(&p, &sim).is_ok(),
            "an unrelated change must not reload the policy"
        );
        assert!(running.validated.lock().unwrap().controller.is_none());

        let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let policy = repo.join("policies/mlp-handshake").display().to_string();
        let p = NodeParams {
            policy: policy.clone(),
            ..gone
        };
        running.validate(&p, &sim).unwrap();
        let held = running
            .validated
            .lock()
            .unwrap()
            .controller
            .as_ref()
            .map(|(name, c)| (name.clone(), c.name().to_string()));
        assert_eq!(held.as_ref().map(|h| h.0.as_str()), Some(policy.as_str()));
        let taken = running.take_controller(&p).unwrap();
        assert_eq!(Some(taken.name().to_string()), held.map(|h| h.1));
        assert!(
            running.validated.lock().unwrap().controller.is_none(),
            "taken, not copied"
        );
    }
}

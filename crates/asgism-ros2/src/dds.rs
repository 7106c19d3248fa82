//! The two nodes over DDS (`ros2-client` on RustDDS): topics, QoS and the loops.

use crate::control::{command_stamp, ControlCore, ControlParams, Output};
use crate::msg::{
    DiagnosticArray, Float64MultiArray, Header, JointState, Odometry, Path, Point, PointStamped,
    Pose, PoseStamped, Time,
};
use crate::sim::{self, SimCore};
use ros2_client::dds::rustdds::mio1::{Events, Interest, Poll, Token};
use ros2_client::qos::{Durability, History, Reliability, WhenFull};
use ros2_client::{
    Context, ContextOptions, MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher,
    QosProfile, Subscription,
};
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

/// The topics (ROS names; on DDS `rt/` + the name without its leading slash) and
/// their types (on DDS `pkg::msg::dds_::Type_`).
pub mod topics {
    /// `sensor_msgs/msg/JointState`, best effort: the wheel angles and rates.
    pub const JOINT_STATES: (&str, &str, &str) = ("joint_states", "sensor_msgs", "JointState");
    /// `nav_msgs/msg/Odometry`, best effort: the pose.
    pub const ODOM: (&str, &str, &str) = ("odom", "nav_msgs", "Odometry");
    /// `geometry_msgs/msg/PoseStamped`, reliable: the goal (RViz's "2D Goal Pose").
    pub const GOAL: (&str, &str, &str) = ("goal_pose", "geometry_msgs", "PoseStamped");
    /// `std_msgs/msg/Float64MultiArray`, reliable: the efforts, on
    /// `/<controller>/commands`.
    pub const COMMANDS: (&str, &str) = ("std_msgs", "Float64MultiArray");
    /// `nav_msgs/msg/Path`, reliable: the plan.
    pub const PLAN: (&str, &str, &str) = ("asgism/plan", "nav_msgs", "Path");
    /// `geometry_msgs/msg/PointStamped`, best effort: the look-ahead point.
    pub const LOOKAHEAD: (&str, &str, &str) = ("asgism/lookahead", "geometry_msgs", "PointStamped");
    /// `diagnostic_msgs/msg/DiagnosticArray`, reliable: the status.
    pub const STATUS: (&str, &str, &str) = ("asgism/status", "diagnostic_msgs", "DiagnosticArray");
    /// `rosgraph_msgs/msg/Clock`, best effort: the simulated time (lock-step).
    pub const CLOCK: (&str, &str, &str) = ("clock", "rosgraph_msgs", "Clock");
}

/// Sensor data: best effort, keep last 10, volatile (ROS's `SensorDataQoS` but depth).
pub fn qos_sensor() -> QosProfile {
    QosProfile::subscription_default()
        .reliability(Reliability::BestEffort)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}

/// Commands, goals, plan and status: reliable, keep last 10, volatile (ROS's
/// default QoS).
pub fn qos_reliable() -> QosProfile {
    QosProfile::publisher_default()
        .reliability(Reliability::Reliable {
            when_full: WhenFull::DEFAULT,
        })
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}

/// The ROS 2 distribution this build speaks (the `jazzy` Cargo feature: Jazzy, else
/// Humble).
pub fn distribution() -> &'static str {
    if cfg!(feature = "jazzy") {
        "jazzy"
    } else {
        "humble"
    }
}

/// A DDS participant with one ROS 2 node.
pub struct Bus {
    _ctx: Context,
    node: Node,
}

fn err(what: &str, e: impl std::fmt::Debug) -> String {
    format!("{what}: {e:?}")
}

impl Bus {
    /// A node `name` on DDS domain `domain`.
    pub fn new(name: &str, domain: u16) -> Result<Bus, String> {
        let ctx = Context::with_options(ContextOptions::new().domain_id(domain))
            .map_err(|e| err("cannot create the DDS participant", e))?;
        let node = ctx
            .new_node(
                NodeName::new("/", name).map_err(|e| err("node name", e))?,
                NodeOptions::new().enable_rosout(false),
            )
            .map_err(|e| err("cannot create the node", e))?;
        Ok(Bus { _ctx: ctx, node })
    }

    fn topic(
        &mut self,
        name: &str,
        pkg: &str,
        ty: &str,
        qos: &QosProfile,
    ) -> Result<ros2_client::dds::rustdds::Topic, String> {
        let n =
            Name::parse(&format!("/{name}")).map_err(|e| err(&format!("topic name {name}"), e))?;
        self.node
            .create_topic(&n, MessageTypeName::new(pkg, ty), qos)
            .map_err(|e| err(&format!("topic {name}"), e))
    }

    /// A publisher on `/name` of type `pkg/msg/ty`.
    pub fn publisher<T: Serialize>(
        &mut self,
        name: &str,
        pkg: &str,
        ty: &str,
        qos: QosProfile,
    ) -> Result<Publisher<T>, String> {
        let t = self.topic(name, pkg, ty, &qos)?;
        self.node
            .create_publisher(&t, Some(qos))
            .map_err(|e| err(&format!("publisher {name}"), e))
    }

    /// A subscription to `/name` of type `pkg/msg/ty`.
    pub fn subscription<T: DeserializeOwned + 'static>(
        &mut self,
        name: &str,
        pkg: &str,
        ty: &str,
        qos: QosProfile,
    ) -> Result<Subscription<T>, String> {
        let t = self.topic(name, pkg, ty, &qos)?;
        self.node
            .create_subscription(&t, Some(qos))
            .map_err(|e| err(&format!("subscription {name}"), e))
    }
}

/// Takes every message waiting on `sub`, the newest last.
fn drain<T: DeserializeOwned + 'static>(sub: &Subscription<T>) -> Vec<T> {
    let mut out = Vec::new();
    while let Ok(Some((m, _))) = sub.take() {
        out.push(m);
    }
    out
}

/// Wall-clock time since the UNIX epoch, as a message stamp.
pub fn wall_stamp() -> Time {
    let d = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap_or_default();
    Time::from_nanos(d.as_nanos() as i64)
}

/// Options of the controller node.
#[derive(Clone, Debug)]
pub struct ControlOptions {
    /// Node parameters.
    pub params: ControlParams,
    /// Name of the `forward_command_controller` (commands on `/<name>/commands`).
    pub controller_name: String,
    /// Lock-step: answer each new measurement stamp (else: a timer at the control
    /// period).
    pub lock_step: bool,
    /// DDS domain.
    pub domain: u16,
    /// Stop after this long (s of wall clock), if given.
    pub duration: Option<f64>,
    /// Stop after this long without a measurement once started (s), if given.
    pub idle_exit: Option<f64>,
    /// Period of the status, plan and look-ahead messages (s).
    pub status_period: f64,
}

/// What a node run ends with.
#[derive(Clone, Debug, Default)]
pub struct NodeReport {
    /// Control periods run (commands published).
    pub periods: u64,
    /// Periods that started late by more than one period (free-running).
    pub overruns: u64,
    /// Periods with zero effort because of a fault.
    pub faults: u64,
}

/// Runs the controller node until its duration or idle limit (or forever); every log
/// line goes to `log`.
pub fn run_control(
    core: &mut ControlCore,
    opts: &ControlOptions,
    log: &mut dyn FnMut(&str),
) -> Result<NodeReport, String> {
    let mut bus = Bus::new("asgism_control", opts.domain)?;
    let (n, p, t) = topics::JOINT_STATES;
    let mut joints: Subscription<JointState> = bus.subscription(n, p, t, qos_sensor())?;
    let (n, p, t) = topics::ODOM;
    let odom: Subscription<Odometry> = bus.subscription(n, p, t, qos_sensor())?;
    let (n, p, t) = topics::GOAL;
    let goal: Subscription<PoseStamped> = bus.subscription(n, p, t, qos_reliable())?;
    let cmd_topic = format!("{}/commands", opts.controller_name);
    let cmd: Publisher<Float64MultiArray> = bus.publisher(
        &cmd_topic,
        topics::COMMANDS.0,
        topics::COMMANDS.1,
        qos_reliable(),
    )?;
    let (n, p, t) = topics::STATUS;
    let status: Publisher<DiagnosticArray> = bus.publisher(n, p, t, qos_reliable())?;
    let (n, p, t) = topics::PLAN;
    let plan: Publisher<Path> = bus.publisher(n, p, t, qos_reliable())?;
    let (n, p, t) = topics::LOOKAHEAD;
    let look: Publisher<PointStamped> = bus.publisher(n, p, t, qos_sensor())?;
    log(&format!(
        "asgism ros2 control: ROS 2 {} on domain {}, {} at {} s, commands on /{cmd_topic}{}",
        distribution(),
        opts.domain,
        core.scenario().controller.label(),
        core.scenario().sim.control_period(),
        if opts.lock_step { ", lock-step" } else { "" }
    ));
    let mut poll = Poll::new().map_err(|e| err("poll", e))?;
    poll.registry()
        .register(&mut joints, Token(0), Interest::READABLE)
        .map_err(|e| err("poll", e))?;
    let mut events = Events::with_capacity(8);
    let start = Instant::now();
    let period = core.scenario().sim.control_period();
    let mut report = NodeReport::default();
    let mut next_tick = 0.0;
    let mut next_status = 0.0;
    let mut last_msg: Option<f64> = None;
    let mut plan_due = true;
    loop {
        let now = start.elapsed().as_secs_f64();
        if opts.duration.is_some_and(|d| now >= d) {
            break;
        }
        if let (Some(idle), Some(l)) = (opts.idle_exit, last_msg) {
            if now - l > idle {
                break;
            }
        }
        let wait = if opts.lock_step {
            0.005
        } else {
            (next_tick - now).clamp(0.0, 0.005)
        };
        if wait > 0.0 {
            let _ = poll.poll(&mut events, Some(Duration::from_secs_f64(wait)));
        }
        let now = start.elapsed().as_secs_f64();
        let js = drain(&joints);
        let got_joints = !js.is_empty();
        for m in &js {
            core.on_joint_state(m, now);
        }
        let od = drain(&odom);
        for m in &od {
            core.on_odom(m, now);
        }
        if got_joints || !od.is_empty() {
            last_msg = Some(now);
        }
        for g in drain(&goal) {
            core.on_goal(&g);
            plan_due = true;
        }
        let out: Option<Output> = if opts.lock_step {
            if got_joints || !od.is_empty() {
                core.step_lockstep()
            } else {
                None
            }
        } else if now >= next_tick {
            next_tick += period;
            if next_tick < now {
                report.overruns += 1;
                next_tick = now + period;
            }
            Some(core.step(now))
        } else {
            None
        };
        let Some(out) = out else { continue };
        cmd.publish(out.command(core.params()))
            .map_err(|e| err("cannot publish the command", e))?;
        report.periods += 1;
        if out.fault.is_some() {
            report.faults += 1;
        }
        for l in &out.log {
            log(&format!("asgism ros2 control: {l}"));
        }
        let status_now = !out.log.is_empty() || now >= next_status;
        if status_now {
            next_status = now + opts.status_period;
            let header = Header {
                stamp: if opts.lock_step {
                    Time::from_nanos(out.stamp_ns)
                } else {
                    wall_stamp()
                },
                frame_id: "odom".into(),
            };
            let _ = status.publish(DiagnosticArray {
                header: header.clone(),
                status: vec![core.status()],
            });
            if let Some([x, y]) = out.lookahead {
                let _ = look.publish(PointStamped {
                    header: header.clone(),
                    point: Point { x, y, z: 0.0 },
                });
            }
            if plan_due {
                plan_due = false;
                let poses = core
                    .plan()
                    .into_iter()
                    .map(|[x, y]| PoseStamped {
                        header: header.clone(),
                        pose: Pose {
                            position: Point { x, y, z: 0.0 },
                            ..Default::default()
                        },
                    })
                    .collect();
                let _ = plan.publish(Path { header, poses });
            }
        }
    }
    Ok(report)
}

/// Options of the robot node.
#[derive(Clone, Debug)]
pub struct SimOptions {
    /// Joint names and command order (those of the controller node).
    pub params: ControlParams,
    /// Name of the `forward_command_controller`.
    pub controller_name: String,
    /// Lock-step: one control period per command, sim time on `/clock` (else: real
    /// time, wall-clock stamps, the newest command held).
    pub lock_step: bool,
    /// DDS domain.
    pub domain: u16,
    /// Lock-step: republish the measurement when no command answers it within this
    /// long (s).
    pub retransmit: f64,
    /// Give up when no command came for this long (s).
    pub timeout: f64,
}

/// What the robot node ends with.
pub struct SimReport {
    /// The run's recording and summary (as `asgism run`'s).
    pub recording: asgism_sim::Recording,
    /// Summary.
    pub summary: asgism_sim::Summary,
    /// Free-running: the measurement-to-command latencies (s) of the commands
    /// received, from the stamp of the measurement a command answers to its arrival.
    pub latencies: Vec<f64>,
    /// Measurements republished (lock-step).
    pub retransmits: u64,
}

/// Runs the robot node to the scenario's horizon.
pub fn run_sim(
    mut core: SimCore,
    opts: &SimOptions,
    log: &mut dyn FnMut(&str),
) -> Result<SimReport, String> {
    let mut bus = Bus::new("asgism_sim", opts.domain)?;
    let (n, p, t) = topics::JOINT_STATES;
    let joints: Publisher<JointState> = bus.publisher(n, p, t, qos_sensor())?;
    let (n, p, t) = topics::ODOM;
    let odom: Publisher<Odometry> = bus.publisher(n, p, t, qos_sensor())?;
    let (n, p, t) = topics::CLOCK;
    let clock: Publisher<crate::msg::Clock> = bus.publisher(n, p, t, qos_sensor())?;
    let cmd_topic = format!("{}/commands", opts.controller_name);
    let mut cmd: Subscription<Float64MultiArray> = bus.subscription(
        &cmd_topic,
        topics::COMMANDS.0,
        topics::COMMANDS.1,
        qos_reliable(),
    )?;
    let mut poll = Poll::new().map_err(|e| err("poll", e))?;
    poll.registry()
        .register(&mut cmd, Token(0), Interest::READABLE)
        .map_err(|e| err("poll", e))?;
    let mut events = Events::with_capacity(8);
    let names = [
        opts.params.right_joint.as_str(),
        opts.params.left_joint.as_str(),
    ];
    let (r, l) = (core.scenario().nominal.r, core.scenario().nominal.l);
    let left_first = opts.params.left_first;
    let effort = |c: &Float64MultiArray| -> Option<[f64; 2]> {
        match c.data[..] {
            [a, b] if a.is_finite() && b.is_finite() => {
                Some(if left_first { [b, a] } else { [a, b] })
            }
            _ => None,
        }
    };
    log(&format!(
        "asgism ros2 sim: ROS 2 {} on domain {}, {} s of {}{}, commands from /{cmd_topic}",
        distribution(),
        opts.domain,
        core.scenario().sim.duration,
        core.scenario().name,
        if opts.lock_step { ", lock-step" } else { "" }
    ));
    let mut latencies = Vec::new();
    let mut retransmits = 0;
    let period = core.scenario().sim.control_period();
    let start = Instant::now();
    let mut last_cmd = Instant::now();
    let mut tau = [0.0; 2];
    let publish = |core: &mut SimCore, stamp: Time| -> Result<(), String> {
        let m = core.measure();
        if opts.lock_step {
            let _ = clock.publish(sim::clock(stamp));
        }
        odom.publish(sim::odometry(&m, stamp, r, l))
            .map_err(|e| err("cannot publish /odom", e))?;
        joints
            .publish(sim::joint_state(&m, stamp, names))
            .map_err(|e| err("cannot publish /joint_states", e))?;
        Ok(())
    };
    if opts.lock_step {
        while !core.done() {
            let stamp = core.stamp();
            publish(&mut core, stamp)?;
            let sent = Instant::now();
            let answer = loop {
                let _ = poll.poll(&mut events, Some(Duration::from_millis(5)));
                if let Some(c) = drain(&cmd)
                    .into_iter()
                    .find(|c| command_stamp(c) == Some(stamp.nanos()))
                {
                    break Some(c);
                }
                if last_cmd.elapsed().as_secs_f64() > opts.timeout {
                    break None;
                }
                if sent.elapsed().as_secs_f64() > opts.retransmit {
                    break None;
                }
            };
            match answer {
                Some(c) => {
                    last_cmd = Instant::now();
                    core.advance(effort(&c).unwrap_or([0.0; 2]));
                }
                None if last_cmd.elapsed().as_secs_f64() > opts.timeout => {
                    return Err(format!(
                        "no command on /{cmd_topic} for {} s at t = {} s",
                        opts.timeout,
                        core.t()
                    ))
                }
                None => retransmits += 1,
            }
        }
    } else {
        let mut next = 0.0;
        while !core.done() {
            let now = start.elapsed().as_secs_f64();
            if now < next {
                let _ = poll.poll(
                    &mut events,
                    Some(Duration::from_secs_f64((next - now).min(0.005))),
                );
            }
            let wall = wall_stamp();
            for c in drain(&cmd) {
                if let Some(s) = command_stamp(&c).filter(|&s| s > 0) {
                    latencies.push((wall.nanos() - s) as f64 * 1e-9);
                }
                if let Some(e) = effort(&c) {
                    tau = e;
                }
                last_cmd = Instant::now();
            }
            if start.elapsed().as_secs_f64() >= next {
                next += period;
                core.advance(tau);
                publish(&mut core, wall_stamp())?;
            }
            if last_cmd.elapsed().as_secs_f64() > opts.timeout {
                return Err(format!("no command on /{cmd_topic} for {} s", opts.timeout));
            }
        }
    }
    let (recording, summary) = core.finish();
    Ok(SimReport {
        recording,
        summary,
        latencies,
        retransmits,
    })
}

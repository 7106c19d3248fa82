//! `asgism ros2 control` and `asgism ros2 sim`: the controller and the plant of a
//! scenario as ROS 2 nodes over DDS (the `asgism-ros2` crate; `docs/ros2.md`).

use super::common::load_scenario;
use crate::{outln, UserError};
use anyhow::{Context, Result};
use asgism_ros2::{ControlCore, ControlOptions, ControlParams, SimCore, SimOptions};
use clap::{Args, Subcommand};
use std::path::PathBuf;

/// Arguments of `asgism ros2`.
#[derive(Args, Debug)]
pub struct Ros2Args {
    #[command(subcommand)]
    command: Ros2Command,
}

#[derive(Subcommand, Debug)]
enum Ros2Command {
    /// The scenario's controller as a ROS 2 node: subscribes /joint_states, /odom and
    /// /goal_pose, publishes the efforts on /<controller>/commands, the plan, the
    /// look-ahead point and the status.
    Control(ControlArgs),
    /// The scenario's plant as a ROS 2 node playing the robot: publishes /joint_states
    /// and /odom, applies the efforts it receives.
    Sim(SimArgs),
}

/// What both nodes share.
#[derive(Args, Debug)]
struct NodeArgs {
    /// Scenario file (TOML). Without it, the built-in paper example.
    scenario: Option<PathBuf>,
    /// Override a scenario field by its dotted path, e.g. `--set controller.kind=asg-ism-safe`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Name of the forward_command_controller: efforts on /<NAME>/commands.
    #[arg(long, default_value = "effort_controller", value_name = "NAME")]
    controller_name: String,
    /// The right wheel's joint in /joint_states.
    #[arg(long, default_value = "wheel_right_joint", value_name = "NAME")]
    right_joint: String,
    /// The left wheel's joint in /joint_states.
    #[arg(long, default_value = "wheel_left_joint", value_name = "NAME")]
    left_joint: String,
    /// The command lists the left wheel first (the controller's `joints` order);
    /// default right first.
    #[arg(long)]
    left_first: bool,
    /// Lock-step: one control period per measurement (control) or per command (sim),
    /// simulated time on /clock.
    #[arg(long)]
    lock_step: bool,
    /// DDS domain [default: $ROS_DOMAIN_ID, else 0].
    #[arg(long, value_name = "N")]
    domain_id: Option<u16>,
}

#[derive(Args, Debug)]
struct ControlArgs {
    #[command(flatten)]
    node: NodeArgs,
    /// A measurement received longer ago than this is stale: zero effort (s).
    #[arg(long, default_value_t = 0.1, value_name = "S")]
    stale_timeout: f64,
    /// Pose by wheel odometry (nominal R, L) instead of /odom.
    #[arg(long)]
    no_odom: bool,
    /// Stop after this many seconds.
    #[arg(long, value_name = "S")]
    duration: Option<f64>,
    /// Stop after this many seconds without a measurement, once one came.
    #[arg(long, value_name = "S")]
    idle_exit: Option<f64>,
    /// Period of the status, look-ahead and plan messages (s); a fault's status is
    /// published at once.
    #[arg(long, default_value_t = 0.1, value_name = "S")]
    status_period: f64,
}

#[derive(Args, Debug)]
struct SimArgs {
    #[command(flatten)]
    node: NodeArgs,
    /// Write trajectory.csv and summary.json (as `asgism run`'s) into DIR at the end.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Lock-step: republish a measurement no command answered within this long (s).
    #[arg(long, default_value_t = 0.2, value_name = "S")]
    retransmit: f64,
    /// Give up when no command came for this long (s).
    #[arg(long, default_value_t = 30.0, value_name = "S")]
    timeout: f64,
}

fn positive(name: &str, v: f64) -> Result<f64, UserError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(UserError(format!(
            "{name} = {v}: must be a finite number > 0 (s)"
        )))
    }
}

fn params(n: &NodeArgs) -> Result<ControlParams, UserError> {
    for (flag, v) in [
        ("--right-joint", &n.right_joint),
        ("--left-joint", &n.left_joint),
    ] {
        if v.is_empty() {
            return Err(UserError(format!("{flag} is empty: give the joint's name")));
        }
    }
    if n.right_joint == n.left_joint {
        return Err(UserError(format!(
            "--right-joint and --left-joint are both `{}`: give the two wheels' joints",
            n.right_joint
        )));
    }
    let valid = |seg: &str| {
        seg.chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && seg.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            && !seg.contains("__")
    };
    if !n.controller_name.split('/').all(valid) {
        return Err(UserError(format!(
            "--controller-name {:?}: must be a ROS name (letters, digits, `_`, segments joined by `/`, not starting with a digit)",
            n.controller_name
        )));
    }
    Ok(ControlParams {
        right_joint: n.right_joint.clone(),
        left_joint: n.left_joint.clone(),
        left_first: n.left_first,
        ..ControlParams::default()
    })
}

fn domain(n: &NodeArgs) -> Result<u16, UserError> {
    let (what, d) = match (n.domain_id, std::env::var("ROS_DOMAIN_ID")) {
        (Some(d), _) => ("--domain-id", d.to_string()),
        (None, Ok(v)) if !v.is_empty() => ("ROS_DOMAIN_ID", v),
        _ => return Ok(0),
    };
    match d.parse::<u16>() {
        Ok(v) if v <= 232 => Ok(v),
        _ => Err(UserError(format!(
            "{what} = {d:?}: must be an integer in 0..=232 (the domains of the DDS port mapping)"
        ))),
    }
}

/// Runs the subcommand.
pub fn main(args: Ros2Args) -> Result<()> {
    match args.command {
        Ros2Command::Control(a) => control(a),
        Ros2Command::Sim(a) => sim(a),
    }
}

fn control(a: ControlArgs) -> Result<()> {
    let sc = load_scenario(a.node.scenario.as_deref(), &a.node.sets)?;
    let mut p = params(&a.node)?;
    p.stale_timeout = positive("--stale-timeout", a.stale_timeout)?;
    p.use_odom = !a.no_odom;
    let opts = ControlOptions {
        params: p.clone(),
        controller_name: a.node.controller_name.clone(),
        lock_step: a.node.lock_step,
        domain: domain(&a.node)?,
        duration: a.duration.map(|d| positive("--duration", d)).transpose()?,
        idle_exit: a
            .idle_exit
            .map(|d| positive("--idle-exit", d))
            .transpose()?,
        status_period: positive("--status-period", a.status_period)?,
    };
    let mut core = ControlCore::new(sc, p);
    let r = asgism_ros2::run_control(&mut core, &opts, &mut |l| eprintln!("{l}"))
        .map_err(anyhow::Error::msg)?;
    outln!(
        "asgism ros2 control: {} periods, {} with zero effort for a fault, {} late",
        r.periods,
        r.faults,
        r.overruns
    )?;
    Ok(())
}

fn sim(a: SimArgs) -> Result<()> {
    let sc = load_scenario(a.node.scenario.as_deref(), &a.node.sets)?;
    let opts = SimOptions {
        params: params(&a.node)?,
        controller_name: a.node.controller_name.clone(),
        lock_step: a.node.lock_step,
        domain: domain(&a.node)?,
        retransmit: positive("--retransmit", a.retransmit)?,
        timeout: positive("--timeout", a.timeout)?,
    };
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir)
            .map_err(|e| UserError(format!("--out {}: cannot create: {e}", dir.display())))?;
    }
    let name = sc.name.clone();
    let r = asgism_ros2::run_sim(SimCore::new(sc), &opts, &mut |l| eprintln!("{l}"))
        .map_err(anyhow::Error::msg)?;
    let s = &r.summary;
    outln!(
        "{name}: status {}, final distance {:.3} m, reached {}, collisions {}, min clearance {:.3} m, {} measurements republished",
        s.status,
        s.final_distance,
        s.reached,
        s.collisions,
        s.min_clearance,
        r.retransmits
    )?;
    if !r.latencies.is_empty() {
        let mut l = r.latencies.clone();
        l.sort_by(f64::total_cmp);
        let q = |p: f64| l[((l.len() - 1) as f64 * p).round() as usize] * 1e3;
        outln!(
            "measurement-to-command latency over {} commands: p50 {:.3} ms, p99 {:.3} ms, max {:.3} ms",
            l.len(),
            q(0.5),
            q(0.99),
            q(1.0)
        )?;
    }
    if let Some(dir) = &a.out {
        let mut csv = Vec::new();
        r.recording.write_csv(&mut csv)?;
        std::fs::write(dir.join("trajectory.csv"), csv)
            .with_context(|| format!("cannot write {}", dir.join("trajectory.csv").display()))?;
        let json = serde_json::to_string_pretty(&r.summary)? + "\n";
        std::fs::write(dir.join("summary.json"), json)
            .with_context(|| format!("cannot write {}", dir.join("summary.json").display()))?;
        outln!("wrote {}", dir.display())?;
    }
    Ok(())
}

//! Runs that can be stopped: [`asgism_sim::run`] itself (the same plant — with the
//! scenario's unmodelled effects, `[plant.hysteresis]`, `[plant.friction]`,
//! `[plant.actuator]` — the same sensor — `[sensors.encoder]` when given, else exact
//! measurements — the same recorder and metrics, so the same summary bit for bit but for
//! the measured update time) with one more observer ([`asgism_sim::RunOptions::observer`])
//! that ends the run when the request is cancelled or past its deadline.

use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use asgism_plot::replay::{frame_budget, replay_value_of_runs, run_value, ReplayRun, VehicleShape};
use asgism_sim::simulation::{Observer, Step, Timing};
use asgism_sim::{RunOptions, RunResult, Scenario};
use serde_json::{json, Value};

/// Checked every this many steps (a few microseconds of simulation each).
const CHECK_EVERY: usize = 256;

struct Stop<'a> {
    cancel: &'a AtomicBool,
    deadline: Instant,
    stopped: bool,
    /// Steps done, published every [`CHECK_EVERY`] steps.
    done: Option<&'a AtomicUsize>,
}

impl Observer for Stop<'_> {
    fn on_step(&mut self, step: &Step) -> ControlFlow<()> {
        if step.index.is_multiple_of(CHECK_EVERY) {
            if let Some(d) = self.done {
                d.store(step.index, Ordering::Relaxed);
            }
            if self.cancel.load(Ordering::Relaxed) || Instant::now() > self.deadline {
                self.stopped = true;
                return ControlFlow::Break(());
            }
        }
        ControlFlow::Continue(())
    }
}

/// What a streaming request watches while its runs go on: the steps each run has
/// done, and a callback for each run that has finished (its index, result and, with
/// trajectories, its entry of the replay's `runs`).
pub(crate) struct Watch<'a> {
    /// Steps done per run.
    pub done: &'a [AtomicUsize],
    /// Called from the run's thread when it has finished.
    pub finished: &'a (dyn Fn(usize, &RunResult, Option<&Value>) + Sync),
}

/// One run as [`asgism_sim::run`] with `Timing::Measure`; `None` when it was stopped.
pub(crate) fn run_cancellable(
    sc: &Scenario,
    cancel: &AtomicBool,
    deadline: Instant,
    done: Option<&AtomicUsize>,
) -> Option<RunResult> {
    let mut stop = Stop {
        cancel,
        deadline,
        stopped: false,
        done,
    };
    let result = asgism_sim::run(
        sc,
        RunOptions {
            timing: Timing::Measure,
            observer: Some(&mut stop),
            ..RunOptions::default()
        },
    );
    (!stop.stopped).then_some(result)
}

/// Runs every scenario (one per controller, each in a thread of its own, started
/// largest first — `dwa`, then the plan-based controllers, then the rest — so that
/// the longest run never starts last) and builds the answer; `None` when stopped. Each
/// thread also prepares its run's replay entry, so that the replay is built in
/// parallel too. With `watch`, publishes the progress and each finished run.
pub(crate) fn run_all(
    sc: &Scenario,
    names: &[String],
    scenarios: &[Scenario],
    cancel: &AtomicBool,
    deadline: Instant,
    trajectories: bool,
    watch: Option<&Watch<'_>>,
) -> Option<Value> {
    let budget = frame_budget(names.len());
    let scene = &sc.scene;
    let mut order: Vec<usize> = (0..scenarios.len()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(cost_rank(&names[i])));
    let mut results: Vec<Option<(RunResult, Option<Value>)>> = std::thread::scope(|s| {
        let handles: Vec<_> = order
            .iter()
            .map(|&i| {
                let one = &scenarios[i];
                let label = names[i].as_str();
                let h = s.spawn(move || {
                    let done = watch.and_then(|w| w.done.get(i));
                    let r = run_cancellable(one, cancel, deadline, done)?;
                    let entry = trajectories.then(|| {
                        let run = ReplayRun {
                            label,
                            recording: &r.recording,
                            summary: Some(&r.summary),
                        };
                        run_value(&run, scene, budget)
                    });
                    if let Some(w) = watch {
                        if let Some(d) = done {
                            d.store(one.sim.n_steps(), Ordering::Relaxed);
                        }
                        (w.finished)(i, &r, entry.as_ref());
                    }
                    Some((r, entry))
                });
                (i, h)
            })
            .collect();
        let mut out: Vec<Option<(RunResult, Option<Value>)>> =
            (0..scenarios.len()).map(|_| None).collect();
        for (i, h) in handles {
            out[i] = h.join().ok().flatten();
        }
        out
    });
    if results.iter().any(Option::is_none) {
        return None;
    }
    let results: Vec<(RunResult, Option<Value>)> = results.drain(..).flatten().collect();
    let runs: Vec<Value> = names
        .iter()
        .zip(&results)
        .map(|(n, (r, _))| json!({ "controller": n, "summary": r.summary }))
        .collect();
    let mut out = json!({
        "name": sc.name,
        "controllers": names,
        "footprint": sc.scene.footprint_radius,
        "duration": sc.sim.duration,
        "dt": sc.sim.dt,
        "runs": runs,
    });
    if trajectories {
        let entries: Vec<Value> = results.into_iter().filter_map(|(_, e)| e).collect();
        let shape: VehicleShape = sc.plant.into();
        let mut replay = replay_value_of_runs(entries, &sc.scene, shape, &sc.name);
        asgism_plot::layers::add_layers(&mut replay, sc, asgism_plot::layers::shows_plan(names));
        out["replay"] = replay;
    }
    Some(out)
}

/// How long a controller's run takes relative to the others on the paper scene
/// ([`Descriptor::cost_rank`](asgism_sim::controllers::Descriptor::cost_rank), from the
/// registry): only the order in which the runs' threads start.
fn cost_rank(name: &str) -> u8 {
    asgism_sim::controllers::descriptor(name).map_or(0, |d| d.cost_rank)
}

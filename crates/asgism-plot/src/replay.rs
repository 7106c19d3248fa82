//! Animated replays: `replay.html` (one run) and `compare.html` (several runs on one
//! scene), each ONE self-contained file — data and script inline, no network access —
//! that opens from disk in any current browser.
//!
//! The page draws the obstacles' forbidden areas, the goal and its tolerance circle,
//! each vehicle as its footprint disc with its heading and both wheels, the output
//! (look-ahead) point, the path trail, and synchronised panels of `τ_R`, `τ_L`, `‖s‖`
//! and the cost `F(δ_t)` with a time cursor; play/pause, a time slider, speeds ×1 to
//! ×16, keyboard shortcuts (space: play/pause; ←/→: −/+1 s, with Shift 0.1 s; ↑/↓:
//! faster/slower; Home/End). Entries of the footprint into an obstacle are marked
//! where (a cross on the scene) and when (a tick on every panel) they happen.
//!
//! Recordings are decimated to at most [`MAX_FRAMES`] frames per run (fewer when
//! several runs share a page, see [`frame_budget`]); the time panels keep each
//! frame's minimum and maximum of the samples it stands for, so torque chattering
//! stays visible as a band. Numbers are rounded to what a screen shows (0.1 mm,
//! 10⁻⁴ s and rad, four significant digits for torques, `‖s‖` and the cost): a 60 s
//! paper run gives a file of a few hundred kB.
//!
//! The data is JSON ([`replay_json`]) in a `<script type="application/json">`
//! element; the same script ([`REPLAY_JS`]) draws the results of `asgism serve`.

use std::path::{Path, PathBuf};

use asgism_sim::{Recording, Scene, Summary};
use serde_json::{json, Map, Value};

use crate::PlotError;

/// The viewer script (plain JavaScript, no dependencies): `AsgReplay.create(el, data)`.
pub const REPLAY_JS: &str = include_str!("../assets/replay.js");
/// The viewer style sheet.
pub const REPLAY_CSS: &str = include_str!("../assets/replay.css");
/// The page shell; `<!--TITLE-->`, `<!--CSS-->`, `<!--DATA-->` and `<!--SCRIPT-->`
/// are replaced by [`replay_html`].
const REPLAY_SHELL: &str = include_str!("../assets/replay.html");

/// Largest number of frames kept per run.
pub const MAX_FRAMES: usize = 2000;

/// Smallest per-run frame budget when many runs share a page.
const MIN_FRAMES: usize = 400;

/// Frame budget per run for a page of `n_runs` runs: [`MAX_FRAMES`] for one run,
/// then shared (about 6000 frames per page) down to 400 per run.
pub fn frame_budget(n_runs: usize) -> usize {
    (6000 / n_runs.max(1)).clamp(MIN_FRAMES, MAX_FRAMES)
}

/// The vehicle as drawn: footprint disc and wheels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleShape {
    /// Half the distance between the wheels, `L` (m).
    pub half_track: f64,
    /// Wheel radius `R` (m).
    pub wheel_radius: f64,
}

impl From<asgism_core::vehicle::DiffDriveParams> for VehicleShape {
    /// The drawn shape of a vehicle with these parameters (`L`, `R`).
    fn from(p: asgism_core::vehicle::DiffDriveParams) -> Self {
        VehicleShape {
            half_track: p.l,
            wheel_radius: p.r,
        }
    }
}

/// One run of a replay.
#[derive(Clone, Copy, Debug)]
pub struct ReplayRun<'a> {
    /// Legend label (e.g. the controller's name).
    pub label: &'a str,
    /// The recorded samples.
    pub recording: &'a Recording,
    /// The run's summary, shown under the legend when given.
    pub summary: Option<&'a Summary>,
}

/// Rounds to `step` (a power of ten), keeping non-finite values as they are (they
/// become `null` in JSON).
fn round_to(v: f64, step: f64) -> f64 {
    if v.is_finite() {
        let r = (v / step).round() * step;
        // Re-parse the printed value so the JSON carries few digits.
        let digits = (-step.log10()).ceil().max(0.0) as usize;
        format!("{r:.digits$}").parse().unwrap_or(r)
    } else {
        v
    }
}

/// Rounds to four significant digits.
fn sig4(v: f64) -> f64 {
    if v.is_finite() && v != 0.0 {
        format!("{v:.3e}").parse().unwrap_or(v)
    } else {
        v
    }
}

fn num(v: f64) -> Value {
    serde_json::Number::from_f64(v)
        .map(Value::Number)
        .unwrap_or(Value::Null)
}

fn arr(v: impl IntoIterator<Item = f64>) -> Value {
    Value::Array(v.into_iter().map(num).collect())
}

/// Indices of the kept frames: every k-th sample and the last one.
fn frame_indices(n: usize, budget: usize) -> Vec<usize> {
    if n == 0 {
        return Vec::new();
    }
    let budget = budget.max(2);
    let step = if n <= budget {
        1
    } else {
        n.div_ceil(budget - 1)
    };
    let mut idx: Vec<usize> = (0..n).step_by(step).collect();
    if idx.last() != Some(&(n - 1)) {
        idx.push(n - 1);
    }
    idx
}

/// The `‖s‖` of a sample.
fn norm_s(rec: &Recording, i: usize) -> f64 {
    let s = &rec.samples[i];
    let n = rec.n_sliding.min(s.s.len());
    s.s[..n].iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// The entries of the footprint into an obstacle among the recorded samples, as
/// `(sample index, obstacle index)`; an overlap at the first sample counts as one
/// (as in [`Summary::collisions`], which counts at every integration step).
pub fn collision_entries(rec: &Recording, scene: &Scene) -> Vec<(usize, usize)> {
    overlaps(rec, scene).1
}

/// Per recorded sample, whether the footprint overlaps some obstacle
/// (`signed distance < footprint radius`), and [`collision_entries`].
///
/// The exact signed distance (for an ellipse, a root-finding) is computed only where
/// a lower bound cannot already decide the overlap: the distance is 1-Lipschitz in the
/// position, so from an exact `d` at sample `j` the distance at `k` is at least
/// `d − Σ‖p_{i+1} − p_i‖`; while that bound stays above the radius (by a margin of
/// 1e-9 m, far above the rounding of the sum), the sample cannot overlap. The flags and
/// entries are those of evaluating every sample exactly.
fn overlaps(rec: &Recording, scene: &Scene) -> (Vec<bool>, Vec<(usize, usize)>) {
    const MARGIN: f64 = 1e-9;
    let r = scene.footprint_radius;
    let m = scene.penalties.len();
    let mut inside = vec![false; m];
    // Lower bounds of each obstacle's signed distance at the current sample.
    let mut lower = vec![f64::NEG_INFINITY; m];
    let mut flags = Vec::with_capacity(rec.samples.len());
    let mut entries = Vec::new();
    let mut prev: Option<nalgebra::Vector2<f64>> = None;
    for (i, s) in rec.samples.iter().enumerate() {
        let p = nalgebra::Vector2::new(s.q[0], s.q[1]);
        let step = prev.map_or(f64::INFINITY, |q| (p - q).norm());
        prev = Some(p);
        let mut any = false;
        for (k, pen) in scene.penalties.iter().enumerate() {
            let lb = lower[k] - step;
            // A NaN bound (a non-finite position) is never trusted.
            let now = if lb >= r + MARGIN {
                lower[k] = lb;
                false
            } else {
                let d = pen.obstacle.signed_distance(&p);
                lower[k] = d;
                d < r
            };
            if now && !inside[k] {
                entries.push((i, k));
            }
            inside[k] = now;
            any |= now;
        }
        flags.push(any);
    }
    (flags, entries)
}

/// The colour slot of a run labelled `label`: the place of that controller in the
/// registry ([`asgism_sim::controllers::names`]), so a controller has one colour and
/// line style on every page whichever others share it; `null` for other labels (the
/// page then uses the run's place).
pub fn slot(label: &str) -> Value {
    asgism_sim::controllers::names()
        .iter()
        .position(|n| *n == label)
        .map_or(Value::Null, Value::from)
}

fn run_json(run: &ReplayRun<'_>, scene: &Scene, budget: usize) -> Value {
    let rec = run.recording;
    let n = rec.samples.len();
    let idx = frame_indices(n, budget);
    let col = |f: &dyn Fn(usize) -> f64| arr(idx.iter().map(|&i| f(i)));
    let smp = |i: usize| &rec.samples[i];
    let mut frames = Map::new();
    frames.insert("t".into(), col(&|i| round_to(smp(i).t, 1e-4)));
    frames.insert("x".into(), col(&|i| round_to(smp(i).q[0], 1e-4)));
    frames.insert("y".into(), col(&|i| round_to(smp(i).q[1], 1e-4)));
    frames.insert("theta".into(), col(&|i| round_to(smp(i).q[2], 1e-4)));
    frames.insert(
        "ox".into(),
        col(&|i| round_to(smp(i).output_point[0], 1e-4)),
    );
    frames.insert(
        "oy".into(),
        col(&|i| round_to(smp(i).output_point[1], 1e-4)),
    );
    // Time series with, when decimated, each frame's min and max over its bucket
    // (samples from this frame up to the next one).
    let series: [(&str, &dyn Fn(usize) -> f64); 4] = [
        ("tau_r", &|i| smp(i).tau[0]),
        ("tau_l", &|i| smp(i).tau[1]),
        ("s", &|i| norm_s(rec, i)),
        ("cost", &|i| smp(i).cost),
    ];
    // Wheel rates: the page derives v and ω from them (with `L`, `R`); no bands (the
    // rates are integrated, smooth at a frame's scale), to keep the page light.
    frames.insert("dphi_r".into(), col(&|i| sig4(smp(i).dphi[0])));
    frames.insert("dphi_l".into(), col(&|i| sig4(smp(i).dphi[1])));
    let decimated = idx.len() < n;
    for (name, f) in series {
        frames.insert(name.into(), col(&|i| sig4(f(i))));
        if decimated {
            let (mut lo, mut hi) = (Vec::new(), Vec::new());
            for (j, &a) in idx.iter().enumerate() {
                let b = idx.get(j + 1).copied().unwrap_or(n).max(a + 1);
                let vals = (a..b).map(f).filter(|v| v.is_finite());
                let (l, h) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                    (l.min(v), h.max(v))
                });
                lo.push(sig4(if l.is_finite() { l } else { f64::NAN }));
                hi.push(sig4(if h.is_finite() { h } else { f64::NAN }));
            }
            frames.insert(format!("{name}_lo"), arr(lo));
            frames.insert(format!("{name}_hi"), arr(hi));
        }
    }
    let (flags, entries) = overlaps(rec, scene);
    let inside: Vec<Value> = idx
        .iter()
        .enumerate()
        .map(|(j, &a)| {
            let b = idx.get(j + 1).copied().unwrap_or(n).max(a + 1);
            Value::from(u8::from(flags[a..b].iter().any(|&f| f)))
        })
        .collect();
    frames.insert("inside".into(), Value::Array(inside));
    let collisions: Vec<Value> = entries
        .into_iter()
        .map(|(i, k)| {
            let s = &rec.samples[i];
            json!({
                "t": num(round_to(s.t, 1e-4)),
                "x": num(round_to(s.q[0], 1e-4)),
                "y": num(round_to(s.q[1], 1e-4)),
                "obstacle": k,
            })
        })
        .collect();
    let output_differs = rec.samples.iter().any(|s| {
        let d = (s.output_point[0] - s.q[0]).hypot(s.output_point[1] - s.q[1]);
        d.is_finite() && d > 1e-9
    });
    json!({
        "label": run.label,
        "slot": slot(run.label),
        "n_sliding": rec.n_sliding,
        "samples": n,
        "output_point": output_differs,
        "summary": run.summary.map(|s| serde_json::to_value(s).unwrap_or(Value::Null)),
        "frames": Value::Object(frames),
        "collisions": collisions,
    })
}

/// The replay data as a JSON value: title, scene (obstacle outlines of the forbidden
/// areas as polygons, start, goal, tolerance, footprint), vehicle shape and, per run,
/// decimated frames (`t`, `x`, `y`, `theta`, output point `ox`, `oy`, `tau_r`,
/// `tau_l`, `s` = ‖s‖, `cost`, with `*_lo`/`*_hi` bucket extremes when decimated, and
/// `inside` flags), the collision entries, the summary and the colour `slot`
/// ([`slot`]).
pub fn replay_value(
    runs: &[ReplayRun<'_>],
    scene: &Scene,
    vehicle: VehicleShape,
    title: &str,
) -> Value {
    let budget = frame_budget(runs.len());
    let runs = runs.iter().map(|r| run_value(r, scene, budget)).collect();
    replay_value_of_runs(runs, scene, vehicle, title)
}

/// One run's entry of [`replay_value`]'s `runs` with `budget` frames at most
/// ([`frame_budget`] of the number of runs), so that runs can be prepared apart (e.g.
/// each on the thread that ran it) and joined by [`replay_value_of_runs`].
pub fn run_value(run: &ReplayRun<'_>, scene: &Scene, budget: usize) -> Value {
    run_json(run, scene, budget)
}

/// [`replay_value`] from the runs' entries ([`run_value`]).
pub fn replay_value_of_runs(
    runs: Vec<Value>,
    scene: &Scene,
    vehicle: VehicleShape,
    title: &str,
) -> Value {
    // A map is drawn as its rectangles (polygons), one entry each.
    let mut obstacles: Vec<Value> = Vec::new();
    for p in &scene.penalties {
        p.obstacle.for_each_part(&mut |part| {
            let kind = match part {
                asgism_core::Obstacle::Ellipse { .. } => "ellipse",
                asgism_core::Obstacle::Circle { .. } => "circle",
                asgism_core::Obstacle::Polygon(_) | asgism_core::Obstacle::Map(_) => "polygon",
            };
            let outline: Vec<Value> = crate::charts::obstacle_outline(part)
                .unwrap_or_default()
                .into_iter()
                .map(|(x, y)| json!([num(round_to(x, 1e-4)), num(round_to(y, 1e-4))]))
                .collect();
            obstacles.push(json!({ "kind": kind, "outline": outline }));
        });
    }
    json!({
        "format": "asgism-replay/1",
        "title": title,
        "scene": {
            "name": scene.name,
            "start": [num(scene.start.x), num(scene.start.y)],
            "start_heading": num(scene.start_heading),
            "goal": [num(scene.goal.x), num(scene.goal.y)],
            "goal_tolerance": num(scene.goal_tolerance),
            "footprint_radius": num(scene.footprint_radius),
            "obstacles": obstacles,
        },
        "vehicle": {
            "half_track": num(vehicle.half_track),
            "wheel_radius": num(vehicle.wheel_radius),
        },
        "runs": runs,
    })
}

/// JSON text safe to place inside a `<script>` element: `<` (which JSON has only
/// inside strings) is written `\u003c`, so no `</script>` or `<!--` can appear.
fn script_safe(json: &str) -> String {
    json.replace('<', "\\u003c")
}

/// [`replay_value`] as JSON text, safe to embed in a `<script>` element.
pub fn replay_json(
    runs: &[ReplayRun<'_>],
    scene: &Scene,
    vehicle: VehicleShape,
    title: &str,
) -> String {
    let v = replay_value(runs, scene, vehicle, title);
    script_safe(&serde_json::to_string(&v).unwrap_or_else(|_| "null".into()))
}

/// HTML text with `&`, `<`, `>`, `"` escaped.
fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The whole self-contained page of replay data `value` ([`replay_value`], perhaps
/// with [`crate::layers::add_layers`]).
pub fn replay_html_of_value(value: &Value) -> String {
    let title = value["title"].as_str().unwrap_or("replay");
    let data = script_safe(&serde_json::to_string(value).unwrap_or_else(|_| "null".into()));
    fill_shell(&[
        ("<!--TITLE-->", &escape_html(title)),
        ("<!--CSS-->", &REPLAY_CSS.replace("</", "<\\/")),
        ("<!--DATA-->", &data),
        (
            "<!--SCRIPT-->",
            &REPLAY_JS.replace("</script", "<\\/script"),
        ),
    ])
}

/// Writes [`replay_html_of_value`] to `dir/file_name` as [`write_replay`] does.
pub fn write_replay_value(
    value: &Value,
    dir: &Path,
    file_name: &str,
) -> Result<PathBuf, PlotError> {
    let stem = file_name.strip_suffix(".html").unwrap_or(file_name);
    crate::render::check_stem(stem)?;
    std::fs::create_dir_all(dir)?;
    let dest = dir.join(file_name);
    crate::atomic::write_bytes(&dest, replay_html_of_value(value).as_bytes())?;
    Ok(dest)
}

/// The whole self-contained page.
pub fn replay_html(
    runs: &[ReplayRun<'_>],
    scene: &Scene,
    vehicle: VehicleShape,
    title: &str,
) -> String {
    replay_html_of_value(&replay_value(runs, scene, vehicle, title))
}

/// The page shell with every placeholder replaced, in one left-to-right pass (text
/// inserted for one placeholder is never searched for another).
fn fill_shell(marks: &[(&str, &str)]) -> String {
    let extra: usize = marks.iter().map(|(_, w)| w.len()).sum();
    let mut out = String::with_capacity(REPLAY_SHELL.len() + 2 * extra);
    let mut rest = REPLAY_SHELL;
    loop {
        let next = marks
            .iter()
            .filter_map(|(m, w)| rest.find(m).map(|i| (i, *m, *w)))
            .min_by_key(|(i, _, _)| *i);
        match next {
            Some((i, m, w)) => {
                out.push_str(&rest[..i]);
                out.push_str(w);
                rest = &rest[i + m.len()..];
            }
            None => break,
        }
    }
    out.push_str(rest);
    out
}

/// Writes [`replay_html`] to `dir/file_name` (creating `dir`), through a temporary
/// file renamed into place as every figure is. Returns the path written.
pub fn write_replay(
    runs: &[ReplayRun<'_>],
    scene: &Scene,
    vehicle: VehicleShape,
    title: &str,
    dir: &Path,
    file_name: &str,
) -> Result<PathBuf, PlotError> {
    write_replay_value(&replay_value(runs, scene, vehicle, title), dir, file_name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_indices_keep_first_and_last() {
        assert_eq!(frame_indices(0, 10), Vec::<usize>::new());
        assert_eq!(frame_indices(5, 10), vec![0, 1, 2, 3, 4]);
        let idx = frame_indices(6001, 2000);
        assert!(idx.len() <= 2000, "{}", idx.len());
        assert_eq!(idx[0], 0);
        assert_eq!(*idx.last().unwrap(), 6000);
    }

    #[test]
    fn rounding() {
        assert_eq!(round_to(1.234_56, 1e-4), 1.2346);
        assert_eq!(sig4(123_456.0), 123_500.0);
        assert!(round_to(f64::NAN, 1e-4).is_nan());
        assert_eq!(script_safe("\"</script>\""), "\"\\u003c/script>\"");
    }
}

//! Scenarios: parse (TOML) → override (`--set`) → validate → build.
//!
//! Errors are one line naming the file, the field and the value.

pub mod effects;
pub mod file;
pub mod map;
pub mod warnings;

pub use crate::controllers::{asg_ism::OutputSpec, ControllerSpec};
pub use crate::input::{locate, Check};

/// A scenario that could not be loaded: the input-error type shared with campaigns.
pub type ScenarioError = crate::input::InputError;

use crate::controllers;
use crate::encoder::EncoderSpec;
use crate::input::{self, one_line, short_num, toml_error};
use crate::scene::Scene;
use crate::simulation::SimConfig;
use asgism_core::obstacle::Polygon;
use asgism_core::{DiffDriveParams, Disturbance, Effects, EstimatorKind, Obstacle, Penalty};
use file::ScenarioFile;
use nalgebra::{Matrix2, SMatrix, Vector2};

/// The seed paper's example (section 8), as shipped in `scenarios/paper.toml`.
pub const PAPER_TOML: &str = include_str!("../../../../scenarios/paper.toml");

/// A validated scenario, ready to build and run.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Name.
    pub name: String,
    /// The effective file (after overrides), as written next to the results.
    pub file: ScenarioFile,
    /// Nominal model (the controller's).
    pub nominal: DiffDriveParams,
    /// True plant parameters.
    pub plant: DiffDriveParams,
    /// Disturbance acting on the plant.
    pub disturbance: Disturbance,
    /// Unmodelled plant effects (`[plant.hysteresis]`, `[plant.friction]`,
    /// `[plant.actuator]`); all off by default.
    pub effects: Effects,
    /// Quantised encoders (`[sensors.encoder]`); `None` = exact measurements.
    pub encoder: Option<EncoderSpec>,
    /// The wheel-rate estimator after the encoders (`[sensors.estimator]`, the
    /// recommended one by default with encoders); `None` without encoders.
    pub estimator: Option<EstimatorKind>,
    /// The chain's choices around the estimator (`[sensors.estimator]`'s `innovation`
    /// and `odometry`).
    pub chain: effects::ChainOptions,
    /// Measurement noise (`[sensors.noise]`): `σ` of position, heading, wheel angle,
    /// wheel rate (m, rad, rad, rad/s) and the seed; `None` = none.
    pub noise: Option<([f64; 4], u64)>,
    /// Start, goal and obstacles.
    pub scene: Scene,
    /// Cost weights `f_1..f_5`.
    pub weights: [f64; 5],
    /// Target heading for the full-state output (rad).
    pub goal_heading: f64,
    /// Controller.
    pub controller: ControllerSpec,
    /// Timing.
    pub sim: SimConfig,
    /// Record one step in this many.
    pub record_every: usize,
    /// Stop once the goal is reached.
    pub stop_at_goal: bool,
    /// Stop once inside the goal tolerance for this long without a break (s); 0 = never.
    pub settle_time: f64,
    /// Stop at the first collision.
    pub stop_at_collision: bool,
}

impl Scenario {
    /// The metrics of a run of this scenario, with its stop rules (`[simulation]`'s
    /// `stop_at_goal`, `settle_time`, `stop_at_collision`).
    pub fn metrics(&self) -> crate::metrics::Metrics<'_> {
        let mut m = crate::metrics::Metrics::new(&self.scene);
        m.stop_at_goal = self.stop_at_goal;
        m.settle_time = self.settle_time;
        m.stop_at_collision = self.stop_at_collision;
        m
    }

    /// The same scenario with another controller, named as in
    /// [`controllers::names`] (`asg-ism/full-state`, `asg-ism/look-ahead`, `apf`, `cbf`,
    /// `smc`, `dwa`): the effective file with that name's selecting keys
    /// ([`controllers::Descriptor::select`]: `controller.kind`, and `controller.output`
    /// for ASG-ISM) replaced, validated again. Every other field, including every
    /// controller's sub-table, is kept.
    pub fn with_controller(&self, name: &str) -> Result<Scenario, ScenarioError> {
        let Some(d) = controllers::descriptor(name) else {
            return Err(ScenarioError::Invalid {
                file: self.name.clone(),
                field: "controller".into(),
                value: format!("\"{name}\""),
                message: format!("must be one of {}", controllers::names().join(", ")),
            });
        };
        let f = select(&self.file, d.select).map_err(|message| ScenarioError::Invalid {
            file: self.name.clone(),
            field: "controller".into(),
            value: format!("\"{name}\""),
            message,
        })?;
        validate(f, &format!("{} (controller {name})", self.name))
    }
}

/// The file with `--set`-style `(dotted key, value)` pairs applied (string values).
fn select(f: &ScenarioFile, pairs: &[(&str, &str)]) -> Result<ScenarioFile, String> {
    let mut doc = toml::Value::try_from(f).map_err(|e| one_line(&e.to_string()))?;
    for (key, value) in pairs {
        let segs: Vec<&str> = key.split('.').collect();
        set_in(&mut doc, &segs, toml::Value::String(value.to_string()))?;
    }
    doc.try_into()
        .map_err(|e: toml::de::Error| one_line(e.message()))
}

/// Loads a scenario file, applies `--set` overrides and validates it.
pub fn load(
    path: &std::path::Path,
    overrides: &[(String, String)],
) -> Result<Scenario, ScenarioError> {
    let src = input::read(path)?;
    from_str_at(&src, &path.display().to_string(), overrides, path.parent())
}

/// Parses, overrides and validates scenario text; `file` names it in messages.
pub fn from_str(
    src: &str,
    file: &str,
    overrides: &[(String, String)],
) -> Result<Scenario, ScenarioError> {
    from_str_at(src, file, overrides, None)
}

/// [`from_str`] for text read from a file in `dir`: a relative `map.yaml` is taken
/// relative to `dir` (and made absolute); without `dir`, relative to the working
/// directory.
pub fn from_str_at(
    src: &str,
    file: &str,
    overrides: &[(String, String)],
    dir: Option<&std::path::Path>,
) -> Result<Scenario, ScenarioError> {
    let parsed = parse_file(src, file)?;
    let mut effective = if overrides.is_empty() {
        parsed
    } else {
        apply_overrides(src, file, overrides)?
    };
    map::resolve(&mut effective, dir);
    let origin = if overrides.is_empty() {
        file.to_string()
    } else {
        format!("{file} (with --set)")
    };
    validate(effective, &origin).map_err(|e| match e {
        // Name the override that set the field (or a field the message names), the
        // last one if several did; else point at the value in the file.
        ScenarioError::Invalid {
            field,
            value,
            message,
            ..
        } => match blamed_override(overrides, &field, &message) {
            Some((k, v)) => ScenarioError::Invalid {
                file: format!("{file}, --set {k}={v}"),
                field,
                value,
                message,
            },
            None => ScenarioError::Invalid {
                file: origin.clone(),
                field,
                value,
                message,
            }
            .located(src, file),
        },
        e => e,
    })
}

/// The top-level tables and keys of a scenario file.
const TOP_LEVEL: [&str; 12] = [
    "name",
    "description",
    "vehicle",
    "plant",
    "disturbance",
    "start",
    "goal",
    "cost",
    "obstacles",
    "controller",
    "simulation",
    "map",
];

/// The override at fault for an error on `field`: the last one whose key is a prefix
/// of `field` (segment by segment), else the last one whose key is a prefix of a field
/// the message names (`simulation.dt` in "… of simulation.dt = 0.001 …").
fn blamed_override<'o>(
    overrides: &'o [(String, String)],
    field: &str,
    message: &str,
) -> Option<&'o (String, String)> {
    let last = |f: &str| overrides.iter().rev().find(|(k, _)| same_prefix(k, f));
    last(field).or_else(|| {
        message
            .split(|ch: char| !(ch.is_alphanumeric() || matches!(ch, '.' | '_' | '[' | ']')))
            .map(|t| t.trim_end_matches('.'))
            .filter(|t| {
                t.split_once('.')
                    .is_some_and(|(top, _)| TOP_LEVEL.contains(&top))
            })
            .filter_map(last)
            .max_by_key(|hit| overrides.iter().position(|o| std::ptr::eq(o, *hit)))
    })
}

/// The built-in paper scenario.
pub fn paper() -> Scenario {
    from_str(PAPER_TOML, "built-in paper scenario", &[]).expect("the built-in scenario is valid")
}

fn parse_file(src: &str, file: &str) -> Result<ScenarioFile, ScenarioError> {
    input::parse_toml(src, file)
}

/// Parses a `--set` value: a TOML value if it parses as one, else a bare string.
fn parse_value(v: &str) -> toml::Value {
    match toml::from_str::<toml::Table>(&format!("v = {v}")) {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or_else(|| toml::Value::String(v.into())),
        Err(_) => toml::Value::String(v.into()),
    }
}

fn apply_overrides(
    src: &str,
    file: &str,
    overrides: &[(String, String)],
) -> Result<ScenarioFile, ScenarioError> {
    let mut root: toml::Table = toml::from_str(src).map_err(|e| toml_error(src, file, ".", &e))?;
    for (key, value) in overrides {
        let err = |message: String| ScenarioError::Override {
            key: key.clone(),
            value: value.clone(),
            message,
        };
        let segs: Vec<&str> = key.split('.').collect();
        if segs.iter().any(|s| s.is_empty()) {
            return Err(err("empty path segment".into()));
        }
        set_path(&mut root, &segs, parse_value(value)).map_err(err)?;
    }
    let doc = toml::Value::Table(root);
    serde_path_to_error::deserialize::<_, ScenarioFile>(doc).map_err(|e| {
        let field = e.path().to_string();
        // The last override that touched the field is the one that counts.
        let hit = overrides.iter().rev().find(|(k, _)| same_prefix(k, &field));
        match hit {
            Some((k, v)) => ScenarioError::Override {
                key: k.clone(),
                value: v.clone(),
                message: one_line(&e.inner().to_string()),
            },
            None => ScenarioError::Parse {
                file: file.into(),
                line: 0,
                column: 0,
                field,
                message: one_line(e.inner().message()),
            },
        }
    })
}

/// Whether one dotted path is a prefix of the other, segment by segment
/// (`controller.rho` is not a prefix of `controller.rho0`; `obstacles.0` matches `obstacles[0]`).
fn same_prefix(a: &str, b: &str) -> bool {
    let segs = |s: &str| -> Vec<String> {
        s.replace('[', ".")
            .replace(']', "")
            .split('.')
            .filter(|x| !x.is_empty())
            .map(str::to_string)
            .collect()
    };
    let (a, b) = (segs(a), segs(b));
    a.iter().zip(&b).all(|(x, y)| x == y)
}

fn set_path(root: &mut toml::Table, segs: &[&str], value: toml::Value) -> Result<(), String> {
    let mut doc = toml::Value::Table(std::mem::take(root));
    let r = set_in(&mut doc, segs, value);
    if let toml::Value::Table(t) = doc {
        *root = t;
    }
    r
}

/// Sets `segs` (table keys or array indices) below `node`, creating missing tables.
fn set_in(node: &mut toml::Value, segs: &[&str], value: toml::Value) -> Result<(), String> {
    let (seg, rest) = segs.split_first().expect("non-empty path");
    let child = match node {
        toml::Value::Table(t) => {
            if rest.is_empty() {
                t.insert(seg.to_string(), value);
                return Ok(());
            }
            t.entry(seg.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()))
        }
        toml::Value::Array(a) => {
            let k: usize = seg
                .parse()
                .map_err(|_| format!("`{seg}` is not an array index"))?;
            let n = a.len();
            let slot = a
                .get_mut(k)
                .ok_or_else(|| format!("index {k} is out of range (the array has {n} entries)"))?;
            if rest.is_empty() {
                *slot = value;
                return Ok(());
            }
            slot
        }
        _ => {
            return Err(format!(
                "cannot set `{seg}` inside a value that is not a table or array"
            ))
        }
    };
    set_in(child, rest, value)
}

/// A coordinate (m): finite and within ±[`MAX_COORDINATE`].
fn coordinate(c: &Check, field: &str, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() && v.abs() <= MAX_COORDINATE {
        Ok(v)
    } else {
        Err(c.fail(
            field,
            short_num(v),
            "must be a coordinate within ±1e6 m (a finite number, |v| ≤ 1e6)",
        ))
    }
}

/// Whether a symmetric 2×2 matrix is positive definite, tested on the matrix scaled by
/// its largest entry (Sylvester's criterion: `a₀₀ > 0` and `det > 0`), so that the
/// answer does not depend on the units: `1e-200·I` is positive definite, although its
/// determinant 1e-400 underflows to 0.
pub fn positive_definite(m: &Matrix2<f64>) -> bool {
    let scale = m.abs().max();
    if !(scale > 0.0 && scale.is_finite()) {
        return false;
    }
    let n = m / scale;
    n[(0, 0)] > 0.0 && n.determinant() > 0.0
}

fn vehicle_params(
    c: &Check,
    prefix: &str,
    v: &DiffDriveParams,
) -> Result<DiffDriveParams, ScenarioError> {
    let f = |n: &str| format!("{prefix}.{n}");
    Ok(DiffDriveParams {
        m_c: c.positive(&f("m_c"), v.m_c)?,
        m_w: c.positive(&f("m_w"), v.m_w)?,
        i_c: c.positive(&f("i_c"), v.i_c)?,
        i_w: c.positive(&f("i_w"), v.i_w)?,
        i_m: c.positive(&f("i_m"), v.i_m)?,
        d: c.finite(&f("d"), v.d)?,
        l: c.positive(&f("l"), v.l)?,
        r: c.positive(&f("r"), v.r)?,
    })
}

fn obstacle(
    c: &Check,
    i: usize,
    o: &file::ObstacleFile,
    cost: &file::CostFile,
) -> Result<Penalty, ScenarioError> {
    let f = |n: &str| format!("obstacles[{i}].{n}");
    let kind = c.one_of(&f("kind"), &o.kind, &["ellipse", "circle", "polygon"])?;
    let chi = c.margin(&f("chi"), o.chi.unwrap_or(cost.chi))?;
    let mu = c.non_negative(&f("mu"), o.mu.unwrap_or(cost.mu))?;
    let eps = c.positive(&f("eps"), o.eps.unwrap_or(cost.eps))?;
    let unused = |name: &str, present: bool| {
        if present {
            Err(c.fail(&f(name), "(set)", &format!("is not used by a {kind}")))
        } else {
            Ok(())
        }
    };
    let need = |name: &str| c.fail(&f(name), "(missing)", &format!("is required for a {kind}"));
    let center = |cen: Option<[f64; 2]>| -> Result<Vector2<f64>, ScenarioError> {
        let cen = cen.ok_or_else(|| need("center"))?;
        for (k, v) in cen.iter().enumerate() {
            coordinate(c, &format!("obstacles[{i}].center[{k}]"), *v)?;
        }
        Ok(Vector2::new(cen[0], cen[1]))
    };
    let shape = match kind {
        "ellipse" => {
            unused("radius", o.radius.is_some())?;
            unused("half_planes", o.half_planes.is_some())?;
            let cen = center(o.center)?;
            let a = o.a.ok_or_else(|| need("a"))?;
            let m = Matrix2::new(a[0][0], a[0][1], a[1][0], a[1][1]);
            let shown = format!("[[{}, {}], [{}, {}]]", a[0][0], a[0][1], a[1][0], a[1][1]);
            if !m.iter().all(|v| v.is_finite()) {
                return Err(c.fail(&f("a"), shown, "must be finite"));
            }
            if (m[(0, 1)] - m[(1, 0)]).abs() > 1e-12 * m.abs().max() {
                return Err(c.fail(&f("a"), shown, "must be symmetric"));
            }
            if !positive_definite(&m) {
                return Err(c.fail(&f("a"), shown, "must be positive definite"));
            }
            // The semi-axes 1/√λ (m) of the eigenvalues λ: within the coordinate range.
            let e = m.symmetric_eigenvalues();
            let axes = [1.0 / e.max().sqrt(), 1.0 / e.min().sqrt()];
            if !(axes[0] >= 1e-6 && axes[1] <= MAX_COORDINATE) {
                return Err(c.fail(
                    &f("a"),
                    shown,
                    &format!(
                        "gives semi-axes {} m and {} m: each must be within [1e-6, 1e6] m (eigenvalues of a within [1e-12, 1e12] m⁻²)",
                        short_num(axes[0]),
                        short_num(axes[1])
                    ),
                ));
            }
            Obstacle::Ellipse {
                center: cen,
                a: m,
                chi,
            }
        }
        "circle" => {
            unused("a", o.a.is_some())?;
            unused("half_planes", o.half_planes.is_some())?;
            let cen = center(o.center)?;
            let r = c.positive(&f("radius"), o.radius.ok_or_else(|| need("radius"))?)?;
            Obstacle::Circle {
                center: cen,
                radius: r,
                chi,
            }
        }
        _ => {
            unused("center", o.center.is_some())?;
            unused("a", o.a.is_some())?;
            unused("radius", o.radius.is_some())?;
            let hp = o.half_planes.as_ref().ok_or_else(|| need("half_planes"))?;
            let shown = format!("{hp:?}");
            for (k, h) in hp.iter().enumerate() {
                let n = h[0].hypot(h[1]);
                if n > 0.0 && (h[2] / n).abs() > MAX_COORDINATE {
                    return Err(c.fail(
                        &format!("obstacles[{i}].half_planes[{k}]"),
                        format!("{h:?}"),
                        "lies farther than 1e6 m from the origin (|b| / ‖n‖ must be ≤ 1e6 m)",
                    ));
                }
            }
            let planes: Vec<(Vector2<f64>, f64)> = hp
                .iter()
                .map(|h| (Vector2::new(h[0], h[1]), h[2]))
                .collect();
            let poly = Polygon::from_half_planes(&planes, chi)
                .map_err(|e| c.fail(&f("half_planes"), &shown, &e.to_string()))?;
            Obstacle::Polygon(poly)
        }
    };
    Ok(Penalty {
        obstacle: shape,
        mu,
        eps,
    })
}

/// Most integration steps a scenario may ask for, `simulation.duration /
/// simulation.dt` (memory does not grow with them: only recorded rows are kept).
pub const MAX_STEPS: usize = 1_000_000_000;

/// Most rows a run may record, `simulation.duration / simulation.record_period + 1`:
/// each row is held in memory until the run ends (152 bytes, so 152 MB at the cap) and
/// written to `trajectory.csv` (about 300 bytes a row). `asgism compare` holds one
/// recording per controller and refuses more than this in total.
pub const MAX_RECORDED_ROWS: usize = 1_000_000;

/// Largest coordinate magnitude (m) of the start, the goal, an obstacle centre and a
/// half-plane's distance from the origin: |x|, |y| ≤ 1e6 m, the default
/// `simulation.divergence_bound`. Far beyond any scene, far from where squares of
/// distances overflow (1e154).
pub const MAX_COORDINATE: f64 = 1e6;

/// Rows recorded over `steps` integration steps, one every `record_every` (the start,
/// every `record_every`-th step, and no more).
pub fn recorded_rows(steps: usize, record_every: usize) -> usize {
    steps.div_ceil(record_every.max(1)) + 1
}

/// The row cap: `rows` recorded `runs` times at once must not exceed
/// [`MAX_RECORDED_ROWS`] in all. The error names `simulation.record_period`, the
/// duration and the cap.
fn rows_within_cap(
    c: &Check,
    record_period: f64,
    duration: f64,
    rows: usize,
    runs: usize,
) -> Result<(), ScenarioError> {
    let total = rows.saturating_mul(runs);
    if total <= MAX_RECORDED_ROWS {
        return Ok(());
    }
    let what = if runs == 1 {
        format!("records {rows} rows")
    } else {
        format!("records {rows} rows for each of {runs} controllers, {total} in all,")
    };
    Err(c.fail(
        "simulation.record_period",
        short_num(record_period),
        &format!(
            "{what} over simulation.duration = {} (duration / record_period + 1 a run), more than the cap of {MAX_RECORDED_ROWS} rows ({} MB in memory)",
            short_num(duration),
            MAX_RECORDED_ROWS * std::mem::size_of::<crate::record::Sample>() / 1_000_000
        ),
    ))
}

impl Scenario {
    /// Rows the run records (`trajectory.csv` has one more, its header).
    pub fn recorded_rows(&self) -> usize {
        recorded_rows(self.sim.n_steps(), self.record_every)
    }

    /// Whether `runs` recordings of this scenario held at once (`asgism compare` holds
    /// one per controller) stay within [`MAX_RECORDED_ROWS`] in all; the error names
    /// the scenario as `origin`.
    pub fn check_recorded_rows(&self, runs: usize, origin: &str) -> Result<(), ScenarioError> {
        let c = Check { file: origin };
        rows_within_cap(
            &c,
            self.file.simulation.record_period,
            self.sim.duration,
            self.recorded_rows(),
            runs,
        )
    }
}

/// Validates a parsed file; `file` names it in messages.
pub fn validate(f: ScenarioFile, file: &str) -> Result<Scenario, ScenarioError> {
    let c = Check { file };
    c.name("name", &f.name)?;
    let nominal = vehicle_params(&c, "vehicle", &f.vehicle)?;
    let p = &f.plant;
    let v = &f.vehicle;
    let plant_file = DiffDriveParams {
        m_c: p.m_c.unwrap_or(v.m_c),
        m_w: p.m_w.unwrap_or(v.m_w),
        i_c: p.i_c.unwrap_or(v.i_c),
        i_w: p.i_w.unwrap_or(v.i_w),
        i_m: p.i_m.unwrap_or(v.i_m),
        d: p.d.unwrap_or(v.d),
        l: p.l.unwrap_or(v.l),
        r: p.r.unwrap_or(v.r),
    };
    let plant = vehicle_params(&c, "plant", &plant_file)?;

    let d = &f.disturbance;
    let disturbance = match c.one_of(
        "disturbance.kind",
        &d.kind,
        &["none", "viscous", "sinusoidal"],
    )? {
        "none" => Disturbance::None,
        "viscous" => {
            c.finite("disturbance.gain", d.gain)?;
            for (r, row) in d.theta.iter().enumerate() {
                for (k, x) in row.iter().enumerate() {
                    c.finite(&format!("disturbance.theta[{r}][{k}]"), *x)?;
                }
            }
            let t = SMatrix::<f64, 2, 5>::from_fn(|r, k| d.theta[r][k]);
            Disturbance::Viscous {
                gain: d.gain,
                theta: t,
            }
        }
        _ => {
            for k in 0..2 {
                c.finite(&format!("disturbance.amplitude[{k}]"), d.amplitude[k])?;
                c.finite(&format!("disturbance.phase[{k}]"), d.phase[k])?;
            }
            c.non_negative("disturbance.frequency", d.frequency)?;
            Disturbance::Sinusoidal {
                amplitude: Vector2::new(d.amplitude[0], d.amplitude[1]),
                frequency: d.frequency,
                phase: Vector2::new(d.phase[0], d.phase[1]),
            }
        }
    };

    let start = Vector2::new(
        coordinate(&c, "start.x", f.start.x)?,
        coordinate(&c, "start.y", f.start.y)?,
    );
    let heading = c.finite("start.heading", f.start.heading)?;
    let goal = Vector2::new(
        coordinate(&c, "goal.x", f.goal.x)?,
        coordinate(&c, "goal.y", f.goal.y)?,
    );
    let goal_heading = c.finite("goal.heading", f.goal.heading)?;
    let tol = c.positive("goal.tolerance", f.goal.tolerance)?;

    for (k, w) in f.cost.weights.iter().enumerate() {
        c.non_negative(&format!("cost.weights[{k}]"), *w)?;
    }
    c.margin("cost.chi", f.cost.chi)?;
    c.positive("cost.eps", f.cost.eps)?;
    c.non_negative("cost.mu", f.cost.mu)?;
    let penalties = f
        .obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| obstacle(&c, i, o, &f.cost))
        .collect::<Result<Vec<_>, _>>()?;
    let mut penalties = penalties;
    if let Some(m) = &f.map {
        penalties.extend(map::penalties(&c, m, &f.cost)?);
    }

    let controller = controllers::validate(&c, &f)?;

    let s = &f.simulation;
    let duration = c.positive("simulation.duration", s.duration)?;
    let dt = c.positive("simulation.dt", s.dt)?;
    c.at_most_duration("simulation.dt", dt, duration)?;
    let steps = duration / dt;
    if steps > MAX_STEPS as f64 {
        return Err(c.fail(
            "simulation.duration",
            short_num(duration),
            &format!(
                "gives {} integration steps of simulation.dt = {}, more than the cap of {} (1e9)",
                short_num(steps.round()),
                short_num(dt),
                MAX_STEPS
            ),
        ));
    }
    let steps_per_control = c.multiple_of("simulation.control_period", s.control_period, dt)?;
    c.at_most_duration("simulation.control_period", s.control_period, duration)?;
    let record_every = c.multiple_of("simulation.record_period", s.record_period, dt)?;
    c.at_most_duration("simulation.record_period", s.record_period, duration)?;
    rows_within_cap(
        &c,
        s.record_period,
        duration,
        recorded_rows(steps.round() as usize, record_every),
        1,
    )?;
    let divergence_bound = c.positive("simulation.divergence_bound", s.divergence_bound)?;
    let limit = c.non_negative("simulation.torque_limit", s.torque_limit)?;
    let footprint_radius = c.non_negative("simulation.footprint_radius", s.footprint_radius)?;
    let settle_time = c.non_negative("simulation.settle_time", s.settle_time)?;
    let plant_effects = effects::effects(&c, &f, &plant, dt)?;
    let encoder = effects::encoder(&c, &f.sensors)?;
    let (estimator, chain) = effects::estimator(&c, &f.sensors, s.control_period)?;
    let noise = effects::noise(&c, &f.sensors)?;

    let sc = Scenario {
        name: f.name.clone(),
        nominal,
        plant,
        disturbance,
        effects: plant_effects,
        encoder,
        estimator,
        chain,
        noise,
        scene: Scene {
            name: f.name.clone(),
            start,
            start_heading: heading,
            goal,
            goal_tolerance: tol,
            penalties,
            footprint_radius,
        },
        weights: f.cost.weights,
        goal_heading,
        controller,
        sim: SimConfig {
            duration,
            dt,
            steps_per_control,
            divergence_bound,
            torque_limit: if limit > 0.0 { Some(limit) } else { None },
        },
        record_every,
        stop_at_goal: s.stop_at_goal,
        settle_time,
        stop_at_collision: s.stop_at_collision,
        file: f,
    };
    sc.controller.check_scenario(&c, &sc)?;
    Ok(sc)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shipped, documented file states exactly the code's defaults.
    #[test]
    fn paper_toml_states_the_defaults() {
        let parsed: ScenarioFile = toml::from_str(PAPER_TOML).unwrap();
        let want = ScenarioFile {
            description: parsed.description.clone(),
            ..ScenarioFile::default()
        };
        assert_eq!(parsed, want);
        let empty: ScenarioFile = toml::from_str("").unwrap();
        assert_eq!(validate(empty, "empty").unwrap().scene, paper().scene);
    }

    #[test]
    fn lookahead_file_differs_only_in_name_description_and_output() {
        let la: ScenarioFile =
            toml::from_str(include_str!("../../../../scenarios/paper-lookahead.toml")).unwrap();
        let mut want = ScenarioFile::default();
        want.controller.output = "look-ahead".into();
        want.name = la.name.clone();
        want.description = la.description.clone();
        assert_eq!(la, want);
        assert_eq!(la.name, "paper-lookahead");
    }

    #[test]
    fn errors_are_one_line_and_name_the_field() {
        let e = from_str("[vehicle]\nm_c = \"heavy\"\n", "x.toml", &[])
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("x.toml:2:7: vehicle.m_c:"), "{e}");
        assert!(!e.contains('\n'));
        let e = from_str(
            "[[obstacles]]\nkind = \"ellipse\"\ncenter = [0, 0]\na = [[1, 0], [0, -1]]\n",
            "y.toml",
            &[],
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .contains("obstacles[0].a = [[1, 0], [0, -1]]: must be positive definite"),
            "{e}"
        );
    }
}

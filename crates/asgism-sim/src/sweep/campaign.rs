//! Loading and validating a campaign: file → [`CampaignFile`] → [`Campaign`].
//!
//! Errors are one line naming the file, the field and the value, like scenario errors.

use super::dist::{Check, Domain};
pub use super::dist::{Dist, Field, ObstacleField};
use super::file::{CampaignFile, DistFile};
use crate::controllers;
use crate::input::{self, split_key_value, InputError};
use crate::scenario::effects::{min_eigenvalue, MAX_COUNTS, RK4_STABLE};
use crate::scenario::{self, Scenario, ScenarioError, PAPER_TOML};
use asgism_core::control::asg_ism_safe::bounding_circle;
use asgism_core::{BoucWen, DiffDriveParams, DryFriction};
use nalgebra::Vector2;
use std::path::{Path, PathBuf};

mod effects;
use effects::{effects, friction, hysteresis};

/// The name of the built-in base scenario in a campaign's `scenario` field.
pub const BUILTIN_PAPER: &str = "builtin:paper";

/// Largest number of samples of a campaign (and of `--samples`): 10⁶. The end of a
/// sweep (the resume check, the sort of `samples.csv` and the summary's quantiles) holds
/// every row in memory, 2.8 to 3.7 times the size of `samples.csv`; 10⁶ samples of five
/// controllers were measured to end at 3.4 GB (`bench/sweep_memory.sh`,
/// `docs/reliability.md`). Memory while sampling does not grow with the count.
pub const MAX_SAMPLES: u64 = 1_000_000;

/// Largest number of random circles per sample.
pub const MAX_CIRCLES: usize = 64;

/// A campaign that could not be loaded. Every message is one line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CampaignError {
    /// The campaign file itself: unreadable, malformed, or a value out of range (the
    /// input-error type shared with scenarios).
    #[error(transparent)]
    Input(#[from] InputError),
    /// The base scenario (with the campaign's `set` and a controller) is invalid.
    /// Shown like [`InputError`]: names escaped, the value also shortened.
    #[error("{}: {} = {}: {source}", input::escape_control(.file), input::escape_control(.field), input::printable(.value))]
    Scenario {
        /// Campaign file name.
        file: String,
        /// The campaign field that led to the scenario (`scenario`, `set[i]`, `controllers[i]`).
        field: String,
        /// Its value.
        value: String,
        /// The scenario's own one-line error.
        source: Box<ScenarioError>,
    },
}

/// Parses campaign text into the file structure; `file` names it in messages.
pub fn parse(src: &str, file: &str) -> Result<CampaignFile, CampaignError> {
    Ok(input::parse_toml(src, file)?)
}

/// What success means for a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Success {
    /// Reached the goal, never collided, no numerical failure.
    ReachedSafe,
    /// Reached the goal, no numerical failure.
    Reached,
    /// Never collided, no numerical failure.
    Safe,
}

impl Success {
    /// The name used in campaign files.
    pub fn name(self) -> &'static str {
        match self {
            Success::ReachedSafe => "reached-safe",
            Success::Reached => "reached",
            Success::Safe => "safe",
        }
    }
    /// A sentence for reports.
    pub fn describe(self) -> &'static str {
        match self {
            Success::ReachedSafe => {
                "the goal reached (within its tolerance at the end), no collision, no numerical failure"
            }
            Success::Reached => "the goal reached (within its tolerance at the end), no numerical failure",
            Success::Safe => "no collision and no numerical failure",
        }
    }
    /// Whether a run with these outcomes succeeded.
    pub fn judge(self, reached: bool, collided: bool, failed: bool) -> bool {
        !failed
            && match self {
                Success::ReachedSafe => reached && !collided,
                Success::Reached => reached,
                Success::Safe => !collided,
            }
    }
}

/// One controller of the campaign and the base scenario that runs it.
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerEntry {
    /// The name given in the campaign (the `controller` column of `samples.csv`).
    pub name: String,
    /// The base scenario with the campaign's `set` and this controller selected.
    pub scenario: Scenario,
}

/// A validated campaign, ready to sample and run.
#[derive(Clone, Debug, PartialEq)]
pub struct Campaign {
    /// Name.
    pub name: String,
    /// Free text.
    pub description: String,
    /// The campaign file's text, verbatim.
    pub text: String,
    /// How the campaign file is named in messages.
    pub file: String,
    /// The `scenario` field as written.
    pub scenario_ref: String,
    /// The base scenario's text, verbatim (the built-in text for `builtin:paper`).
    pub base_text: String,
    /// How the base scenario is named in messages.
    pub base_file: String,
    /// The directory a relative path in the base scenario (its `[map]`'s `yaml`) is
    /// resolved against: the base scenario file's directory (`None` for `builtin:paper`).
    /// A sweep stores it (absolute) in `sweep.json`, so that `run --from-sweep` finds the
    /// map from the sweep directory.
    pub base_dir: Option<PathBuf>,
    /// The base scenario with the campaign's `set` (and its own controller).
    pub base: Scenario,
    /// Number of samples.
    pub samples: u64,
    /// Campaign seed.
    pub seed: u64,
    /// Controllers, in campaign order.
    pub controllers: Vec<ControllerEntry>,
    /// Success criterion.
    pub success: Success,
    /// Bins of the uncertainty level.
    pub bins: usize,
    /// Sampled plant parameters (`plant.*`), in the order m_c, m_w, i_c, i_w, i_m, d, l, r.
    pub plant: Vec<Field>,
    /// `disturbance.scale`.
    pub disturbance_scale: Option<Field>,
    /// `disturbance.piecewise.{amplitude, period}`.
    pub piecewise: Option<[Field; 2]>,
    /// `disturbance.sinusoidal.{amplitude, frequency, phase}`.
    pub sinusoidal: Option<[Field; 3]>,
    /// `noise.{position, heading, wheel_angle, wheel_rate}` (None = exact measurements).
    pub noise: [Option<Field>; 4],
    /// `[plant.hysteresis]`: the sampled Bouc–Wen hysteresis (on in every sample when
    /// present).
    pub hysteresis: Option<SampledEffect<BoucWen>>,
    /// `[plant.friction]`: the sampled dry friction (on in every sample when present).
    pub friction: Option<SampledEffect<DryFriction>>,
    /// `plant.actuator.time_constant`: the sampled actuator lag `T_a` (s).
    pub actuator_lag: Option<Field>,
    /// `sensors.encoder.counts`: the sampled encoder resolution (counts/rev).
    pub encoder_counts: Option<Field>,
    /// `simulation.control_period`.
    pub control_period: Option<Field>,
    /// `simulation.torque_limit`.
    pub torque_limit: Option<Field>,
    /// `start.{x, y, heading}`.
    pub start: Vec<Field>,
    /// The random obstacle field.
    pub obstacles: Option<ObstacleField>,
    /// `[free_space]`: starts and goals drawn in the base scene's free space.
    pub free_space: Option<FreeSpace>,
    /// Upper bound of the uncertainty level implied by the `[plant]` distributions.
    pub uncertainty_bound: f64,
}

/// A sampled effect table (`[plant.hysteresis]`, `[plant.friction]`): the model every
/// sample starts from and the keys drawn per sample.
#[derive(Clone, Debug, PartialEq)]
pub struct SampledEffect<M> {
    /// The base scenario's model, or the scenario table's default when the base has
    /// none: the value of every key the campaign does not sample.
    pub base: M,
    /// The sampled keys (`plant.hysteresis.k`, …), in the model's key order; each is a
    /// `samples.csv` column.
    pub fields: Vec<Field>,
}

/// Where the base scenario comes from.
#[derive(Clone, Copy, Debug)]
pub enum BaseSource<'a> {
    /// Resolve the campaign's `scenario` field (relative to this directory).
    Resolve(&'a Path),
    /// Use this text, named by this label (a stored sweep's `base-scenario.toml`); a
    /// relative path in it (a map) is relative to the label's directory.
    Text(&'a str, &'a str),
    /// A stored sweep's base scenario: its text, its label, and the directory a relative
    /// path in it (a map) is resolved against ([`Campaign::base_dir`] when the sweep
    /// ran; `None`: the label's directory).
    Stored {
        /// The base scenario's text.
        text: &'a str,
        /// How it is named in messages.
        label: &'a str,
        /// The directory of its relative paths.
        dir: Option<&'a Path>,
    },
}

/// The `--set` overrides that select controller `name` in a scenario, or `None` if no
/// controller has that name.
///
/// `base` keeps the scenario's own controller; a registered name
/// ([`controllers::names`]) gives its [`Descriptor::select`](controllers::Descriptor)
/// keys; a bare `controller.kind` value ([`controllers::kinds`], e.g. `asg-ism`) sets only
/// `controller.kind`.
pub fn controller_overrides(name: &str) -> Option<Vec<(String, String)>> {
    let kv = |k: &str, v: &str| (k.to_string(), v.to_string());
    if name == "base" {
        Some(Vec::new())
    } else if let Some(d) = controllers::descriptor(name) {
        Some(d.select.iter().map(|(k, v)| kv(k, v)).collect())
    } else if controllers::kinds().contains(&name) {
        Some(vec![kv("controller.kind", name)])
    } else {
        None
    }
}

impl Campaign {
    /// Loads a campaign file and its base scenario.
    pub fn load(path: &Path) -> Result<Campaign, CampaignError> {
        let file = path.display().to_string();
        let text = input::read(path)?;
        let dir = path.parent().unwrap_or(Path::new(""));
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "campaign".into());
        Campaign::from_text(&text, &file, &stem, BaseSource::Resolve(dir))
    }

    /// Validates campaign text; `file` names it in messages, `stem` is the default name.
    /// An out-of-range value is located (`file:line:column`) in the text.
    pub fn from_text(
        text: &str,
        file: &str,
        stem: &str,
        base: BaseSource<'_>,
    ) -> Result<Campaign, CampaignError> {
        Campaign::from_text_unlocated(text, file, stem, base).map_err(|e| match e {
            CampaignError::Input(e) => CampaignError::Input(e.located(text, file)),
            other => other,
        })
    }

    fn from_text_unlocated(
        text: &str,
        file: &str,
        stem: &str,
        base: BaseSource<'_>,
    ) -> Result<Campaign, CampaignError> {
        let f = parse(text, file)?;
        let c = Check {
            input: input::Check { file },
        };
        // The sections in the order their errors are reported.
        let (base_text, base_file, resolve_dir, base_dir) = base_text(&f, &c, base)?;
        let sets = sets(&f, &c)?;
        // A map of the base scenario is relative to the scenario's file.
        let base_sc = scenario::from_str_at(&base_text, &base_file, &sets, resolve_dir.as_deref())
            .map_err(|e| {
                if f.set.is_empty() {
                    c.scenario_err("scenario", &f.scenario, e)
                } else {
                    c.scenario_err("set", &f.set.join(", "), e)
                }
            })?;
        let controllers = controllers(
            &f,
            &c,
            &sets,
            &base_text,
            &base_file,
            resolve_dir.as_deref(),
        )?;
        let success = run_settings(&f, &c)?;
        let (plant, uncertainty_bound) = plant(&f, &c, &base_sc)?;
        let (disturbance_scale, piecewise, sinusoidal) = disturbance(&f, &c)?;
        let noise = noise(&f, &c)?;
        let hysteresis = hysteresis(&f, &c, &base_sc)?;
        let friction = friction(&f, &c, &base_sc, &plant)?;
        let (actuator_lag, encoder_counts) = effects(&f, &c, &base_sc)?;
        let (control_period, torque_limit) = simulation(&f, &c, &base_sc)?;
        let start = start(&f, &c, &base_sc)?;
        let obstacles = obstacles(&f, &c, &base_sc)?;
        let free_space = free_space(&f, &c, &base_sc)?;
        let name = name(&f, &c, stem)?;
        Ok(Campaign {
            name,
            description: f.description.clone(),
            text: text.to_string(),
            file: file.to_string(),
            scenario_ref: f.scenario.clone(),
            base_text,
            base_file,
            base_dir,
            base: base_sc,
            samples: f.samples,
            seed: f.seed,
            controllers,
            success,
            bins: f.bins,
            plant,
            disturbance_scale,
            piecewise,
            sinusoidal,
            noise,
            hysteresis,
            friction,
            actuator_lag,
            encoder_counts,
            control_period,
            torque_limit,
            start,
            obstacles,
            free_space,
            uncertainty_bound,
        })
    }

    /// The controller names, in campaign order.
    pub fn controller_names(&self) -> Vec<&str> {
        self.controllers.iter().map(|c| c.name.as_str()).collect()
    }

    /// The position of controller `name`, if the campaign runs it.
    pub fn controller_index(&self, name: &str) -> Option<usize> {
        self.controllers.iter().position(|c| c.name == name)
    }
}

impl Check<'_> {
    /// A base scenario that is invalid with campaign field `field` = `value`.
    fn scenario_err(&self, field: &str, value: &str, source: ScenarioError) -> CampaignError {
        CampaignError::Scenario {
            file: self.input.file.into(),
            field: field.into(),
            value: format!("\"{value}\""),
            source: Box::new(source),
        }
    }
}

/// The base scenario's text, how it is named in messages, the directory its relative
/// paths are resolved against, and the directory kept as [`Campaign::base_dir`].
type BaseText = (String, String, Option<PathBuf>, Option<PathBuf>);

/// `scenario`: the base scenario ([`BaseText`]).
fn base_text(f: &CampaignFile, c: &Check, base: BaseSource<'_>) -> Result<BaseText, CampaignError> {
    let parent = |label: &str| Path::new(label).parent().map(Path::to_path_buf);
    Ok(match base {
        BaseSource::Text(t, label) => (t.to_string(), label.to_string(), parent(label), None),
        BaseSource::Stored { text, label, dir } => (
            text.to_string(),
            label.to_string(),
            dir.map(Path::to_path_buf).or_else(|| parent(label)),
            dir.map(Path::to_path_buf),
        ),
        BaseSource::Resolve(dir) if f.scenario == BUILTIN_PAPER => {
            let _ = dir;
            (
                PAPER_TOML.to_string(),
                BUILTIN_PAPER.to_string(),
                None,
                None,
            )
        }
        BaseSource::Resolve(dir) => {
            if f.scenario.trim().is_empty() {
                return Err(c.fail(
                    "scenario",
                    "\"\"",
                    "must name a scenario file (relative to the campaign) or builtin:paper",
                ));
            }
            let p = dir.join(&f.scenario);
            let label = p.display().to_string();
            // A regular file only (a FIFO would block, a device never end).
            let t = input::read(&p).map_err(|e| c.scenario_err("scenario", &f.scenario, e))?;
            let d = p.parent().map(Path::to_path_buf);
            (t, label, d.clone(), d)
        }
    })
}

/// `set`: the `KEY=VALUE` overrides of the base scenario.
fn sets(f: &CampaignFile, c: &Check) -> Result<Vec<(String, String)>, CampaignError> {
    let mut sets = Vec::with_capacity(f.set.len());
    for (i, s) in f.set.iter().enumerate() {
        match split_key_value(s) {
            Some(kv) => sets.push(kv),
            None => {
                return Err(c.fail(
                    &format!("set[{i}]"),
                    format!("\"{s}\""),
                    "expected \"KEY=VALUE\", e.g. \"simulation.duration=10\"",
                ))
            }
        }
    }
    Ok(sets)
}

/// `controllers`: each name with the base scenario that runs it.
fn controllers(
    f: &CampaignFile,
    c: &Check,
    sets: &[(String, String)],
    base_text: &str,
    base_file: &str,
    base_dir: Option<&Path>,
) -> Result<Vec<ControllerEntry>, CampaignError> {
    if f.controllers.is_empty() {
        return Err(c.fail("controllers", "[]", "needs at least one controller"));
    }
    let mut controllers: Vec<ControllerEntry> = Vec::new();
    for (i, name) in f.controllers.iter().enumerate() {
        let field = format!("controllers[{i}]");
        if name.trim().is_empty()
            || name.contains(',')
            || name.contains('"')
            || name.chars().any(char::is_control)
        {
            return Err(c.fail(
                &field,
                format!("\"{name}\""),
                "must be a controller name such as asg-ism/look-ahead (no commas, quotes or control characters)",
            ));
        }
        if controllers.iter().any(|e| &e.name == name) {
            return Err(c.fail(&field, format!("\"{name}\""), "is listed twice"));
        }
        let mut o = sets.to_vec();
        o.extend(controller_overrides(name).ok_or_else(|| {
            c.fail(
                &field,
                format!("\"{name}\""),
                &format!("must be base or one of {}", controllers::names().join(", ")),
            )
        })?);
        let sc = scenario::from_str_at(base_text, base_file, &o, base_dir)
            .map_err(|e| c.scenario_err(&field, name, e))?;
        controllers.push(ControllerEntry {
            name: name.clone(),
            scenario: sc,
        });
    }
    Ok(controllers)
}

/// `samples`, `seed`, `success` and `bins`; returns the success criterion.
fn run_settings(f: &CampaignFile, c: &Check) -> Result<Success, CampaignError> {
    if f.samples == 0 || f.samples > MAX_SAMPLES {
        return Err(c.fail(
            "samples",
            f.samples,
            &format!("must be in 1..={MAX_SAMPLES}"),
        ));
    }
    if f.seed > i64::MAX as u64 {
        return Err(c.fail("seed", f.seed, "must be in 0..=9223372036854775807"));
    }
    let success =
        match c
            .input
            .one_of("success", &f.success, &["reached-safe", "reached", "safe"])?
        {
            "reached-safe" => Success::ReachedSafe,
            "reached" => Success::Reached,
            _ => Success::Safe,
        };
    if !(1..=100).contains(&f.bins) {
        return Err(c.fail("bins", f.bins, "must be in 1..=100"));
    }
    Ok(success)
}

/// `[plant]`: the sampled true parameters and the uncertainty bound they imply.
fn plant(
    f: &CampaignFile,
    c: &Check,
    base_sc: &Scenario,
) -> Result<(Vec<Field>, f64), CampaignError> {
    let p = &f.plant;
    let bp = base_sc.plant;
    let nominal = base_sc.nominal;
    let plant_fields: [(&str, &Option<DistFile>, f64, f64, Domain); 8] = [
        ("m_c", &p.m_c, bp.m_c, nominal.m_c, Domain::Positive),
        ("m_w", &p.m_w, bp.m_w, nominal.m_w, Domain::Positive),
        ("i_c", &p.i_c, bp.i_c, nominal.i_c, Domain::Positive),
        ("i_w", &p.i_w, bp.i_w, nominal.i_w, Domain::Positive),
        ("i_m", &p.i_m, bp.i_m, nominal.i_m, Domain::Positive),
        ("d", &p.d, bp.d, nominal.d, Domain::Finite),
        ("l", &p.l, bp.l, nominal.l, Domain::Positive),
        ("r", &p.r, bp.r, nominal.r, Domain::Positive),
    ];
    let mut plant = Vec::new();
    let mut uncertainty_bound: f64 = 0.0;
    for (n, d, b, nom, dom) in plant_fields {
        let support = match d {
            Some(d) => {
                let fld = c.field(&format!("plant.{n}"), d, b, dom)?;
                let s = fld.dist.support(b);
                plant.push(fld);
                s
            }
            None => vec![b],
        };
        if nom != 0.0 {
            for v in support {
                uncertainty_bound = uncertainty_bound.max((v / nom - 1.0).abs());
            }
        }
    }
    Ok((plant, uncertainty_bound))
}

/// The validated `[disturbance]`: scale, piecewise-constant and sinusoidal torques.
type Disturbances = (Option<Field>, Option<[Field; 2]>, Option<[Field; 3]>);

/// `[disturbance]`.
fn disturbance(f: &CampaignFile, c: &Check) -> Result<Disturbances, CampaignError> {
    let dd = &f.disturbance;
    let disturbance_scale = dd
        .scale
        .as_ref()
        .map(|d| c.field("disturbance.scale", d, 1.0, Domain::NonNegative))
        .transpose()?;
    let piecewise = match &dd.piecewise {
        Some(pw) => Some([
            c.absolute(
                "disturbance.piecewise.amplitude",
                &pw.amplitude,
                Domain::NonNegative,
            )?,
            c.absolute("disturbance.piecewise.period", &pw.period, Domain::Positive)?,
        ]),
        None => None,
    };
    let sinusoidal = match &dd.sinusoidal {
        Some(s) => Some([
            c.absolute(
                "disturbance.sinusoidal.amplitude",
                &s.amplitude,
                Domain::NonNegative,
            )?,
            c.absolute(
                "disturbance.sinusoidal.frequency",
                &s.frequency,
                Domain::NonNegative,
            )?,
            c.absolute("disturbance.sinusoidal.phase", &s.phase, Domain::Finite)?,
        ]),
        None => None,
    };
    Ok((disturbance_scale, piecewise, sinusoidal))
}

/// `[sensors.noise]`, or its older spelling `[noise]` (not both).
fn noise(f: &CampaignFile, c: &Check) -> Result<[Option<Field>; 4], CampaignError> {
    let old = &f.noise;
    let old_given = [
        &old.position,
        &old.heading,
        &old.wheel_angle,
        &old.wheel_rate,
    ]
    .iter()
    .any(|d| d.is_some());
    let (nz, prefix) = match &f.sensors.noise {
        Some(_) if old_given => {
            return Err(c.fail(
                "noise",
                "[noise]",
                "given together with [sensors.noise]: [noise] is its older spelling, give one",
            ))
        }
        Some(n) => (n, "sensors.noise"),
        None => (old, "noise"),
    };
    let mut noise: [Option<Field>; 4] = Default::default();
    for (k, (n, d)) in [
        ("position", &nz.position),
        ("heading", &nz.heading),
        ("wheel_angle", &nz.wheel_angle),
        ("wheel_rate", &nz.wheel_rate),
    ]
    .into_iter()
    .enumerate()
    {
        if let Some(d) = d {
            noise[k] = Some(c.absolute(&format!("{prefix}.{n}"), d, Domain::NonNegative)?);
        }
    }
    Ok(noise)
}

/// A distribution as the campaign file writes it (error messages).
fn shown(d: &Dist, base: f64) -> String {
    match d {
        Dist::Rel(r) => format!("{{ rel = {r} }} around the base value {base}"),
        Dist::Abs(a) => format!("{{ abs = {a} }} around the base value {base}"),
        Dist::Uniform(lo, hi) => format!("{{ uniform = [{lo}, {hi}] }}"),
        Dist::Choice(v) => format!("{{ choice = {v:?} }}"),
        Dist::Value(v) => format!("{{ value = {v} }}"),
    }
}

/// `[simulation]`: the control period and the torque limit.
fn simulation(
    f: &CampaignFile,
    c: &Check,
    base_sc: &Scenario,
) -> Result<(Option<Field>, Option<Field>), CampaignError> {
    let sim = &f.simulation;
    let dt = base_sc.sim.dt;
    let control_period = match &sim.control_period {
        Some(d) => {
            let fld = c.field(
                "simulation.control_period",
                d,
                base_sc.sim.control_period(),
                Domain::Positive,
            )?;
            if let Dist::Choice(v) = &fld.dist {
                for (k, x) in v.iter().enumerate() {
                    let r = x / dt;
                    if *x < dt * (1.0 - 1e-9) || (r - r.round()).abs() > 1e-6 * r.max(1.0) {
                        return Err(c.fail(
                            &format!("simulation.control_period.choice[{k}]"),
                            x,
                            &format!("must be a whole multiple of the base simulation.dt = {dt}"),
                        ));
                    }
                }
            }
            Some(fld)
        }
        None => None,
    };
    let torque_limit = sim
        .torque_limit
        .as_ref()
        .map(|d| {
            c.field(
                "simulation.torque_limit",
                d,
                base_sc.sim.torque_limit.unwrap_or(0.0),
                Domain::NonNegative,
            )
        })
        .transpose()?;
    Ok((control_period, torque_limit))
}

/// `[start]`.
fn start(f: &CampaignFile, c: &Check, base_sc: &Scenario) -> Result<Vec<Field>, CampaignError> {
    let st = &f.start;
    let mut start = Vec::new();
    for (n, d, b) in [
        ("x", &st.x, base_sc.scene.start.x),
        ("y", &st.y, base_sc.scene.start.y),
        ("heading", &st.heading, base_sc.scene.start_heading),
    ] {
        if let Some(d) = d {
            start.push(c.field(&format!("start.{n}"), d, b, Domain::Finite)?);
        }
    }
    Ok(start)
}

/// The validated `[free_space]` (see [`super::file::FreeSpaceFile`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FreeSpace {
    /// Least distance of a drawn point to every base obstacle (m).
    pub clearance: f64,
    /// Least start–goal distance (m).
    pub min_distance: f64,
    /// `[[x_min, y_min], [x_max, y_max]]` (m).
    pub region: [[f64; 2]; 2],
}

/// `[free_space]`.
fn free_space(
    f: &CampaignFile,
    c: &Check,
    base_sc: &Scenario,
) -> Result<Option<FreeSpace>, CampaignError> {
    let Some(fs) = &f.free_space else {
        return Ok(None);
    };
    for (key, d) in [("start.x", &f.start.x), ("start.y", &f.start.y)] {
        if d.is_some() {
            return Err(c.fail(
                "free_space",
                key,
                "draws the start's x and y itself: leave them out of [start]",
            ));
        }
    }
    let clearance = c.input.positive(
        "free_space.clearance",
        fs.clearance.unwrap_or(base_sc.scene.footprint_radius + 0.1),
    )?;
    let min_distance = c
        .input
        .non_negative("free_space.min_distance", fs.min_distance)?;
    let region = match fs.region {
        Some(r) => r,
        None => {
            let mut lo = Vector2::new(f64::INFINITY, f64::INFINITY);
            let mut hi = -lo;
            for ob in base_sc.scene.obstacles() {
                let (a, b) = ob.bounding_box(bounding_circle(ob));
                lo = lo.inf(&a);
                hi = hi.sup(&b);
            }
            [[lo.x, lo.y], [hi.x, hi.y]]
        }
    };
    let [[x0, y0], [x1, y1]] = region;
    if ![x0, y0, x1, y1].iter().all(|v| v.is_finite()) || x0 > x1 || y0 > y1 {
        return Err(c.fail(
            "free_space.region",
            format!("[[{x0}, {y0}], [{x1}, {y1}]]"),
            "must be finite [[x_min, y_min], [x_max, y_max]] with min ≤ max (the default, the obstacles' box, needs an obstacle)",
        ));
    }
    Ok(Some(FreeSpace {
        clearance,
        min_distance,
        region,
    }))
}

/// `[obstacles]`: the random circle field.
fn obstacles(
    f: &CampaignFile,
    c: &Check,
    base_sc: &Scenario,
) -> Result<Option<ObstacleField>, CampaignError> {
    let Some(o) = &f.obstacles else {
        return Ok(None);
    };
    let count = c
        .absolute("obstacles.count", &o.count, Domain::NonNegative)?
        .dist;
    for v in count.support(0.0) {
        if v.round() > MAX_CIRCLES as f64 {
            return Err(c.fail(
                "obstacles.count",
                v,
                &format!("can be at most {MAX_CIRCLES}"),
            ));
        }
    }
    let radius = c
        .absolute("obstacles.radius", &o.radius, Domain::Positive)?
        .dist;
    let (s, g) = (base_sc.scene.start, base_sc.scene.goal);
    let region = o.region.unwrap_or([
        [s.x.min(g.x) - 2.0, s.y.min(g.y) - 2.0],
        [s.x.max(g.x) + 2.0, s.y.max(g.y) + 2.0],
    ]);
    let [[x0, y0], [x1, y1]] = region;
    if ![x0, y0, x1, y1].iter().all(|v| v.is_finite()) || x0 > x1 || y0 > y1 {
        return Err(c.fail(
            "obstacles.region",
            format!("[[{x0}, {y0}], [{x1}, {y1}]]"),
            "must be finite [[x_min, y_min], [x_max, y_max]] with min ≤ max",
        ));
    }
    c.input.non_negative("obstacles.keep_clear", o.keep_clear)?;
    let cost = &base_sc.file.cost;
    let mu = c
        .input
        .non_negative("obstacles.mu", o.mu.unwrap_or(cost.mu))?;
    let eps = c
        .input
        .positive("obstacles.eps", o.eps.unwrap_or(cost.eps))?;
    let chi = c.input.margin("obstacles.chi", o.chi.unwrap_or(cost.chi))?;
    Ok(Some(ObstacleField {
        count,
        radius,
        region,
        keep_clear: o.keep_clear,
        mu,
        eps,
        chi,
    }))
}

/// `name`: the campaign's name (default: the file stem), one safe path component
/// ([`input::Check::name`]): it names the output directory `out/<name>`.
fn name(f: &CampaignFile, c: &Check, stem: &str) -> Result<String, CampaignError> {
    let name = f.name.clone().unwrap_or_else(|| stem.to_string());
    c.input.name("name", &name)?;
    Ok(name)
}

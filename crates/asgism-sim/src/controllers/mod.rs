//! The controller registry: one file per controller kind, one list of them.
//!
//! Every place that names controllers is derived from [`KINDS`]: the names users type
//! ([`names`]: `asgism compare --controllers`, campaign `controllers = [...]`,
//! [`Scenario::with_controller`](crate::Scenario::with_controller)), `compare`'s
//! default set ([`compare_default`]), the values of `controller.kind` and the
//! unknown-name errors. Each kind's file owns its scenario table (a serde struct with
//! `deny_unknown_fields`, so unknown keys are located like every other parse error), its
//! validation (the core parameters' `validate()` where there is one), its build from a
//! [`Scenario`], its names and labels, its sliding dimension and its output point.
//!
//! Adding a controller: see "How to add a controller" in ARCHITECTURE.md.

use crate::run::BoxedController;
use crate::scenario::file::ScenarioFile;
use crate::scenario::{Check, Scenario, ScenarioError};
use serde::{Deserialize, Serialize};
use std::any::Any;
use std::fmt;
use std::sync::Arc;

/// One name users type, e.g. `asg-ism/look-ahead`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Descriptor {
    /// The name (`asg-ism/full-state`, `asg-ism/look-ahead`, `apf`, …), as printed in
    /// tables, `samples.csv` and titles.
    pub name: &'static str,
    /// One line for listings (a playground, `--help`).
    pub label: &'static str,
    /// The `--set` overrides that select it in a scenario, e.g.
    /// `[("controller.kind", "asg-ism"), ("controller.output", "look-ahead")]`.
    pub select: &'static [(&'static str, &'static str)],
    /// Whether `asgism compare` runs it when `--controllers` is not given.
    pub in_compare: bool,
    /// How long its run takes relative to the others on the paper scene, 0 (the
    /// cheapest) to 3 (measured with `cargo run --release -p asgism-web --example
    /// compare_parts`): only the order in which the playground starts the runs'
    /// threads (the costliest first).
    pub cost_rank: u8,
    /// Whether building it computes a plan over the scene (`asgism-nav`), which the
    /// playground builds for its first scene before the first request.
    pub builds_plan: bool,
}

/// The [`Kind`] of a controller with one name, the value of `controller.kind` itself
/// (selected by `controller.kind = NAME` alone, run by `compare` by default): the name
/// is written once, here.
///
/// `kind!("apf", validate, label = "…", cost_rank = 2, builds_plan = false)`.
macro_rules! kind {
    ($name:literal, $validate:expr, label = $label:expr, cost_rank = $cost:expr, builds_plan = $plan:expr $(,)?) => {
        $crate::controllers::Kind {
            kind: $name,
            names: &[$crate::controllers::Descriptor {
                name: $name,
                label: $label,
                select: &[("controller.kind", $name)],
                in_compare: true,
                cost_rank: $cost,
                builds_plan: $plan,
            }],
            validate: $validate,
        }
    };
}

/// One value of `controller.kind` and the names it answers to.
#[derive(Clone, Copy)]
pub struct Kind {
    /// The value of `controller.kind` (`asg-ism`, `apf`, …).
    pub kind: &'static str,
    /// The names of this kind, in the order `compare` runs them.
    pub names: &'static [Descriptor],
    /// Checks this kind's keys of `[controller]` (every kind's, whichever is selected,
    /// so that `compare` can run them all) and returns its validated configuration.
    pub validate: fn(&Check, &ScenarioFile) -> Result<ControllerSpec, ScenarioError>,
}

/// A validated controller configuration: what a kind's `validate` returns.
///
/// Implemented once per kind, next to its table (see [`asg_ism::AsgIsmSpec`]).
pub trait ControllerConfig: fmt::Debug + Send + Sync + Any {
    /// Its name, one of the [`Descriptor::name`]s of its kind.
    fn name(&self) -> &'static str;
    /// Dimension of the sliding variable (0 for laws without one).
    fn sliding_dim(&self) -> usize;
    /// Look-ahead distance of the output point (m; 0 for the axle midpoint).
    fn output_lookahead(&self) -> f64;
    /// Builds the controller for a scenario: nominal model and scene only (the plant's
    /// true parameters and disturbance stay in [`Scenario::plant`]).
    fn build(&self, sc: &Scenario) -> BoxedController;
    /// Checks that need the validated scenario (start, goal, obstacles, timing), run
    /// for the selected controller only. Default: none.
    fn check_scenario(&self, _c: &Check, _sc: &Scenario) -> Result<(), ScenarioError> {
        Ok(())
    }
}

/// The controller a scenario asks for: a validated [`ControllerConfig`] of one kind.
#[derive(Clone)]
pub struct ControllerSpec {
    config: Arc<dyn ControllerConfig>,
    eq: fn(&dyn Any, &dyn Any) -> bool,
}

fn eq_as<T: PartialEq + 'static>(a: &dyn Any, b: &dyn Any) -> bool {
    matches!((a.downcast_ref::<T>(), b.downcast_ref::<T>()), (Some(a), Some(b)) if a == b)
}

impl ControllerSpec {
    /// Wraps a kind's validated configuration.
    pub fn new<T: ControllerConfig + PartialEq>(config: T) -> Self {
        ControllerSpec {
            config: Arc::new(config),
            eq: eq_as::<T>,
        }
    }
    /// The configuration, if it is a `T` (e.g. [`asg_ism::AsgIsmSpec`]).
    pub fn get<T: ControllerConfig>(&self) -> Option<&T> {
        let any: &dyn Any = self.config.as_ref();
        any.downcast_ref::<T>()
    }
    /// Its name, one of [`names`], e.g. `asg-ism/full-state`.
    pub fn name(&self) -> &'static str {
        self.config.name()
    }
    /// A short label, one of [`names`], e.g. `asg-ism/full-state`.
    pub fn label(&self) -> String {
        self.config.name().to_string()
    }
    /// Its descriptor.
    pub fn descriptor(&self) -> &'static Descriptor {
        descriptor(self.name()).expect("every configuration is registered")
    }
    /// Look-ahead distance of the output point (0 for the axle midpoint).
    pub fn output_lookahead(&self) -> f64 {
        self.config.output_lookahead()
    }
    /// Dimension of the sliding variable (0 for laws without one).
    pub fn sliding_dim(&self) -> usize {
        self.config.sliding_dim()
    }
    /// Builds the controller for a scenario.
    pub fn build(&self, sc: &Scenario) -> BoxedController {
        self.config.build(sc)
    }
    /// Checks that need the validated scenario.
    pub(crate) fn check_scenario(&self, c: &Check, sc: &Scenario) -> Result<(), ScenarioError> {
        self.config.check_scenario(c, sc)
    }
}

impl PartialEq for ControllerSpec {
    fn eq(&self, other: &Self) -> bool {
        let (a, b): (&dyn Any, &dyn Any) = (self.config.as_ref(), other.config.as_ref());
        (self.eq)(a, b)
    }
}

impl fmt::Debug for ControllerSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.config.fmt(f)
    }
}

/// Declares the registry: the kind modules, in order, and the `[controller]` table.
///
/// `asg_ism` owns the keys of `[controller]` itself (the paper's format); every other
/// kind `x` owns the sub-table `[controller.x]`, the type `x::Table`.
macro_rules! controllers {
    ($flat:ident; $($table:ident),* $(,)?) => {
        pub mod $flat;
        $(pub mod $table;)*

        /// Every kind, in the order of `controller.kind`'s values and of [`names`].
        pub const KINDS: &[Kind] = &[$flat::KIND, $($table::KIND),*];

        /// `[controller]`: `kind`, the keys of the `asg-ism` law (the paper's format:
        /// they sit in `[controller]` itself, validated by [`asg_ism`]) and one
        /// sub-table per other kind (`[controller.apf]`, …).
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct ControllerFile {
            /// Control law, one of [`kinds`]: `asg-ism` (the seed paper), or a baseline
            /// `apf`, `cbf`, `smc`, `dwa` (parameters in `[controller.apf]`, …).
            /// Default `asg-ism`.
            pub kind: String,
            /// Sliding output of `asg-ism`: `full-state` (the paper) or `look-ahead`.
            /// Default `full-state`.
            pub output: String,
            /// Look-ahead distance `ℓ` (m) of the `asg-ism` look-ahead output (the
            /// baselines have their own, `controller.apf.lookahead`, …). Default 0.3.
            pub lookahead: f64,
            /// `θ` of eq. (36) (s). Default 0.1.
            pub theta: f64,
            /// Pseudo-inverse regularisation `ρ ≥ 0`. Default: 0.01 for `full-state`,
            /// 0 for `look-ahead` (see `scenarios/paper.toml`).
            #[serde(skip_serializing_if = "Option::is_none")]
            pub rho: Option<f64>,
            /// Reaching margin `ρ₀`. Default 1.
            pub rho0: f64,
            /// Disturbance bound `F⁺`. Default 10 (see `scenarios/paper.toml`).
            pub f_plus: f64,
            /// `sign` (as printed) or `saturation`. Default `sign`.
            pub switching: String,
            /// Boundary-layer width for `saturation` (units of `s`). Default 0.05.
            pub boundary_layer: f64,
            $(
                #[doc = concat!("`[controller.", stringify!($table), "]`: see [`", stringify!($table), "::Table`].")]
                pub $table: $table::Table,
            )*
        }

        impl Default for ControllerFile {
            fn default() -> Self {
                ControllerFile {
                    kind: "asg-ism".into(),
                    output: "full-state".into(),
                    lookahead: 0.3,
                    theta: 0.1,
                    rho: None,
                    rho0: 1.0,
                    f_plus: 10.0,
                    switching: "sign".into(),
                    boundary_layer: 0.05,
                    $($table: Default::default(),)*
                }
            }
        }
    };
}

controllers!(asg_ism; asg_ism_safe, apf, cbf, smc, dwa, plan_track, mppi);

/// Every name users type, in the order of [`KINDS`] (`asg-ism/full-state`,
/// `asg-ism/look-ahead`, then one name per other kind).
pub fn names() -> Vec<&'static str> {
    descriptors().map(|d| d.name).collect()
}

/// Every descriptor, in order.
pub fn descriptors() -> impl Iterator<Item = &'static Descriptor> {
    KINDS.iter().flat_map(|k| k.names.iter())
}

/// The names `asgism compare` runs by default, in order.
pub fn compare_default() -> Vec<&'static str> {
    descriptors()
        .filter(|d| d.in_compare)
        .map(|d| d.name)
        .collect()
}

/// The descriptor of a name, if it is registered.
pub fn descriptor(name: &str) -> Option<&'static Descriptor> {
    descriptors().find(|d| d.name == name)
}

/// The values of `controller.kind`, in order.
pub fn kinds() -> Vec<&'static str> {
    KINDS.iter().map(|k| k.kind).collect()
}

/// The controller `name` for a scenario: the scenario with that controller selected
/// ([`Scenario::with_controller`]), built.
pub fn build(name: &str, sc: &Scenario) -> Result<BoxedController, ScenarioError> {
    Ok(sc.with_controller(name)?.controller())
}

/// Validates every kind's keys and returns the selected kind's configuration.
pub(crate) fn validate(c: &Check, f: &ScenarioFile) -> Result<ControllerSpec, ScenarioError> {
    let kind = c.one_of("controller.kind", &f.controller.kind, &kinds())?;
    let mut selected = None;
    for k in KINDS {
        let spec = (k.validate)(c, f)?;
        if k.kind == kind {
            selected = Some(spec);
        }
    }
    Ok(selected.expect("one_of checked the kind"))
}

/// Default look-ahead distance of the `apf`, `cbf` and `smc` baselines (m).
pub const BASELINE_LOOKAHEAD: f64 = 0.15;

/// A look-ahead distance: finite and non-zero (the Jacobian is singular at 0).
pub(crate) fn lookahead(c: &Check, field: &str, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() && v != 0.0 {
        Ok(v)
    } else {
        Err(c.fail(field, v, "must be a finite number ≠ 0"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{self, from_str};
    use crate::sweep::controller_overrides;

    /// The one list gives the names, in the order every output prints them: each
    /// kind's names in turn, unique, each selected by its own `controller.kind`;
    /// compare's default is that order filtered. (No list is written here: a new
    /// controller needs no edit of this test.)
    #[test]
    fn names_kinds_and_compare_default_come_from_the_one_list() {
        let mut all = Vec::new();
        for k in KINDS {
            assert!(!k.names.is_empty(), "{}", k.kind);
            for d in k.names {
                assert_eq!(d.select[0], ("controller.kind", k.kind), "{}", d.name);
                assert!(d.name.starts_with(k.kind), "{} of {}", d.name, k.kind);
                assert!(d.cost_rank <= 3, "{}", d.name);
                all.push(d.name);
            }
        }
        assert_eq!(names(), all);
        let want: Vec<&str> = descriptors()
            .filter(|d| d.in_compare)
            .map(|d| d.name)
            .collect();
        assert_eq!(compare_default(), want);
        assert_eq!(names()[..2], ["asg-ism/full-state", "asg-ism/look-ahead"]);
        assert_eq!(kinds()[0], "asg-ism", "the paper's law first");
        let kinds: Vec<&str> = KINDS.iter().map(|k| k.kind).collect();
        assert_eq!(super::kinds(), kinds);
        let mut n = names();
        n.sort_unstable();
        n.dedup();
        assert_eq!(n.len(), all.len(), "names are unique");
        let mut k = kinds.clone();
        k.sort_unstable();
        k.dedup();
        assert_eq!(k.len(), kinds.len(), "kinds are unique");
    }

    /// Each name selects a scenario whose controller reports that name, through the
    /// scenario (`with_controller`) and through a campaign's `--set` overrides alike.
    #[test]
    fn every_name_selects_itself_by_both_routes() {
        let paper = scenario::paper();
        for d in descriptors() {
            let sc = paper.with_controller(d.name).unwrap();
            assert_eq!(sc.controller.name(), d.name);
            assert_eq!(sc.controller.descriptor(), d);
            let o = controller_overrides(d.name).unwrap();
            let sc2 = from_str(scenario::PAPER_TOML, "paper", &o).unwrap();
            assert_eq!(sc2.controller, sc.controller, "{}", d.name);
            assert!(build(d.name, &paper).is_ok());
        }
        // Selecting keeps every other controller's table.
        let apf = from_str("[controller.cbf]\nk0 = 0.5\n", "x", &[])
            .unwrap()
            .with_controller("apf")
            .unwrap();
        assert_eq!(apf.file.controller.cbf.k0, 0.5);
        assert_eq!(apf.file.controller.kind, "apf");
    }

    /// The unknown-name errors list the registered names.
    #[test]
    fn unknown_names_are_refused_with_the_list() {
        let e = scenario::paper()
            .with_controller("pid")
            .unwrap_err()
            .to_string();
        assert!(
            e.ends_with(&format!("must be one of {}", names().join(", "))),
            "{e}"
        );
        assert!(controller_overrides("pid").is_none());
        assert!(controller_overrides("asg-ism/sideways").is_none());
        assert_eq!(controller_overrides("base"), Some(vec![]));
        let e = from_str("[controller]\nkind = \"pid\"\n", "x.toml", &[])
            .unwrap_err()
            .to_string();
        assert!(
            e.ends_with(&format!("must be one of {}", kinds().join(", "))),
            "{e}"
        );
    }

    /// Every kind but `asg-ism` owns a `[controller.<kind>]` table, and an unknown key
    /// in it is still located by line and column.
    #[test]
    fn every_table_is_in_the_format_and_unknown_keys_are_located() {
        let doc = toml::Value::try_from(ControllerFile::default()).unwrap();
        for k in &KINDS[1..] {
            let key = k.kind.replace('-', "_");
            assert!(doc.get(&key).is_some_and(|v| v.is_table()), "{key}");
            let src = format!("[controller.{key}]\nbogus = 1\n");
            let e = from_str(&src, "x.toml", &[]).unwrap_err().to_string();
            assert!(
                e.starts_with(&format!("x.toml:2:1: controller.{key}")) && e.contains("bogus"),
                "{e}"
            );
        }
    }

    /// Every kind's table is validated whichever controller is selected (so that
    /// `compare` can run them all), and the error names the field and the value.
    #[test]
    fn every_table_is_validated_whatever_the_kind() {
        for (src, want) in [
            ("[controller.apf]\nkp = -1\n", "controller.apf.kp = -1"),
            ("[controller.cbf]\nk1 = 1\n", "controller.cbf.k1 = 1"),
            (
                "[controller.smc]\nlookahead = 0\n",
                "controller.smc.lookahead = 0",
            ),
            (
                "[controller.dwa]\nsamples_v = 0\n",
                "controller.dwa.samples_v = 0",
            ),
            ("[controller]\ntheta = 0\n", "controller.theta = 0"),
            (
                "[controller.asg_ism_safe]\nlambda = 2\n",
                "controller.asg_ism_safe.lambda = 2",
            ),
            (
                "[controller.asg_ism_safe]\nmargin = 0\n",
                "controller.asg_ism_safe.margin = 0",
            ),
        ] {
            let e = from_str(src, "x.toml", &[]).unwrap_err().to_string();
            assert!(e.contains(want) && !e.contains('\n'), "{e}");
        }
    }
}

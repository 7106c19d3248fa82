//! The closed-loop cases of `asgism report`, by name: the two paper runs, the goal-only
//! runs for Lemma 1, the Theorem 1 grid (output × switching × control period), the
//! obstacle-avoidance grid (output × penalty parameters) and the ablations over ρ, ρ₀
//! and F⁺. [`Cases<Case>`] lists them; [`Cases::run`] runs them in parallel into a
//! [`Cases<Outcome>`] with the same names.

use asgism_sim::scenario::{self, Scenario};
use asgism_sim::{run, Recording, RunOptions, Summary};
use rayon::prelude::*;

type Sets = Vec<(String, String)>;

fn sets(pairs: &[(&str, String)]) -> Sets {
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect()
}

fn scenario_with(s: &Sets) -> Scenario {
    scenario::from_str(scenario::PAPER_TOML, "paper", s).expect("report scenarios are valid")
}

/// One closed-loop case of the report: the paper scenario with these overrides.
pub struct Case {
    /// Shown on the progress bar.
    pub label: String,
    sets: Sets,
}

/// What a case measured.
pub struct Outcome {
    /// The scenario it ran.
    pub sc: Scenario,
    /// Its summary.
    pub summary: Summary,
    /// Its recording.
    pub recording: Recording,
    /// The switching gain `k_t` of the first control update.
    pub gain: f64,
    /// The last recorded `V = ½‖s‖²`.
    pub final_v: f64,
    /// The largest recorded `V`.
    pub max_v: f64,
}

fn run_case(c: &Case) -> Outcome {
    let sc = scenario_with(&c.sets);
    let r = run(&sc, RunOptions::default());
    let mut ctl = sc.controller();
    let x0 = sc.initial_state();
    ctl.reset(0.0, &x0);
    let gain = ctl
        .update(0.0, &x0)
        .map(|_| ctl.diagnostics().gain)
        .unwrap_or(f64::NAN);
    let max_v = r
        .recording
        .samples
        .iter()
        .map(|s| s.lyapunov)
        .fold(0.0, f64::max);
    let final_v = r
        .recording
        .samples
        .last()
        .map(|s| s.lyapunov)
        .unwrap_or(f64::NAN);
    Outcome {
        sc,
        summary: r.summary,
        recording: r.recording,
        gain,
        final_v,
        max_v,
    }
}

/// A case of the Theorem 1 grid.
#[derive(Clone, Debug)]
pub struct Theorem {
    /// `controller.output`.
    pub out: &'static str,
    /// `controller.switching`.
    pub sw: &'static str,
    /// The control period `T_c` (s).
    pub tc: f64,
}

/// A case of the obstacle-avoidance grid.
#[derive(Clone, Debug)]
pub struct Avoid {
    /// `controller.output`.
    pub out: &'static str,
    /// `obstacles.*.mu` of every obstacle.
    pub mu: f64,
    /// `cost.eps`.
    pub eps: f64,
}

/// An ablation: one controller parameter set to one value.
#[derive(Clone, Debug)]
pub struct Ablation {
    /// `controller.output`.
    pub out: String,
    /// The dotted key, e.g. `controller.rho`.
    pub key: String,
    /// Its value as written.
    pub value: String,
}

/// The penalty parameters (μ, ε) of the obstacle-avoidance grid; the first is the
/// published one.
pub const PENALTIES: [(f64, f64); 4] = [(1.0, 0.5), (10.0, 0.5), (1.0, 0.05), (10.0, 0.05)];

/// The report's closed-loop cases by name (`T` = [`Case`] before the runs,
/// [`Outcome`] after).
pub struct Cases<T> {
    /// The literal full-state law on the paper scene.
    pub full_state: T,
    /// The look-ahead output ℓ = 0.3 m on the paper scene.
    pub look_ahead: T,
    /// Full-state, goal-only (convex) cost, for Lemma 1.
    pub lemma_full_state: T,
    /// Look-ahead, goal-only (convex) cost, for Lemma 1.
    pub lemma_look_ahead: T,
    /// The Theorem 1 grid, in table order.
    pub theorem: Vec<(Theorem, T)>,
    /// The obstacle-avoidance grid, in table order.
    pub avoid: Vec<(Avoid, T)>,
    /// The ablations, in table order.
    pub ablation: Vec<(Ablation, T)>,
}

fn la() -> (&'static str, String) {
    ("controller.output", "look-ahead".to_string())
}

impl Cases<Case> {
    /// The cases of the report; `fast` leaves out the 10 µs control period.
    pub fn new(fast: bool) -> Cases<Case> {
        let full_state = Case {
            label: "full-state (literal)".into(),
            sets: vec![],
        };
        let look_ahead = Case {
            label: "look-ahead ℓ = 0.3 m".into(),
            sets: sets(&[la()]),
        };
        // Goal-only (convex) cost for Lemma 1.
        let no_obs = |o: &str| -> Sets {
            let mut s = sets(&[("controller.output", o.to_string())]);
            s.push(("obstacles".into(), "[]".into()));
            s
        };
        let lemma_full_state = Case {
            label: "lemma/full-state".into(),
            sets: no_obs("full-state"),
        };
        let lemma_look_ahead = Case {
            label: "lemma/look-ahead".into(),
            sets: no_obs("look-ahead"),
        };
        // Theorem 1 against the control period and the switching function.
        let periods: &[f64] = if fast {
            &[1e-4, 1e-3, 1e-2]
        } else {
            &[1e-5, 1e-4, 1e-3, 1e-2]
        };
        let mut theorem = Vec::new();
        for out in ["full-state", "look-ahead"] {
            for sw in ["sign", "saturation"] {
                for &tc in periods {
                    let dt = tc.min(1e-3);
                    let case = Case {
                        label: format!("thm1/{out}/{sw}/{tc}"),
                        sets: sets(&[
                            ("controller.output", out.into()),
                            ("controller.switching", sw.into()),
                            ("simulation.dt", dt.to_string()),
                            ("simulation.control_period", tc.to_string()),
                            ("simulation.record_period", "0.01".into()),
                        ]),
                    };
                    theorem.push((Theorem { out, sw, tc }, case));
                }
            }
        }
        // Obstacle avoidance against the penalty parameters.
        let mut avoid = Vec::new();
        for out in ["full-state", "look-ahead"] {
            for &(mu, eps) in &PENALTIES {
                let mut s = sets(&[
                    ("controller.output", out.into()),
                    ("cost.eps", eps.to_string()),
                ]);
                for k in 0..3 {
                    s.push((format!("obstacles.{k}.mu"), mu.to_string()));
                }
                let case = Case {
                    label: format!("avoid/{out}/{mu}/{eps}"),
                    sets: s,
                };
                avoid.push((Avoid { out, mu, eps }, case));
            }
        }
        // Ablations over ρ, ρ₀, F⁺.
        let mut ablations: Vec<Ablation> = Vec::new();
        for (out, rhos) in [
            ("full-state", vec!["0.001", "0.01", "0.1", "1"]),
            ("look-ahead", vec!["0", "0.0001", "0.001", "0.01"]),
        ] {
            let mut push = |key: &str, value: &str| {
                ablations.push(Ablation {
                    out: out.into(),
                    key: key.into(),
                    value: value.into(),
                })
            };
            for r in rhos {
                push("controller.rho", r);
            }
            for r in ["0.1", "1", "10"] {
                push("controller.rho0", r);
            }
            for f in ["0", "10", "50"] {
                push("controller.f_plus", f);
            }
        }
        let ablation = ablations
            .into_iter()
            .map(|a| {
                let case = Case {
                    label: format!("abl/{}/{}/{}", a.out, a.key, a.value),
                    sets: sets(&[
                        ("controller.output", a.out.clone()),
                        (&a.key, a.value.clone()),
                    ]),
                };
                (a, case)
            })
            .collect();
        Cases {
            full_state,
            look_ahead,
            lemma_full_state,
            lemma_look_ahead,
            theorem,
            avoid,
            ablation,
        }
    }

    /// Runs every case in parallel, showing each on the progress bar `pb`.
    pub fn run(&self, pb: &indicatif::ProgressBar) -> Cases<Outcome> {
        self.map_par(|c| {
            pb.set_message(c.label.clone());
            let o = run_case(c);
            pb.inc(1);
            o
        })
    }
}

impl<T: Sync> Cases<T> {
    /// The number of cases.
    pub fn len(&self) -> usize {
        4 + self.theorem.len() + self.avoid.len() + self.ablation.len()
    }

    /// Every case in a fixed order.
    fn all(&self) -> Vec<&T> {
        let mut v = vec![
            &self.full_state,
            &self.look_ahead,
            &self.lemma_full_state,
            &self.lemma_look_ahead,
        ];
        v.extend(self.theorem.iter().map(|(_, t)| t));
        v.extend(self.avoid.iter().map(|(_, t)| t));
        v.extend(self.ablation.iter().map(|(_, t)| t));
        v
    }

    /// `f` of every case, computed in parallel, under the same names.
    fn map_par<U: Send>(&self, f: impl Fn(&T) -> U + Sync) -> Cases<U> {
        let done: Vec<U> = self.all().par_iter().map(|t| f(t)).collect();
        let mut it = done.into_iter();
        let mut next = || it.next().expect("one result per case");
        Cases {
            full_state: next(),
            look_ahead: next(),
            lemma_full_state: next(),
            lemma_look_ahead: next(),
            theorem: self
                .theorem
                .iter()
                .map(|(k, _)| (k.clone(), next()))
                .collect(),
            avoid: self
                .avoid
                .iter()
                .map(|(k, _)| (k.clone(), next()))
                .collect(),
            ablation: self
                .ablation
                .iter()
                .map(|(k, _)| (k.clone(), next()))
                .collect(),
        }
    }
}

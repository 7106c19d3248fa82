//! `asg-ism`: the seed paper's law (36), (43)–(45) (section 7), on the full-state
//! output `h(q) = q` (`asg-ism/full-state`, the paper) or on the point `ℓ` ahead of the
//! axle (`asg-ism/look-ahead`). Its keys are those of `[controller]` itself
//! (`output`, `lookahead`, `theta`, `rho`, `rho0`, `f_plus`, `switching`,
//! `boundary_layer`; see [`ControllerFile`]).

use super::{ControllerConfig, ControllerFile, ControllerSpec, Descriptor, Kind};
use crate::run::BoxedController;
use crate::scenario::file::ScenarioFile;
use crate::scenario::{Check, Scenario, ScenarioError};
use asgism_core::{AsgIsm, AsgIsmParams, FullState, LookAhead, PenaltyCost, Switching};
use nalgebra::{Vector2, Vector5};

/// The registry entry.
pub const KIND: Kind = Kind {
    kind: "asg-ism",
    names: &[
        Descriptor {
            name: "asg-ism/full-state",
            label: "ASG-ISM, full-state output (the paper: s ∈ R⁵, J = S(q))",
            select: &[
                ("controller.kind", "asg-ism"),
                ("controller.output", "full-state"),
            ],
            in_compare: true,
            cost_rank: 0,
            builds_plan: false,
        },
        Descriptor {
            name: "asg-ism/look-ahead",
            label: "ASG-ISM on the look-ahead point (s ∈ R², ℓ = controller.lookahead)",
            select: &[
                ("controller.kind", "asg-ism"),
                ("controller.output", "look-ahead"),
            ],
            in_compare: true,
            cost_rank: 0,
            builds_plan: false,
        },
    ],
    validate,
};

/// Sliding output choice.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OutputSpec {
    /// `h(q) = q` (the paper).
    FullState,
    /// The point `ℓ` ahead of the axle.
    LookAhead(f64),
}

/// A validated `asg-ism` configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AsgIsmSpec {
    /// Which output.
    pub output: OutputSpec,
    /// Law parameters.
    pub params: AsgIsmParams,
}

impl ControllerConfig for AsgIsmSpec {
    fn name(&self) -> &'static str {
        match self.output {
            OutputSpec::FullState => "asg-ism/full-state",
            OutputSpec::LookAhead(_) => "asg-ism/look-ahead",
        }
    }
    fn sliding_dim(&self) -> usize {
        match self.output {
            OutputSpec::FullState => 5,
            OutputSpec::LookAhead(_) => 2,
        }
    }
    fn output_lookahead(&self) -> f64 {
        match self.output {
            OutputSpec::FullState => 0.0,
            OutputSpec::LookAhead(l) => l,
        }
    }
    fn build(&self, sc: &Scenario) -> BoxedController {
        let pens = sc.scene.penalties.clone();
        let goal = sc.scene.goal;
        match self.output {
            OutputSpec::FullState => {
                let w = Vector5::from(sc.weights);
                let cost = PenaltyCost::new(w, goal, pens);
                let target = Vector5::new(goal.x, goal.y, sc.goal_heading, 0.0, 0.0);
                Box::new(AsgIsm::new(self.params, sc.nominal, FullState, cost, target))
            }
            OutputSpec::LookAhead(l) => {
                let w = Vector2::new(sc.weights[0], sc.weights[1]);
                let cost = PenaltyCost::new(w, goal, pens);
                Box::new(AsgIsm::new(
                    self.params,
                    sc.nominal,
                    LookAhead { l },
                    cost,
                    goal,
                ))
            }
        }
    }
}

fn validate(c: &Check, f: &ScenarioFile) -> Result<ControllerSpec, ScenarioError> {
    let cf: &ControllerFile = &f.controller;
    let output = match c.one_of(
        "controller.output",
        &cf.output,
        &["full-state", "look-ahead"],
    )? {
        "full-state" => OutputSpec::FullState,
        _ => OutputSpec::LookAhead(c.finite("controller.lookahead", cf.lookahead)?),
    };
    let switching = match c.one_of(
        "controller.switching",
        &cf.switching,
        &["sign", "saturation"],
    )? {
        "sign" => Switching::Sign,
        _ => Switching::Saturation {
            width: cf.boundary_layer,
        },
    };
    let params = AsgIsmParams {
        theta: cf.theta,
        rho: cf.rho.unwrap_or(match output {
            OutputSpec::FullState => 0.01,
            OutputSpec::LookAhead(_) => 0.0,
        }),
        rho0: cf.rho0,
        f_plus: cf.f_plus,
        switching,
    };
    params
        .validate()
        .map_err(|e| c.param("controller.", &[("switching.width", "boundary_layer")], e))?;
    Ok(ControllerSpec::new(AsgIsmSpec { output, params }))
}

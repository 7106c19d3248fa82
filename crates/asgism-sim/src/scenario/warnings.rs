//! Warnings for legal but suspicious scenarios. They never stop a run.

use super::{OutputSpec, Scenario};
use crate::controllers::asg_ism::AsgIsmSpec;
use asgism_core::disturbance::{Disturbance, DisturbanceModel};
use asgism_core::{FullState, LookAhead, SlidingOutput, State};
use nalgebra::{SMatrix, Vector2, Vector5};

/// Reference forward speed at which a speed-dependent disturbance is evaluated (m/s).
pub const REFERENCE_SPEED: f64 = 1.0;

/// Largest chattering band `k_t·T_c` of `s` considered harmless (units of `s`, m/s for
/// positions): beyond it the sampled switching moves `s` by more than 5 cm/s per period.
pub const MAX_BAND: f64 = 0.05;

impl Scenario {
    /// Warnings for this scenario, each one line naming the field and the values.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        let r = self.scene.footprint_radius;
        // The penalty past the file's `[[obstacles]]` is the map.
        let analytic = self.file.obstacles.len();
        for (k, pen) in self.scene.penalties.iter().enumerate() {
            let what = if k < analytic {
                format!("obstacles[{k}]")
            } else {
                "the map".to_string()
            };
            let d = pen.obstacle.signed_distance(&self.scene.start) - r;
            if d < 0.0 {
                out.push(format!(
                    "start = ({}, {}) is inside {what} (signed clearance {d:.3} m)",
                    self.scene.start.x, self.scene.start.y
                ));
            }
            let d = pen.obstacle.signed_distance(&self.scene.goal) - r;
            if d < 0.0 {
                out.push(format!(
                    "goal = ({}, {}) is inside {what} (signed clearance {d:.3} m)",
                    self.scene.goal.x, self.scene.goal.y
                ));
            }
        }
        if let Some(&AsgIsmSpec { output, params }) = self.controller.get::<AsgIsmSpec>() {
            let m = &self.nominal;
            // The disturbance at the reference speed, straight ahead at the start heading.
            let (st, fbar) = self.disturbance_ahead(REFERENCE_SPEED);
            let di = m
                .d_matrix()
                .try_inverse()
                .unwrap_or_else(nalgebra::Matrix2::zeros);
            let (norm_jdj, dist_acc) = match output {
                OutputSpec::FullState => {
                    gain_and_disturbance(&FullState.jacobian(m, &st.q), &di, &fbar)
                }
                OutputSpec::LookAhead(l) => {
                    gain_and_disturbance(&LookAhead { l }.jacobian(m, &st.q), &di, &fbar)
                }
            };
            let k = norm_jdj * params.f_plus + params.rho0;
            if fbar.norm() > params.f_plus {
                out.push(format!(
                    "controller.f_plus = {}: below ‖F̄‖ = {:.3} N m of the scenario's disturbance at {REFERENCE_SPEED} m/s (assumption (31) fails)",
                    params.f_plus,
                    fbar.norm()
                ));
            }
            if k < dist_acc {
                out.push(format!(
                    "controller.f_plus = {}, controller.rho0 = {}: the switching gain k_t = {k:.3} is below the disturbance it must dominate, max|(J D⁻¹ F̄)_i| = {dist_acc:.3}, at {REFERENCE_SPEED} m/s",
                    params.f_plus, params.rho0
                ));
            }
            let tc = self.sim.control_period();
            if k * tc > MAX_BAND {
                out.push(format!(
                    "simulation.control_period = {tc}: too long for the gain k_t = {k:.3}: the sampled switching band k_t·T_c = {:.3} exceeds {MAX_BAND}",
                    k * tc
                ));
            }
        }
        if let (Some(spec), Some(limit)) = (
            self.controller
                .get::<crate::controllers::asg_ism_safe::Spec>(),
            self.sim.torque_limit,
        ) {
            out.extend(self.safe_saturation(&spec.params_for(self), limit));
        }
        out
    }

    /// The state moving straight ahead at `speed` (m/s) from the start pose, and the
    /// magnitudes `|F̄_i|` of the scenario's disturbance there (a sinusoid's amplitude).
    fn disturbance_ahead(&self, speed: f64) -> (State, Vector2<f64>) {
        let w = speed / self.plant.r;
        let st = State {
            q: Vector5::new(
                self.scene.start.x,
                self.scene.start.y,
                self.scene.start_heading,
                0.0,
                0.0,
            ),
            dphi: Vector2::new(w, w),
        };
        let qd = self.plant.qdot(&st);
        let fbar = match self.disturbance {
            Disturbance::Sinusoidal { amplitude, .. } => amplitude.abs(),
            d => d.force(0.0, &st, &qd).abs(),
        };
        (st, fbar)
    }

    /// asg-ism-safe under a torque limit `limit` (N m): whether the premises of its
    /// Proposition 1 (`docs/safe-variant.md`, "Saturated actuators") can hold.
    fn safe_saturation(&self, p: &asgism_core::AsgIsmSafeParams, limit: f64) -> Vec<String> {
        let mut out = Vec::new();
        let m = &self.nominal;
        let (st, fbar) = self.disturbance_ahead(p.v_max);
        let hold = fbar.max();
        if hold >= limit {
            out.push(format!(
                "simulation.torque_limit = {limit}: below the {hold:.3} N m per wheel the \
                 scenario's disturbance needs at asg-ism-safe's cruise speed v_max = {} m/s: \
                 the actuator cannot reject it there (the vehicle will be slower or stop; the \
                 barrier still brakes)",
                p.v_max
            ));
        }
        // The law's largest demand: ‖D J⁻¹‖ (a_max + k_t), k_t = ‖J D⁻¹‖F⁺ + δ_M a_max + ρ₀.
        let j = LookAhead { l: p.lookahead }.jacobian(m, &st.q);
        let di = m
            .d_matrix()
            .try_inverse()
            .unwrap_or_else(nalgebra::Matrix2::zeros);
        let jd = norm2(&(j * di));
        let dj = j
            .try_inverse()
            .map(|ji| norm2(&(m.d_matrix() * ji)))
            .unwrap_or(f64::INFINITY);
        let k_t = jd * p.f_plus + p.mismatch * p.a_max + p.rho0;
        let worst = dj * (p.a_max + k_t);
        if limit < worst {
            out.push(format!(
                "simulation.torque_limit = {limit}: below the {worst:.3} N m asg-ism-safe may \
                 ask, ‖D J⁻¹‖(a_max + k_t) with k_t = {k_t:.3} m/s²: the band ‖w‖ ≤ W < k_t \
                 of its Proposition 1 holds only while the clipped torque suffices (the \
                 anti-windup keeps s in its layer; docs/safe-variant.md, saturated actuators)"
            ));
        }
        out
    }
}

/// The spectral norm of a 2×2 matrix.
fn norm2(a: &nalgebra::Matrix2<f64>) -> f64 {
    let g = a.transpose() * a;
    let (tr, det) = (g.trace(), g.determinant());
    (0.5 * tr + (0.25 * tr * tr - det).max(0.0).sqrt()).sqrt()
}

fn gain_and_disturbance<const N: usize>(
    j: &SMatrix<f64, N, 2>,
    di: &nalgebra::Matrix2<f64>,
    fbar: &Vector2<f64>,
) -> (f64, f64) {
    let norm = spectral(j, di);
    let acc = (j * di * fbar).abs().max();
    (norm, acc)
}

/// `‖J D⁻¹ Jᵀ‖₂` = λ_max of the 2×2 `JᵀJ D⁻¹`.
fn spectral<const N: usize>(j: &SMatrix<f64, N, 2>, di: &nalgebra::Matrix2<f64>) -> f64 {
    let g = j.transpose() * j * di;
    let (tr, det) = (g.trace(), g.determinant());
    0.5 * tr + (0.25 * tr * tr - det).max(0.0).sqrt()
}

#[cfg(test)]
mod tests {
    use super::super::{from_str, paper, PAPER_TOML};

    #[test]
    fn the_paper_scenarios_warn_only_about_the_full_state_band() {
        // The literal full-state gain k_t ≈ 132 makes a 1 ms period chatter by 0.13 per step.
        let w = paper().warnings();
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].starts_with("simulation.control_period = 0.001: too long for the gain"),
            "{w:?}"
        );
        let la = from_str(
            PAPER_TOML,
            "p",
            &[("controller.output".into(), "look-ahead".into())],
        )
        .unwrap();
        assert_eq!(la.warnings(), Vec::<String>::new());
    }

    #[test]
    fn suspicious_settings_are_warned() {
        let sets = |v: &[(&str, &str)]| {
            v.iter()
                .map(|(a, b)| (a.to_string(), b.to_string()))
                .collect::<Vec<_>>()
        };
        let sc = from_str(
            PAPER_TOML,
            "p",
            &sets(&[("start.x", "0"), ("start.y", "0")]),
        )
        .unwrap();
        assert!(
            sc.warnings()
                .iter()
                .any(|w| w.contains("inside obstacles[0]")),
            "{:?}",
            sc.warnings()
        );
        let sc = from_str(
            PAPER_TOML,
            "p",
            &sets(&[
                ("controller.output", "look-ahead"),
                ("controller.f_plus", "0"),
                ("controller.rho0", "0.1"),
            ]),
        )
        .unwrap();
        let w = sc.warnings();
        assert!(w.iter().any(|w| w.contains("below ‖F̄‖")), "{w:?}");
        assert!(w.iter().any(|w| w.contains("switching gain")), "{w:?}");
        let sc = from_str(
            PAPER_TOML,
            "p",
            &sets(&[
                ("controller.output", "look-ahead"),
                ("simulation.control_period", "0.05"),
            ]),
        )
        .unwrap();
        assert!(
            sc.warnings()
                .iter()
                .any(|w| w.contains("too long for the gain")),
            "{:?}",
            sc.warnings()
        );
    }
}

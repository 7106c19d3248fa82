//! The shipped paper scenario (`scenarios/paper.toml`) holds what `docs/errata.md`
//! says it holds, read through the public scenario loader: the documented defaults
//! (E14) as numbers, the triangle's vertices (E4) and a disturbance gain of its own,
//! apart from θ (E11).

use asgism_core::{Disturbance, DisturbanceModel, Obstacle, State};
use asgism_sim::controllers::asg_ism::AsgIsmSpec;
use asgism_sim::scenario::{self, OutputSpec, Scenario};
use nalgebra::{Vector2, Vector5};

fn with(sets: &[(&str, &str)]) -> Scenario {
    let sets: Vec<(String, String)> = sets
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    scenario::from_str(scenario::PAPER_TOML, "paper", &sets).unwrap()
}

fn asg_params(sc: &Scenario) -> (asgism_core::AsgIsmParams, OutputSpec) {
    let spec = sc.controller.get::<AsgIsmSpec>().expect("not ASG-ISM");
    (spec.params, spec.output)
}

fn viscous_gain(sc: &Scenario) -> f64 {
    match sc.plant().disturbance {
        Disturbance::Viscous { gain, .. } => gain,
        other => panic!("not viscous: {other:?}"),
    }
}

/// Erratum E11: the friction gain of the example is a field of its own. θ = 0.5 changes
/// the controller's θ and leaves the plant's gain at 0.1 (and the force it exerts);
/// a gain of 0.3 leaves θ at 0.1.
#[test]
fn disturbance_gain_is_apart_from_theta() {
    let base = scenario::paper();
    let sc = with(&[("controller.theta", "0.5")]);
    assert_eq!(asg_params(&sc).0.theta, 0.5);
    assert_eq!(viscous_gain(&sc), 0.1);
    let st = State {
        q: Vector5::new(1.0, 2.0, 0.3, 0.0, 0.0),
        dphi: Vector2::new(3.0, -1.0),
    };
    let qd = sc.nominal.qdot(&st);
    let f = sc.plant().disturbance.force(0.0, &st, &qd);
    let want = -0.1 * (asgism_core::disturbance::PAPER_THETA * qd);
    assert!((f - want).abs().max() < 1e-15, "F̄ = {f}, want {want}");
    assert_eq!(f, base.plant().disturbance.force(0.0, &st, &qd));

    let sc = with(&[("disturbance.gain", "0.3")]);
    assert_eq!(viscous_gain(&sc), 0.3);
    assert_eq!(asg_params(&sc).0.theta, 0.1);
}

/// Erratum E14: the documented defaults themselves, not one project-written source
/// against another: ρ = 0.01 (full-state) or 0 (look-ahead), ρ₀ = 1, F⁺ = 10, θ = 0.1,
/// sign switching, a 60 s horizon at dt = 1 ms with a 1 ms control period; and an
/// empty scenario file gets the same values.
#[test]
fn documented_defaults_are_the_values() {
    let empty = scenario::from_str("", "empty.toml", &[]).unwrap();
    for sc in [scenario::paper(), empty] {
        let (p, out) = asg_params(&sc);
        assert_eq!(out, OutputSpec::FullState, "{}", sc.name);
        assert_eq!(p.rho, 0.01, "{}", sc.name);
        assert_eq!(p.rho0, 1.0, "{}", sc.name);
        assert_eq!(p.f_plus, 10.0, "{}", sc.name);
        assert_eq!(p.theta, 0.1, "{}", sc.name);
        assert_eq!(p.switching, asgism_core::Switching::Sign, "{}", sc.name);
        assert_eq!(sc.sim.duration, 60.0, "{}", sc.name);
        assert_eq!(sc.sim.dt, 0.001, "{}", sc.name);
        assert_eq!(sc.sim.control_period(), 0.001, "{}", sc.name);
        assert_eq!(viscous_gain(&sc), 0.1, "{}", sc.name);
        assert_eq!(sc.scene.start, Vector2::new(-8.0, -5.0));
        assert_eq!(sc.scene.goal, Vector2::new(8.0, 13.0));
    }
    let la = with(&[("controller.output", "look-ahead")]);
    let (p, out) = asg_params(&la);
    assert_eq!(out, OutputSpec::LookAhead(0.3));
    assert_eq!(p.rho, 0.0);
    assert_eq!((p.rho0, p.f_plus, p.theta), (1.0, 10.0, 0.1));
}

/// Erratum E4: the third obstacle of the shipped scenario is the triangle with
/// vertices (4, 1), (4, 9), (−4, 9), read from the file (not typed here as half-planes)
/// with the margin χ = 0 (the shipped χ = 0.01 moves each side by 0.01 m).
#[test]
fn shipped_triangle_has_the_papers_vertices() {
    let sc = with(&[("cost.chi", "0")]);
    assert_eq!(sc.scene.penalties.len(), 3);
    let Obstacle::Polygon(p) = &sc.scene.penalties[2].obstacle else {
        panic!("the third obstacle is not a polygon");
    };
    let v = p.vertex_slice();
    assert_eq!(v.len(), 3, "{v:?}");
    for want in [
        Vector2::new(4.0, 1.0),
        Vector2::new(4.0, 9.0),
        Vector2::new(-4.0, 9.0),
    ] {
        assert!(
            v.iter().any(|x| (x - want).norm() < 1e-12),
            "missing vertex {want:?} in {v:?}"
        );
    }
    // Inside and outside as the figure has them.
    let inside = Vector2::new(2.0, 7.0);
    let outside = Vector2::new(-2.0, 4.0);
    assert!(sc.scene.penalties[2].obstacle.signed_distance(&inside) < 0.0);
    assert!(sc.scene.penalties[2].obstacle.signed_distance(&outside) > 0.0);
}

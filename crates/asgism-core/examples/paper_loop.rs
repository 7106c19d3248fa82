//! The seed paper's closed loop (section 8) with the core alone: the full-state ASG-ISM
//! law (36), (43)–(45) on the nominal model, the true plant with the paper's viscous
//! disturbance, RK4 at dt = 1 ms with the torque held over each step (zero-order hold).
//!
//! `cargo run --release -p asgism-core --example paper_loop`
//! (`asgism run` does the same with recording, metrics and figures.)

use asgism_core::obstacle::Polygon;
use asgism_core::{
    AsgIsm, AsgIsmParams, Controller, DiffDriveParams, Disturbance, FullState, Obstacle, Penalty,
    PenaltyCost, Plant, State, Switching,
};
use nalgebra::{Matrix2, Vector2, Vector5};

fn main() {
    let model = DiffDriveParams::default(); // nominal = true parameters here
    let plant = Plant {
        params: model,
        disturbance: Disturbance::paper(),
    };
    let chi = 0.01;
    let ellipse = |c: [f64; 2], a: [f64; 4]| Obstacle::Ellipse {
        center: Vector2::new(c[0], c[1]),
        a: Matrix2::new(a[0], a[1], a[2], a[3]),
        chi,
    };
    let planes = [
        (Vector2::new(-1.0, -1.0), -5.0),
        (Vector2::new(1.0, 0.0), 4.0),
        (Vector2::new(0.0, 1.0), 9.0),
    ];
    let triangle = Obstacle::Polygon(Polygon::from_half_planes(&planes, chi).unwrap());
    let obstacles = [
        ellipse([0.0, 0.0], [0.3, 0.4, 0.4, 0.9]),
        ellipse([14.0, 7.0], [0.9, 0.0, 0.0, 0.3]),
        triangle,
    ];
    let penalties = obstacles.map(|obstacle| Penalty {
        obstacle,
        mu: 1.0,
        eps: 0.5,
    });
    let goal = Vector2::new(8.0, 13.0);
    let cost = PenaltyCost::new(Vector5::new(1.0, 1.0, 0.0, 0.0, 0.0), goal, penalties);
    let params = AsgIsmParams {
        theta: 0.1,
        rho: 0.01,
        rho0: 1.0,
        f_plus: 10.0,
        switching: Switching::Sign,
    };
    params.validate().expect("the paper's parameters are valid");
    let target = Vector5::new(goal.x, goal.y, 0.0, 0.0, 0.0);
    let mut ctrl = AsgIsm::new(params, model, FullState, cost, target);

    let (dt, steps) = (1e-3, 60_000);
    let mut x = State::at_rest(-8.0, -5.0, 0.0).to_vector();
    ctrl.reset(0.0, &State::from_vector(&x));
    let mut max_s: f64 = 0.0;
    for i in 0..steps {
        let t = i as f64 * dt;
        let tau = ctrl
            .update(t, &State::from_vector(&x))
            .expect("the law has a torque");
        let d = ctrl.diagnostics();
        max_s = max_s.max(d.s[..d.n].iter().map(|v| v * v).sum::<f64>().sqrt());
        let f = |t: f64, x: &_| plant.derivative(t, x, &tau);
        let k1 = f(t, &x);
        let k2 = f(t + dt / 2.0, &(x + dt / 2.0 * k1));
        let k3 = f(t + dt / 2.0, &(x + dt / 2.0 * k2));
        let k4 = f(t + dt, &(x + dt * k3));
        x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    let end = State::from_vector(&x);
    let dist = (Vector2::new(end.q[0], end.q[1]) - goal).norm();
    println!(
        "after {} s: distance to the goal {dist:.3} m, sup ‖s‖ = {max_s:.3}",
        steps as f64 * dt
    );
}

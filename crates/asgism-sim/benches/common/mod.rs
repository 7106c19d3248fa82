//! Shared fixtures of the benchmarks: the paper scene, a 50-obstacle scene, states
//! along a paper run.

#![allow(dead_code)]

use asgism_core::obstacle::Polygon;
use asgism_core::{Obstacle, Penalty, State};
use asgism_sim::scenario::{self, Scenario};
use nalgebra::{Matrix2, Vector2, Vector5};

/// The paper scenario with `controller.output` set to `output`.
pub fn paper(output: &str) -> Scenario {
    let sets = [("controller.output".to_string(), output.to_string())];
    scenario::from_str(scenario::PAPER_TOML, "paper", &sets).unwrap()
}

/// A small deterministic generator (64-bit LCG, top 53 bits).
pub struct Lcg(u64);

impl Lcg {
    pub fn new(seed: u64) -> Self {
        Lcg(seed)
    }
    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// `n` fixed obstacles: the paper's three first, then circles, rotated ellipses and
/// triangles/quadrilaterals in turn, scattered over `[-12, 22] × [-10, 18]` m.
pub fn obstacles(n: usize) -> Vec<Penalty> {
    let paper = paper("full-state").scene.penalties;
    let mut out: Vec<Penalty> = paper.into_iter().take(n).collect();
    let mut rng = Lcg::new(0x5eed_a5a5);
    let mut k = 0;
    while out.len() < n {
        let c = Vector2::new(rng.uniform(-12.0, 22.0), rng.uniform(-10.0, 18.0));
        let size = rng.uniform(0.3, 1.5);
        let obstacle = match k % 3 {
            0 => Obstacle::Circle {
                center: c,
                radius: size,
                chi: 0.01,
            },
            1 => {
                let phi = rng.uniform(0.0, std::f64::consts::PI);
                let (s, co) = phi.sin_cos();
                let r = Matrix2::new(co, -s, s, co);
                let l = Matrix2::new(1.0 / (size * size), 0.0, 0.0, 1.0 / (4.0 * size * size));
                Obstacle::Ellipse {
                    center: c,
                    a: r * l * r.transpose(),
                    chi: 0.01,
                }
            }
            _ => {
                let m = 3 + (k / 3) % 2;
                let rot = rng.uniform(0.0, 1.0);
                let planes: Vec<(Vector2<f64>, f64)> = (0..m)
                    .map(|i| {
                        let a = rot + std::f64::consts::TAU * i as f64 / m as f64;
                        let nrm = Vector2::new(a.cos(), a.sin());
                        (nrm, nrm.dot(&c) + size)
                    })
                    .collect();
                Obstacle::Polygon(Polygon::from_half_planes(&planes, 0.01).unwrap())
            }
        };
        out.push(Penalty {
            obstacle,
            mu: 1.0,
            eps: 0.5,
        });
        k += 1;
    }
    out
}

/// The paper scenario (output `output`) with its obstacles replaced by [`obstacles`]`(n)`.
pub fn with_obstacles(output: &str, n: usize) -> Scenario {
    let mut sc = paper(output);
    sc.scene.penalties = obstacles(n);
    sc
}

/// States along the paper's look-ahead run (every 10 ms over 60 s): moving wheels,
/// turning headings, active penalties.
pub fn states() -> Vec<State> {
    let r = asgism_sim::run(&paper("look-ahead"), asgism_sim::RunOptions::default());
    r.recording
        .samples
        .iter()
        .map(|s| State {
            q: Vector5::from(s.q),
            dphi: Vector2::from(s.dphi),
        })
        .collect()
}

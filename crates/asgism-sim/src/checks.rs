//! Checks of the seed paper's claims: Lemma 1 (39)–(40), the reaching claim of
//! Theorem 1, and obstacle avoidance by the desired dynamics (37).

use crate::desired::DesiredSample;
use asgism_core::{Cost, Penalty, PenaltyCost};
use nalgebra::{SVector, Vector2};

/// `F* = inf F` over the plane (the feasible set of (35) where obstacles are
/// forbidden), found by a grid search of step `h` over `[lo, hi]²` of positions and a
/// local refinement. Only the position components of `δ` carry weight here (the
/// weights of `δ_3..δ_5` are zero in every shipped scenario), so the other components
/// are held at 0.
pub fn cost_minimum<const N: usize>(
    cost: &PenaltyCost<Vec<Penalty>, N>,
    lo: Vector2<f64>,
    hi: Vector2<f64>,
    h: f64,
) -> (f64, Vector2<f64>) {
    let eval = |p: Vector2<f64>| {
        let mut d = SVector::<f64, N>::zeros();
        d[0] = p.x - cost.goal.x;
        d[1] = p.y - cost.goal.y;
        let feasible = cost.penalties.iter().all(|pen| pen.obstacle.g(&p) > 0.0);
        if feasible {
            cost.value(&d)
        } else {
            f64::INFINITY
        }
    };
    let mut best = (f64::INFINITY, cost.goal);
    let nx = ((hi.x - lo.x) / h).ceil() as usize;
    let ny = ((hi.y - lo.y) / h).ceil() as usize;
    for i in 0..=nx {
        for j in 0..=ny {
            let p = Vector2::new(lo.x + i as f64 * h, lo.y + j as f64 * h);
            let v = eval(p);
            if v < best.0 {
                best = (v, p);
            }
        }
    }
    // Pattern search refinement.
    let mut step = h;
    while step > 1e-9 {
        let mut improved = false;
        for d in [
            Vector2::new(step, 0.0),
            Vector2::new(-step, 0.0),
            Vector2::new(0.0, step),
            Vector2::new(0.0, -step),
        ] {
            let v = eval(best.1 + d);
            if v < best.0 {
                best = (v, best.1 + d);
                improved = true;
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    best
}

/// Lemma 1 along a trajectory: `F(δ_t) − F* ≤ Φ_{t0}/(t + θ)` with
/// `Φ_{t0} = (t0 + θ)[F(δ_{t0}) − F*] + ½‖δ* − η‖²` (40), `t0 = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LemmaCheck {
    /// `Φ_0` of (40).
    pub phi0: f64,
    /// `max_t (F(δ_t) − F*)(t + θ)/Φ_0`: the bound holds iff this is ≤ 1.
    pub worst_ratio: f64,
    /// Time of the worst ratio (s).
    pub worst_t: f64,
    /// Exponent `α` of a least-squares fit `F − F* ≈ C (t + θ)^(−α)` over `t ≥ 1 s`
    /// (the lemma guarantees at least `α = 1` in envelope).
    pub decay_exponent: f64,
    /// `F(δ_T) − F*` at the end.
    pub final_gap: f64,
}

/// Evaluates Lemma 1 on samples `(t, F(δ_t))` with `F*`, `θ`, `δ*` and `η`.
pub fn lemma1<const N: usize>(
    samples: &[(f64, f64)],
    f_star: f64,
    theta: f64,
    delta_star: &SVector<f64, N>,
    eta: &SVector<f64, N>,
) -> LemmaCheck {
    let f0 = samples.first().map(|s| s.1).unwrap_or(f64::NAN);
    let phi0 = theta * (f0 - f_star) + 0.5 * (delta_star - eta).norm_squared();
    let mut worst = (f64::NEG_INFINITY, 0.0);
    let (mut sx, mut sy, mut sxx, mut sxy, mut n) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(t, f) in samples {
        let gap = f - f_star;
        let ratio = gap * (t + theta) / phi0;
        if ratio > worst.0 {
            worst = (ratio, t);
        }
        if t >= 1.0 && gap > 0.0 {
            let (x, y) = ((t + theta).ln(), gap.ln());
            sx += x;
            sy += y;
            sxx += x * x;
            sxy += x * y;
            n += 1.0;
        }
    }
    let slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    LemmaCheck {
        phi0,
        worst_ratio: worst.0,
        worst_t: worst.1,
        decay_exponent: -slope,
        final_gap: samples.last().map(|s| s.1 - f_star).unwrap_or(f64::NAN),
    }
}

/// [`lemma1`] along a recorded closed loop that started at rest: `F(δ_t)` is the
/// recorded cost and `η = −δ_0` (eq. (45) with `δ̇_0 = 0`) comes from the first
/// recorded output point.
pub fn lemma1_of_recording(
    rec: &crate::Recording,
    goal: Vector2<f64>,
    f_star: f64,
    theta: f64,
    delta_star: &SVector<f64, 2>,
) -> LemmaCheck {
    let samples: Vec<(f64, f64)> = rec.samples.iter().map(|s| (s.t, s.cost)).collect();
    let p0 = rec
        .samples
        .first()
        .map(|s| s.output_point)
        .unwrap_or([f64::NAN; 2]);
    let eta = goal - Vector2::new(p0[0], p0[1]);
    lemma1(&samples, f_star, theta, delta_star, &eta)
}

/// Clearances along a sampled path.
#[derive(Clone, Debug, PartialEq)]
pub struct PathClearance {
    /// Minimum signed clearance to each obstacle (m; negative = inside).
    pub min_per_obstacle: Vec<f64>,
    /// Time inside each obstacle (s).
    pub time_per_obstacle: Vec<f64>,
    /// Time inside any obstacle (s).
    pub time_inside: f64,
}

/// Clearances of positions sampled `dt_sample` apart against the obstacles' forbidden
/// areas (exact Euclidean distances).
pub fn path_clearance(
    points: impl IntoIterator<Item = Vector2<f64>>,
    penalties: &[Penalty],
    dt_sample: f64,
) -> PathClearance {
    let mut c = PathClearance {
        min_per_obstacle: vec![f64::INFINITY; penalties.len()],
        time_per_obstacle: vec![0.0; penalties.len()],
        time_inside: 0.0,
    };
    for p in points {
        let mut any = false;
        for (k, pen) in penalties.iter().enumerate() {
            let d = pen.obstacle.signed_distance(&p);
            c.min_per_obstacle[k] = c.min_per_obstacle[k].min(d);
            if d < 0.0 {
                c.time_per_obstacle[k] += dt_sample;
                any = true;
            }
        }
        if any {
            c.time_inside += dt_sample;
        }
    }
    c
}

/// [`path_clearance`] of the positions of a desired-dynamics trajectory.
pub fn desired_clearance<const N: usize>(
    samples: &[DesiredSample<N>],
    goal: Vector2<f64>,
    penalties: &[Penalty],
    dt_sample: f64,
) -> PathClearance {
    path_clearance(
        samples
            .iter()
            .map(|s| Vector2::new(s.delta[0], s.delta[1]) + goal),
        penalties,
        dt_sample,
    )
}

//! The barrier filter of `asg-ism-safe`: the exact reduced-order CBF QP with its
//! circulation ([`safety_filter`]; the module documentation of [`super`], "The filter is
//! exact and always feasible" and "Circulation"), and the bounding circle that skips
//! far obstacles.

use crate::obstacle::Obstacle;
use libm::sqrt;
use nalgebra::Vector2;

/// Central-difference step of `∇d_i` (m).
const GRADIENT_STEP: f64 = 1e-6;
/// Width `δ` of the blend of the circulation's turn direction in `∇d·e⊥` (between
/// "away from the obstacle" and "left" for a head-on block).
const CIRCULATION_BLEND: f64 = 0.2;
/// Lateral share `|e⊥·v_ref|/‖v_ref‖` of the reference above which the circulation
/// turns the way the reference turns (linear blend below it).
const FOLLOW_BLEND: f64 = 0.5;

/// The output of the safety filter at one update.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Filtered {
    /// The filtered velocity `v_cmd` (m/s).
    pub v: Vector2<f64>,
    /// Smallest barrier `min_i h_i` over the obstacles evaluated (m); `+∞` if none was
    /// within the influence distance (then every `h_i > v_max/α`).
    pub h_min: f64,
    /// Smallest constraint slack `min_i (c_i·v_cmd + α h_i)` over the obstacles
    /// evaluated (m/s), `+∞` if none: premise (a) of Proposition 1 is `slack ≥ 0`.
    pub slack: f64,
    /// Number of obstacles evaluated exactly.
    pub evaluated: usize,
    /// Whether the constraints had a common solution (always, when every `h_i ≥ 0`).
    pub feasible: bool,
}

/// A disc containing the obstacle's forbidden area: centre and radius (m).
///
/// A twin of `dwa::bounds::bounding_circle`, kept apart on purpose: this one bounds a
/// circle by its full `radius` (not `radius·√(1 − χ)`, the forbidden area) and
/// computes an ellipse's smallest eigenvalue as `tr/2 − √(tr²/4 − det)`, so it is a
/// little looser and rounds differently. Both are sound (each disc contains the
/// forbidden area), but they decide which obstacles are skipped: the planner's grid
/// (`asgism-nav`, per-tile pre-filter), the barrier filter, plan-track's arc check
/// and the report's random starts use this one, and DWA's distance bounds the other,
/// under its bit-for-bit parity tests (`dwa_parity`). Unifying them would change
/// which obstacles the planner evaluates near the rounding limit, and so possibly
/// the plans and every number derived from them; it was left undone.
#[inline]
pub fn bounding_circle(ob: &Obstacle) -> (Vector2<f64>, f64) {
    match ob {
        Obstacle::Circle { center, radius, .. } => (*center, *radius),
        Obstacle::Ellipse { center, a, chi } => {
            let tr = 0.5 * (a[(0, 0)] + a[(1, 1)]);
            let det = a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)];
            let lmin = tr - sqrt((tr * tr - det).max(0.0));
            (*center, sqrt((1.0 - chi).max(0.0) / lmin))
        }
        Obstacle::Polygon(poly) => {
            let v = poly.vertex_slice();
            let mut c = Vector2::zeros();
            for x in v {
                c += x;
            }
            c /= v.len() as f64;
            let mut r2: f64 = 0.0;
            for x in v {
                r2 = r2.max((x - c).norm_squared());
            }
            (c, sqrt(r2))
        }
        Obstacle::Map(m) => m.field.bounding_circle(),
    }
}

/// Exact signed distance `d(a)` and the directional derivative `∇d(a)·e` (central
/// difference along `e`, step 10⁻⁶ m; a map's exact gradient).
#[inline]
fn distance_and_slope(ob: &Obstacle, a: &Vector2<f64>, e: &Vector2<f64>) -> (f64, f64) {
    // A map: its exact gradient (one query instead of three; `obstacle_map.rs`).
    if let Obstacle::Map(m) = ob {
        let (d, g) = m.distance_and_gradient(a);
        return (d, g.dot(e));
    }
    let d = ob.signed_distance(a);
    let hp = ob.signed_distance(&(a + e * GRADIENT_STEP));
    let hm = ob.signed_distance(&(a - e * GRADIENT_STEP));
    (d, (hp - hm) / (2.0 * GRADIENT_STEP))
}

/// The exact solution of the reduced-order CBF QP
/// `min ‖v − v_ref‖² s.t. (∇d_i(a)·e)(e·v) ≥ −α (d_i(a) − keep_out)` over `obstacles`
/// (see the module documentation). Obstacles whose bounding circle shows
/// `h_i > v_max/α` are skipped: they cannot bind for `‖v_ref‖ ≤ v_max`. When the
/// constraints contradict each other (possible only if some `h_i < 0`) the forward
/// speed is the middle of the two bounds and `feasible` is false. A violated barrier's
/// demand `−αh_i/γ_i` is capped at `±α·influence` (the cruise speed).
pub fn safety_filter(
    obstacles: &[Obstacle],
    a: &Vector2<f64>,
    e: &Vector2<f64>,
    v_ref: &Vector2<f64>,
    keep_out: f64,
    alpha: f64,
    influence: f64,
    circulation: f64,
) -> Filtered {
    // ‖v_ref‖ ≤ v_max = α · influence.
    let cap = alpha * influence;
    let mut lo = f64::NEG_INFINITY;
    let mut hi = f64::INFINITY;
    let mut h_min = f64::INFINITY;
    let mut evaluated = 0;
    // Up to this many exact constraints are kept for the slack (more than any scene has
    // near one point; beyond it the slack is still checked by the bounds lo/hi).
    const KEEP: usize = 16;
    let mut kept = [(0usize, 0.0f64, 0.0f64); KEEP];
    for (idx, ob) in obstacles.iter().enumerate() {
        let (c, rad) = bounding_circle(ob);
        if (a - c).norm() - rad - keep_out > influence {
            continue;
        }
        let (d, gamma) = distance_and_slope(ob, a, e);
        let h = d - keep_out;
        if h > influence {
            continue;
        }
        if evaluated < KEEP {
            kept[evaluated] = (idx, gamma, h);
        }
        evaluated += 1;
        h_min = h_min.min(h);
        // A violated barrier (h < 0, reachable only through the tracking error) asks
        // for a recovery speed −αh/γ that grows without bound as γ → 0: it is capped
        // at the cruise speed.
        if gamma > 0.0 {
            lo = lo.max((-alpha * h / gamma).min(cap));
        } else if gamma < 0.0 {
            hi = hi.min((-alpha * h / gamma).max(-cap));
        }
    }
    let sigma0 = e.dot(v_ref);
    let feasible = lo <= hi;
    let sigma = if feasible {
        sigma0.clamp(lo, hi)
    } else {
        0.5 * (lo + hi)
    };
    let mut v = v_ref + e * (sigma - sigma0);
    // Circulation on the free lateral direction: each constraint that would clamp the
    // forward speed by Δσ_i = (σ0 − b_i)₊ (ahead) or (b_i − σ0)₊ (behind) adds κΔσ_i
    // along τ_i e⊥, turning the heading so that its |γ_i| shrinks. The constraints
    // involve σ only, so this changes no constraint's satisfaction; each term is
    // continuous in the state.
    //
    // With many constraints at once (dense clutter) the sum is capped at κ·max_i Δσ_i
    // (≤ 2κ·cap): a sum over ten touching cylinders would otherwise ask for a lateral
    // speed ten times the cruise speed, saturate the nominal acceleration and break
    // the tracking premise (A2) the barrier's guarantee rests on. Past KEEP
    // constraints the slopes are evaluated again in a second pass.
    if circulation > 0.0 {
        let en = Vector2::new(-e.y, e.x);
        let mut lateral = 0.0;
        let mut widest: f64 = 0.0;
        let lat_ref = en.dot(v_ref);
        let ref_speed = sqrt(v_ref.norm_squared());
        // follow ∈ [0, 1]: 1 once |e⊥·v_ref| ≥ δ‖v_ref‖; lat_sign · follow is continuous.
        let (follow, lat_sign) = if ref_speed > 0.0 {
            let f = (lat_ref / (FOLLOW_BLEND * ref_speed)).clamp(-1.0, 1.0);
            (f.abs(), f.signum())
        } else {
            (0.0, 0.0)
        };
        let second = evaluated > KEEP;
        let n = if second { obstacles.len() } else { evaluated };
        for q in 0..n {
            let (idx, gamma, h) = if second {
                let ob = &obstacles[q];
                let (c, rad) = bounding_circle(ob);
                if (a - c).norm() - rad - keep_out > influence {
                    continue;
                }
                let (d, gamma) = distance_and_slope(ob, a, e);
                if d - keep_out > influence {
                    continue;
                }
                (q, gamma, d - keep_out)
            } else {
                kept[q]
            };
            if gamma == 0.0 {
                continue;
            }
            let b = (-alpha * h / gamma).clamp(-cap, cap);
            let clamp = if gamma < 0.0 { sigma0 - b } else { b - sigma0 };
            if !(clamp > 0.0) {
                continue;
            }
            let ob = &obstacles[idx];
            // dγ/dθ = ∇d·e⊥: turn to raise γ when γ < 0 (blocked ahead), to lower it
            // when γ > 0 (blocked behind); x > 0 means "turn left" does that.
            let lat = if let Obstacle::Map(m) = ob {
                m.distance_and_gradient(a).1.dot(&en)
            } else {
                (ob.signed_distance(&(a + en * GRADIENT_STEP))
                    - ob.signed_distance(&(a - en * GRADIENT_STEP)))
                    / (2.0 * GRADIENT_STEP)
            };
            let x = -gamma.signum() * lat;
            // Left when x ≥ 0 or head-on, right when x ≤ −δ, linear in between.
            let shrink = (1.0 + 2.0 * x / CIRCULATION_BLEND).clamp(-1.0, 1.0);
            // Where the reference itself turns the heading (its lateral part is not
            // small), turn its way: the vehicle then rotates towards v_ref, which ends
            // the clamp (blocked behind: the reference comes ahead; blocked ahead: it
            // comes along the face) instead of balancing the reference's own turn — an
            // equilibrium the random mazes showed, backed against a corridor wall.
            let turn = follow * lat_sign + (1.0 - follow) * shrink;
            lateral += circulation * clamp * turn;
            widest = widest.max(clamp);
        }
        let bound = circulation * widest;
        v += en * lateral.clamp(-bound, bound);
    }
    let mut slack = f64::INFINITY;
    for &(_, gamma, h) in &kept[..evaluated.min(KEEP)] {
        slack = slack.min(gamma * sigma + alpha * h);
    }
    Filtered {
        v,
        h_min,
        slack,
        evaluated,
        feasible,
    }
}

//! The unit tests of [`super`]: the `f32` rollouts against an `f64` reference, the
//! arc-length index, the early out, the small-angle series.

use super::path::{arc_bins, arc_point};
use super::rollout::cos_sin_small;
use super::*;
use core::sync::atomic::{AtomicUsize, Ordering};

/// Block lookups of the cost critic (the early out's test counts them).
pub(super) static LOOKUPS: AtomicUsize = AtomicUsize::new(0);

/// Two circles, a straight path along `y = 0` from the origin to `(10, 0)`.
fn scene(params: MppiParams) -> Mppi {
    straight_path_scene(params, &[(4.0, 0.9), (7.0, -1.2)], 10.0)
}

/// The `f32` rollouts against an `f64` reference of the same samples (the same
/// deviates, `libm`'s `cos`/`sin` of the accumulated heading, the `f64` grid
/// interpolation): positions within 2·10⁻⁵ m, every sample's cost within 10⁻⁵
/// relative (path critics off: their weights 0), the same collisions. The
/// message gives the measured worst errors (`docs/mppi.md`).
#[test]
fn f32_rollouts_match_an_f64_reference() {
    let params = MppiParams {
        batch_size: 300,
        path_follow_weight: 0.0,
        path_align_weight: 0.0,
        ..MppiParams::default()
    };
    let pr = params;
    let mut c = scene(params);
    c.mean_v.fill(0.6);
    for (t, w) in c.mean_w.iter_mut().enumerate() {
        *w = 0.3 * sin(t as f64 * 0.2);
    }
    let (mean_v, mean_w) = (c.mean_v.clone(), c.mean_w.clone());
    let pose = (2.2, 0.05, 0.05);
    let (v0, w0) = (0.5, 0.1);
    c.optimise(pose, v0, w0);
    // The same deviates, block by block and step by step.
    let (k_n, n, s_n) = (pr.batch_size, pr.time_steps, c.batch.slots);
    let mut rng = NormalBatch::new(pr.seed);
    let mut z = vec![0.0f32; 2 * BLOCK];
    let (mut worst_pos, mut worst_cost) = (0.0f64, 0.0f64);
    let mut free = 0;
    let left = c.path_left();
    let n_cost = (n - 1) / pr.cost_point_step + 1;
    for k0 in (0..k_n).step_by(BLOCK) {
        let m = BLOCK.min(k_n - k0);
        let mut zs = vec![[0.0f64; 2]; m * n];
        for t in 0..n {
            rng.fill(&mut z[..2 * m]);
            for l in 0..m {
                zs[l * n + t] = [z[l] as f64, z[m + l] as f64];
            }
        }
        for l in 0..m {
            let (mut x, mut y, mut th) = pose;
            let (mut vp, mut wp) = (v0, w0);
            let (dv, dw) = (pr.ax_max * pr.model_dt, pr.az_max * pr.model_dt);
            let (gv, gw) = (
                pr.gamma / (pr.vx_std * pr.vx_std),
                pr.gamma / (pr.wz_std * pr.wz_std),
            );
            let (mut score, mut con, mut back, mut rep, mut hit) = (0.0, 0.0, 0.0, 0.0, false);
            for t in 0..n {
                let (mv, mw) = (mean_v[t], mean_w[t]);
                let uv = mv + pr.vx_std * zs[l * n + t][0];
                let uw = mw + pr.wz_std * zs[l * n + t][1];
                con += (uv - pr.vx_max).max(0.0) + (pr.vx_min - uv).max(0.0);
                let v = uv.clamp(pr.vx_min, pr.vx_max).clamp(vp - dv, vp + dv);
                let w = uw.clamp(-pr.wz_max, pr.wz_max).clamp(wp - dw, wp + dw);
                vp = v;
                wp = w;
                x += v * cos(th) * pr.model_dt;
                y += v * sin(th) * pr.model_dt;
                th += w * pr.model_dt;
                score += gv * mv * (v - mv) + gw * mw * (w - mw);
                back += (-v).max(0.0);
                let sl = c.batch.slot[t];
                if sl != NO_SLOT {
                    let i = k0 * s_n + sl * m + l;
                    let ex = (pose.0 + c.batch.x[i] as f64 - x).abs();
                    let ey = (pose.1 + c.batch.y[i] as f64 - y).abs();
                    worst_pos = worst_pos.max(ex).max(ey);
                }
                if t % pr.cost_point_step == 0 && !hit {
                    let (d, cost) = c.field.at2(x, y);
                    if d <= pr.inscribed_radius {
                        hit = true;
                    } else {
                        rep += cost;
                    }
                }
            }
            let mut sc = score + pr.constraint_weight * con * pr.model_dt;
            if left >= pr.prefer_forward_threshold {
                sc += pr.prefer_forward_weight * back * pr.model_dt;
            }
            let scale = pr.cost_weight / n_cost as f64;
            sc += if hit {
                pr.collision_cost * scale
            } else {
                rep * scale
            };
            let got = c.batch.cost[k0 + l];
            assert_eq!(
                got > 0.5 * pr.collision_cost * scale,
                hit,
                "sample {}",
                k0 + l
            );
            if !hit {
                worst_cost = worst_cost.max((got - sc).abs() / sc.abs().max(1.0));
                free += 1;
            }
        }
    }
    eprintln!(
        "f32 rollouts against f64: positions {worst_pos:.2e} m, costs of the {free} \
         samples clear of the obstacles {worst_cost:.2e} relative"
    );
    assert!(free > k_n / 4, "{free}");
    assert!(worst_pos < 2e-5, "{worst_pos}");
    assert!(worst_cost < 1e-5, "{worst_cost}");
}

/// The arc-length index gives the path point of the original walk: the last
/// point with `arc[i] < a` (or the first), then the nearer of it and the next.
#[test]
fn arc_index_matches_the_walk() {
    let mut x = 0.377_f64;
    let mut next = || {
        x = (x * 997.0 + 0.31).fract();
        x
    };
    for len in [1usize, 2, 3, 17, 80] {
        let mut arc = vec![0.0f32; len];
        for i in 1..len {
            // Uneven steps, some of them 0 (repeated points).
            let r = next();
            arc[i] = arc[i - 1] + if r < 0.1 { 0.0 } else { (0.1 * r) as f32 };
        }
        let mut mid = vec![0.0f32; len];
        let mut bins = vec![0u32; 2 * len];
        let inv = arc_bins(&arc, &mut mid, &mut bins);
        for _ in 0..2000 {
            let a = ((next() * 1.2 - 0.1) * arc[len - 1].max(0.1) as f64) as f32;
            let mut i = 0;
            while i + 1 < len && arc[i + 1] < a {
                i += 1;
            }
            let want = if i + 1 < len && arc[i + 1] - a < a - arc[i] {
                i + 1
            } else {
                i
            };
            let got = arc_point(a, &mid, &bins, inv);
            // Equal, but for a within rounding of a midpoint.
            let tie = i + 1 < len && (a - mid[i]).abs() <= 1e-6;
            assert!(got == want || tie, "len {len}, a {a}: {got} vs {want}");
        }
    }
}

/// The early out of the cost critic skips lookups and changes no cost: along a
/// closed loop, every sample's cost is the same to the bit with and without it.
#[test]
fn early_out_skips_lookups_and_changes_nothing() {
    let params = MppiParams {
        batch_size: 256,
        ..MppiParams::default()
    };
    let mut on = scene(params);
    let mut off = scene(params);
    off.early_out = false;
    let (mut looked_on, mut looked_off) = (0, 0);
    let mut pose = (1.0, 0.0, 0.0);
    let mut rates = (0.8, 0.0);
    on.mean_v.fill(0.8);
    off.mean_v.fill(0.8);
    for _ in 0..90 {
        let before = LOOKUPS.load(Ordering::Relaxed);
        on.optimise(pose, rates.0, rates.1);
        let mid = LOOKUPS.load(Ordering::Relaxed);
        off.optimise(pose, rates.0, rates.1);
        looked_on += mid - before;
        looked_off += LOOKUPS.load(Ordering::Relaxed) - mid;
        for (a, b) in on.batch.cost.iter().zip(&off.batch.cost) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        // Follow the command for one period (kinematics).
        rates = (on.mean_v[0], on.mean_w[0]);
        let dt = params.period;
        pose.0 += rates.0 * cos(pose.2) * dt;
        pose.1 += rates.0 * sin(pose.2) * dt;
        pose.2 += rates.1 * dt;
        on.shift(dt);
        off.shift(dt);
        let p = Vector2::new(pose.0, pose.1);
        on.advance(&p);
        off.advance(&p);
    }
    eprintln!("early out: {looked_on} of {looked_off} block lookups, moved to {pose:?}");
    assert!(pose.0 > 1.2, "moved {pose:?}");
    assert!(
        (looked_on as f64) < 0.8 * looked_off as f64,
        "{looked_on} of {looked_off} block lookups"
    );
}

/// The series agrees with `libm` to a few ulps over `|δ| ≤ 0.5`.
#[test]
fn small_angle_series_matches_libm() {
    for i in -1000..=1000 {
        let d = i as f64 * 5e-4;
        let (c, s) = cos_sin_small(d);
        assert!((c - cos(d)).abs() <= 4.0 * f64::EPSILON, "{d}");
        assert!(
            (s - sin(d)).abs() <= 4.0 * f64::EPSILON * d.abs().max(1e-300),
            "{d}"
        );
    }
}

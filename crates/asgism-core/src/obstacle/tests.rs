//! Unit tests of `obstacle.rs`: the levels, the gradients and the exact signed
//! distances of every shape.

use super::*;
use approx::assert_relative_eq;

fn paper_triangle() -> Obstacle {
    Obstacle::Polygon(
        Polygon::from_half_planes(
            &[
                (Vector2::new(-1.0, -1.0), -5.0),
                (Vector2::new(1.0, 0.0), 4.0),
                (Vector2::new(0.0, 1.0), 9.0),
            ],
            0.0,
        )
        .unwrap(),
    )
}

#[test]
fn triangle_vertices_are_the_papers() {
    let Obstacle::Polygon(p) = paper_triangle() else {
        unreachable!()
    };
    let v = p.vertex_slice();
    assert_eq!(v.len(), 3);
    for want in [
        Vector2::new(4.0, 1.0),
        Vector2::new(4.0, 9.0),
        Vector2::new(-4.0, 9.0),
    ] {
        assert!(
            v.iter().any(|x| (x - want).norm() < 1e-12),
            "missing vertex {want:?}"
        );
    }
}

#[test]
fn circle_distance_is_exact() {
    let c = Obstacle::Circle {
        center: Vector2::new(1.0, 2.0),
        radius: 2.0,
        chi: 0.0,
    };
    assert_relative_eq!(
        c.signed_distance(&Vector2::new(4.0, 6.0)),
        3.0,
        epsilon = 1e-12
    );
    assert_relative_eq!(
        c.signed_distance(&Vector2::new(1.0, 2.5)),
        -1.5,
        epsilon = 1e-12
    );
}

#[test]
fn ellipse_distance_matches_circle_and_axis() {
    let e = Obstacle::Ellipse {
        center: Vector2::zeros(),
        a: Matrix2::identity() * 0.25,
        chi: 0.0,
    };
    assert_relative_eq!(
        e.signed_distance(&Vector2::new(3.0, 4.0)),
        3.0,
        epsilon = 1e-9
    );
    let e = Obstacle::Ellipse {
        center: Vector2::zeros(),
        a: Matrix2::new(1.0 / 9.0, 0.0, 0.0, 1.0),
        chi: 0.0,
    };
    assert_relative_eq!(
        e.signed_distance(&Vector2::new(0.0, 3.0)),
        2.0,
        epsilon = 1e-9
    );
    assert_relative_eq!(
        e.signed_distance(&Vector2::new(5.0, 0.0)),
        2.0,
        epsilon = 1e-9
    );
    assert_relative_eq!(
        e.signed_distance(&Vector2::new(0.0, 0.0)),
        -1.0,
        epsilon = 1e-9
    );
}

#[test]
fn ellipse_distance_is_minimum_over_boundary_samples() {
    // A rotated ellipse (the paper's A_1): compare with a dense boundary sampling.
    let a = Matrix2::new(0.3, 0.4, 0.4, 0.9);
    let e = Obstacle::Ellipse {
        center: Vector2::new(0.5, -0.2),
        a,
        chi: 0.01,
    };
    let l = a.symmetric_eigen();
    for p in [
        Vector2::new(3.0, 4.0),
        Vector2::new(-4.0, 1.0),
        Vector2::new(0.7, 0.1),
        Vector2::new(-2.0, -3.0),
    ] {
        let mut best = f64::INFINITY;
        for k in 0..200_000 {
            let t = k as f64 / 200_000.0 * core::f64::consts::TAU;
            let u = Vector2::new(libm::cos(t), libm::sin(t));
            // Boundary point: e with eᵀAe = 1 − χ.
            let mut x = Vector2::zeros();
            for i in 0..2 {
                let v = l.eigenvectors.column(i);
                x += v * (u[i] * sqrt(0.99 / l.eigenvalues[i]));
            }
            best = best.min((p - Vector2::new(0.5, -0.2) - x).norm());
        }
        let d = e.signed_distance(&p);
        assert_relative_eq!(d.abs(), best, epsilon = 1e-4);
        assert_eq!(d < 0.0, e.g(&p) < 0.0);
    }
}

/// The Newton root finder finds the bisection's root to a few ulps, so the
/// distances agree to rounding (scaled by the conditioning `1/(s̄ + 1)` both methods
/// share), inside and outside, near and far, for elongated and round ellipses.
#[test]
fn newton_root_matches_bisection() {
    let mut state = 0x1234_5678_9abc_def0u64;
    let mut uniform = |lo: f64, hi: f64| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((state >> 11) as f64 / (1u64 << 53) as f64)
    };
    let (mut worst, mut worst_ulps): (f64, f64) = (0.0, 0.0);
    for _ in 0..200_000 {
        let e1 = uniform(0.05, 3.0);
        let e0 = e1 * uniform(1.0, 30.0);
        let scale = [0.01, 1.0, 5.0, 100.0][(uniform(0.0, 4.0) as usize).min(3)];
        let (y0, y1) = (uniform(0.0, scale * e0), uniform(0.0, scale * e0));
        let z0 = y0 / e0;
        let z1 = y1 / e1;
        let g = z0 * z0 + z1 * z1 - 1.0;
        if !(y0 > 0.0 && y1 > 0.0) || g == 0.0 {
            continue;
        }
        let r0 = (e0 / e1) * (e0 / e1);
        let dist = |s: f64| {
            let x0 = r0 * y0 / (s + r0);
            let x1 = y1 / (s + 1.0);
            sqrt((x0 - y0) * (x0 - y0) + (x1 - y1) * (x1 - y1))
        };
        let (sn, sb) = (
            root_newton(r0, z0, z1, g, f64::NAN),
            root_bisect(r0, z0, z1, g),
        );
        let (a, b) = (dist(sn), dist(sb));
        // In ulps of s, or of s + 1 near s = 0 where G itself is known to ±ε.
        let ulps = fabs(sn - sb) / (f64::EPSILON * fabs(sb).max(fabs(sb + 1.0)));
        worst_ulps = worst_ulps.max(ulps);
        // The distance is as well conditioned as s + 1 allows (bisection too).
        let cond = 1.0 + (1.0 / (sb + 1.0)).max(r0 / (sb + r0));
        worst = worst.max(fabs(a - b) / (y0.max(y1).max(e0) * cond));
    }
    assert!(worst_ulps <= 32.0, "roots differ by {worst_ulps} ulps");
    assert!(worst < 1e-14, "worst relative difference {worst}");
}

/// Hinted queries along a trajectory (a random walk in and out of ellipses, the
/// hint shared across two ellipses for part of it) give the cold query's distance to
/// rounding.
#[test]
fn hinted_distance_matches_cold_distance() {
    let shapes = [
        Obstacle::Ellipse {
            center: Vector2::new(0.5, -0.2),
            a: Matrix2::new(0.3, 0.4, 0.4, 0.9),
            chi: 0.01,
        },
        Obstacle::Ellipse {
            center: Vector2::new(14.0, 7.0),
            a: Matrix2::new(0.9, 0.0, 0.0, 0.3),
            chi: 0.01,
        },
        Obstacle::Ellipse {
            center: Vector2::zeros(),
            a: Matrix2::new(0.01, 0.0, 0.0, 4.0),
            chi: 0.0,
        },
    ];
    let mut state = 0x0bad_5eed_u64;
    let mut step = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.2
    };
    let mut worst: f64 = 0.0;
    let mut shared = DistanceHint::default();
    for (k, ob) in shapes.iter().enumerate() {
        let Obstacle::Ellipse { center, .. } = ob else {
            unreachable!()
        };
        let mut hint = DistanceHint::default();
        let mut p = center + Vector2::new(6.0, -4.0);
        for i in 0..40_000 {
            // Drift towards the centre and back out, with jitter.
            let towards = if i < 20_000 { 1.0 } else { -1.0 } * 0.0003 * (center - p);
            p += towards + Vector2::new(step(), step());
            let cold = ob.signed_distance(&p);
            let warm = ob.signed_distance_hinted(&p, &mut hint);
            let other = if k < 2 && i % 3 == 0 {
                ob.signed_distance_hinted(&p, &mut shared)
            } else {
                cold
            };
            let scale = 1.0 + (p - center).norm();
            worst = worst
                .max(fabs(warm - cold) / scale)
                .max(fabs(other - cold) / scale);
        }
    }
    assert!(worst < 1e-13, "worst relative difference {worst}");
}

#[test]
fn polygon_distance_inside_and_outside() {
    let t = paper_triangle();
    assert_relative_eq!(
        t.signed_distance(&Vector2::new(5.0, 5.0)),
        1.0,
        epsilon = 1e-12
    );
    assert_relative_eq!(
        t.signed_distance(&Vector2::new(5.0, 10.0)),
        2f64.sqrt(),
        epsilon = 1e-12
    );
    assert_relative_eq!(
        t.signed_distance(&Vector2::new(3.0, 8.0)),
        -1.0,
        epsilon = 1e-12
    );
    assert!(t.level(&Vector2::new(3.0, 8.0)) == 0.0);
    assert_relative_eq!(t.level(&Vector2::new(5.0, 10.0)), 2.0, epsilon = 1e-12);
}

#[test]
fn unbounded_polygon_rejected() {
    let r = Polygon::from_half_planes(
        &[
            (Vector2::new(1.0, 0.0), 1.0),
            (Vector2::new(0.0, 1.0), 1.0),
            (Vector2::new(1.0, 1.0), 3.0),
        ],
        0.0,
    );
    assert_eq!(r, Err(PolygonError::Unbounded));
}

/// A 2 cm wall at χ = 0.01 (thinner than 2χ) is refused with a message that names
/// the margin; the same wall at χ = 0 is a polygon.
#[test]
fn a_wall_thinner_than_twice_the_margin_names_the_margin() {
    let wall = [
        (Vector2::new(1.0, 0.0), 1.0),
        (Vector2::new(-1.0, 0.0), 1.0),
        (Vector2::new(0.0, 1.0), 0.01),
        (Vector2::new(0.0, -1.0), 0.01),
    ];
    let e = Polygon::from_half_planes(&wall, 0.01).unwrap_err();
    assert_eq!(e, PolygonError::ThinnerThanMargin);
    // The message, written into a fixed buffer (the core stays without std and alloc).
    struct Buf([u8; 512], usize);
    impl core::fmt::Write for Buf {
        fn write_str(&mut self, t: &str) -> core::fmt::Result {
            let end = self.1 + t.len();
            if end > self.0.len() {
                return Err(core::fmt::Error);
            }
            self.0[self.1..end].copy_from_slice(t.as_bytes());
            self.1 = end;
            Ok(())
        }
    }
    let mut buf = Buf([0; 512], 0);
    core::fmt::write(&mut buf, format_args!("{e}")).unwrap();
    let text = core::str::from_utf8(&buf.0[..buf.1]).unwrap();
    assert!(text.contains("cost.chi"), "{text}");
    assert!(Polygon::from_half_planes(&wall, 0.0).is_ok());
    // Parallel planes facing apart bound nothing, margin or not.
    let open = [
        (Vector2::new(1.0, 0.0), 1.0),
        (Vector2::new(-1.0, 0.0), 1.0),
        (Vector2::new(1.0, 0.0), 2.0),
    ];
    assert_eq!(
        Polygon::from_half_planes(&open, 0.01).unwrap_err(),
        PolygonError::Unbounded
    );
}

//! A scene shared by the unit tests and the bench (`benches/mppi.rs`): not part of the
//! law.

use super::{Mppi, MppiParams};
use asgism_core::{DiffDriveParams, Obstacle};
use nalgebra::Vector2;

/// An [`Mppi`] with `params` and the default vehicle model among circles of radius
/// 0.4 m centred at `centres` (m), towards the goal `(length, 0)` along the straight
/// path from the origin, points 0.05 m apart (`length` a multiple of 0.05 m); the grid
/// includes the origin. Test and bench support only.
pub fn straight_path_scene(params: MppiParams, centres: &[(f64, f64)], length: f64) -> Mppi {
    let obs: Vec<Obstacle> = centres
        .iter()
        .map(|&(x, y)| Obstacle::Circle {
            center: Vector2::new(x, y),
            radius: 0.4,
            chi: 0.0,
        })
        .collect();
    let goal = Vector2::new(length, 0.0);
    let points = (length / 0.05).round() as usize;
    let path: Vec<Vector2<f64>> = (0..=points)
        .map(|i| Vector2::new(i as f64 * 0.05, 0.0))
        .collect();
    let mut c = Mppi::new(
        params,
        DiffDriveParams::default(),
        &obs,
        goal,
        &[Vector2::zeros()],
    );
    c.set_path(&path);
    c
}

//! The geometry of a scenario: start, goal and obstacles (what a figure draws).

use asgism_core::{Obstacle, Penalty};
use nalgebra::Vector2;

/// Start, goal and obstacles of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// Scenario name.
    pub name: String,
    /// Start position of the axle midpoint (m).
    pub start: Vector2<f64>,
    /// Start heading (rad).
    pub start_heading: f64,
    /// Goal position (m).
    pub goal: Vector2<f64>,
    /// Goal tolerance (m).
    pub goal_tolerance: f64,
    /// Obstacle penalty terms (shape, μ, ε).
    pub penalties: Vec<Penalty>,
    /// Radius of the vehicle footprint disc used for clearances (m); 0 = a point.
    pub footprint_radius: f64,
}

impl Scene {
    /// The obstacle shapes.
    pub fn obstacles(&self) -> impl Iterator<Item = &Obstacle> {
        self.penalties.iter().map(|p| &p.obstacle)
    }
}

//! `[map]`: an occupancy-grid map in the ROS `map_server` format as exact obstacles.
//!
//! The map's blocked cells (occupied, and unknown unless `unknown = "free"`) are
//! merged into disjoint rectangles of whole cells ([`asgism_map::rectangles`]) whose
//! union is exactly the blocked set; each becomes a four-sided
//! [`Obstacle::Polygon`] (rotated by the map's yaw) with margin `χ = 0`, so the
//! squares are not shrunk. Every controller, the metrics and the planner then see the
//! map as they see analytic obstacles: collisions and clearances are exact against
//! the cell squares (the least signed distance over the rectangles is the exact
//! distance to their union outside it; inside it is the depth below the nearest
//! rectangle's boundary, never positive). In the cost (33) each rectangle is a
//! polygon penalty term with `map.mu`, `map.eps` (an extension of the paper, whose
//! obstacles are analytic).

use super::file::{CostFile, MapFile, ScenarioFile};
use crate::input::Check;
use asgism_core::obstacle::Polygon;
use asgism_core::{Obstacle, Penalty};
use asgism_map::{Rect, Unknown};
use nalgebra::Vector2;
use std::path::Path;

/// Most rectangles a map may give (each is an obstacle every controller step may
/// visit): 200,000.
pub const MAX_RECTANGLES: usize = 200_000;

/// Makes a relative `map.yaml` relative to `dir`, the scenario file's directory, and
/// absolute (so that the effective file written next to the results runs from
/// anywhere). Without `dir` (text not read from a file) the path is left as it is:
/// relative to the working directory.
pub(super) fn resolve(f: &mut ScenarioFile, dir: Option<&Path>) {
    let (Some(m), Some(dir)) = (f.map.as_mut(), dir) else {
        return;
    };
    let p = Path::new(&m.yaml);
    if m.yaml.is_empty() || p.is_absolute() {
        return;
    }
    if let Ok(abs) = std::path::absolute(dir.join(p)) {
        m.yaml = abs.display().to_string();
    }
}

/// The unknown-cell policy named by `map.unknown`.
pub fn unknown_policy(c: &Check, m: &MapFile) -> Result<Unknown, crate::input::InputError> {
    Ok(
        match c.one_of("map.unknown", &m.unknown, &["occupied", "free"])? {
            "free" => Unknown::Free,
            _ => Unknown::Occupied,
        },
    )
}

/// Loads the map of `[map]`; a failure names the scenario, `map.yaml` and, in the
/// message, the map file and its field.
pub fn load(c: &Check, m: &MapFile) -> Result<asgism_map::OccupancyMap, crate::input::InputError> {
    if m.yaml.is_empty() {
        return Err(c.fail("map.yaml", "\"\"", "must name a map_server YAML file"));
    }
    asgism_map::load(Path::new(&m.yaml)).map_err(|e| {
        // The YAML itself unreadable: its reason alone; else the map's file and field.
        let why = if e.field == "yaml" && Path::new(&e.file) == Path::new(&m.yaml) {
            e.message
        } else {
            e.to_string()
        };
        c.fail("map.yaml", format!("\"{}\"", m.yaml), &why)
    })
}

/// The world-frame polygon of a rectangle of cells of `map`.
pub fn rectangle_polygon(map: &asgism_map::OccupancyMap, r: &Rect) -> Polygon {
    let h = map.resolution;
    let (s, c) = map.origin[2].sin_cos();
    let o = Vector2::new(map.origin[0], map.origin[1]);
    let ex = Vector2::new(c, s);
    let ey = Vector2::new(-s, c);
    let (u0, u1) = (r.i0 as f64 * h, r.i1 as f64 * h);
    let (v0, v1) = (r.j0 as f64 * h, r.j1 as f64 * h);
    Polygon::from_half_planes(
        &[
            (ex, u1 + ex.dot(&o)),
            (-ex, -u0 - ex.dot(&o)),
            (ey, v1 + ey.dot(&o)),
            (-ey, -v0 - ey.dot(&o)),
        ],
        0.0,
    )
    .expect("a rectangle of whole cells bounds a polygon")
}

/// The penalty terms of the map of `[map]`: one polygon per rectangle.
pub fn penalties(
    c: &Check,
    m: &MapFile,
    cost: &CostFile,
) -> Result<Vec<Penalty>, crate::input::InputError> {
    let unknown = unknown_policy(c, m)?;
    let mu = c.non_negative("map.mu", m.mu.unwrap_or(cost.mu))?;
    let eps = c.positive("map.eps", m.eps.unwrap_or(cost.eps))?;
    let map = load(c, m)?;
    let rects = asgism_map::rectangles(map.width, map.height, &map.blocked(unknown));
    if rects.len() > MAX_RECTANGLES {
        return Err(c.fail(
            "map.yaml",
            format!("\"{}\"", m.yaml),
            &format!(
                "gives {} rectangles of blocked cells, more than the cap of {MAX_RECTANGLES}",
                rects.len()
            ),
        ));
    }
    Ok(rects
        .iter()
        .map(|r| Penalty {
            obstacle: Obstacle::Polygon(rectangle_polygon(&map, r)),
            mu,
            eps,
        })
        .collect())
}

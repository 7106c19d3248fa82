//! Section 8.5: every controller on the shipped occupancy-grid map scenes of issue #26
//! (`scenarios/maps/`: the map_server maps of `docs/maps.md`).

use super::beyond::every_controller_table;
use asgism_sim::scenario::{self, Scenario};
use std::fmt::Write as _;
use std::path::Path;

/// The map scenes (file stems of `scenarios/maps/*.toml`).
const MAPS: [&str; 3] = ["maze", "office", "warehouse"];

/// The map scenes, read from the source tree (a map scene names its map by a path
/// relative to its file, so it is loaded from there, not compiled in), footprint 0.2 m
/// as `asgism compare`, the horizon at most `horizon` s.
fn scenes(horizon: f64) -> anyhow::Result<Vec<(&'static str, Scenario)>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/maps");
    MAPS.iter()
        .map(|&name| {
            let sets = [(
                "simulation.footprint_radius".to_string(),
                super::beyond::FOOTPRINT.to_string(),
            )];
            let mut s = scenario::load(&dir.join(format!("{name}.toml")), &sets)
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            s.sim.duration = s.sim.duration.min(horizon);
            Ok((name, s))
        })
        .collect()
}

/// Writes section 8.5 (`fast`: 10 s horizons).
pub fn section(w: &mut String, fast: bool) -> anyhow::Result<()> {
    let scenes = scenes(if fast { 10.0 } else { f64::INFINITY })?;
    writeln!(w, "### 8.5 The map scenes of issue #26, every controller\n")?;
    writeln!(
        w,
        "`scenarios/maps/`: occupancy-grid maps in the ROS `map_server` format (`docs/maps.md`): a maze (its map rotated by its origin's yaw), an office floor, a warehouse with aisles a little wider than the body. The controllers see a map as one obstacle, the exact signed distance to its occupied cells (cbf: the cells as rectangles). Each cell: reached (time to goal, s) or the status; min body clearance (m); collisions. Horizon: the scene's, stopping at the goal; footprint disc {} m. `asgism compare scenarios/maps/NAME.toml` gives the full table of one scene.\n",
        super::beyond::FOOTPRINT
    )?;
    every_controller_table(w, &scenes)?;
    w.push('\n');
    Ok(())
}

//! The page layers of `asgism_plot::layers`: the plan of asg-ism-safe and a scenario's
//! occupancy map as the replay data carries them.

use asgism_plot::layers::{map_layer, plan_layer, shows_plan};
use std::path::Path;

fn scenario(rel: &str) -> asgism_sim::Scenario {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(rel);
    asgism_sim::scenario::load(&p, &[]).expect("a shipped scenario loads")
}

#[test]
fn the_plan_layer_runs_from_the_start_to_the_goal_with_the_keep_out_of_the_law() {
    let sc = scenario("paper.toml");
    let p = plan_layer(&sc).expect("the paper scene can be given asg-ism-safe");
    assert_eq!(p["controller"], "asg-ism-safe");
    assert_eq!(p["reached"], true);
    // Body: the law's default radius (0.2 m, above the scene's footprint 0) + margin 0.1 m.
    assert_eq!(p["keep_out"].as_f64(), Some(0.3));
    let path = p["path"].as_array().unwrap();
    let xy = |v: &serde_json::Value| (v[0].as_f64().unwrap(), v[1].as_f64().unwrap());
    assert_eq!(xy(&path[0]), (sc.scene.start.x, sc.scene.start.y));
    let (gx, gy) = xy(path.last().unwrap());
    assert!((gx - sc.scene.goal.x).hypot(gy - sc.scene.goal.y) <= 0.02 + 1e-4);
    // Every point of the path keeps out of every obstacle by the keep-out, less the
    // plan's grid resolution (the field is interpolated between nodes).
    for v in path {
        let (x, y) = xy(v);
        let d = sc
            .scene
            .obstacles()
            .map(|o| o.signed_distance(&nalgebra::Vector2::new(x, y)))
            .fold(f64::INFINITY, f64::min);
        assert!(d > 0.3 - 0.1, "({x}, {y}) is {d} m from an obstacle");
    }
    assert!(shows_plan(&["smc", "plan-track"]) && !shows_plan(&["smc", "apf"]));
}

#[test]
fn the_map_layer_codes_every_cell_of_the_map() {
    let sc = scenario("maps/office.toml");
    let m = map_layer(&sc).expect("a map scene has a map layer");
    let map = asgism_map::load(Path::new(&sc.file.map.as_ref().unwrap().yaml)).unwrap();
    assert_eq!(m["width"].as_u64(), Some(map.width as u64));
    assert_eq!(m["height"].as_u64(), Some(map.height as u64));
    assert_eq!(
        m["first_obstacle"].as_u64(),
        Some(0),
        "no analytic obstacles"
    );
    // Decode the run-length code: the classes of every cell, bottom row first.
    let code = m["cells"].as_array().unwrap();
    let mut cells = Vec::new();
    for pair in code.chunks(2) {
        let (c, n) = (pair[0].as_u64().unwrap(), pair[1].as_u64().unwrap());
        cells.extend(std::iter::repeat_n(c, n as usize));
    }
    let want: Vec<u64> = map
        .cells
        .iter()
        .map(|c| match c {
            asgism_map::Cell::Free => 0,
            asgism_map::Cell::Occupied => 1,
            asgism_map::Cell::Unknown => 2,
        })
        .collect();
    assert_eq!(cells, want);
    assert!(want.contains(&2), "the office has unknown cells");
    assert!(map_layer(&scenario("paper.toml")).is_none());
}

//! Extra layers of the replay and compare pages, as JSON the viewer draws under the
//! runs: the plan of the planning controllers ([`plan_layer`]) and a scenario's
//! occupancy map ([`map_layer`]).
//!
//! Both are optional entries of the replay data's `scene` (`scene.plan`,
//! `scene.map`), added by [`add_layers`]; a page without them draws as before.

use asgism_sim::controllers::asg_ism_safe;
use asgism_sim::Scenario;
use serde_json::{json, Value};

/// Step of the plan's path by descent (m).
const PATH_STEP: f64 = 0.02;
/// Most points of the descent (a 400 m path at [`PATH_STEP`]).
const PATH_POINTS: usize = 20_000;
/// Spacing of the path's points as sent to the page (m).
const PATH_SPACING: f64 = 0.1;

/// Rounds to 0.1 mm for the page.
fn mm(v: f64) -> Value {
    serde_json::Number::from_f64((v * 1e4).round() / 1e4).map_or(Value::Null, Value::Number)
}

/// The plan `asg-ism-safe` builds for `sc` (its `[controller.asg_ism_safe]` parameters,
/// whatever `controller.kind` says), as drawn on the page: `{"controller", "path":
/// [[x, y]], "keep_out", "body", "margin", "reached"}`.
///
/// `path` is the descent of the plan's arrival-time field `T` from the start
/// ([`asgism_nav::Plan::extract_path`], step 0.02 m, points kept 0.1 m apart): the
/// path the field the controller follows leads along (the controller itself follows
/// `−∇T` filtered by its barrier, so its trail may differ). `keep_out = body + margin`
/// is the distance `r + m` the barrier keeps from every obstacle
/// ([`asgism_core::AsgIsmSafeParams::keep_out`]): the page draws each
/// obstacle grown by it (its Minkowski sum with that disc), the area the axle
/// midpoint may not enter. `reached`: the descent ends at the goal. `None` when the
/// scenario cannot be given that controller.
pub fn plan_layer(sc: &Scenario) -> Option<Value> {
    let safe = sc.with_controller("asg-ism-safe").ok()?;
    let spec = safe.controller.get::<asg_ism_safe::Spec>()?;
    let params = spec.params_for(&safe);
    let obstacles: Vec<_> = safe.scene.obstacles().copied().collect();
    let plan = asgism_nav::Plan::new(
        &obstacles,
        &safe.scene.goal,
        &[safe.scene.start],
        &spec.plan_params(&safe),
    );
    let path = plan.extract_path(&safe.scene.start, PATH_STEP, PATH_POINTS);
    let reached = path
        .last()
        .is_some_and(|p| (p - plan.goal()).norm() <= PATH_STEP);
    let mut kept: Vec<Value> = Vec::new();
    let mut last: Option<nalgebra::Vector2<f64>> = None;
    for (i, p) in path.iter().enumerate() {
        let far = last.is_none_or(|q| (p - q).norm() >= PATH_SPACING);
        if far || i + 1 == path.len() {
            kept.push(json!([mm(p.x), mm(p.y)]));
            last = Some(*p);
        }
    }
    Some(json!({
        "controller": "asg-ism-safe",
        "path": kept,
        "keep_out": mm(params.keep_out()),
        "body": mm(params.body_radius),
        "margin": mm(params.margin),
        "reached": reached,
    }))
}

/// A scenario's occupancy map (`[map]`), as drawn on the page: `{"width", "height",
/// "resolution", "origin": [x, y, yaw], "unknown": "occupied" | "free", "first_obstacle",
/// "cells"}`, where `cells` is the run-length code of the cell classes row-major from
/// the bottom row (`[class, count, class, count, …]`, class 0 free, 1 occupied,
/// 2 unknown) and `first_obstacle` the index of the first of the map's rectangles
/// among the scene's obstacles (they come after the analytic ones; the page draws the
/// map instead of them). `None` without a map or when it cannot be read (a loaded
/// scenario has read it already).
pub fn map_layer(sc: &Scenario) -> Option<Value> {
    let m = sc.file.map.as_ref()?;
    let map = asgism_map::load(std::path::Path::new(&m.yaml)).ok()?;
    let mut cells: Vec<Value> = Vec::new();
    let class = |c: &asgism_map::Cell| match c {
        asgism_map::Cell::Free => 0u8,
        asgism_map::Cell::Occupied => 1,
        asgism_map::Cell::Unknown => 2,
    };
    let mut run: Option<(u8, u64)> = None;
    for c in &map.cells {
        let k = class(c);
        run = match run {
            Some((v, n)) if v == k => Some((v, n + 1)),
            Some((v, n)) => {
                cells.push(v.into());
                cells.push(n.into());
                Some((k, 1))
            }
            None => Some((k, 1)),
        };
    }
    if let Some((v, n)) = run {
        cells.push(v.into());
        cells.push(n.into());
    }
    let first = sc.file.obstacles.len().min(sc.scene.penalties.len());
    Some(json!({
        "width": map.width,
        "height": map.height,
        "resolution": map.resolution,
        "origin": map.origin,
        "unknown": m.unknown,
        "first_obstacle": first,
        "cells": cells,
    }))
}

/// Adds [`plan_layer`] (when `plan` is true) and [`map_layer`] to the `scene` of
/// replay data `value`.
pub fn add_layers(value: &mut Value, sc: &Scenario, plan: bool) {
    if plan {
        if let Some(p) = plan_layer(sc) {
            value["scene"]["plan"] = p;
        }
    }
    if let Some(m) = map_layer(sc) {
        value["scene"]["map"] = m;
    }
}

/// Whether a page of these controllers shows the plan: one of them plans
/// (`asg-ism-safe`, `plan-track`).
pub fn shows_plan<S: AsRef<str>>(controllers: &[S]) -> bool {
    controllers
        .iter()
        .any(|c| matches!(c.as_ref(), "asg-ism-safe" | "plan-track"))
}

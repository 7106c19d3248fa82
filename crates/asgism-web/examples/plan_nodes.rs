//! Grid nodes of the paper scene's plans: `plan-track` and `asg-ism-safe` both plan on
//! a 0.05 m grid with 3 m around the obstacles, start and goal (what
//! [`asgism_web::PLAN_CACHE_NODES`] is sized against).
//!
//!     cargo run --release -p asgism-web --example plan_nodes
use asgism_nav::grid::GridSpec;

fn main() {
    let sc = asgism_sim::scenario::paper();
    let obs: Vec<_> = sc.scene.obstacles().copied().collect();
    let g = GridSpec::covering(&obs, &[sc.scene.start, sc.scene.goal], 3.0, 0.05, 4_000_000);
    println!("{} × {} = {} nodes", g.nx, g.ny, g.len());
}

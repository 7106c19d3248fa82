//! Whether a path exists is part of every campaign row, decided by a flood fill
//! independent of the controllers: a goal inside an obstacle is `goal_blocked`, and
//! such samples are counted apart in the summary (no controller can be asked to reach
//! them), while the paper scene has a path on every draw.

use asgism_nav::reach::Reach;
use asgism_sim::scenario::PAPER_TOML;
use asgism_sim::sweep::{report, table, BaseSource, Campaign};

fn campaign(text: &str, base: &'static str) -> Campaign {
    Campaign::from_text(text, "test.toml", "test", BaseSource::Text(base, "base"))
        .unwrap_or_else(|e| panic!("{e}"))
}

const CAMPAIGN: &str = r#"
controllers = ["asg-ism/look-ahead"]
samples = 6
seed = 9
set = ["simulation.duration=0.2", "simulation.footprint_radius=0.2"]
[start]
x = { abs = 0.5 }
"#;

#[test]
fn the_paper_scene_has_a_path_on_every_draw() {
    let c = campaign(CAMPAIGN, PAPER_TOML);
    for i in 0..6 {
        assert_eq!(c.sample(i).path, Reach::Exists, "sample {i}");
    }
}

#[test]
fn a_goal_inside_an_obstacle_has_no_path_and_is_counted_apart() {
    // The paper scene with a fourth obstacle, a circle of radius 1 m on the goal (8, 13).
    let base: &'static str = Box::leak(
        format!(
            "{PAPER_TOML}\n[[obstacles]]\nkind = \"circle\"\ncenter = [8.0, 13.5]\nradius = 1.0\n"
        )
        .into_boxed_str(),
    );
    let c = campaign(CAMPAIGN, base);
    let mut text = table::header_line(&c);
    for i in 0..6 {
        let s = c.sample(i);
        assert_eq!(s.path, Reach::GoalBlocked, "sample {i}");
        let run = c.run_sample(&s, 0, false);
        let line = table::row(&c, &s, 0, &run.summary);
        assert_eq!(line.split(',').nth(4), Some("goal_blocked"), "{line}");
        text.push_str(&line);
    }
    let (t, _) =
        table::parse(&text, "samples.csv", &table::header(&c)).unwrap_or_else(|e| panic!("{e}"));
    let r = report::report(&c, &t, None);
    assert_eq!(
        r.without_path.get("goal_blocked"),
        Some(&(0..6).collect::<Vec<u64>>())
    );
    let ctl = &r.controllers[0];
    assert_eq!((ctl.runs, ctl.runs_with_path), (6, 0));
    assert_eq!(ctl.success_rate_with_path, None);
    assert!(report::markdown(&r).contains("- goal_blocked (6): 0-5"));
}

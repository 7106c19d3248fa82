"""A `[map]` scene from Python (issue #26, docs/maps.md): `load_scenario` reads the
map relative to the scenario file, `run` reaches the goal without a collision and
gives the summary of `asgism run`, and the scene lists the map as its rectangles."""

import json
import subprocess

import asgism


def test_map_scene_runs_like_the_cli(cli, root, tmp_path):
    scenario_file = root / "scenarios" / "maps" / "maze.toml"
    out = tmp_path / "out"
    subprocess.run(
        [str(cli), "run", str(scenario_file), "--out", str(out), "--no-figures"],
        check=True,
        capture_output=True,
    )
    summary = json.loads((out / "summary.json").read_text())
    sc = asgism.load_scenario(scenario_file)
    r = asgism.run(sc)
    assert r.summary["reached"] is True
    assert r.summary["collisions"] == 0
    for k, v in summary.items():
        if k != "mean_update_ns":
            assert r.summary[k] == v, k
    obstacles = sc.scene["obstacles"]
    # The maze's blocked cells as disjoint rectangles (docs/maps.md: 34).
    assert len(obstacles) == 34
    assert all(o["kind"] == "polygon" and len(o["vertices"]) == 4 for o in obstacles)

"""`asgism.run` is `asgism run`: the same trajectory, to the printed digits, and the
same summary; a Python loop over `Controller` and `Plant` reproduces `run`."""

import json
import subprocess

import numpy as np
import pytest

import asgism

SHORT = {"simulation.duration": 8}


def cli_run(cli, root, tmp_path, scenario_file, sets):
    out = tmp_path / "out"
    args = [str(cli), "run", str(root / scenario_file), "--out", str(out), "--no-figures"]
    for k, v in sets.items():
        args += ["--set", f"{k}={v}"]
    subprocess.run(args, check=True, capture_output=True)
    with open(out / "trajectory.csv") as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1, ndmin=2)
    summary = json.loads((out / "summary.json").read_text())
    return header, data, summary


@pytest.mark.parametrize(
    "scenario_file,controller",
    [
        ("scenarios/paper.toml", None),
        ("scenarios/paper-lookahead.toml", None),
        ("scenarios/paper.toml", "smc"),
        ("scenarios/paper.toml", "dwa"),
    ],
)
def test_run_equals_cli_trajectory_csv(cli, root, tmp_path, scenario_file, controller):
    sets = dict(SHORT)
    if controller is not None:
        sets["controller.kind"] = controller
    header, data, summary = cli_run(cli, root, tmp_path, scenario_file, sets)
    sc = asgism.load_scenario(root / scenario_file, sets)
    r = asgism.run(sc)
    assert r.columns == header
    assert len(r.trajectory["t"]) == data.shape[0] > 700
    for j, name in enumerate(header):
        # The CSV holds the shortest text that reads back to the same f64: equal bits.
        np.testing.assert_array_equal(r.trajectory[name], data[:, j], err_msg=name)
    assert set(r.summary) == set(summary)
    for k, v in summary.items():
        if k != "mean_update_ns":
            assert r.summary[k] == v, k


def closed_loop(sc, kind=None):
    """The loop of a Rust run (`simulate`), written in Python."""
    sim = sc.sim
    plant = asgism.Plant(sc)
    ctl = asgism.Controller(sc, kind)
    dt, every, rec = sim["dt"], sim["steps_per_control"], sim["record_every"]
    n = round(sim["duration"] / dt)
    ctl.reset(0.0, plant.q, plant.dphi)
    tau = np.zeros(2)
    rows = []
    for i in range(n):
        t = i * dt
        if i % every == 0:
            tau = ctl.update(t, plant.q, plant.dphi)
        if i % rec == 0:
            rows.append([t, *plant.q, *plant.dphi, *tau])
        plant.step(tau, dt)
    rows.append([n * dt, *plant.q, *plant.dphi, *tau])
    return np.array(rows)


@pytest.mark.parametrize(
    "output,kind",
    [("look-ahead", None), ("full-state", None)]
    + [("full-state", k) for k in asgism.CONTROLLERS if not k.startswith("asg-ism/")],
)
def test_controller_plant_loop_reproduces_run(output, kind):
    sc = asgism.load_scenario(
        None,
        {"controller.output": output, "simulation.duration": 6, "simulation.control_period": 0.002},
    )
    r = asgism.run(sc, kind)
    mine = closed_loop(sc, kind)
    cols = ["t", "x", "y", "theta", "phi_r", "phi_l", "dphi_r", "dphi_l", "tau_r", "tau_l"]
    theirs = np.column_stack([r.trajectory[c] for c in cols])
    assert mine.shape == theirs.shape
    err = np.abs(mine - theirs).max()
    assert err <= 1e-12, err
    # The vehicle was driven: the comparison is not of two resting vehicles (the
    # full-state law barely moves the vehicle, but it turns the wheels).
    assert np.abs(mine[:, 8:10]).max() > 1.0
    assert np.abs(mine[-1, 1:6] - mine[0, 1:6]).max() > 1e-3


def test_plant_saturates_and_keeps_time():
    sc = asgism.load_scenario(None, {"simulation.torque_limit": 1.0})
    a, b = asgism.Plant(sc), asgism.Plant(sc)
    a.step([50.0, -50.0], 0.01)
    b.step([1.0, -1.0], 0.01)
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.dphi, b.dphi)
    assert a.torque_limit == 1.0
    p = asgism.Plant(sc)
    for _ in range(1000):
        p.step([0.0, 0.0], 0.001)
    assert p.t == 1000 * 0.001
    p.reset(t=2.0)
    assert p.t == 2.0 and np.array_equal(p.q, sc.initial_state()[0])


def test_compare_runs_every_controller_with_the_cli_footprint():
    sc = asgism.load_scenario(None, {"simulation.duration": 2})
    runs = asgism.compare(sc)
    assert [r.controller for r in runs] == list(asgism.COMPARE_DEFAULT)
    assert set(asgism.COMPARE_DEFAULT) <= set(asgism.CONTROLLERS)
    # The CLI's default footprint (0.2 m when the scenario gives 0).
    one = asgism.run(sc.with_overrides({"simulation.footprint_radius": 0.2}), "asg-ism/look-ahead")
    la = runs[asgism.COMPARE_DEFAULT.index("asg-ism/look-ahead")]
    assert la.summary == {**one.summary, "mean_update_ns": la.summary["mean_update_ns"]}
    plain = asgism.run(sc, "asg-ism/look-ahead")
    assert plain.summary["min_clearance"] == pytest.approx(one.summary["min_clearance"] + 0.2)
    two = asgism.compare(sc, ["smc", "apf"], footprint=0.0)
    assert [r.controller for r in two] == ["smc", "apf"]


def test_to_pandas_has_the_csv_columns():
    r = asgism.run(asgism.load_scenario(None, {"simulation.duration": 1}))
    df = r.to_pandas()
    assert list(df.columns) == r.columns
    assert len(df) == 101
    assert r.columns[-2:] == ["out_x", "out_y"] and "s_5" in r.columns


def test_controller_diagnostics():
    sc = asgism.load_scenario(None, {"controller.output": "look-ahead"})
    c = asgism.Controller(sc)
    q, d = sc.initial_state()
    c.reset(0.0, q, d)
    u = c.update(0.0, q, d)
    assert u.shape == (2,) and np.all(np.isfinite(u))
    diag = c.diagnostics
    assert diag["n"] == 2 and diag["s"].shape == (2,)
    assert diag["gain"] > 0 and diag["cost"] > 0
    # s_0 = 0 (eq. (45)).
    assert np.all(diag["s"] == 0)
    for kind in asgism.CONTROLLERS:
        k = asgism.Controller(sc, kind)
        k.reset(0.0, q, d)
        assert k.update(0.0, q, d).shape == (2,)
        assert k.name == kind


@pytest.mark.parametrize("output", ["look-ahead", "full-state"])
def test_monitor_gives_the_summary_and_recording_of_run(output):
    """The co-simulation's metrics are the Rust metrics: a Python loop over the Rust
    plant fed to the Monitor gives `run`'s summary and trajectory."""
    from asgism import _native

    sc = asgism.load_scenario(
        None, {"controller.output": output, "simulation.duration": 4,
               "simulation.footprint_radius": 0.5, "obstacles.0.center": [-7.0, -4.0]},
    )
    r = asgism.run(sc)
    sim = sc.sim
    plant = asgism.Plant(sc)
    ctl = asgism.Controller(sc)
    mon = _native.Monitor(sc._s, sim["record_every"])
    dt, n = sim["dt"], round(sim["duration"] / sim["dt"])
    ctl.reset(0.0, plant.q, plant.dphi)
    tau = np.zeros(2)
    for i in range(n):
        t = i * dt
        if i % sim["steps_per_control"] == 0:
            tau = ctl.update(t, plant.q, plant.dphi)
        mon.observe(t, dt, plant.q.tolist(), plant.dphi.tolist(), tau.tolist(), i % sim["steps_per_control"] == 0, ctl._c)
        plant.step(tau, dt)
    mon.observe(n * dt, 0.0, plant.q.tolist(), plant.dphi.tolist(), tau.tolist(), False, ctl._c)
    m = asgism._make_run(mon.finish("completed"))
    assert m.summary == {**r.summary, "mean_update_ns": 0.0}
    # The scene was not trivial: the footprint entered an obstacle.
    assert r.summary["collisions"] >= 1 and r.summary["time_in_obstacles"] > 0
    assert m.columns == r.columns
    for c in r.columns:
        np.testing.assert_array_equal(m.trajectory[c], r.trajectory[c], err_msg=c)

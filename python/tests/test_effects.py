"""`asgism.Plant` honours the scenario's unmodelled effects (`[plant.hysteresis]`,
`[plant.friction]`, `[plant.actuator]`) and `Plant.measure` is the simulator's sensor
(`[sensors.encoder]`): a Python loop reproduces `asgism run`'s trajectory.csv. Also the
`no_path` status of plan-track and asg-ism-safe reaches Python."""

import json
import math
import subprocess

import numpy as np
import pytest

import asgism

EFFECTS = {
    "plant.hysteresis.k": 6.0,
    "plant.hysteresis.beta": 12.0,
    "plant.friction.coulomb": 0.3,
    "plant.friction.breakaway": 0.45,
    "plant.actuator.time_constant": 0.008,
}
ENCODER = {"sensors.encoder.counts": 1024}
BASE = {"controller.output": "look-ahead", "simulation.duration": 6,
        "simulation.control_period": 0.002}


def closed_loop(sc, kind=None):
    """The loop of a Rust run (`simulate`) in Python, the controller on `measure()`."""
    sim = sc.sim
    plant = asgism.Plant(sc)
    ctl = asgism.Controller(sc, kind)
    dt, every, rec = sim["dt"], sim["steps_per_control"], sim["record_every"]
    n = round(sim["duration"] / dt)
    ctl.reset(0.0, *plant.measure())
    tau = np.zeros(2)
    rows = []
    for i in range(n):
        t = i * dt
        if i % every == 0:
            tau = ctl.update(t, *plant.measure())
        if i % rec == 0:
            rows.append([t, *plant.q, *plant.dphi, *tau])
        plant.step(tau, dt)
    rows.append([n * dt, *plant.q, *plant.dphi, *tau])
    return np.array(rows)


def cli_trajectory(cli, tmp_path, sets):
    out = tmp_path / "out"
    args = [str(cli), "run", "--out", str(out), "--no-figures"]
    for k, v in sets.items():
        args += ["--set", f"{k}={v}"]
    subprocess.run(args, check=True, capture_output=True)
    with open(out / "trajectory.csv") as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1, ndmin=2)
    cols = ["t", "x", "y", "theta", "phi_r", "phi_l", "dphi_r", "dphi_l", "tau_r", "tau_l"]
    return np.column_stack([data[:, header.index(c)] for c in cols])


@pytest.mark.parametrize("sets", [EFFECTS, ENCODER, {**EFFECTS, **ENCODER}],
                         ids=["effects", "encoder", "both"])
def test_python_loop_reproduces_asgism_run_with_effects(cli, tmp_path, sets):
    sets = {**BASE, **sets}
    sc = asgism.load_scenario(None, sets)
    mine = closed_loop(sc)
    theirs = cli_trajectory(cli, tmp_path, sets)
    assert mine.shape == theirs.shape
    err = np.abs(mine - theirs).max()
    assert err <= 1e-12, err
    # The effects matter: the same loop without them ends elsewhere.
    plain = closed_loop(asgism.load_scenario(None, BASE))
    assert np.abs(plain[-1, 1:3] - mine[-1, 1:3]).max() > 1e-3


def test_plant_effect_state_and_applied_torque():
    sc = asgism.load_scenario(None, EFFECTS)
    assert sc.effects["actuator"] == {"time_constant": 0.008, "rate_limit": None}
    assert sc.effects["hysteresis"]["k"] == 6.0 and sc.effects["encoder"] is None
    assert sc.effects["friction"]["breakaway"] == 0.45
    assert asgism.load_scenario().effects == {
        "hysteresis": None, "friction": None, "actuator": None, "encoder": None}
    p = asgism.Plant(sc)
    np.testing.assert_array_equal(p.applied_torque([2.0, 2.0]), [0.0, 0.0])
    for _ in range(8):  # one time constant at 1 ms steps
        p.step([2.0, 2.0], 0.001)
    a = p.applied_torque([2.0, 2.0])
    assert a[0] == pytest.approx(2.0 * (1 - math.exp(-1)), rel=1e-3)
    assert np.abs(p.hysteresis_state).max() > 0.0
    p.reset()
    np.testing.assert_array_equal(p.hysteresis_state, [0.0, 0.0])
    np.testing.assert_array_equal(p.applied_torque([2.0, 2.0]), [0.0, 0.0])
    with pytest.raises(ValueError, match=r"Plant.derivative: the scenario has \[plant"):
        p.derivative(0.0, *sc.initial_state(), [0.0, 0.0])
    # Without effects the applied torque is the command, after the saturation.
    q = asgism.Plant(asgism.load_scenario(None, {"simulation.torque_limit": 1.0}))
    np.testing.assert_array_equal(q.applied_torque([3.0, -0.5]), [1.0, -0.5])


def test_measure_quantises_like_the_encoder():
    # The backward difference of the counts (selected: the default estimator is the
    # observer, tested below).
    sc = asgism.load_scenario(
        None,
        {"sensors.encoder.counts": 64, "sensors.estimator.kind": "backward-difference"},
    )
    p = asgism.Plant(sc)
    delta = 2 * math.pi / 64
    q0, d0 = p.measure()
    np.testing.assert_array_equal(d0, [0.0, 0.0])
    for _ in range(50):
        p.step([1.0, 0.5], 0.001)
    q, d = p.measure()
    true_q = p.q
    for k in (3, 4):
        assert q[k] / delta == pytest.approx(round(q[k] / delta), abs=1e-9)
        assert 0.0 <= true_q[k] - q[k] < delta
    # The rate: counts since the last measurement over the elapsed 0.05 s.
    np.testing.assert_allclose(d, (q[3:5] - q0[3:5]) / 0.05, rtol=1e-12)
    np.testing.assert_array_equal(p.measure()[1], d)  # same time, same reading
    # The default estimator (the observer, told the torque of each step) smooths the
    # counts: its rate is not the counts' difference, and it is what `asgism run`
    # measures (test_python_loop_reproduces_asgism_run_with_effects).
    o = asgism.Plant(asgism.load_scenario(None, {"sensors.encoder.counts": 64}))
    o.measure()
    for _ in range(50):
        o.step([1.0, 0.5], 0.001)
        o.measure()
    qo, do = o.measure()
    assert np.all(np.isfinite(do))
    assert not np.allclose(do, (qo[3:5] - q0[3:5]) / 0.05, rtol=1e-6)
    # Without an encoder: the exact state.
    e = asgism.Plant(asgism.load_scenario())
    e.step([1.0, 0.5], 0.001)
    np.testing.assert_array_equal(e.measure()[0], e.q)
    np.testing.assert_array_equal(e.measure()[1], e.dphi)


ENCLOSED = """
[[obstacles]]
kind = "circle"
center = [8.0, 13.0]
radius = 2.0
"""


def test_no_path_status_reaches_python():
    from asgism import _native

    text = asgism.load_scenario(None, {"simulation.duration": 1}).to_toml() + ENCLOSED
    sc = asgism.load_scenario(text)
    for kind in ("plan-track", "asg-ism-safe"):
        r = asgism.run(sc, kind)
        assert r.status == "no_path", (kind, r.status)
    c = asgism.Controller(sc, "plan-track")
    q, d = sc.initial_state()
    c.reset(0.0, q, d)
    with pytest.raises(asgism.ControlError) as e:
        c.update(0.0, q, d)
    assert e.value.kind == "no_path"
    # A monitored external run can end with it too.
    m = _native.Monitor(sc._s, 10)
    m.observe(0.0, 0.0, list(q), list(d), [0.0, 0.0], True)
    raw = m.finish("no_path", 0.0)
    assert json.loads(raw[1])["status"] == "no_path"
    with pytest.raises(ValueError, match="no_path"):
        m.finish("nopath", 0.0)


def test_mujoco_refuses_plant_effect_tables_not_the_sensor():
    am = pytest.importorskip("asgism.mujoco")
    with pytest.raises(ValueError, match=r"MujocoPlant: .* has .*\[plant\.hysteresis\]"):
        am.MujocoPlant(asgism.load_scenario(None, EFFECTS))
    # The sensor is not the plant's: cosimulate reads MuJoCo through asgism.Sensor.
    am.MujocoPlant(asgism.load_scenario(None, {**ENCODER, "sensors.noise.wheel_rate": 0.05}))


def sensor_loop(sc):
    """`closed_loop` with the controller reading the TRUE state through
    `asgism.Sensor` (as `asgism.mujoco.cosimulate` does) instead of `Plant.measure`."""
    sim = sc.sim
    plant = asgism.Plant(sc)
    sensor = asgism.Sensor(sc)
    ctl = asgism.Controller(sc)
    dt, every, rec = sim["dt"], sim["steps_per_control"], sim["record_every"]
    n = round(sim["duration"] / dt)
    sensor.reset(plant.q, plant.dphi)
    ctl.reset(0.0, *sensor.measure(0.0, plant.q, plant.dphi))
    tau = np.zeros(2)
    rows = []
    for i in range(n):
        t = i * dt
        if i % every == 0:
            tau = ctl.update(t, *sensor.measure(t, plant.q, plant.dphi))
            sensor.command(tau)
        if i % rec == 0:
            rows.append([t, *plant.q, *plant.dphi, *tau])
        plant.step(tau, dt)
    rows.append([n * dt, *plant.q, *plant.dphi, *tau])
    return np.array(rows)


@pytest.mark.parametrize("sets", [ENCODER, {**ENCODER, "sensors.noise.wheel_rate": 0.05},
                                  {"sensors.noise.position": 0.01}],
                         ids=["encoder", "encoder+noise", "noise"])
def test_sensor_is_the_measurement_chain_of_asgism_run(cli, tmp_path, sets):
    """asgism.Sensor on the true state reproduces `asgism run` bit for bit (the
    observer told the commanded torque, the noise seeded as in the run)."""
    sets = {**BASE, **sets}
    sc = asgism.load_scenario(None, sets)
    assert asgism.Sensor(sc).active
    mine = sensor_loop(sc)
    theirs = cli_trajectory(cli, tmp_path, sets)
    assert mine.shape == theirs.shape
    err = np.abs(mine - theirs).max()
    assert err <= 1e-12, err
    # Without the chain (the exact state) the loop ends elsewhere.
    exact = asgism.load_scenario(None, BASE)
    assert not asgism.Sensor(exact).active
    plain = sensor_loop(exact)
    assert np.abs(plain[:, 8:10] - mine[:, 8:10]).max() > 1e-3


def test_sensor_bad_arguments():
    s = asgism.Sensor(asgism.load_scenario(None, ENCODER))
    with pytest.raises(ValueError, match="q"):
        s.measure(0.0, [0.0] * 4, [0.0, 0.0])
    with pytest.raises(ValueError, match="tau"):
        s.command([0.0])
    with pytest.raises(ValueError, match="t"):
        s.measure(math.nan, [0.0] * 5, [0.0, 0.0])

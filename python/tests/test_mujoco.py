"""The MuJoCo plant: its model is that of (28) (mass, inertia, loads), its open-loop
response matches the reduced model while the tyres do not slip, and co-simulations of
the controllers track the Rust plant over the tested spans and end with named statuses.
"""

import math

import numpy as np
import pytest

import asgism

am = pytest.importorskip("asgism.mujoco")


def test_model_has_the_mass_and_inertia_of_the_reduced_model():
    import mujoco

    sc = asgism.load_scenario(None, {"plant.m_c": 14.0, "plant.d": 0.06, "plant.i_w": 0.03})
    p = sc.plant
    mp = am.MujocoPlant(sc)
    m, d = mp.model, mp.data
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    total = p["m_c"] + 2 * p["m_w"]
    yaw = p["i_c"] + p["m_c"] * p["d"] ** 2 + 2 * p["m_w"] * p["l"] ** 2 + 2 * p["i_m"]
    np.testing.assert_allclose(np.diag(full)[:3], total, rtol=1e-9)
    # Free-joint rotations are about the body origin, the axle midpoint A.
    assert full[5, 5] == pytest.approx(yaw, rel=1e-6)
    assert full[6, 6] == pytest.approx(p["i_w"], rel=1e-9)
    assert full[7, 7] == pytest.approx(p["i_w"], rel=1e-9)
    # Static loads: the front caster carries m_c g d / x_c, the tyres share the rest.
    g = 9.81
    caster = p["m_c"] * g * p["d"] / am.CASTER_OFFSET
    want = (total * g - caster) / 2
    np.testing.assert_allclose(mp.static_normal, want, rtol=0.01)


def open_loop(sc, duration, profile):
    mp = am.MujocoPlant(sc)
    rp = asgism.Plant(sc)
    ts = mp.timestep
    err = {"position": 0.0, "theta": 0.0, "wheel_rate": 0.0}
    peak = 0.0
    for k in range(int(round(duration / ts))):
        u = profile(k * ts)
        mp.step(u)
        rp.step(u, ts)
        q, dphi = mp.measure()
        qr, dr = rp.q, rp.dphi
        err["position"] = max(err["position"], math.hypot(q[0] - qr[0], q[1] - qr[1]))
        err["theta"] = max(err["theta"], abs(q[2] - qr[2]))
        err["wheel_rate"] = max(err["wheel_rate"], abs(dphi[0] - dr[0]), abs(dphi[1] - dr[1]))
        peak = max(peak, abs(dr[0]), abs(dr[1]))
    return err, peak, mp.contact_metrics(), rp


@pytest.mark.parametrize("disturbance", ["viscous", "none"])
def test_open_loop_response_matches_the_reduced_model_without_slip(disturbance):
    """A smooth torque profile (peaks 1.3 N m) for 5 s. Tolerances: the axle midpoint
    within 1 cm of the reduced model (28) integrated by the Rust RK4, the heading within
    0.02 rad, the wheel rates within 0.3 rad/s (2 % of their peak here); measured
    (viscous): 3.4 mm, 5.9 mrad, 0.10 rad/s."""
    sc = asgism.load_scenario(None, {"disturbance.kind": disturbance})

    def profile(t):
        w = 2 * math.pi * 0.3 * t
        return (1.0 + 0.3 * math.sin(w), 1.0 - 0.3 * math.sin(w + 0.5))

    err, peak, contact, rp = open_loop(sc, 5.0, profile)
    # The premise: the tyres neither slide nor unload.
    assert contact["sliding_share"] == 0.0
    assert contact["unloaded_share"] == 0.0
    assert contact["min_normal_ratio"] > 0.3
    # The vehicle did move: metres and several radians.
    assert math.hypot(*(rp.q[:2] - sc.initial_state()[0][:2])) > 0.2 or abs(rp.q[2]) > 1
    assert peak > 10
    assert err["position"] < 0.01, err
    assert err["theta"] < 0.02, err
    assert err["wheel_rate"] < 0.3, err


def test_large_torques_slide_the_tyres():
    """The contact metrics can see slip: 20 N m reversals every 10 ms (the full-state
    law's chattering scale) on a low-friction ground."""
    sc = asgism.load_scenario(None)
    mp = am.MujocoPlant(sc, friction=0.3)
    for k in range(2000):
        s = 20.0 if (k // 20) % 2 == 0 else -20.0
        mp.step((s, -s))
    c = mp.contact_metrics()
    assert c["sliding_share"] > 0.5
    assert c["max_slip_speed"] > 0.1


def path_diff(a, b):
    n = min(len(a.trajectory["t"]), len(b.trajectory["t"]))
    return np.hypot(a.trajectory["x"][:n] - b.trajectory["x"][:n],
                    a.trajectory["y"][:n] - b.trajectory["y"][:n]).max()


def test_cosimulation_of_the_look_ahead_law_tracks_the_rust_plant():
    """Over the tested span of 10 s the path stays within 10 cm of the Rust plant's
    (measured: 2.7 mm)."""
    sc = asgism.load_scenario(None, {"controller.output": "look-ahead", "simulation.duration": 10})
    r = asgism.run(sc)
    m = am.cosimulate(sc)
    assert m.plant == "mujoco" and m.status == "completed"
    assert set(m.summary) == set(r.summary)
    assert m.columns == r.columns
    assert m.trajectory["t"][-1] == pytest.approx(10.0)
    assert len(m.trajectory["t"]) == len(r.trajectory["t"])
    d = path_diff(m, r)
    assert d < 0.10, d
    # It went somewhere: the comparison is of two moving vehicles.
    assert r.summary["final_distance"] < 20
    assert m.summary["control_updates"] == r.summary["control_updates"]
    c = m.contact
    for k in ("unloaded_share", "sliding_share", "max_lateral_slip", "max_slip_speed",
              "lateral_slip_distance", "min_normal_ratio"):
        assert math.isfinite(c[k]) and c[k] >= 0, k
    assert 0 <= c["unloaded_share"] <= 1 and 0 <= c["sliding_share"] <= 1
    assert c["steps"] == 20000


@pytest.mark.parametrize("controller", [c for c in asgism.CONTROLLERS if c != "asg-ism/look-ahead"])
def test_short_cosimulation_of_each_controller(controller):
    """3 s of each registered law (the look-ahead one has its own test above) on
    MuJoCo: completed, same verdicts as on the Rust plant, the path within 10 cm of the
    Rust plant's over those 3 s (the tested span), and the contact metrics of the 60 s
    runs in docs/mujoco-table.md (the full-state law unloads the tyres, the others do
    not)."""
    sc = asgism.load_scenario(None, {"simulation.duration": 3})
    r = asgism.run(sc, controller)
    m = am.cosimulate(sc, controller)
    assert m.controller == controller
    assert m.status == r.status == "completed"
    assert m.summary["reached"] == r.summary["reached"]
    assert m.summary["collided"] == r.summary["collided"]
    assert path_diff(m, r) < 0.10
    c = m.contact
    if controller == "asg-ism/full-state":
        # Its ±21 N m torque reversals unload a tyre about half of the time (measured
        # 51 %): they exceed the tipping moment of the platform about a caster.
        assert c["unloaded_share"] > 0.2 and c["sliding_share"] > 0.2
    else:
        assert c["unloaded_share"] < 0.01 and c["sliding_share"] < 0.01


def test_cosimulation_reads_the_vehicle_through_the_encoders():
    """Issue #24: MuJoCo's wheel joint angles quantised by 500-count encoders, the pose
    dead-reckoned on the observer's angles, the wheel rates of the recommended observer
    (asgism.Sensor): the first 10 s of asg-ism-safe on the paper scene (footprint 0.2 m)
    stay within 10 cm of the Rust plant read through the same chain, with the chattering
    within 10 % of it (measured 4.34 against 4.40 N m/s: the chain is in the loop, exact
    states give 1.37 on either plant), and the chain's two new parts matter on MuJoCo too
    (the linear innovation on the counted odometry: 112.9 N m/s)."""
    base = {"controller.kind": "asg-ism-safe", "simulation.footprint_radius": 0.2,
            "simulation.duration": 10, "sensors.encoder.counts": 500}
    sc = asgism.load_scenario(None, base)
    m, r = am.cosimulate(sc), asgism.run(sc)
    assert m.status == r.status == "completed" and not m.summary["collided"]
    assert path_diff(m, r) < 0.10
    c_m, c_r = m.summary["chattering"], r.summary["chattering"]
    assert abs(c_m - c_r) <= 0.10 * c_r, (c_m, c_r)
    assert c_m <= 100, c_m
    exact = am.cosimulate(asgism.load_scenario(
        None, {k: v for k, v in base.items() if not k.startswith("sensors.")}))
    old = am.cosimulate(sc.with_overrides({"sensors.estimator.innovation": "linear",
                                           "sensors.estimator.odometry": "counts"}))
    assert exact.summary["chattering"] < 0.5 * c_m, (exact.summary["chattering"], c_m)
    assert old.summary["chattering"] > 10 * c_m, (old.summary["chattering"], c_m)


def test_unstable_or_failed_runs_end_with_a_named_status(tmp_path, monkeypatch):
    # MuJoCo writes its warnings to MUJOCO_LOG.TXT in the working directory.
    monkeypatch.chdir(tmp_path)
    sc = asgism.load_scenario(None, {"simulation.duration": 1})
    m = am.cosimulate(sc.with_overrides({"simulation.divergence_bound": 7.5}))
    assert m.status == "diverged" and m.summary["failure_time"] == pytest.approx(0.0005)
    # Wheels of 1 g and 1e-6 kg m² under the law's 20 N m torques: MuJoCo's accelerations
    # blow up (its "unstable" warning) before any state passes the (disabled) bound.
    tiny = {"plant.i_w": 1e-6, "plant.i_m": 1e-6, "plant.m_w": 1e-3,
            "simulation.divergence_bound": 1e300}
    m = am.cosimulate(sc.with_overrides(tiny))
    assert m.status == "non_finite" and 0 < m.summary["failure_time"] < 0.01
    m = am.cosimulate(sc.with_overrides({"controller.rho": 0}))
    assert m.status == "singular" and m.summary["failure_time"] == 0.0
    m = am.cosimulate(sc.with_overrides({"simulation.stop_at_goal": True, "goal.x": -8.0,
                                         "goal.y": -5.0}))
    assert m.status == "stopped"


def test_bad_arguments():
    sc = asgism.load_scenario()
    with pytest.raises(ValueError, match="friction"):
        am.mjcf(sc, friction=-1)
    with pytest.raises(ValueError, match="timestep"):
        am.mjcf(sc, timestep=0.01)
    with pytest.raises(ValueError, match="must divide"):
        am.cosimulate(sc, duration=0.01, timestep=0.0003)
    with pytest.raises(asgism.ScenarioError):
        am.cosimulate(sc, "pid")
    with pytest.raises(asgism.ScenarioError):
        am.cosimulate(sc, duration=-1)

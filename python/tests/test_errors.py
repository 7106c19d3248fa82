"""Bad input gets a Python exception with a clear message, never a crash."""

import math

import numpy as np
import pytest

import asgism


def test_scenario_error_names_file_field_value(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text('name = "bad"\n[vehicle]\nm_c = -3.0\n')
    with pytest.raises(asgism.ScenarioError) as e:
        asgism.load_scenario(p)
    err = e.value
    assert isinstance(err, ValueError)
    assert err.file == str(p) and err.field == "vehicle.m_c" and err.value == "-3"
    assert (err.line, err.column) == (3, 7)
    assert "\n" not in str(err) and str(err).startswith(f"{p}:3:7: vehicle.m_c = -3")


def test_scenario_error_for_text_override_read_and_parse(tmp_path):
    with pytest.raises(asgism.ScenarioError) as e:
        asgism.load_scenario('[controller]\nrho0 = "x"\n')
    assert e.value.file == "<string>" and e.value.field == "controller.rho0"
    assert e.value.line == 2
    with pytest.raises(asgism.ScenarioError) as e:
        asgism.load_scenario(None, {"simulation.dt": -1})
    assert (e.value.field, e.value.value) == ("simulation.dt", "-1")
    with pytest.raises(asgism.ScenarioError) as e:
        asgism.load_scenario(None, {"vehicle.nope": 1})
    assert e.value.file == "--set" and e.value.field == "vehicle.nope"
    with pytest.raises(asgism.ScenarioError) as e:
        asgism.load_scenario(tmp_path / "missing.toml")
    assert e.value.file == str(tmp_path / "missing.toml") and e.value.field is None
    with pytest.raises(asgism.ScenarioError):
        asgism.load_scenario("[[[ not toml\n")
    with pytest.raises(TypeError):
        asgism.load_scenario(None, {"vehicle.m_c": object()})
    with pytest.raises(TypeError):
        asgism.load_scenario(42)


def test_unknown_controller_kind():
    sc = asgism.load_scenario()
    for call in (
        lambda: asgism.run(sc, "pid"),
        lambda: asgism.Controller(sc, "pid"),
        lambda: asgism.compare(sc, ["smc", "pid"]),
        lambda: sc.with_controller("pid"),
    ):
        with pytest.raises(asgism.ScenarioError) as e:
            call()
        assert e.value.field == "controller" and e.value.value == '"pid"'
        assert "asg-ism/full-state" in str(e.value)


def test_controller_bad_calls():
    sc = asgism.load_scenario()
    c = asgism.Controller(sc)
    q, d = sc.initial_state()
    with pytest.raises(RuntimeError, match="before Controller.reset"):
        c.update(0.0, q, d)
    with pytest.raises(ValueError, match=r"q must have shape \(5,\)"):
        c.reset(0.0, q[:4], d)
    c.reset(0.0, q, d)
    with pytest.raises(ValueError, match=r"dphi must have shape \(2,\), got \(2, 1\)"):
        c.update(0.0, q, d.reshape(2, 1))
    bad = q.copy()
    bad[2] = math.nan
    with pytest.raises(ValueError, match=r"q\[2\] = NaN: must be finite"):
        c.update(0.0, bad, d)
    with pytest.raises(ValueError, match="must be finite"):
        c.update(math.inf, q, d)
    with pytest.raises(TypeError):
        c.update(0.0, ["a", "b", "c", "d", "e"], d)
    # The controller still works after the rejected calls.
    assert np.all(np.isfinite(c.update(0.0, q, d)))


@pytest.mark.parametrize("kind", asgism.CONTROLLERS)
def test_every_controller_kind_rejects_update_before_reset_and_bad_states(kind):
    sc = asgism.load_scenario()
    c = asgism.Controller(sc, kind)
    q, d = sc.initial_state()
    with pytest.raises(RuntimeError, match="before Controller.reset"):
        c.update(0.0, q, d)
    c.reset(0.0, q, d)
    bad = d.copy()
    bad[1] = math.inf
    with pytest.raises(ValueError, match=r"dphi\[1\] = inf: must be finite"):
        c.update(0.0, q, bad)
    with pytest.raises(ValueError, match=r"q must have shape \(5,\)"):
        c.update(0.0, q[:3], d)
    assert np.all(np.isfinite(c.update(0.0, q, d)))


def test_control_error_is_raised_not_crashed():
    # rho = 0 with the full-state output makes J Jᵀ + ρI singular (5×5 of rank 2).
    sc = asgism.load_scenario(None, {"controller.rho": 0})
    c = asgism.Controller(sc)
    q, d = sc.initial_state()
    c.reset(0.0, q, d)
    with pytest.raises(asgism.ControlError) as e:
        c.update(0.0, q, d)
    assert e.value.kind == "singular" and isinstance(e.value, RuntimeError)
    r = asgism.run(sc)
    assert r.status == "singular"


def test_plant_bad_calls():
    p = asgism.Plant(asgism.load_scenario())
    with pytest.raises(ValueError, match=r"tau must have shape \(2,\)"):
        p.step([1.0, 2.0, 3.0], 0.001)
    with pytest.raises(ValueError, match=r"tau\[1\] = NaN"):
        p.step([1.0, math.nan], 0.001)
    for dt in (0.0, -1.0, math.nan):
        with pytest.raises(ValueError, match="dt"):
            p.step([0.0, 0.0], dt)
    with pytest.raises(ValueError):
        p.reset(q=[0.0] * 3)
    assert p.t == 0.0


def test_override_error_of_another_field_has_no_stale_line(tmp_path):
    """A cross-field check triggered by `Scenario.with_overrides` names the file but no
    line: the line would be that of the effective scenario's text, not of the file."""
    p = tmp_path / "cbf.toml"
    p.write_text('name = "cbf"\n\n[controller.cbf]\nk0 = 1.0\nk1 = 2.0\n')
    sc = asgism.load_scenario(p)
    with pytest.raises(asgism.ScenarioError) as e:
        sc.with_overrides({"controller.cbf.k0": 100})
    assert e.value.field == "controller.cbf.k1" and e.value.file == str(p)
    assert e.value.line is None
    # Loaded with the override directly, the line is that of the file.
    with pytest.raises(asgism.ScenarioError) as e:
        asgism.load_scenario(p, {"controller.cbf.k0": 100})
    assert e.value.field == "controller.cbf.k1" and e.value.file == str(p)
    assert (e.value.line, e.value.column) == (5, 6)

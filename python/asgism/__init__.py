"""asgism from Python: the Rust simulator of the ASG version of Integral Sliding Mode
control (Vargas, Meda, Poznyak) for a nonholonomic differential-drive vehicle.

Everything here calls the Rust crates (``asgism-sim``, ``asgism-core``) through the
native module ``asgism._native``; nothing is implemented twice.

>>> import asgism
>>> sc = asgism.load_scenario(None, {"controller.output": "look-ahead"})
>>> r = asgism.run(sc)
>>> r.summary["final_distance"], r.trajectory["x"][-1]

* :func:`load_scenario` -- a scenario file or TOML text, with ``--set``-style overrides;
  bad input raises :class:`ScenarioError` (``.file``, ``.field``, ``.value``);
* :func:`run`, :func:`compare` -- what ``asgism run`` and ``asgism compare`` compute, as
  :class:`Run` objects (``.summary`` as in ``summary.json``, ``.trajectory`` with the
  columns of ``trajectory.csv`` as NumPy arrays);
* :class:`Controller`, :class:`Plant` -- any controller of a scenario, to close the
  loop around your own plant, and the scenario's own plant (the reduced dynamics (28)
  with the true parameters and the disturbance, integrated by the Rust RK4 step);
* :class:`Sensor` -- the scenario's measurement chain (encoders, estimator, noise) on
  its own, for a plant of your own;
* :mod:`asgism.mujoco` -- the same controllers on a MuJoCo contact-physics vehicle.

Units are SI and radians. ``q = (x_a, y_a, θ, φ_R, φ_L)``, ``dphi = (φ̇_R, φ̇_L)``.
"""

from __future__ import annotations

import json
import math
import os
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._native import ControlError, ScenarioError

__version__ = "0.1.0"

__all__ = [
    "COMPARE_DEFAULT",
    "CONTROLLERS",
    "ControlError",
    "Controller",
    "Plant",
    "Run",
    "Scenario",
    "ScenarioError",
    "Sensor",
    "compare",
    "load_scenario",
    "run",
]

#: Every controller name (the Rust controller registry, ``asgism_sim::controllers``).
CONTROLLERS: Tuple[str, ...] = tuple(_native.controller_names())

#: The controllers ``asgism compare`` runs by default, in its order.
COMPARE_DEFAULT: Tuple[str, ...] = tuple(_native.compare_default())

#: Footprint radius (m) that ``asgism compare`` uses when the scenario gives 0.
COMPARE_FOOTPRINT = 0.2

ArrayLike = Union[Sequence[float], np.ndarray]


def _toml_value(v: Any) -> str:
    """The text of a ``--set`` value for a Python value."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        f = float(v)
        if math.isnan(f):
            return "nan"
        if math.isinf(f):
            return "inf" if f > 0 else "-inf"
        return repr(f)
    if isinstance(v, str):
        return v
    if isinstance(v, Mapping):
        items = ", ".join(f"{k} = {_toml_literal(x)}" for k, x in v.items())
        return "{" + items + "}"
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_toml_literal(x) for x in v) + "]"
    raise TypeError(f"override value {v!r}: unsupported type {type(v).__name__}")


def _toml_literal(v: Any) -> str:
    """Like :func:`_toml_value`, but strings are quoted (inside arrays and tables)."""
    if isinstance(v, str):
        return json.dumps(v)
    return _toml_value(v)


def _overrides(overrides: Optional[Mapping[str, Any]]) -> List[Tuple[str, str]]:
    if overrides is None:
        return []
    if not isinstance(overrides, Mapping):
        raise TypeError("overrides must be a dict {dotted.key: value}")
    return [(str(k), _toml_value(v)) for k, v in overrides.items()]


def _vec(name: str, x: ArrayLike, n: int) -> List[float]:
    """``x`` as a list of ``n`` floats, or a ValueError naming ``name`` and its shape."""
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as e:
        raise TypeError(f"{name} must be an array of {n} numbers: {e}") from None
    if a.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {a.shape}")
    return a.tolist()


class Scenario:
    """A validated scenario (every field is documented in ``scenarios/paper.toml``).

    Made by :func:`load_scenario`; immutable: :meth:`with_overrides` and
    :meth:`with_controller` return new scenarios.
    """

    __slots__ = ("_s",)

    def __init__(self, native: "_native.Scenario") -> None:
        self._s = native

    @property
    def name(self) -> str:
        """The scenario's ``name``."""
        return self._s.name

    @property
    def origin(self) -> str:
        """The file it was read from, ``<string>``, or ``built-in paper scenario``."""
        return self._s.origin

    @property
    def controller(self) -> str:
        """The name of the scenario's controller (one of :data:`CONTROLLERS`)."""
        return self._s.controller

    @property
    def sliding_dim(self) -> int:
        """Dimension of the controller's sliding variable (0 for laws without one)."""
        return self._s.sliding_dim

    @property
    def output_lookahead(self) -> float:
        """Look-ahead distance of the controller's output point (m)."""
        return self._s.output_lookahead

    @property
    def nominal(self) -> Dict[str, float]:
        """The controller's nominal vehicle parameters (``[vehicle]``)."""
        return self._s.nominal()

    @property
    def plant(self) -> Dict[str, float]:
        """The true plant parameters (``[vehicle]`` overridden by ``[plant]``)."""
        return self._s.plant()

    @property
    def effects(self) -> Dict[str, Any]:
        """The plant's unmodelled effects and the sensor (``docs/effects.md``):
        ``hysteresis``, ``friction``, ``actuator`` and ``encoder``, each a dict of its
        table's keys or None when the scenario has no such table."""
        return self._s.effects()

    @property
    def sim(self) -> Dict[str, Any]:
        """Timing: ``duration``, ``dt``, ``control_period``, ``steps_per_control``,
        ``record_period``, ``record_every``, ``divergence_bound``, ``torque_limit``
        (None when unlimited), ``stop_at_goal``."""
        return self._s.sim()

    @property
    def scene(self) -> Dict[str, Any]:
        """Start, goal, goal tolerance, footprint radius and obstacles (each a dict
        with ``kind`` and its geometry)."""
        return self._s.scene()

    def initial_state(self) -> Tuple[np.ndarray, np.ndarray]:
        """``(q, dphi)`` at rest at the start pose."""
        q, d = self._s.initial_state()
        return np.array(q), np.array(d)

    def to_toml(self) -> str:
        """The effective scenario as TOML (what ``asgism run`` writes)."""
        return self._s.to_toml()

    def with_overrides(self, overrides: Mapping[str, Any]) -> "Scenario":
        """The same scenario with ``--set``-style overrides, e.g.
        ``{"controller.rho0": 2, "simulation.duration": 5}``; validated again."""
        return Scenario(self._s.with_overrides(_overrides(overrides)))

    def with_controller(self, name: str) -> "Scenario":
        """The same scenario with another controller (one of :data:`CONTROLLERS`)."""
        return Scenario(self._s.with_controller(str(name)))

    def __repr__(self) -> str:
        return f"Scenario(name={self.name!r}, controller={self.controller!r}, origin={self.origin!r})"


def _looks_like_toml(s: str) -> bool:
    return ("\n" in s or "=" in s) and not os.path.exists(s)


def load_scenario(
    path_or_toml_text: Union[str, "os.PathLike[str]", None] = None,
    overrides: Optional[Mapping[str, Any]] = None,
) -> Scenario:
    """Loads and validates a scenario, as ``asgism run`` does.

    ``path_or_toml_text`` is a path (``str`` or :class:`os.PathLike`), TOML text (a
    ``str`` holding a newline or ``=`` that is not an existing file), or ``None`` for
    the built-in paper scenario. ``overrides`` are ``--set``-style
    ``{dotted.key: value}`` pairs (Python values: numbers, booleans, strings, lists).

    Raises :class:`ScenarioError` (a ``ValueError``) with the CLI's one-line message
    and the attributes ``file``, ``field``, ``value`` (``line``, ``column``,
    ``message``).
    """
    ov = _overrides(overrides)
    if path_or_toml_text is None:
        return Scenario(_native.load_scenario(None, False, ov))
    if isinstance(path_or_toml_text, os.PathLike):
        return Scenario(_native.load_scenario(os.fspath(path_or_toml_text), True, ov))
    if isinstance(path_or_toml_text, Scenario):
        return path_or_toml_text.with_overrides(overrides or {})
    if not isinstance(path_or_toml_text, str):
        raise TypeError("load_scenario takes a path, TOML text or None")
    s = path_or_toml_text
    return Scenario(_native.load_scenario(s, not _looks_like_toml(s), ov))


def _scenario(scenario: Union[Scenario, str, "os.PathLike[str]", None]) -> Scenario:
    if isinstance(scenario, Scenario):
        return scenario
    return load_scenario(scenario)


class Run:
    """One finished run.

    Attributes:
        controller: the controller's name.
        status: how it ended (``completed``, ``stopped``, ``non_finite``,
            ``diverged``, ``singular``, ``infeasible``, ``no_path``,
            ``control_failed``, ``non_finite_metric``).
        summary: the metrics, with the keys of ``summary.json``.
        trajectory: the columns of ``trajectory.csv`` (``t, x, y, theta, phi_r,
            phi_l, dphi_r, dphi_l, tau_r, tau_l, cost, lyapunov, s_1..s_n, out_x,
            out_y``) as 1-D float64 arrays.
        plant: ``"reduced"`` (the Rust plant) or ``"mujoco"``.
        contact: contact metrics of a MuJoCo run (see :mod:`asgism.mujoco`), else None.
        wall_time: seconds of wall-clock time the run took (not deterministic).
    """

    def __init__(
        self,
        controller: str,
        summary: Dict[str, Any],
        trajectory: Dict[str, np.ndarray],
        plant: str = "reduced",
        contact: Optional[Dict[str, Any]] = None,
        wall_time: Optional[float] = None,
    ) -> None:
        self.controller = controller
        self.summary = summary
        self.trajectory = trajectory
        self.plant = plant
        self.contact = contact
        self.wall_time = wall_time

    @property
    def status(self) -> str:
        """How the run ended (``summary["status"]``)."""
        return self.summary["status"]

    @property
    def columns(self) -> List[str]:
        """The trajectory's column names, in ``trajectory.csv`` order."""
        return list(self.trajectory)

    def to_pandas(self):
        """The trajectory as a :class:`pandas.DataFrame` (needs pandas)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("Run.to_pandas needs pandas: pip install pandas") from e
        return pd.DataFrame(self.trajectory)

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"Run(controller={self.controller!r}, plant={self.plant!r}, status={self.status!r}, "
            f"final_distance={s.get('final_distance')!r}, reached={s.get('reached')!r})"
        )


def _make_run(raw: tuple, **kw: Any) -> Run:
    label, summary_json, columns, rows, data = raw
    table = np.frombuffer(data, dtype="<f8").reshape(rows, len(columns))
    trajectory = {c: np.ascontiguousarray(table[:, j]) for j, c in enumerate(columns)}
    return Run(label, json.loads(summary_json), trajectory, **kw)


def run(
    scenario: Union[Scenario, str, "os.PathLike[str]", None] = None,
    controller: Optional[str] = None,
) -> Run:
    """Runs a scenario on the Rust plant, exactly as ``asgism run`` does.

    ``controller`` replaces the scenario's (one of :data:`CONTROLLERS`); an unknown
    name raises :class:`ScenarioError`. A numerical failure is a status of the
    returned run, not an exception.
    """
    import time

    sc = _scenario(scenario)
    start = time.perf_counter()
    raw = _native.run(sc._s, None if controller is None else str(controller))
    return _make_run(raw, wall_time=time.perf_counter() - start)


def compare(
    scenario: Union[Scenario, str, "os.PathLike[str]", None] = None,
    controllers: Optional[Iterable[str]] = None,
    footprint: Optional[float] = None,
) -> List[Run]:
    """Runs several controllers on one scene, as ``asgism compare`` does.

    ``controllers`` defaults to :data:`COMPARE_DEFAULT`. The clearances use a footprint
    disc of radius ``footprint`` (m), by default the scenario's
    ``simulation.footprint_radius``, or :data:`COMPARE_FOOTPRINT` when that is 0 (the
    CLI's default).
    """
    sc = _scenario(scenario)
    names = list(COMPARE_DEFAULT if controllers is None else controllers)
    sc = sc.with_overrides({"simulation.footprint_radius": _footprint(sc, footprint)})
    # Validate every name before running any.
    scenarios = [sc.with_controller(n) for n in names]
    return [run(s) for s in scenarios]


def _footprint(sc: Scenario, footprint: Optional[float]) -> float:
    if footprint is not None:
        f = float(footprint)
        if not (math.isfinite(f) and f >= 0):
            raise ValueError(f"footprint = {footprint}: must be a finite number >= 0 (m)")
        return f
    f = sc.scene["footprint_radius"]
    return f if f > 0 else COMPARE_FOOTPRINT


class Controller:
    """A controller of a scenario, with the scenario's nominal model, to be closed
    around any plant.

    ``kind`` is one of :data:`CONTROLLERS` (default: the scenario's). Call
    :meth:`reset` once, then :meth:`update` at every control instant; the torque is
    meant to be held (zero-order hold) until the next update.
    """

    __slots__ = ("_c", "scenario")

    def __init__(self, scenario: Union[Scenario, str, "os.PathLike[str]", None] = None,
                 kind: Optional[str] = None) -> None:
        sc = _scenario(scenario)
        self.scenario = sc if kind is None else sc.with_controller(kind)
        self._c = _native.Controller(self.scenario._s, None)

    @property
    def name(self) -> str:
        """The controller's name."""
        return self._c.name

    @property
    def sliding_dim(self) -> int:
        """Dimension of the sliding variable (0 for laws without one)."""
        return self._c.sliding_dim

    def reset(self, t0: float, q: ArrayLike, dphi: ArrayLike) -> None:
        """Starts the law at time ``t0`` (s) from the measured ``q`` (5) and ``dphi``
        (2); ASG-ISM sets its integral term here so that ``s_t0 = 0`` (eq. (45))."""
        self._c.reset(float(t0), _vec("q", q, 5), _vec("dphi", dphi, 2))

    def update(self, t: float, q: ArrayLike, dphi: ArrayLike) -> np.ndarray:
        """One control update at ``t``: the torques ``(τ_R, τ_L)`` (N m), shape (2,).

        Raises ``RuntimeError`` before :meth:`reset`, ``ValueError`` for a wrong shape
        or a non-finite entry, :class:`ControlError` when the law cannot produce a
        torque (singular matrix, infeasible QP, ...).
        """
        return np.array(self._c.update(float(t), _vec("q", q, 5), _vec("dphi", dphi, 2)))

    @property
    def diagnostics(self) -> Dict[str, Any]:
        """Of the last update: ``s`` (array, the sliding variable (36)), ``n``,
        ``cost`` (F(δ_t)), ``gain`` (k_t of (43)), ``lyapunov`` (½‖s‖²)."""
        d = self._c.diagnostics
        d["s"] = np.array(d["s"])
        return d

    def __repr__(self) -> str:
        return f"Controller({self.name!r}, scenario={self.scenario.name!r})"


class Plant:
    """The scenario's plant: the reduced dynamics (28) with the TRUE parameters and
    the disturbance, the unmodelled effects of its ``[plant.hysteresis]``,
    ``[plant.friction]`` and ``[plant.actuator]`` tables (``docs/effects.md``; their
    internal variables ``z`` and ``τ_a`` are part of the integrated state), the
    actuator saturation, and the Rust RK4 step: the integrator of a Rust run.

    The scenario's sensor is :meth:`measure`: with ``[sensors.encoder]`` it quantises
    the wheel angles, differences the counts and dead-reckons the pose exactly as the
    simulator does, so a loop that gives the :class:`Controller` ``plant.measure()``
    at every control update (and at its reset) reproduces :func:`run` and
    ``asgism run``; without an encoder it is the exact state. :attr:`q` and
    :attr:`dphi` are always the TRUE state (what a run records), not a measurement."""

    __slots__ = ("_p", "scenario")

    def __init__(self, scenario: Union[Scenario, str, "os.PathLike[str]", None] = None) -> None:
        self.scenario = _scenario(scenario)
        self._p = _native.Plant(self.scenario._s)

    def reset(self, q: Optional[ArrayLike] = None, dphi: Optional[ArrayLike] = None,
              t: float = 0.0) -> None:
        """Sets the state (default: at rest at the start pose) and the time; the
        effects start at rest (``z = 0``, ``τ_a = 0``) and the encoders at this state."""
        self._p.reset(None if q is None else _vec("q", q, 5),
                      None if dphi is None else _vec("dphi", dphi, 2), float(t))

    def step(self, tau: ArrayLike, dt: float) -> None:
        """One RK4 step of ``dt`` (s) with the commanded torque ``tau`` (N m) held,
        after the scenario's saturation (with ``[plant.actuator]`` the applied torque
        lags behind it). Over steps of equal ``dt`` the time is ``t0 + k·dt``."""
        self._p.step(_vec("tau", tau, 2), float(dt))

    def measure(self) -> Tuple[np.ndarray, np.ndarray]:
        """``(q, dphi)`` as the controller measures them now: the scenario's encoders
        (``[sensors.encoder]``: angles to ``2π/counts``, rates as the backward
        difference of the counts since the previous call, 0 at the first; pose by dead
        reckoning or exact), else the exact state. Call it once per control update,
        as the simulator does; a second call at the same time repeats the reading.
        :meth:`reset` restarts the encoders."""
        q, d = self._p.measure()
        return np.array(q), np.array(d)

    @property
    def hysteresis_state(self) -> np.ndarray:
        """The Bouc–Wen internal variables ``(z_R, z_L)`` (rad; 0 without hysteresis)."""
        return np.array(self._p.hysteresis_state)

    def applied_torque(self, tau: ArrayLike) -> np.ndarray:
        """The torque the actuators apply now under the command ``tau`` (N m, after
        the saturation): the lagged torque with ``[plant.actuator]``, else ``tau``."""
        return np.array(self._p.applied_torque(_vec("tau", tau, 2)))

    @property
    def t(self) -> float:
        """Current time (s)."""
        return self._p.t

    @property
    def q(self) -> np.ndarray:
        """Current ``q = (x_a, y_a, θ, φ_R, φ_L)``."""
        return np.array(self._p.q)

    @property
    def dphi(self) -> np.ndarray:
        """Current wheel rates ``(φ̇_R, φ̇_L)`` (rad/s)."""
        return np.array(self._p.dphi)

    @property
    def torque_limit(self) -> Optional[float]:
        """Actuator saturation (N m), None when unlimited."""
        return self._p.torque_limit

    def derivative(self, t: float, q: ArrayLike, dphi: ArrayLike, tau: ArrayLike) -> np.ndarray:
        """``(q̇, φ̈)`` (7) of the reduced dynamics (28) with the disturbance. Raises
        ValueError when the scenario has an effect table (its internal state is not
        an argument here; use :meth:`step`)."""
        return np.array(self._p.derivative(float(t), _vec("q", q, 5), _vec("dphi", dphi, 2),
                                           _vec("tau", tau, 2)))

    def disturbance_force(self, t: float, q: ArrayLike, dphi: ArrayLike,
                          qdot: ArrayLike) -> np.ndarray:
        """The disturbance ``F̄(t, q, q̇)`` (N m at the wheels) for a measured ``qdot``."""
        return np.array(self._p.disturbance_force(float(t), _vec("q", q, 5),
                                                  _vec("dphi", dphi, 2), _vec("qdot", qdot, 5)))

    def __repr__(self) -> str:
        return f"Plant(scenario={self.scenario.name!r}, t={self.t!r})"


class Sensor:
    """The scenario's measurement chain on its own: ``[sensors.encoder]`` (wheel
    angles quantised to ``2π/counts``, the pose dead-reckoned or exact),
    ``[sensors.estimator]`` (the wheel rates; the recommended observer when encoders
    are on and none is named) and ``[sensors.noise]``, the same chain as ``asgism
    run`` and :meth:`Plant.measure`, for a plant you step yourself (MuJoCo's vehicle
    in :func:`asgism.mujoco.cosimulate`). Without encoders and noise it returns the
    state it is given.

    Per control update, in time order: ``q_m, dphi_m = sensor.measure(t, q, dphi)`` of
    the TRUE state, the controller's update on them, then ``sensor.command(tau)`` with
    the torque held over the period (the observer uses it)."""

    __slots__ = ("_s", "scenario")

    def __init__(self, scenario: Union[Scenario, str, "os.PathLike[str]", None] = None) -> None:
        self.scenario = _scenario(scenario)
        self._s = _native.Sensor(self.scenario._s)

    @property
    def active(self) -> bool:
        """Whether the chain changes the state (encoders or noise)."""
        return self._s.active

    def reset(self, q: ArrayLike, dphi: ArrayLike) -> None:
        """Restarts the chain at the true state ``(q, dphi)``: the encoders count from
        its wheel angles, the estimator and the noise start over."""
        self._s.reset(_vec("q", q, 5), _vec("dphi", dphi, 2))

    def measure(self, t: float, q: ArrayLike, dphi: ArrayLike) -> Tuple[np.ndarray, np.ndarray]:
        """What the controller reads at ``t`` (s) of the true state ``(q, dphi)``."""
        qm, dm = self._s.measure(float(t), _vec("q", q, 5), _vec("dphi", dphi, 2))
        return np.array(qm), np.array(dm)

    def command(self, tau: ArrayLike) -> None:
        """Tells the estimator the torque ``tau`` (N m, after the saturation) held
        over the coming control period."""
        self._s.command(_vec("tau", tau, 2))

    def __repr__(self) -> str:
        return f"Sensor(scenario={self.scenario.name!r}, active={self.active!r})"

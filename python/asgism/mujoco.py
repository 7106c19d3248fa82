"""A MuJoCo contact-physics plant for the asgism controllers (co-simulation).

The reduced model (28) of the seed paper assumes wheels that roll without slipping.
This module puts the same controllers, unchanged and still in Rust, on a vehicle whose
wheels touch the ground through MuJoCo's frictional contacts, so that a law that flips
its torque by many N m every millisecond can unload or slide a tyre.

The model (:func:`mjcf`), generated from the scenario's PLANT parameters (the true
ones; the controller keeps its nominal model):

* the platform: mass ``m_c`` with its centre of mass ``d`` ahead of the axle midpoint
  A, yaw inertia ``I_c`` about the centre of mass, on a free joint;
* two driven wheels at ``y = ∓L`` (right, left) on hinge joints about the axle: mass
  ``m_w``, inertia ``I_w`` about the axle and ``I_m`` about a diameter, touching the
  ground with a sphere of radius ``R`` (one contact point each), with the wheel-ground
  friction coefficient ``friction`` (default 1.0);
* two passive, frictionless caster balls (``condim = 1``) 0.2 m ahead of and behind the
  axle: the one on the side of the centre of mass carries the static load, the other
  hangs 2 mm above the ground and only stops the platform from tipping over when the
  wheel torques react on it (the planar model (28) has no pitch);
* a ground plane, and the obstacles as visual-only geoms (they do not collide).

So the total mass ``m = m_c + 2 m_w`` and the yaw inertia about A,
``I_c + m_c d² + 2 m_w L² + 2 I_m``, are those of (28) and the casters add nothing.

The loop (:func:`cosimulate`): MuJoCo steps at ``timestep`` (default: the largest
divisor of the scenario's ``dt`` not above 0.5 ms); at every control instant the Rust
controller is updated from the measured ``q = (x_a, y_a, θ, φ_R, φ_L)`` and ``φ̇`` and
its torque, after the scenario's saturation, is held on the wheel joints; the
scenario's disturbance ``F̄(t, q, q̇)`` (computed by the Rust plant from the measured
``q̇``) is applied as generalised forces on the wheel joints at every physics step, as
it enters (28) like ``τ``. The summary is computed by the Rust metrics over the
recorded physics steps (the same keys as ``summary.json``), and :attr:`Run.contact`
adds:

* ``unloaded_share``: share of physics steps with a driven tyre's normal force below
  20 % of its static value (0 when in the air);
* ``sliding_share``: share of physics steps with a driven tyre in contact whose contact
  point slides over the ground faster than 1 cm/s;
* ``max_lateral_slip`` (m/s): the largest speed of a tyre's contact point along its
  axle (sideways);
* ``max_slip_speed`` (m/s), ``lateral_slip_distance`` (m, the larger of the two tyres'
  ``∫|v_lateral| dt``), ``min_normal_ratio`` (the smallest normal force over its
  static value), ``static_normal_force`` (N, right and left), ``timestep``,
  ``friction``, ``steps``.

A run that goes unstable ends with a named status as in Rust: ``non_finite`` (a
non-finite state, or a MuJoCo instability warning), ``diverged`` (beyond the
scenario's ``divergence_bound``), or the controller's failure (``singular``,
``infeasible``, ``control_failed``).

Reference: E. Todorov, T. Erez, Y. Tassa, "MuJoCo: A physics engine for model-based
control", IROS 2012; the official ``mujoco`` Python bindings.
"""

from __future__ import annotations

import math
import time
from typing import Any, Dict, Optional, Tuple, Union

import numpy as np

from . import Plant, Run, Scenario, _make_run, _native, _scenario

try:
    import mujoco as _mj
except ImportError as _e:  # pragma: no cover - depends on the environment
    raise ImportError("asgism.mujoco needs the mujoco package: pip install mujoco") from _e

__all__ = ["MujocoPlant", "cosimulate", "mjcf", "UNLOADED_FRACTION", "SLIDING_SPEED"]

#: A driven tyre counts as unloaded below this fraction of its static normal force.
UNLOADED_FRACTION = 0.2
#: A driven tyre counts as sliding above this contact-point slip speed (m/s).
SLIDING_SPEED = 0.01
#: Largest physics time step (s) chosen by default.
MAX_TIMESTEP = 0.0005
#: Distance of the casters ahead of and behind the axle (m).
CASTER_OFFSET = 0.2
#: Radius of the caster balls (m).
CASTER_RADIUS = 0.03
#: Height above the ground of the caster on the far side of the centre of mass (m).
CASTER_GAP = 0.002


def default_timestep(scenario: Scenario) -> float:
    """The largest divisor of the scenario's ``dt`` not above :data:`MAX_TIMESTEP`."""
    dt = scenario.sim["dt"]
    return dt / math.ceil(dt / MAX_TIMESTEP - 1e-9)


def _f(v: float) -> str:
    return repr(float(v))


def _obstacle_geoms(scene: Dict[str, Any]) -> Tuple[str, str]:
    """Visual-only geoms (and mesh assets) for the obstacles' forbidden areas."""
    geoms, assets = [], []
    style = 'contype="0" conaffinity="0" group="1" rgba="0.85 0.3 0.25 0.5"'
    h = 0.25  # half height (m), for drawing only
    for k, o in enumerate(scene["obstacles"]):
        chi = o["chi"]
        if o["kind"] == "ellipse":
            a = np.array(o["a"], dtype=float)
            w, v = np.linalg.eigh(a)
            semi = np.sqrt((1.0 - chi) / w)
            ang = math.atan2(v[1, 0], v[0, 0])
            cx, cy = o["center"]
            geoms.append(
                f'<geom name="obstacle{k}" type="ellipsoid" size="{_f(semi[0])} {_f(semi[1])} {h}" '
                f'pos="{_f(cx)} {_f(cy)} {h}" euler="0 0 {_f(ang)}" {style}/>'
            )
        elif o["kind"] == "circle":
            cx, cy = o["center"]
            r = o["radius"] * math.sqrt(1.0 - chi)
            geoms.append(
                f'<geom name="obstacle{k}" type="cylinder" size="{_f(r)} {h}" '
                f'pos="{_f(cx)} {_f(cy)} {h}" {style}/>'
            )
        else:
            pts = []
            for x, y in o["vertices"]:
                pts += [f"{_f(x)} {_f(y)} 0", f"{_f(x)} {_f(y)} {2 * h}"]
            assets.append(f'<mesh name="obstacle{k}" vertex="{" ".join(pts)}"/>')
            geoms.append(f'<geom name="obstacle{k}" type="mesh" mesh="obstacle{k}" {style}/>')
    return "\n    ".join(geoms), "\n    ".join(assets)


def mjcf(
    scenario: Union[Scenario, str, None] = None,
    friction: float = 1.0,
    timestep: Optional[float] = None,
) -> str:
    """The MJCF text of the scenario's vehicle (PLANT parameters) and scene.

    ``friction`` is the wheel-ground sliding friction coefficient (≥ 0); ``timestep``
    the physics step (s), by default :func:`default_timestep`.
    """
    sc = _scenario(scenario)
    if not (math.isfinite(friction) and friction >= 0):
        raise ValueError(f"friction = {friction}: must be a finite number >= 0")
    ts = default_timestep(sc) if timestep is None else float(timestep)
    if not (math.isfinite(ts) and 0 < ts <= 0.001):
        raise ValueError(f"timestep = {timestep}: must be in (0, 0.001] s")
    p = sc.plant
    scene = sc.scene
    m_c, m_w, i_c, i_w, i_m, d, L, R = (p[k] for k in ("m_c", "m_w", "i_c", "i_w", "i_m", "d", "l", "r"))
    x0, y0 = scene["start"]
    gx, gy = scene["goal"]
    tol = scene["goal_tolerance"]
    th0 = scene["start_heading"]
    rc = CASTER_RADIUS
    # The caster on the side of the centre of mass carries the static load; the other
    # one hangs CASTER_GAP above the ground and only stops the platform from tipping.
    gap_front = 0.0 if d > 0 else CASTER_GAP
    gap_rear = 0.0 if d < 0 else CASTER_GAP
    # Roll and pitch inertias of the platform are not in the planar model (28); a
    # plate-like body of the same yaw inertia is used.
    obstacles, assets = _obstacle_geoms(scene)
    wheel = (
        '<inertial pos="0 0 0" mass="{m}" diaginertia="{im} {iw} {im}"/>\n'
        '        <geom name="tyre_{s}" type="sphere" size="{R}" condim="3" friction="{mu} 0 0" rgba="0.1 0.1 0.1 1"/>'
    )
    wr = wheel.format(m=_f(m_w), im=_f(i_m), iw=_f(i_w), s="r", R=_f(R), mu=_f(friction))
    wl = wheel.format(m=_f(m_w), im=_f(i_m), iw=_f(i_w), s="l", R=_f(R), mu=_f(friction))
    return f"""<mujoco model="asgism {sc.name}">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{_f(ts)}" gravity="0 0 -9.81" integrator="implicitfast" cone="elliptic" impratio="10"/>
  <default>
    <geom solref="0.004 1" solimp="0.95 0.99 0.001"/>
  </default>
  <asset>
    {assets}
  </asset>
  <worldbody>
    <geom name="ground" type="plane" size="0 0 0.05" condim="3" friction="{_f(friction)} 0 0" rgba="0.8 0.8 0.8 1"/>
    <geom name="goal" type="cylinder" size="{_f(tol)} 0.001" pos="{_f(gx)} {_f(gy)} 0.001" contype="0" conaffinity="0" group="1" rgba="0.2 0.7 0.3 0.5"/>
    {obstacles}
    <body name="chassis" pos="{_f(x0)} {_f(y0)} {_f(R)}" euler="0 0 {_f(th0)}">
      <freejoint name="root"/>
      <inertial pos="{_f(d)} 0 0" mass="{_f(m_c)}" diaginertia="{_f(i_c / 2)} {_f(i_c / 2)} {_f(i_c)}"/>
      <geom name="deck" type="box" size="0.22 {_f(0.8 * L)} 0.02" pos="0 0 0.03" contype="0" conaffinity="0" group="1" rgba="0.2 0.4 0.8 1"/>
      <geom name="caster_front" type="sphere" size="{_f(rc)}" pos="{CASTER_OFFSET} 0 {_f(rc - R + gap_front)}" condim="1" priority="1" friction="0 0 0" rgba="0.5 0.5 0.5 1"/>
      <geom name="caster_rear" type="sphere" size="{_f(rc)}" pos="{-CASTER_OFFSET} 0 {_f(rc - R + gap_rear)}" condim="1" priority="1" friction="0 0 0" rgba="0.5 0.5 0.5 1"/>
      <body name="wheel_r" pos="0 {_f(-L)} 0">
        <joint name="phi_r" type="hinge" axis="0 1 0"/>
        {wr}
      </body>
      <body name="wheel_l" pos="0 {_f(L)} 0">
        <joint name="phi_l" type="hinge" axis="0 1 0"/>
        {wl}
      </body>
    </body>
  </worldbody>
</mujoco>
"""


class MujocoPlant:
    """The vehicle of :func:`mjcf` in MuJoCo, with the scenario's disturbance.

    :meth:`measure` gives the true ``(q, dphi)`` of the MuJoCo vehicle; :meth:`step`
    advances one physics step with a held wheel torque, applying ``F̄`` and sampling
    the contact metrics. The scenario's sensor (``[sensors.encoder]``,
    ``[sensors.estimator]``, ``[sensors.noise]``) is not part of the plant: a
    controller reads it through :class:`asgism.Sensor`, as :func:`cosimulate` does. A
    scenario with a plant effect table (``[plant.hysteresis]``, ``[plant.friction]``,
    ``[plant.actuator]``) is refused with a ValueError naming them: this vehicle does
    not model them (MuJoCo's own contact friction is the ``friction`` argument).
    """

    def __init__(
        self,
        scenario: Union[Scenario, str, None] = None,
        friction: float = 1.0,
        timestep: Optional[float] = None,
        settle: float = 0.3,
    ) -> None:
        self.scenario = _scenario(scenario)
        tables = [k for k, v in self.scenario.effects.items()
                  if v is not None and k != "encoder"]
        if tables:
            names = ", ".join(f"[plant.{k}]" for k in tables)
            raise ValueError(
                f"MujocoPlant: scenario {self.scenario.name!r} has {names}; the MuJoCo "
                "vehicle does not model these effects (use asgism.Plant, or remove them)")
        self.xml = mjcf(self.scenario, friction, timestep)
        self.friction = float(friction)
        self.model = _mj.MjModel.from_xml_string(self.xml)
        self.data = _mj.MjData(self.model)
        self.timestep = float(self.model.opt.timestep)
        m = self.model
        self._chassis = m.body("chassis").id
        self._wheels = (m.body("wheel_r").id, m.body("wheel_l").id)
        self._tyres = (m.geom("tyre_r").id, m.geom("tyre_l").id)
        self._qadr = (m.joint("phi_r").qposadr[0], m.joint("phi_l").qposadr[0])
        self._vadr = (m.joint("phi_r").dofadr[0], m.joint("phi_l").dofadr[0])
        # The Rust plant only computes the disturbance F̄(t, q, q̇) here.
        self._rust = Plant(self.scenario)._p
        self._settle = settle
        self._v6 = np.zeros(6)
        self.reset()

    # -- state -------------------------------------------------------------------
    def reset(self) -> None:
        """Places the vehicle at the start pose, lets it settle on its contacts with
        zero torque (``settle`` s), then sets the wheel angles and all velocities to
        zero, ``t = 0``, and measures the static normal forces of the tyres."""
        m, d = self.model, self.data
        _mj.mj_resetData(m, d)
        for _ in range(int(round(self._settle / self.timestep))):
            _mj.mj_step(m, d)
        sc = self.scenario.scene
        d.qpos[0], d.qpos[1] = sc["start"]
        for a in self._qadr:
            d.qpos[a] = 0.0
        d.qvel[:] = 0.0
        d.qacc_warmstart[:] = 0.0
        _mj.mj_forward(m, d)
        self.static_normal = [self._normal(g) for g in self._tyres]
        w, x, y, z = d.qpos[3:7]
        self._theta_raw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
        th0 = float(self.scenario.scene["start_heading"])
        self._theta = th0 + (self._theta_raw - th0 + math.pi) % (2 * math.pi) - math.pi
        self.k = 0
        self.t = 0.0
        self._reset_contact()

    def _normal(self, geom: int) -> float:
        """Normal force (N) on a geom, summed over its contacts."""
        f = self._v6
        total = 0.0
        d = self.data
        for i in range(d.ncon):
            c = d.contact[i]
            if c.geom1 == geom or c.geom2 == geom:
                _mj.mj_contactForce(self.model, d, i, f)
                total += float(f[0])
        return total

    def _heading(self) -> float:
        """θ, unwrapped continuously from the platform's yaw (its quaternion)."""
        w, x, y, z = self.data.qpos[3:7]
        raw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
        delta = (raw - self._theta_raw + math.pi) % (2 * math.pi) - math.pi
        self._theta_raw = raw
        self._theta += delta
        return self._theta

    def measure(self) -> Tuple[list, list]:
        """The true ``q = (x_a, y_a, θ, φ_R, φ_L)`` and ``φ̇ = (φ̇_R, φ̇_L)`` (from the
        joint positions and velocities: the platform's free joint sits at the axle
        midpoint A); :class:`asgism.Sensor` turns them into what the controller reads."""
        qp, qv = self.data.qpos, self.data.qvel
        q = [float(qp[0]), float(qp[1]), self._theta, float(qp[self._qadr[0]]), float(qp[self._qadr[1]])]
        return q, [float(qv[self._vadr[0]]), float(qv[self._vadr[1]])]

    def qdot(self) -> list:
        """The true generalised velocity ``q̇ = (ẋ_a, ẏ_a, θ̇, φ̇_R, φ̇_L)``."""
        qp, qv = self.data.qpos, self.data.qvel
        w, x, y, z = qp[3:7]
        # θ̇: the world z component of the body-frame angular velocity qvel[3:6].
        wz = 2 * (x * z - w * y) * qv[3] + 2 * (y * z + w * x) * qv[4] + (1 - 2 * (x * x + y * y)) * qv[5]
        return [float(qv[0]), float(qv[1]), float(wz), float(qv[self._vadr[0]]), float(qv[self._vadr[1]])]

    # -- contact metrics ---------------------------------------------------------
    def _reset_contact(self) -> None:
        self._n = 0
        self._unloaded = 0
        self._sliding = 0
        self._max_lat = 0.0
        self._max_slip = 0.0
        self._lat_dist = [0.0, 0.0]
        self._min_ratio = math.inf

    def _slip(self) -> Tuple[list, list, list]:
        """Per tyre: in contact, slip speed, lateral slip speed (at the current
        positions and velocities). Plain floats: this runs at every physics step."""
        m, d = self.model, self.data
        inc, slip, lat = [False, False], [0.0, 0.0], [0.0, 0.0]
        v = self._v6
        for i in range(d.ncon):
            c = d.contact[i]
            for k, g in enumerate(self._tyres):
                if c.geom1 != g and c.geom2 != g:
                    continue
                b = self._wheels[k]
                _mj.mj_objectVelocity(m, d, _mj.mjtObj.mjOBJ_BODY, b, v, 0)
                wx, wy, wz, vx, vy, vz = v.tolist()
                px, py, pz = (c.pos - d.xpos[b]).tolist()
                # Velocity of the tyre's material point at the contact: v + ω × r.
                ux, uy, uz = vx + wy * pz - wz * py, vy + wz * px - wx * pz, vz + wx * py - wy * px
                nx, ny, nz = c.frame[:3].tolist()
                un = ux * nx + uy * ny + uz * nz
                tx, ty, tz = ux - un * nx, uy - un * ny, uz - un * nz
                # The wheel's axle (its body y axis), in the tangent plane.
                xm = d.xmat[b]
                ax, ay, az = float(xm[1]), float(xm[4]), float(xm[7])
                an = ax * nx + ay * ny + az * nz
                ax, ay, az = ax - an * nx, ay - an * ny, az - an * nz
                na = math.sqrt(ax * ax + ay * ay + az * az)
                inc[k] = True
                slip[k] = max(slip[k], math.sqrt(tx * tx + ty * ty + tz * tz))
                if na > 0:
                    lat[k] = max(lat[k], abs(tx * ax + ty * ay + tz * az) / na)
        return inc, slip, lat

    def contact_metrics(self) -> Dict[str, Any]:
        """The contact metrics sampled so far (see the module docs)."""
        n = max(self._n, 1)
        return {
            "unloaded_share": float(self._unloaded) / n,
            "sliding_share": self._sliding / n,
            "max_lateral_slip": self._max_lat,
            "max_slip_speed": self._max_slip,
            "lateral_slip_distance": max(self._lat_dist),
            "min_normal_ratio": float(self._min_ratio) if self._n else math.nan,
            "static_normal_force": list(self.static_normal),
            "timestep": self.timestep,
            "friction": self.friction,
            "steps": self._n,
        }

    # -- stepping ----------------------------------------------------------------
    def step(self, tau) -> None:
        """One physics step of :attr:`timestep` with the wheel torques ``tau`` (N m)
        held and the disturbance ``F̄`` at the current state; samples the contacts."""
        m, d = self.model, self.data
        _mj.mj_step1(m, d)
        q, dphi = self.measure()
        f = self._rust.disturbance_force(self.t, q, dphi, self.qdot())
        inc, slip, lat = self._slip()
        for k in range(2):
            d.qfrc_applied[self._vadr[k]] = float(tau[k]) + f[k]
        _mj.mj_step2(m, d)
        # Normal forces of this step's contacts (solved in mj_step2).
        n_r, n_l = self._normal(self._tyres[0]), self._normal(self._tyres[1])
        r_r, r_l = n_r / self.static_normal[0], n_l / self.static_normal[1]
        self._n += 1
        self._unloaded += r_r < UNLOADED_FRACTION or r_l < UNLOADED_FRACTION
        self._sliding += (inc[0] and slip[0] > SLIDING_SPEED) or (inc[1] and slip[1] > SLIDING_SPEED)
        self._max_lat = max(self._max_lat, lat[0], lat[1])
        self._max_slip = max(self._max_slip, slip[0], slip[1])
        self._lat_dist[0] += lat[0] * self.timestep
        self._lat_dist[1] += lat[1] * self.timestep
        self._min_ratio = min(self._min_ratio, r_r, r_l)
        self.k += 1
        self.t = self.k * self.timestep
        self._heading()
        if not np.all(np.isfinite(d.qpos)):
            self._theta = math.nan

    def unstable(self) -> bool:
        """Whether MuJoCo flagged an instability (bad accelerations)."""
        return int(self.data.warning[_mj.mjtWarning.mjWARN_BADQACC].number) > 0


_FAILURES = {"singular": "singular", "infeasible": "infeasible", "no_path": "no_path"}


def cosimulate(
    scenario: Union[Scenario, str, None] = None,
    controller: Optional[str] = None,
    duration: Optional[float] = None,
    friction: float = 1.0,
    timestep: Optional[float] = None,
) -> Run:
    """Runs the scenario's controller (or ``controller``, one of
    :data:`asgism.CONTROLLERS`) on the MuJoCo vehicle for ``duration`` s (default:
    the scenario's). The controller reads the vehicle through the scenario's
    measurement chain (:class:`asgism.Sensor`: with ``[sensors.encoder]`` MuJoCo's
    wheel joint angles quantised to the counts, the dead-reckoned pose and the
    estimator's wheel rates; ``[sensors.noise]``), exactly as in ``asgism run``; the
    metrics see the true state. Returns a :class:`asgism.Run` with ``plant =
    "mujoco"``, the Rust summary of the recorded steps and :attr:`Run.contact`."""
    sc = _scenario(scenario)
    if controller is not None:
        sc = sc.with_controller(controller)
    if duration is not None:
        sc = sc.with_overrides({"simulation.duration": float(duration)})
    start = time.perf_counter()
    sim = sc.sim
    plant = MujocoPlant(sc, friction, timestep)
    ts = plant.timestep
    ratio = sim["dt"] / ts
    sub = int(round(ratio))
    if abs(ratio - sub) > 1e-9:
        raise ValueError(f"timestep = {ts}: must divide simulation.dt = {sim['dt']}")
    every = sim["steps_per_control"] * sub
    n = int(round(sim["duration"] / ts))
    ctl = _native.Controller(sc._s, None)
    monitor = _native.Monitor(sc._s, sim["record_every"] * sub)
    limit = sim["torque_limit"]
    bound = sim["divergence_bound"]
    sensor = _native.Sensor(sc._s)
    q, dphi = plant.measure()
    sensor.reset(q, dphi)
    ctl.reset(0.0, *sensor.measure(0.0, q, dphi))
    tau = (0.0, 0.0)
    status, t_end = "completed", None
    k = 0
    for k in range(n):
        t = k * ts
        q, dphi = plant.measure()
        update = k % every == 0
        if update:
            try:
                u = ctl.update(t, *sensor.measure(t, q, dphi))
            except _native.ControlError as e:
                monitor.observe(t, 0.0, q, dphi, list(tau), False, ctl)
                status, t_end = _FAILURES.get(e.kind, "control_failed"), t
                break
            tau = (u if limit is None else tuple(min(max(v, -limit), limit) for v in u))
            sensor.command(list(tau))
        if monitor.observe(t, ts, q, dphi, list(tau), update, ctl):
            status, t_end = "stopped", t
            break
        plant.step(tau)
        q, dphi = plant.measure()
        t1 = (k + 1) * ts
        if not all(math.isfinite(v) for v in (*q, *dphi)) or plant.unstable():
            status, t_end = "non_finite", t1
            break
        if any(abs(v) > bound for v in (*q, *dphi)):
            monitor.observe(t1, 0.0, q, dphi, list(tau), False, ctl)
            status, t_end = "diverged", t1
            break
    else:
        q, dphi = plant.measure()
        monitor.observe(n * ts, 0.0, q, dphi, list(tau), False, ctl)
    raw = monitor.finish(status, t_end)
    return _make_run(raw, plant="mujoco", contact=plant.contact_metrics(),
                     wall_time=time.perf_counter() - start)

#!/usr/bin/env python3
"""Reference implementation of asgism's closed loop in plain Python + NumPy.

Written the way a control engineer typically writes this today: one function per
block, small NumPy arrays, `@` for matrix products, `np.linalg.solve` for the 2x2
systems, a Python loop over the time steps. It is *not* vectorised cleverness: the
point is to benchmark against the usual way, and to check the Rust implementation
against an independent one.

What it implements (same equations as the Rust crates, same order of operations where
that is natural):

* the vehicle's reduced dynamics (28):   D phi_dd + Vbar(phi_d) phi_d = tau + Fbar,
  with q_dot = S(q) phi_d, D and Vbar in closed form (crates/asgism-core/src/vehicle.rs);
* the paper's viscous disturbance Fbar = -gain * Theta q_dot (disturbance.rs);
* the penalty cost (33) and its subgradient (cost.rs, obstacle.rs): ellipses, circles
  and polygons (kappa = sum [g_i]_+^2);
* the ASG-ISM law (36), (43)-(45) as implemented in control/asg_ism.rs (the 2x2
  push-through form), on the full-state or the look-ahead output (output.rs);
* fixed-step RK4 with the torque held over each step (zero-order hold), recording
  every `record_period` (simulation.rs, integrate.rs, record.rs).

Usage:  asgism_ref.py SCENARIO.toml OUT.csv [--duration SECONDS]

SCENARIO.toml is the effective scenario that `asgism run` writes next to its results
(every field spelled out). OUT.csv has the columns
t,x,y,theta,phi_r,phi_l,dphi_r,dphi_l,tau_r,tau_l,cost,lyapunov,s_1..s_n,out_x,out_y
like trajectory.csv. The wall time of the simulation loop is printed on stderr as
`loop_seconds=...`.
"""

import argparse
import sys
import time
import tomllib

import numpy as np


# ---------------------------------------------------------------- vehicle model ----

class Vehicle:
    """Differential-drive parameters (SI) and the reduced dynamics (28)."""

    def __init__(self, p):
        self.m_c, self.m_w = p["m_c"], p["m_w"]
        self.i_c, self.i_w, self.i_m = p["i_c"], p["i_w"], p["i_m"]
        self.d, self.l, self.r = p["d"], p["l"], p["r"]

    def total_mass(self):
        return self.m_c + 2.0 * self.m_w

    def total_inertia(self):
        return self.i_c + self.m_c * self.d * self.d + 2.0 * self.m_w * self.l * self.l + 2.0 * self.i_m

    def body_rates(self, dphi):
        v = 0.5 * self.r * (dphi[0] + dphi[1])
        w = 0.5 * self.r / self.l * (dphi[0] - dphi[1])
        return v, w

    def S(self, q):
        s, c = np.sin(q[2]), np.cos(q[2])
        h = 0.5 * self.r
        w = h / self.l
        return np.array([[h * c, h * c],
                         [h * s, h * s],
                         [w, -w],
                         [1.0, 0.0],
                         [0.0, 1.0]])

    def S_dot(self, q, dphi):
        s, c = np.sin(q[2]), np.cos(q[2])
        _, w = self.body_rates(dphi)
        h = 0.5 * self.r
        m = np.zeros((5, 2))
        m[0, 0] = -h * s * w
        m[0, 1] = -h * s * w
        m[1, 0] = h * c * w
        m[1, 1] = h * c * w
        return m

    def D(self):
        r2 = self.r * self.r
        a = self.total_mass() * r2 / 4.0
        b = self.total_inertia() * r2 / (4.0 * self.l * self.l)
        return np.array([[a + b + self.i_w, a - b],
                         [a - b, a + b + self.i_w]])

    def V_bar(self, dphi):
        _, w = self.body_rates(dphi)
        k = self.r * self.r * self.m_c * self.d * w / (2.0 * self.l)
        return np.array([[0.0, k], [-k, 0.0]])


def plant_derivative(veh, dist, t, x, tau):
    """x = (q, phi_dot) -> (q_dot, phi_ddot) with the disturbance acting."""
    q, dphi = x[:5], x[5:]
    qd = veh.S(q) @ dphi
    fbar = dist(t, q, qd)
    rhs = tau + fbar - veh.V_bar(dphi) @ dphi
    acc = np.linalg.solve(veh.D(), rhs)
    return np.concatenate([qd, acc])


def rk4_step(f, t, x, h):
    k1 = f(t, x)
    k2 = f(t + 0.5 * h, x + 0.5 * h * k1)
    k3 = f(t + 0.5 * h, x + 0.5 * h * k2)
    k4 = f(t + h, x + h * k3)
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


# ------------------------------------------------------------- cost and subgradient ----

def obstacle_level_and_gradient(ob, p):
    """Penalty level h(p) >= 0 and its gradient (zero where h = 0)."""
    kind = ob["kind"]
    if kind == "ellipse":
        e = p - ob["center"]
        ae = ob["a"] @ e
        g = e @ ae - 1.0 + ob["chi"]
        if g > 0.0:
            return g, 2.0 * ae
        return 0.0, np.zeros(2)
    if kind == "circle":
        e = p - ob["center"]
        inv = 1.0 / (ob["radius"] * ob["radius"])
        g = (e @ e) * inv - 1.0 + ob["chi"]
        if g > 0.0:
            return g, 2.0 * inv * e
        return 0.0, np.zeros(2)
    # polygon: kappa = sum [g_i]_+^2, g_i = n_i . p - b_i + chi
    kappa = 0.0
    grad = np.zeros(2)
    for n, b in zip(ob["normals"], ob["offsets"]):
        gi = n @ p - b + ob["chi"]
        if gi > 0.0:
            kappa += gi * gi
            grad += 2.0 * gi * n
    return kappa, grad


def cost_and_subgradient(weights, goal, obstacles, delta):
    """F(delta) of (33) and one subgradient a(delta) (sign 0 = 0)."""
    f = np.sum(weights * np.abs(delta))
    a = weights * np.sign(delta)
    p = delta[:2] + goal
    for ob in obstacles:
        h, dh = obstacle_level_and_gradient(ob, p)
        den = h + ob["eps"]
        v = ob["mu"] / den
        f += v
        a[:2] += -(v / den) * dh
    return f, a


# ----------------------------------------------------------------- sliding outputs ----

class FullState:
    n = 5

    def value(self, veh, q):
        return q.copy()

    def jacobian(self, veh, q):
        return veh.S(q)

    def drift(self, veh, q, dphi):
        return veh.S_dot(q, dphi) @ dphi


class LookAhead:
    n = 2

    def __init__(self, ell):
        self.ell = ell

    def value(self, veh, q):
        return np.array([q[0] + self.ell * np.cos(q[2]), q[1] + self.ell * np.sin(q[2])])

    def jacobian(self, veh, q):
        s, c = np.sin(q[2]), np.cos(q[2])
        rot = np.array([[c, -self.ell * s], [s, self.ell * c]])
        h = 0.5 * veh.r
        w = h / veh.l
        return rot @ np.array([[h, h], [w, -w]])

    def drift(self, veh, q, dphi):
        s, c = np.sin(q[2]), np.cos(q[2])
        v, w = veh.body_rates(dphi)
        return np.array([-v * w * s - self.ell * w * w * c, v * w * c - self.ell * w * w * s])


# ------------------------------------------------------------------ the ASG-ISM law ----

class AsgIsm:
    """The law (36), (43)-(45) in the 2x2 form of control/asg_ism.rs."""

    def __init__(self, ctrl, veh, output, weights, goal, obstacles, target):
        self.theta, self.rho, self.rho0, self.f_plus = ctrl["theta"], ctrl["rho"], ctrl["rho0"], ctrl["f_plus"]
        self.switching, self.width = ctrl["switching"], ctrl["boundary_layer"]
        self.veh, self.out = veh, output
        self.weights, self.goal, self.obstacles, self.target = weights, goal, obstacles, target

    def reset(self, t0, q, dphi):
        delta = self.out.value(self.veh, q) - self.target
        ddelta = self.out.jacobian(self.veh, q) @ dphi
        self.eta = -(t0 + self.theta) * ddelta - delta          # eq. (45): s_t0 = 0
        self.integral = np.zeros(self.out.n)
        self.last = None

    def update(self, t, q, dphi):
        veh = self.veh
        J = self.out.jacobian(veh, q)
        delta = self.out.value(veh, q) - self.target
        ddelta = J @ dphi
        f, a = cost_and_subgradient(self.weights, self.goal, self.obstacles, delta)

        if self.last is not None:                              # left rectangle rule
            tp, ap = self.last
            self.integral = self.integral + ap * (t - tp)
        self.last = (t, a)

        mu = t + self.theta
        g_tilde = self.integral / mu
        s = ddelta + (delta + self.eta) / mu + g_tilde        # eq. (36)

        D = veh.D()
        dinv_vb = np.linalg.solve(D, veh.V_bar(dphi) @ dphi)
        p = self.out.drift(veh, q, dphi) - J @ dinv_vb + (ddelta - (delta + self.eta) / mu - g_tilde + a) / mu

        G = J.T @ J                                            # ||J D^-1 J^T|| = lambda_max(G D^-1)
        GD = G @ np.linalg.inv(D)
        tr, det = np.trace(GD), np.linalg.det(GD)
        norm = 0.5 * tr + np.sqrt(max(0.25 * tr * tr - det, 0.0))
        k = norm * self.f_plus + self.rho0

        if self.switching == "sign":
            sw = np.sign(s)
        else:
            sw = np.clip(s / self.width, -1.0, 1.0)

        I2 = np.eye(2)
        w1 = np.linalg.solve(G + self.rho * I2, J.T @ sw)
        w2 = np.linalg.solve(G + 2.0 * self.rho * I2, J.T @ p)
        tau = D @ (-k * w1 - w2)
        return tau, f, s


# -------------------------------------------------------------------- the scenario ----

def load(path):
    with open(path, "rb") as fh:
        sc = tomllib.load(fh)
    veh_p = dict(sc["vehicle"])
    plant_p = dict(veh_p)
    plant_p.update({k: v for k, v in sc.get("plant", {}).items()})
    cost = sc["cost"]
    obstacles = []
    for o in sc["obstacles"]:
        ob = {"kind": o["kind"], "mu": o.get("mu", cost["mu"]), "eps": o.get("eps", cost["eps"]),
              "chi": o.get("chi", cost["chi"])}
        if o["kind"] == "ellipse":
            ob["center"], ob["a"] = np.array(o["center"], float), np.array(o["a"], float)
        elif o["kind"] == "circle":
            ob["center"], ob["radius"] = np.array(o["center"], float), float(o["radius"])
        else:
            hp = np.array(o["half_planes"], float)
            ob["normals"], ob["offsets"] = list(hp[:, :2]), list(hp[:, 2])
        obstacles.append(ob)
    ctrl = dict(sc["controller"])
    if ctrl.get("rho") is None:
        ctrl["rho"] = 0.01 if ctrl["output"] == "full-state" else 0.0
    return sc, Vehicle(veh_p), Vehicle(plant_p), obstacles, ctrl


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario")
    ap.add_argument("out")
    ap.add_argument("--duration", type=float, default=None, help="override simulation.duration (s)")
    args = ap.parse_args()

    sc, nominal, plant, obstacles, ctrl = load(args.scenario)
    dist_cfg = sc["disturbance"]
    if dist_cfg["kind"] == "viscous":
        theta_m = np.array(dist_cfg["theta"], float)
        gain = dist_cfg["gain"]
        dist = lambda t, q, qd: -gain * (theta_m @ qd)  # noqa: E731
    elif dist_cfg["kind"] == "none":
        dist = lambda t, q, qd: np.zeros(2)  # noqa: E731
    else:
        sys.exit(f"disturbance kind {dist_cfg['kind']!r} not implemented in the reference")

    goal = np.array([sc["goal"]["x"], sc["goal"]["y"]])
    if ctrl["output"] == "full-state":
        output = FullState()
        weights = np.array(sc["cost"]["weights"], float)
        target = np.array([goal[0], goal[1], sc["goal"]["heading"], 0.0, 0.0])
        ell = 0.0
    else:
        output = LookAhead(ctrl["lookahead"])
        weights = np.array(sc["cost"]["weights"][:2], float)
        target = goal.copy()
        ell = ctrl["lookahead"]
    law = AsgIsm(ctrl, nominal, output, weights, goal, obstacles, target)

    sim = sc["simulation"]
    dt = sim["dt"]
    duration = args.duration if args.duration is not None else sim["duration"]
    n_steps = int(round(duration / dt))
    every = int(round(sim["control_period"] / dt))
    rec_every = int(round(sim["record_period"] / dt))
    limit = sim["torque_limit"]

    x = np.array([sc["start"]["x"], sc["start"]["y"], sc["start"]["heading"], 0.0, 0.0, 0.0, 0.0])
    f = lambda t, x_: plant_derivative(plant, dist, t, x_, tau)  # noqa: E731  (tau held)

    rows = []

    def record(t, x, tau, cost, s):
        out = [x[0] + ell * np.cos(x[2]), x[1] + ell * np.sin(x[2])]
        rows.append([t, *x, *tau, cost, 0.5 * float(s @ s), *s, *out])

    start = time.perf_counter()
    law.reset(0.0, x[:5], x[5:])
    tau, cost, s = np.zeros(2), 0.0, np.zeros(output.n)
    status = "completed"
    for i in range(n_steps):
        t = i * dt
        if i % every == 0:
            tau, cost, s = law.update(t, x[:5], x[5:])
            if limit > 0.0:
                tau = np.clip(tau, -limit, limit)
        if i % rec_every == 0:
            record(t, x, tau, cost, s)
        x = rk4_step(f, t, x, dt)
        if not np.all(np.isfinite(x)):
            status = "non_finite"
            break
    record(n_steps * dt, x, tau, cost, s)
    loop = time.perf_counter() - start

    header = "t,x,y,theta,phi_r,phi_l,dphi_r,dphi_l,tau_r,tau_l,cost,lyapunov," + \
        ",".join(f"s_{i + 1}" for i in range(output.n)) + ",out_x,out_y"
    np.savetxt(args.out, np.array(rows), delimiter=",", header=header, comments="", fmt="%.17g")
    print(f"status={status} steps={n_steps} loop_seconds={loop:.3f}", file=sys.stderr)


if __name__ == "__main__":
    main()

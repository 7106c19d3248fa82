"""An independent robot on Eclipse Cyclone DDS for ``asgism ros2 control``.

    .venv/bin/python deploy/ros2/robot.py lockstep --asgism target/release/asgism [--duration 30]
    .venv/bin/python deploy/ros2/robot.py faults --asgism target/release/asgism

Both start the controller node (``asgism ros2 control``) as a child process on a DDS
domain of their own, talk to it over Cyclone DDS (PyPI ``cyclonedds``: topics
``rt/<name>``, types ``pkg::msg::dds_::Type_``), stop it, and exit 0 when every check
passed, 1 when one failed (the checks are printed), 2 on bad arguments.

``lockstep``: the robot is the asgism Python ``Plant`` of the paper scene (with
asg-ism-safe, or ``--set`` overrides); it publishes ``/joint_states``, ``/odom`` and
``/clock`` at sim time ``i·dt``, waits for the command answering that stamp
(republishing the measurement after ``--retransmit`` s), holds it over one control
period, and records the run with the Rust ``Monitor``. Checks: the trajectory equals
``asgism.run``'s (``asgism run``'s) to 1e-9 m at every recorded row, the goal is
reached, 0 collisions.

``faults``: the controller free-running at its control period; the robot publishes
good measurements, then none (stale), then malformed ones (wrong joint names, NaN,
wrong array length), then a goal inside an obstacle. Checks: no command is ever
non-finite; each fault gives zero effort and its state on ``/asgism/status``; the
rejected goal is on the status.
"""

import argparse
import math
import os
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import msgs  # noqa: E402

from cyclonedds.core import Policy, Qos, ReadCondition, SampleState, ViewState, InstanceState  # noqa: E402
from cyclonedds.core import WaitSet  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402

import asgism  # noqa: E402
from asgism import _native  # noqa: E402

SENSOR = Qos(Policy.Reliability.BestEffort, Policy.Durability.Volatile, Policy.History.KeepLast(10))
RELIABLE = Qos(Policy.Reliability.Reliable(duration(milliseconds=100)), Policy.Durability.Volatile,
               Policy.History.KeepLast(10))
JOINTS = ["wheel_right_joint", "wheel_left_joint"]


class Bus:
    """The robot's DDS entities."""

    def __init__(self, domain: int, controller: str = "effort_controller"):
        self.dp = DomainParticipant(domain)
        t = lambda name, ty: Topic(self.dp, "rt/" + name, ty)  # noqa: E731
        self.joints = DataWriter(self.dp, t("joint_states", msgs.JointState), qos=SENSOR)
        self.odom = DataWriter(self.dp, t("odom", msgs.Odometry), qos=SENSOR)
        self.clock = DataWriter(self.dp, t("clock", msgs.Clock), qos=SENSOR)
        self.goal = DataWriter(self.dp, t("goal_pose", msgs.PoseStamped), qos=RELIABLE)
        self.cmd = DataReader(self.dp, t(controller + "/commands", msgs.Float64MultiArray), qos=RELIABLE)
        self.status = DataReader(self.dp, t("asgism/status", msgs.DiagnosticArray), qos=RELIABLE)
        self.ws = WaitSet(self.dp)
        self.ws.attach(ReadCondition(self.cmd, SampleState.Any | ViewState.Any | InstanceState.Any))

    def publish(self, q, dphi, stamp_ns: int, names=JOINTS, position=None, velocity=None):
        st = msgs.stamp_of(stamp_ns)
        self.clock.write(msgs.Clock(clock=st))
        o = msgs.Odometry(header=msgs.Header(stamp=st, frame_id="odom"), child_frame_id="base_link")
        o.pose.pose.position = msgs.Point(x=float(q[0]), y=float(q[1]), z=0.0)
        o.pose.pose.orientation = msgs.Quaternion(x=0.0, y=0.0, z=math.sin(0.5 * q[2]), w=math.cos(0.5 * q[2]))
        self.odom.write(o)
        self.joints.write(msgs.JointState(
            header=msgs.Header(stamp=st, frame_id=""), name=list(names),
            position=[float(q[3]), float(q[4])] if position is None else position,
            velocity=[float(dphi[0]), float(dphi[1])] if velocity is None else velocity,
            effort=[]))

    def commands(self, wait: float = 0.0):
        if wait > 0:
            self.ws.wait(duration(microseconds=int(wait * 1e6)))
        return [s for s in self.cmd.take(N=1000) if isinstance(s, msgs.Float64MultiArray)]

    def statuses(self):
        return [s.status[0] for s in self.status.take(N=1000)
                if isinstance(s, msgs.DiagnosticArray) and s.status]


def start_controller(args, extra):
    cmd = [args.asgism, "ros2", "control", "--domain-id", str(args.domain)]
    for s in args.set:
        cmd += ["--set", s]
    cmd += extra
    print("robot: starting", " ".join(cmd), flush=True)
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def stop(proc):
    if proc.poll() is None:
        proc.terminate()
    try:
        out, err = proc.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
    return out, err


def scenario(args):
    ov = {}
    for s in args.set:
        k, _, v = s.partition("=")
        ov[k] = v
    return asgism.load_scenario(None, ov)


def lockstep(args) -> bool:
    sc = scenario(args)
    sim = sc.sim
    dt = sim["dt"]
    every = int(round(sim["control_period"] / dt))
    n = int(round(args.duration / dt))
    sc = sc.with_overrides({"simulation.duration": args.duration})
    plant = asgism.Plant(sc)
    monitor = _native.Monitor(sc._s, sim["record_every"])
    bus = Bus(args.domain)
    proc = start_controller(args, ["--lock-step", "--idle-exit", "5",
                                   "--set", f"simulation.duration={args.duration}"])
    retransmits = 0
    tau = [0.0, 0.0]
    ok = True
    started = time.monotonic()
    try:
        i = 0
        while i < n:
            qm, dm = plant.measure()
            stamp = int(round(i * dt * 1e9))
            bus.publish(qm, dm, stamp)
            sent = time.monotonic()
            cmd = None
            while cmd is None:
                for c in bus.commands(wait=0.005):
                    if msgs.command_stamp(c) == stamp:
                        cmd = c
                if cmd is None and time.monotonic() - sent > args.retransmit:
                    if proc.poll() is not None or time.monotonic() - started > args.timeout:
                        print(f"robot: FAIL no command for t = {i * dt} s (controller exit {proc.poll()})")
                        return False
                    retransmits += 1
                    bus.publish(qm, dm, stamp)
                    sent = time.monotonic()
            if not all(math.isfinite(v) for v in cmd.data) or len(cmd.data) != 2:
                print(f"robot: FAIL command {cmd.data} at t = {i * dt}")
                return False
            tau = list(cmd.data)
            lim = plant.torque_limit
            if lim is not None:
                tau = [min(max(v, -lim), lim) for v in tau]
            for k in range(every):
                if i >= n:
                    break
                monitor.observe(i * dt, dt, plant.q, plant.dphi, tau, k == 0)
                plant.step(tau, dt)
                i += 1
        monitor.observe(n * dt, 0.0, plant.q, plant.dphi, tau, False)
    finally:
        out, err = stop(proc)
        sys.stderr.write(err[-2000:])
    got = asgism._make_run(monitor.finish("completed", None))
    ref = asgism.run(sc)
    rows = min(len(got.trajectory["t"]), len(ref.trajectory["t"]))
    dx = np.hypot(got.trajectory["x"][:rows] - ref.trajectory["x"][:rows],
                  got.trajectory["y"][:rows] - ref.trajectory["y"][:rows])
    worst = float(dx.max())
    wall = time.monotonic() - started
    print(f"robot: {n} steps, {n // every} control periods over DDS in {wall:.1f} s, "
          f"{retransmits} measurements republished")
    print(f"robot: largest distance to asgism run's trajectory {worst:.3e} m over {rows} rows "
          f"(asgism run: {len(ref.trajectory['t'])} rows)")
    s = got.summary
    print(f"robot: reached {s['reached']}, collisions {s['collisions']}, final distance "
          f"{s['final_distance']:.4f} m (asgism run: reached {ref.summary['reached']}, "
          f"final distance {ref.summary['final_distance']:.4f} m)")
    checks = [
        ("same rows as asgism run", rows == len(ref.trajectory["t"]) == len(got.trajectory["t"])),
        ("trajectory equals asgism run's to 1e-9 m", worst <= 1e-9),
        ("reached", bool(s["reached"])),
        ("0 collisions", s["collisions"] == 0),
    ]
    for name, c in checks:
        print(f"robot: {'ok  ' if c else 'FAIL'} {name}")
        ok &= c
    return ok


def faults(args) -> bool:
    sc = scenario(args)
    plant = asgism.Plant(sc)
    q, d = plant.measure()
    bus = Bus(args.domain)
    proc = start_controller(args, ["--stale-timeout", "0.1", "--status-period", "0.05",
                                   "--duration", "60"])
    checks = []
    bad = []  # every command ever received that is not finite

    def phase(seconds, send):
        """Runs `send(stamp_ns)` at 100 Hz for `seconds`; returns the commands and statuses."""
        cmds, stats = [], []
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if send is not None:
                send(time.time_ns())
            got = bus.commands(wait=0.01)
            cmds += got
            stats += bus.statuses()
        for c in cmds:
            if len(c.data) != 2 or not all(math.isfinite(v) for v in c.data):
                bad.append(c.data)
        return cmds, stats

    def tail(cmds, k=10):
        return [list(c.data) for c in cmds[-k:]]

    def last_state(stats):
        return msgs.status_values(stats[-1]).get("state") if stats else None

    good = lambda ns: bus.publish(q, d, ns)  # noqa: E731
    try:
        # Discovery: good measurements until the status says ok (at most 20 s).
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            _, stats = phase(0.2, good)
            if last_state(stats) == "ok":
                break
        cmds, stats = phase(0.5, good)
        checks.append(("good measurements: state ok, a nonzero effort",
                       last_state(stats) == "ok" and any(v != 0 for c in cmds for v in c.data)))
        cases = [
            ("stale (no measurement for 0.5 s)", "stale", None),
            ("wrong joint names", "malformed",
             lambda ns: bus.publish(q, d, ns, names=["left", "right"])),
            ("NaN velocity", "malformed",
             lambda ns: bus.publish(q, d, ns, velocity=[float("nan"), 0.0])),
            ("wrong array length", "malformed",
             lambda ns: bus.publish(q, d, ns, position=[0.0])),
        ]
        for name, state, send in cases:
            cmds, stats = phase(0.5, send)
            zero = len(cmds) >= 10 and all(v == 0.0 for c in cmds[-10:] for v in c.data)
            s = stats[-1] if stats else None
            print(f"robot: {name}: state {last_state(stats)!r}, level {s.level if s else None}, "
                  f"message {s.message if s else None!r}, last commands {tail(cmds, 2)}")
            checks.append((f"{name}: zero effort, state {state}", zero and last_state(stats) == state
                           and s.level >= 2))
            # Recover before the next case.
            _, stats = phase(0.3, good)
            checks.append((f"after {name}: ok again", last_state(stats) == "ok"))
        # A goal inside the first obstacle (the paper's ellipse centre).
        obst = sc.scene["obstacles"][0]
        cx, cy = obst["center"] if "center" in obst else obst["vertices"][0]
        bus.goal.write(msgs.PoseStamped(header=msgs.Header(frame_id="odom"),
                                        pose=msgs.Pose(position=msgs.Point(x=cx, y=cy, z=0.0))))
        cmds, stats = phase(0.5, good)
        vals = msgs.status_values(stats[-1]) if stats else {}
        print(f"robot: goal inside an obstacle: level {stats[-1].level if stats else None}, "
              f"message {stats[-1].message if stats else None!r}")
        checks.append(("goal inside an obstacle: rejected on the status (WARN), goal kept",
                       bool(stats) and stats[-1].level == 1 and "rejected" in vals.get("goal_note", "")
                       and [float(v) for v in vals.get("goal", "nan, nan").split(",")]
                       == [float(v) for v in sc.scene["goal"]]))
    finally:
        out, err = stop(proc)
    logs = [l for l in err.splitlines() if "zero effort" in l]
    print("robot: controller log lines on faults:\n  " + "\n  ".join(logs))
    checks.append(("a log line for each fault kind", all(any(k in l for l in logs)
                                                         for k in ("stale", "malformed"))))
    checks.append(("no command was ever non-finite", not bad))
    ok = True
    for name, c in checks:
        print(f"robot: {'ok  ' if c else 'FAIL'} {name}")
        ok &= c
    return ok


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mode", choices=["lockstep", "faults"])
    ap.add_argument("--asgism", required=True, help="path of the asgism binary")
    ap.add_argument("--domain", type=int, default=int(os.environ.get("ROS_DOMAIN_ID", "0") or 0))
    ap.add_argument("--duration", type=float, default=30.0, help="simulated seconds (lockstep)")
    ap.add_argument("--retransmit", type=float, default=0.2)
    ap.add_argument("--timeout", type=float, default=600.0, help="wall-clock bound (s)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = ap.parse_args()
    if not args.set:
        args.set = ["controller.kind=asg-ism-safe"]
    ok = lockstep(args) if args.mode == "lockstep" else faults(args)
    print(f"robot {args.mode}: {'passed' if ok else 'FAILED'}")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()

"""Co-simulation of asgism controllers on the MuJoCo vehicle against the Rust plant.

    .venv/bin/python python/examples/cosim.py [--duration 60] [--span 30]
        [--controllers asg-ism/look-ahead,asg-ism/full-state,...] [--scenario FILE]

For each controller: the run on the Rust plant (the reduced model (28)) and on MuJoCo
(asgism.mujoco.cosimulate), the verdicts of both, the largest distance between the two
paths of the axle midpoint over the first SPAN seconds and over the whole run, the
contact metrics and the wall-clock time of the co-simulation. Prints a Markdown table.
"""

import argparse
import time

import numpy as np

import asgism
import asgism.mujoco as am


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenario", default=None, help="scenario file (default: the paper's)")
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--span", type=float, default=30.0)
    ap.add_argument("--controllers", default="asg-ism/look-ahead,asg-ism/full-state")
    ap.add_argument("--friction", type=float, default=1.0)
    a = ap.parse_args()
    sc = asgism.load_scenario(a.scenario, {"simulation.duration": a.duration})
    fp = asgism._footprint(sc, None)
    sc = sc.with_overrides({"simulation.footprint_radius": fp})
    print(f"scenario {sc.name}, {a.duration} s, footprint {fp} m, friction {a.friction}")
    print()
    print("| controller | plant | status | reached | final distance (m) | min clearance (m) | collisions "
          f"| path diff ≤ {a.span:g} s (m) | path diff all (m) | unloaded < 20 % | sliding > 1 cm/s "
          "| max lateral slip (m/s) | wall time (s) |")
    print("|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name in a.controllers.split(","):
        t0 = time.perf_counter()
        r = asgism.run(sc, name)
        t_r = time.perf_counter() - t0
        m = am.cosimulate(sc, name, friction=a.friction)
        n = min(len(r.trajectory["t"]), len(m.trajectory["t"]))
        d = np.hypot(m.trajectory["x"][:n] - r.trajectory["x"][:n],
                     m.trajectory["y"][:n] - r.trajectory["y"][:n])
        span = r.trajectory["t"][:n] <= a.span + 1e-9
        for run, plant, wall in ((r, "rust", t_r), (m, "mujoco", m.wall_time)):
            s = run.summary
            c = run.contact
            cols = [name, plant, s["status"], "yes" if s["reached"] else "no",
                    f"{s['final_distance']:.3f}", f"{s['min_clearance']:.3f}", str(s["collisions"])]
            if c is None:
                cols += ["", "", "", "", "", f"{wall:.2f}"]
            else:
                cols += [f"{d[span].max():.4f}", f"{d.max():.4f}",
                         f"{100 * c['unloaded_share']:.2f} %", f"{100 * c['sliding_share']:.2f} %",
                         f"{c['max_lateral_slip']:.4f}", f"{wall:.2f}"]
            print("| " + " | ".join(cols) + " |")


if __name__ == "__main__":
    main()

"""The paper's example (section 8) from Python: Fig. 2, the paths of the vehicle.

    .venv/bin/python python/examples/paper.py [OUT.png]

Runs the built-in paper scenario with the literal full-state law and with the
look-ahead output (the same law on the point ℓ = 0.3 m ahead of the axle), and draws
both paths with the obstacles, the start and the goal, as Fig. 2 of the paper, into
OUT.png (default: out/python/fig2_trajectory.png).
"""

import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import asgism  # noqa: E402


def draw_obstacles(ax, scene):
    for o in scene["obstacles"]:
        if o["kind"] == "ellipse":
            a = np.array(o["a"])
            w, v = np.linalg.eigh(a)
            s = np.linspace(0, 2 * np.pi, 200)
            pts = v @ (np.sqrt((1 - o["chi"]) / w)[:, None] * np.array([np.cos(s), np.sin(s)]))
            xy = np.array(o["center"])[:, None] + pts
        elif o["kind"] == "circle":
            s = np.linspace(0, 2 * np.pi, 200)
            r = o["radius"] * np.sqrt(1 - o["chi"])
            xy = np.array(o["center"])[:, None] + r * np.array([np.cos(s), np.sin(s)])
        else:
            xy = np.array(o["vertices"] + o["vertices"][:1]).T
        ax.fill(xy[0], xy[1], color="tab:red", alpha=0.35, lw=1)


def main() -> None:
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join("out", "python", "fig2_trajectory.png")
    sc = asgism.load_scenario()  # the built-in paper scenario (scenarios/paper.toml)
    runs = [asgism.run(sc, "asg-ism/full-state"), asgism.run(sc, "asg-ism/look-ahead")]
    scene = sc.scene
    fig, ax = plt.subplots(figsize=(7, 7))
    draw_obstacles(ax, scene)
    for r, color in zip(runs, ("tab:blue", "tab:green")):
        df = r.to_pandas() if _has_pandas() else r.trajectory
        ax.plot(df["x"], df["y"], color=color,
                label=f"{r.controller} (final distance {r.summary['final_distance']:.2f} m)")
    ax.plot(*scene["start"], "ko", label="start")
    ax.plot(*scene["goal"], "k*", ms=12, label="goal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    ax.set_title("Fig. 2: trajectory of the axle midpoint (paper scenario, 60 s)")
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    fig.savefig(out, dpi=120, bbox_inches="tight")
    print(f"wrote {out}")
    for r in runs:
        print(r)


def _has_pandas() -> bool:
    try:
        import pandas  # noqa: F401
    except ImportError:
        return False
    return True


if __name__ == "__main__":
    main()

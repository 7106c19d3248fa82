#!/usr/bin/env python3
"""Runs the Rust closed loop (`asgism run --no-figures`) and the NumPy reference
(bench/reference/asgism_ref.py) on the same scenario, checks that the trajectories
agree, and prints the speed ratio.

    python3 bench/compare_numpy.py [--repeat 10] [--duration 60] [--no-build]

Cases: the paper scenario (scenarios/paper.toml, built in) with the look-ahead output
and with the paper's full-state output, each with `controller.switching = sign` (as
printed) and `saturation`. Both programs read the same effective scenario: the
reference reads the `scenario.toml` that `asgism run` writes next to its results.

Agreement is measured on the state columns (x, y, theta, phi_r, phi_l, dphi_r, dphi_l)
of trajectory.csv at the same sample times (every record_period = 10 ms), as
|rust - numpy| / max(1, max_t |rust|) per column, the worst column counted. What is
checked (exit status 1 if not met):

* look-ahead, sign and saturation: <= 1e-6 over the whole run;
* full-state, sign: <= 1e-6 over the first 5 s. The literal full-state law chatters
  (s in R^5 with two inputs cannot slide, erratum E9); a one-ulp difference in a
  component of s near zero flips one SIGN and the two chattering trajectories part by
  rounding-level amounts that then grow: beyond ~8 s they differ at 1e-12, beyond
  ~20 s at 1e-6. The first time each threshold is crossed is printed.
* full-state, saturation: reported only. With k ~ 132 and a boundary layer of 0.05
  the sampled loop inside the layer is unstable at 1 kHz (gain k/phi * dt > 2), so
  rounding differences grow about tenfold every 13 ms from the first steps.
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
REF = ROOT / "bench" / "reference" / "asgism_ref.py"
BIN = ROOT / "target" / "release" / "asgism"
STATE = ["x", "y", "theta", "phi_r", "phi_l", "dphi_r", "dphi_l"]
TOL = 1e-6

# (output, switching, horizon checked in s (None: whole run; 0: report only))
CASES = [
    ("look-ahead", "sign", None),
    ("look-ahead", "saturation", None),
    ("full-state", "sign", 5.0),
    ("full-state", "saturation", 0.0),
]


def ensure_numpy():
    try:
        import numpy  # noqa: F401
    except ImportError:
        print("numpy missing: pip install numpy", file=sys.stderr)
        subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "numpy"], check=True)


def read_csv(path):
    import numpy as np
    return np.genfromtxt(path, delimiter=",", names=True)


def deviation(rust, ref):
    """Worst relative deviation over the state columns at each common sample."""
    import numpy as np
    n = min(len(rust), len(ref))
    if not np.allclose(rust["t"][:n], ref["t"][:n], rtol=0, atol=1e-9):
        sys.exit("sample times differ")
    worst = np.zeros(n)
    for c in STATE:
        scale = max(1.0, float(np.max(np.abs(rust[c][:n]))))
        worst = np.maximum(worst, np.abs(rust[c][:n] - ref[c][:n]) / scale)
    return rust["t"][:n], worst


def first_above(t, dev, thr):
    import numpy as np
    idx = np.nonzero(dev > thr)[0]
    return f"{t[idx[0]]:.2f} s" if len(idx) else "never"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=10, help="Rust runs per case (median wall time)")
    ap.add_argument("--duration", type=float, default=60.0, help="simulation.duration (s)")
    ap.add_argument("--no-build", action="store_true", help="do not run cargo build")
    args = ap.parse_args()

    ensure_numpy()
    if not args.no_build:
        subprocess.run(["cargo", "build", "--release", "--quiet", "--bin", "asgism"], cwd=ROOT, check=True)

    ok = True
    rows = []
    with tempfile.TemporaryDirectory(prefix="asgism-cmp-") as tmp:
        for output, switching, horizon in CASES:
            name = f"{output}/{switching}"
            out = Path(tmp) / f"{output}-{switching}"
            cmd = [str(BIN), "run", "--no-figures", "--out", str(out),
                   "--set", f"controller.output={output}", "--set", f"controller.switching={switching}",
                   "--set", f"simulation.duration={args.duration}"]
            walls = []
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
                if r.returncode != 0:
                    sys.exit(f"{' '.join(cmd)} failed:\n{r.stderr}")
                walls.append(time.perf_counter() - t0)
            rust_wall = statistics.median(walls)

            ref_csv = Path(tmp) / f"{output}-{switching}-numpy.csv"
            t0 = time.perf_counter()
            r = subprocess.run([sys.executable, str(REF), str(out / "scenario.toml"), str(ref_csv)],
                               check=True, stderr=subprocess.PIPE, text=True)
            py_wall = time.perf_counter() - t0
            loop = float(r.stderr.split("loop_seconds=")[1].split()[0])

            t, dev = deviation(read_csv(out / "trajectory.csv"), read_csv(ref_csv))
            if horizon is None:
                within, label = float(dev.max()), f"0-{t[-1]:.0f} s"
            elif horizon > 0:
                within, label = float(dev[t <= horizon].max()), f"0-{horizon:.0f} s"
            else:
                within, label = float("nan"), "report only"
            passed = horizon == 0 or within <= TOL
            ok &= passed
            rows.append((name, label, within, float(dev.max()), first_above(t, dev, 1e-12),
                         first_above(t, dev, 1e-6), rust_wall, py_wall, loop, passed))

    print(f"{'case':24} {'checked':>11} {'max dev':>9} {'whole run':>9} {'>1e-12 at':>10} {'>1e-6 at':>9}"
          f" {'rust s':>7} {'numpy s':>8} {'(loop)':>7} {'ratio':>6}")
    for name, label, within, whole, f12, f6, rw, pw, lp, passed in rows:
        mark = "-" if label == "report only" else ("ok" if passed else "FAIL")
        print(f"{name:24} {label:>11} {within:9.1e} {whole:9.1e} {f12:>10} {f6:>9} {rw:7.3f} {pw:8.2f}"
              f" {lp:7.2f} {pw / rw:5.0f}x {mark}")
    print(f"\nrust s: median wall time of `asgism run --no-figures` over {args.repeat} runs (process start,"
          " scenario, simulation, trajectory.csv, summary.json);\nnumpy s: wall time of one run of"
          " asgism_ref.py (import, simulation, CSV); (loop): its simulation loop alone; ratio = numpy s / rust s.")
    print(f"machine: {os.cpu_count()} logical CPUs; load average {os.getloadavg()[0]:.2f}")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()

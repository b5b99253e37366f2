#!/usr/bin/env python3
"""Compare the cube's x(t) of a `cases/dambreak-cube.toml` run with the experiment.

    .venv/bin/python scripts/compare-cube.py out/dambreak-cube/dambreak-cube.h5 [plot.png]

Prints, for every experimental point (t_shifted = t_exp - 0.245 s), the simulated x, the
experimental x and error bar, and whether the point falls inside; writes a plot with the
DualSPHysics-Chrono series (dp = 0.0125 m) beside it.
"""
import csv
import sys
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "cases" / "data"


def table(path):
    rows = [r for r in csv.reader(l for l in open(path) if not l.startswith("#"))]
    return np.array([[float(v) for v in r] for r in rows[1:]])


def main():
    run = Path(sys.argv[1])
    png = Path(sys.argv[2]) if len(sys.argv) > 2 else run.with_suffix(".cube_x.png")
    with h5py.File(run, "r") as f:
        t = f["bodies/cube/time"][:]
        x = f["bodies/cube/position"][:, 0]
        dp = f["parameters"].attrs["dp"]
        wall = f["run"].attrs["wall_time_s"]
    exp = table(DATA / "canelas_cube1_x_exp.csv")
    dsph = table(DATA / "canelas_cube1_x_dualsphysics_dp0125.csv")
    inside = 0
    compared = 0
    print(f"dp = {dp} m, run wall time {wall:.0f} s")
    print("| t_shifted [s] | x simulated [m] | x experiment [m] | error bar [m] | inside |")
    print("|---|---|---|---|---|")
    for _, ts, xe, err in exp:
        if ts < t[0] or ts > t[-1]:
            continue
        xs = float(np.interp(ts, t, x))
        ok = abs(xs - xe) <= abs(err)
        compared += 1
        inside += ok
        print(f"| {ts:.3f} | {xs:.4f} | {xe:.4f} | {abs(err):.4f} | {'yes' if ok else 'no'} |")
    print(f"{inside} of {compared} experimental points inside their error bars")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(t, x, label=f"debris-sph, dp = {dp} m")
    ax.plot(dsph[:, 0], dsph[:, 1], "--", label="DualSPHysics-Chrono, dp = 0.0125 m")
    ax.errorbar(exp[:, 1], exp[:, 2], yerr=np.abs(exp[:, 3]), fmt="ko", capsize=3, label="experiment")
    ax.set_xlabel("t - 0.245 s [s]")
    ax.set_ylabel("cube centre x [m]")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    print(f"plot: {png}")


if __name__ == "__main__":
    main()

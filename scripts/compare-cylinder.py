#!/usr/bin/env python3
"""Compare the sinking cylinder of `cases/floating-cylinder-2d.toml` runs with the numerical
solutions of Fekken (2004, VOF) and Moyo & Greenhow (2000, potential flow).

    .venv/bin/python scripts/compare-cylinder.py RUN.h5 [RUN.h5 ...] [--png plot.png]

For each run: the centre's displacement dz/R and velocity v/sqrt(gR) at T = t*sqrt(g/R) =
1, 2, 3, 4, 6, 7.5 beside both references, and the RMS difference over T <= 2 (where the two references
agree) and T <= 4 from Fekken's displacement and from both velocities. R and the start height are
read from the case text stored in the file.
"""
import argparse
import csv
import tomllib
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data" / "floating_cylinder"
G = 9.81


def table(name):
    rows = [r for r in csv.reader(l for l in open(DATA / name) if not l.startswith("#"))]
    return np.array([[float(v) for v in r] for r in rows[1:]])


def load(path):
    with h5py.File(path, "r") as f:
        case = tomllib.loads(f.attrs["case_toml"])
        dp = float(f["parameters"].attrs["dp"])
        body = next(b for b in case["body"] if b["shape"] == "cylinder")
        g = f[f"bodies/{body['name']}"]
        t, z, vz = g["time"][:], g["position"][:, 2], g["velocity"][:, 2]
        run = dict(f["run"].attrs)
    r = body["radius"]
    return dict(dp=dp, T=t * np.sqrt(G / r), dz=(z - body["centre"][2]) / r, V=vz / np.sqrt(G * r), wall=run.get("wall_time_s", float("nan")), steps=run.get("steps", 0))


def rms(T, y, ref, t_max):
    """RMS difference from the reference over T <= t_max; NaN when the run ends before t_max."""
    if T[-1] < t_max:
        return float("nan")
    m = (ref[:, 0] <= t_max) & (ref[:, 0] >= T[0])
    return float(np.sqrt(np.mean((np.interp(ref[m, 0], T, y) - ref[m, 1]) ** 2)))


def cell(v):
    return f"{v:.3f}" if np.isfinite(v) else "–"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--png")
    a = ap.parse_args()
    fd, fv = table("Fekken2004_displacement.csv"), table("Fekken2004_velocity.csv")
    mv = table("MoyoGreenhow2000_velocity.csv")
    runs = [load(p) for p in a.runs]
    print("| dp [m] | T | dz/R | Fekken | V | Fekken | Moyo & Greenhow |")
    print("|---|---|---|---|---|---|---|")
    for r in runs:
        for T in (1.0, 2.0, 3.0, 4.0, 6.0, 7.5):
            if T > r["T"][-1]:
                continue
            print(f"| {r['dp']} | {T:g} | {np.interp(T, r['T'], r['dz']):.3f} | {np.interp(T, fd[:, 0], fd[:, 1]):.3f} | "
                  f"{np.interp(T, r['T'], r['V']):.3f} | {np.interp(T, fv[:, 0], fv[:, 1]):.3f} | {np.interp(T, mv[:, 0], mv[:, 1]):.3f} |")
    print()
    print("| dp [m] | steps | wall [s] | RMS dz/R vs Fekken, T ≤ 2 / ≤ 4 | RMS V vs Fekken, T ≤ 2 / ≤ 4 | RMS V vs Moyo & Greenhow, T ≤ 2 / ≤ 4 |")
    print("|---|---|---|---|---|---|")
    for r in runs:
        e = [rms(r["T"], r[k], ref, tm) for k, ref in (("dz", fd), ("V", fv), ("V", mv)) for tm in (2.0, 4.0)]
        print(f"| {r['dp']} | {r['steps']} | {r['wall']:.0f} | {cell(e[0])} / {cell(e[1])} | {cell(e[2])} / {cell(e[3])} | {cell(e[4])} / {cell(e[5])} |")
    for r in runs:
        if r["T"][-1] < 4.0:
            print(f"(dp = {r['dp']}: the run ends at T = {r['T'][-1]:.2f}; – where a window needs a longer run)")
    if not a.png:
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    md = table("MoyoGreenhow2000_displacement.csv")
    fig, ax = plt.subplots(2, 1, figsize=(7, 7), sharex=True)
    ax[0].plot(fd[:, 0], fd[:, 1], "k-", label="Fekken 2004 (VOF)")
    ax[0].plot(md[:, 0], md[:, 1], "k--", label="Moyo & Greenhow 2000 (potential flow)")
    ax[1].plot(fv[:, 0], fv[:, 1], "k-")
    ax[1].plot(mv[:, 0], mv[:, 1], "k--")
    for r in runs:
        ax[0].plot(r["T"], r["dz"], label=f"debris-sph, dp = R/{1.0 / r['dp']:.0f}" if r["dp"] else "debris-sph")
        ax[1].plot(r["T"], r["V"])
    ax[0].set_ylabel("dz / R")
    ax[1].set_ylabel("v / √(gR)")
    ax[1].set_xlabel("T = t √(g/R)")
    for x in ax:
        x.grid(alpha=0.3)
    ax[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.png, dpi=120)
    print(f"plot: {a.png}")


if __name__ == "__main__":
    main()

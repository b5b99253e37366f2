#!/usr/bin/env python3
"""Summarise a debris-sph run file: statistics, gauge extremes, and a PNG of every gauge series.

usage: summarize.py RUN.h5 [--png OUT.png]
"""
import argparse
import sys
from pathlib import Path

import h5py
import numpy as np


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path)
    ap.add_argument("--png", type=Path, default=None, help="plot file [RUN-gauges.png]")
    a = ap.parse_args()
    with h5py.File(a.run, "r") as f:
        r = f["run"].attrs
        p = f["parameters"].attrs
        print(f"run        {a.run}  status: {text(f.attrs['status'])}")
        print(f"case       {text(f.attrs['case_name'])}  dp = {p['dp']} m, h = {p['h']:.5f} m, c0 = {p['c0']:.2f} m/s")
        print(f"simulated  {r['sim_time']:.4f} s in {r['steps']} steps, {r['particles_now']} particles, "
              f"wall {r['wall_time_s']:.1f} s, {r['particle_steps'] / max(r['wall_time_s'], 1e-9):.3e} particle-steps/s")
        print(f"removed    {r['removed_total']} fluid particles; dt clamped {r['dt_clamped']} times")
        t = f["gauges/time"][:]
        series = []
        for kind in ("depth", "point", "force"):
            if kind not in f["gauges"]:
                continue
            for name, g in f["gauges"][kind].items():
                key = {"depth": "depth", "point": "pressure", "force": "force"}[kind]
                v = g[key][:]
                if v.ndim == 2:
                    v = np.linalg.norm(v, axis=1)
                    label = f"|{key}|"
                else:
                    label = key
                unit = text(g[key].attrs.get("unit", ""))
                ok = np.isfinite(v)
                if ok.any():
                    i = np.nanargmax(v)
                    print(f"gauge      {name:<18} {label:<10} max {v[i]:.4g} {unit} at t = {t[i]:.4f} s, final {v[ok][-1]:.4g} {unit}")
                else:
                    # A probe no fluid reached records NaN at every sample (docs/output-format.md).
                    print(f"gauge      {name:<18} {label:<10} no value: no fluid in reach at any of its {len(v)} samples")
                series.append((name, label, unit, v))
    if not series:
        return 0
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot", file=sys.stderr)
        return 0
    png = a.png or a.run.with_name(a.run.stem + "-gauges.png")
    fig, axes = plt.subplots(len(series), 1, figsize=(8, 2.2 * len(series)), sharex=True, squeeze=False)
    for ax, (name, label, unit, v) in zip(axes[:, 0], series):
        ax.plot(t, v, lw=1)
        ax.set_ylabel(f"{label} [{unit}]")
        ax.set_title(name, fontsize=9, loc="left")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    print(f"plot       {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

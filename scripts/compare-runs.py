#!/usr/bin/env python3
"""Compare the gauges and bodies of two runs of the same scene (e.g. a trimmed and a full
reservoir, two gate openings, two dp).

    .venv/bin/python scripts/compare-runs.py A.h5 B.h5 [--threshold 0.005]

For every depth gauge both runs have: the largest difference and the nRMSE of B against A over
the common time span (nRMSE = RMS(B − A) / (max A − min A)), and the arrival time (first sample
with depth above --threshold m) in each. For every body: the impact force m·max|a_x| and its
time. Prints a markdown table.
"""
import argparse

import h5py
import numpy as np


def depth_gauges(f):
    g = f.get("gauges/depth")
    return {} if g is None else {name: g[name]["depth"][()] for name in g}


def arrival(t, d, threshold):
    hit = np.nonzero(d > threshold)[0]
    return t[hit[0]] if len(hit) else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--threshold", type=float, default=0.005, help="depth (m) that marks the surge's arrival")
    args = ap.parse_args()
    with h5py.File(args.a) as fa, h5py.File(args.b) as fb:
        ta, tb = fa["gauges/time"][()], fb["gauges/time"][()]
        ga, gb = depth_gauges(fa), depth_gauges(fb)
        print(f"A = {args.a}\nB = {args.b}\n")
        print("| gauge | max abs(B − A) (m) | nRMSE | arrival A (s) | arrival B (s) |")
        print("|---|---|---|---|---|")
        for name in sorted(set(ga) & set(gb)):
            a, b = ga[name], gb[name]
            t_end = min(ta[-1], tb[-1])
            t = ta[ta <= t_end]
            a = np.nan_to_num(a[: len(t)])
            bi = np.nan_to_num(np.interp(t, tb, b))
            span = a.max() - a.min()
            nrmse = np.sqrt(np.mean((bi - a) ** 2)) / span if span > 0 else float("nan")
            print(f"| {name} | {np.abs(bi - a).max():.4f} | {nrmse:.4f} | {arrival(t, a, args.threshold):.3f} | {arrival(t, bi, args.threshold):.3f} |")
        for label, f in (("A", fa), ("B", fb)):
            for name, g in f.get("bodies", {}).items():
                print(f"\n{label}: body {name}: impact force m·max|a_x| = {g.attrs['impact_force_x']:.2f} N at t = {g.attrs['impact_force_x_time']:.4f} s;"
                      f" sampled {g.attrs['impact_force_x_sampled']:.2f} N at t = {g.attrs['impact_force_x_sampled_time']:.4f} s")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Compare sensor 2 of `cases/lobovsky-2d.toml` runs with the experiments' band.

    .venv/bin/python scripts/compare-lobovsky.py RUN.h5[=LABEL] [RUN.h5[=LABEL] ...] [--png plot.png [--smooth MS]] [--bootstrap N]

For each run: the arrival (first p > 0.5 rho g H), the raw peak and its time, the mean pressure
over the impact (t/T 2.55-2.65), and the mean pressure over each tenth of t/T from 2.8 to 3.5 and
over the whole window, beside the experiments' 2.5 % / 50 % / 97.5 % curves (Lobovsky et al.
2014, 100 repeats; T = sqrt(H/g), H = 0.3 m). A sample without a value (the probe's kernel less
than half full) is left out of the means and counted. It prints how long the pressure stays above the top of the experiments'
peak band around the peak (a spike of one sample, or an event a sensor would record). Also the mean
horizontal force on the downstream wall over the window (gauge F_downstream_wall, N per metre
of width in 2D) and, from the snapshot nearest t = 0.6 s,
the inflow 0.21 m upstream (depth and momentum flux rho u^2 h) and the flow in the corner
under the sensor: the mean velocity of the fluid within 2 cm of both the
floor and the downstream wall (a negative u is flow away from the wall along the floor), and the
pressure of the wall's first particle layer at z = 1-2 cm and 2-3 cm.
With --png, plots p / (rho g H) against t/T over 2.3-3.6 with the band; --smooth plots each run's
running mean over MS milliseconds instead of the raw samples (the printed figures stay raw).
Given several runs at one dp (realisations of one setting, say: scripts/lobovsky-ensemble.sh), a
line per dp sums them up (a LABEL written GROUP/NAME puts its run in the ensemble GROUP, so that
runs of two formulations at one dp are summed up apart): the median, smallest and largest raw
peak and how many fall inside the experiments' peak band (the largest values of their 2.5 % and
97.5 % curves), and the same for the window's mean; with --png, PLOT-ensemble.png beside the plot shows them against the two bands.
It also takes the statistic the experiments' band is made of: the runs resampled on the
experiments' time grid and, at each instant, their median and range (the experiments give the
median and the 2.5 % / 97.5 % points of p(t) over their repeats at each instant, and their "peak"
is the largest value of such a curve). The median curve's peak and its window mean are then read
as the experiments' are; an instant where a run has no value is left out of these curves. Over the
impact (t/T 2.55-2.65) it gives the median curve's mean and the runs' own means beside the
experiments' median and 2.5 % curves there: a level that a few runs already fix, where the median
curve's peak still moves with every run added; with three runs or more, the smallest and largest
peak of the median curves with one run left out, and with --bootstrap N the 2.5 / 50 / 97.5 %
points of that peak over N ensembles drawn from the runs with replacement (seed 1, so a given list
of runs in a given order gives the same figures) and the share of draws inside the band (the
draws overstate the spread: a spiky run drawn twice or more holds the median). Over the impact it
also gives the share of the median curve's instants inside, under and above the band. With
--png, PLOT-pointwise.png shows them against the band.
"""
import csv
import sys
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
BAND = ROOT / "tests" / "data" / "lobovsky2014" / "lobovsky2014_H300_sensor2_z15mm_percentiles.csv"
H, G, RHO0 = 0.3, 9.81, 1000.0
WALL_X = 1.61  # m, the downstream wall's surface in cases/lobovsky-2d.toml
T = np.sqrt(H / G)
WINDOW = (2.8, 3.5)
# The impact: the experiments' median peak (t/T 2.599) ± 0.05 (± 8.7 ms), where their 2.5 % curve
# stays above 1.6 rho g H; a run's mean over it does not hang on the instant of a spike.
IMPACT = (2.55, 2.65)


def band():
    rows = [r for r in csv.reader(l for l in open(BAND) if not l.startswith("#"))]
    return np.array([[float(v) for v in r] for r in rows[1:]])


def window_means(t, p, lo, hi):
    m = (t >= lo) & (t < hi) & np.isfinite(p)
    return p[m].mean() if m.any() else float("nan")


def resample(t, p, grid):
    """p(t) (samples at the run's step times) linearly interpolated at the times `grid`; NaN
    where either neighbouring sample has no value or `grid` lies outside the run."""
    i = np.searchsorted(t, grid)
    inside = (i > 0) & (i < len(t))
    i = np.clip(i, 1, len(t) - 1)
    step = t[i] - t[i - 1]
    # (A sample repeated at one time: take the later one.)
    w = np.divide(grid - t[i - 1], step, out=np.ones_like(grid), where=step > 0)
    out = (1 - w) * p[i - 1] + w * p[i]
    out[~inside] = np.nan
    return out


def above_top(t, p, k, top):
    """How long (in units of t) the samples around sample k stay above `top`, k included; 0 when
    p[k] is not above it (the time from the first to the last sample of that run)."""
    if not p[k] > top:
        return 0.0
    j0, j1 = k, k
    while j0 > 0 and p[j0 - 1] > top:
        j0 -= 1
    while j1 < len(p) - 1 and p[j1 + 1] > top:
        j1 += 1
    return float(t[j1] - t[j0])


def pointwise(curves):
    """Median, smallest and largest of the runs at each instant (NaN where a run has no value)."""
    c = np.vstack(curves)
    ok = np.isfinite(c).all(axis=0)
    med, lo, hi = (np.full(c.shape[1], np.nan) for _ in range(3))
    med[ok], lo[ok], hi[ok] = np.median(c[:, ok], axis=0), c[:, ok].min(axis=0), c[:, ok].max(axis=0)
    return med, lo, hi


def corner_flow(f, dp):
    """The corner under the sensor in the snapshot nearest t = 0.6 s (None without snapshots)."""
    snaps = f.get("snapshots")
    if snaps is None or len(snaps) == 0:
        return None
    key = min(snaps, key=lambda k: abs(snaps[k].attrs["time"] - 0.6))
    s = snaps[key]
    x, z = s["position"][:, 0], s["position"][:, 2]
    kind, v, p = s["kind"][:], s["velocity"][:], s["pressure"][:] / (RHO0 * G * H)
    m = (kind == 0) & (x > WALL_X - 0.02) & (z < 0.02)
    wall = (kind != 0) & (x > WALL_X) & (x < WALL_X + dp)
    # (At a coarse dp a 1 cm band may hold no particle of the layer.)
    layer = [p[wall & (z >= a) & (z < a + 0.01)] for a in (0.01, 0.02)]
    layer = [f"{q.mean():.2f}" if q.size else "-" for q in layer]
    # The inflow 0.21 m upstream of the wall: depth (fluid area of a 5 cm strip over its width)
    # and momentum flux rho u^2 h, N/m.
    strip = (kind == 0) & (np.abs(x - 1.4) < 0.025) & (z < 0.25)
    depth = strip.sum() * dp * dp / 0.05
    flux = RHO0 * (v[strip, 0] ** 2).sum() * dp * dp / 0.05
    return (
        f"t = {s.attrs['time']:.3f} s: inflow at x = 1.40 m depth {1000 * depth:.1f} mm, rho u^2 h {flux:.0f} N/m; "
        f"corner fluid (x > {WALL_X - 0.02:.2f} m, z < 0.02 m) mean u {v[m, 0].mean():+.2f}, "
        f"w {v[m, 2].mean():+.2f} m/s; wall first layer p at z 1-2 / 2-3 cm {layer[0]} / {layer[1]} rho g H"
    )


def main():
    args = sys.argv[1:]
    png, smooth_ms = None, 0.0
    if "--png" in args:
        i = args.index("--png")
        png = Path(args[i + 1])
        del args[i : i + 2]
    draws = 0
    if "--bootstrap" in args:
        i = args.index("--bootstrap")
        if i + 1 >= len(args) or not args[i + 1].isdigit():
            sys.exit("--bootstrap takes the number of draws, a whole number (2000, say)")
        draws = int(args[i + 1])
        del args[i : i + 2]
    if "--smooth" in args:
        i = args.index("--smooth")
        smooth_ms = float(args[i + 1])
        del args[i : i + 2]
    if not args:
        sys.exit(__doc__)
    b = band()
    edges = np.round(np.arange(WINDOW[0], WINDOW[1] + 1e-9, 0.1), 1)
    print(f"experiments, t/T {WINDOW[0]}-{WINDOW[1]} by tenths: 2.5 % / 50 % / 97.5 %")
    for k, name in enumerate(("2.5 %", "50 %", "97.5 %"), start=1):
        tenths = " ".join(f"{window_means(b[:, 0], b[:, k], lo, hi):.3f}" for lo, hi in zip(edges[:-1], edges[1:]))
        print(f"  {name:7s} {tenths}  whole {window_means(b[:, 0], b[:, k], *WINDOW):.3f}")
    top = np.nanmax(b[:, 3])
    runs, by_key = [], {}
    for a in args:
        path, _, label = a.partition("=")
        with h5py.File(path, "r") as f:
            t = f["gauges/time"][:] / T
            p = f["gauges/point/sensor2/pressure"][:] / (RHO0 * G * H)
            dp = float(f["parameters"].attrs["dp"])
            fx = f["gauges/force/F_downstream_wall/force"][:, 0]
            corner = corner_flow(f, dp)
        group = label.partition("/")[0] if "/" in label else ""
        label = label or f"dp = H/{H / dp:.0f}"
        runs.append((label, t, p))
        arrive = t[np.argmax(np.nan_to_num(p) > 0.5)]
        k = np.nanargmax(p)
        # One window for every figure of the run: the mean, the samples counted, the wall force.
        w = (t >= WINDOW[0]) & (t <= WINDOW[1])
        missing = int((~np.isfinite(p[w])).sum())
        tenths = " ".join(f"{window_means(t, p, lo, hi):.3f}" for lo, hi in zip(edges[:-1], edges[1:]))
        print(
            f"{label}: arrival t/T {arrive:.3f}, peak {p[k]:.3f} at t/T {t[k]:.3f}, "
            f"mean t/T {WINDOW[0]}-{WINDOW[1]} {np.nanmean(p[w]):.3f} "
            f"(by tenths {tenths}; {missing} of {int(w.sum())} samples without a value; run to t/T {t[-1]:.2f}); "
            f"wall force Fx mean {fx[w].mean():.1f} N/m; above the peak band's top for {1000 * T * above_top(t, p, k, top):.3f} ms around the peak; "
            f"mean over the impact t/T {IMPACT[0]}-{IMPACT[1]} {window_means(t, p, *IMPACT):.3f}"
        )
        if corner:
            print("  " + corner)
        by_key.setdefault((group, dp), []).append((float(p[k]), float(np.nanmean(p[w])), resample(t, p, b[:, 0]), window_means(t, p, *IMPACT)))
    ensembles = {key: v for key, v in sorted(by_key.items(), key=lambda kv: (-kv[0][1], kv[0][0])) if len(v) > 1}

    def name(key):
        group, dp = key
        return f"H/{H / dp:.0f}" + (f" ({group})" if group else "")

    peak_band = (np.nanmax(b[:, 1]), np.nanmax(b[:, 3]))
    mean_band = (window_means(b[:, 0], b[:, 1], *WINDOW), window_means(b[:, 0], b[:, 3], *WINDOW))

    def summary(name, v, lo_hi):
        inside = sum(lo_hi[0] <= x <= lo_hi[1] for x in v)
        return (f"{name} median {np.median(v):.3f} ({min(v):.3f} .. {max(v):.3f}), "
                f"{inside} of {len(v)} inside {lo_hi[0]:.3f}-{lo_hi[1]:.3f}")

    for key, v in ensembles.items():
        print(f"ensemble at dp = {name(key)}, {len(v)} runs: " + summary("peak", [x[0] for x in v], peak_band) + "; "
              + summary(f"mean t/T {WINDOW[0]}-{WINDOW[1]}", [x[1] for x in v], mean_band))
    # The experiments' statistic: per instant over the repeats, then the curve's peak.
    curves = {}
    for key, v in ensembles.items():
        med, lo, hi = pointwise([x[2] for x in v])
        curves[key] = (med, lo, hi)
        k = np.nanargmax(med)
        gaps = int((~np.isfinite(med[(b[:, 0] >= WINDOW[0]) & (b[:, 0] <= WINDOW[1])])).sum())
        print(f"pointwise at dp = {name(key)}, {len(v)} runs on the experiments' grid: median curve's peak {med[k]:.3f} "
              f"at t/T {b[k, 0]:.3f} (experiments' median curve {np.nanmax(b[:, 2]):.3f} at t/T {b[np.nanargmax(b[:, 2]), 0]:.3f}, "
              f"band {peak_band[0]:.3f}-{peak_band[1]:.3f}: {'inside' if peak_band[0] <= med[k] <= peak_band[1] else 'outside'}); "
              f"peaks of the smallest / largest curves {np.nanmax(lo):.3f} / {np.nanmax(hi):.3f}; "
              f"median curve's mean t/T {WINDOW[0]}-{WINDOW[1]} {window_means(b[:, 0], med, *WINDOW):.3f} "
              f"(experiments' median {window_means(b[:, 0], b[:, 2], *WINDOW):.3f}, band {mean_band[0]:.3f}-{mean_band[1]:.3f}; "
              f"{gaps} of the window's instants where a run has no value)")
        own = [x[3] for x in v if np.isfinite(x[3])]
        runs_own = (f"the runs' own means {np.median(own):.3f} ({min(own):.3f} .. {max(own):.3f}), {len(own)} of {len(v)} runs with a value there"
                    if own else "no run has a value there")
        w = (b[:, 0] >= IMPACT[0]) & (b[:, 0] <= IMPACT[1]) & np.isfinite(med)
        share = (lambda m: f"{100 * m.mean():.0f} %") if w.any() else (lambda m: "-")
        print(f"impact at dp = {name(key)}, {len(v)} runs, t/T {IMPACT[0]}-{IMPACT[1]}: median curve's mean "
              f"{window_means(b[:, 0], med, *IMPACT):.3f} (experiments' median {window_means(b[:, 0], b[:, 2], *IMPACT):.3f}, "
              f"their 2.5 % curve {window_means(b[:, 0], b[:, 1], *IMPACT):.3f}); {runs_own}; "
              f"the median curve's instants there inside the band {share((med[w] >= b[w, 1]) & (med[w] <= b[w, 3]))}, "
              f"under it {share(med[w] < b[w, 1])}, above it {share(med[w] > b[w, 3])}")
        if len(v) >= 3:
            # How much one run moves the median curve's peak: the ensembles without run i.
            loo = [np.nanmax(pointwise([x[2] for j, x in enumerate(v) if j != i])[0]) for i in range(len(v))]
            print(f"leaving one run out at dp = {name(key)}, {len(v)} runs: median curve's peak {min(loo):.3f} .. {max(loo):.3f}")
        if draws > 0:
            rng = np.random.default_rng(1)
            boot = np.array([np.nanmax(pointwise([v[j][2] for j in rng.integers(0, len(v), len(v))])[0]) for _ in range(draws)])
            inside = 100 * np.mean((boot >= peak_band[0]) & (boot <= peak_band[1]))
            q = np.percentile(boot, [2.5, 50, 97.5])
            print(f"bootstrap at dp = {name(key)}, {len(v)} runs, {draws} draws: median curve's peak 2.5 / 50 / 97.5 % "
                  f"{q[0]:.3f} / {q[1]:.3f} / {q[2]:.3f}, inside the band in {inside:.0f} % of draws")
    if png:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(8, 4.5))
        ax.fill_between(b[:, 0], b[:, 1], b[:, 3], color="0.85", label="experiments, 2.5-97.5 %")
        ax.plot(b[:, 0], b[:, 2], color="k", lw=1, label="experiments, median")
        for label, t, p in runs:
            if smooth_ms > 0:
                # Running mean over smooth_ms of the samples (uniform in time but for the first).
                n = max(1, int(round(smooth_ms * 1e-3 / (T * np.median(np.diff(t))))))
                ok = np.isfinite(p).astype(float)
                p = np.convolve(np.nan_to_num(p), np.ones(n), mode="same") / np.maximum(np.convolve(ok, np.ones(n), mode="same"), 1)
                label = f"{label} ({smooth_ms:g} ms mean)"
            ax.plot(t, p, lw=0.8 if smooth_ms == 0 else 1.2, label=label)
        ax.axvspan(*WINDOW, color="tab:blue", alpha=0.05)
        ax.set_xlim(2.3, 3.6)
        ax.set_ylim(-0.2, 2.6)
        ax.set_xlabel("t / T,  T = sqrt(H/g)")
        ax.set_ylabel("p / (rho g H), sensor 2 (z = 15 mm)")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(png, dpi=120)
        print(f"wrote {png}")
        if ensembles:
            fig, axes = plt.subplots(1, 2, figsize=(9, 4))
            names = [name(key) for key in ensembles]
            for ax, col, band_, what in ((axes[0], 0, peak_band, "raw peak"), (axes[1], 1, mean_band, f"mean, t/T {WINDOW[0]}-{WINDOW[1]}")):
                ax.axhspan(*band_, color="0.85", label="experiments, 2.5-97.5 %")
                for i, v in enumerate(ensembles.values()):
                    y = [x[col] for x in v]
                    ax.plot(i + np.linspace(-0.15, 0.15, len(y)), y, "o", ms=5, color="tab:blue", label="runs" if i == 0 else None)
                    ax.plot([i - 0.25, i + 0.25], [np.median(y)] * 2, color="k", lw=1.5, label="median" if i == 0 else None)
                ax.set_xticks(range(len(names)), [f"{n}\n({len(v)} runs)" for n, v in zip(names, ensembles.values())])
                ax.set_xlim(-0.6, len(names) - 0.4)
                ax.set_ylabel(f"p / (rho g H), sensor 2, {what}")
                if col == 0:
                    ax.set_yscale("log")
                ax.legend(fontsize=8)
            fig.tight_layout()
            ens_png = png.with_name(png.stem + "-ensemble.png")
            fig.savefig(ens_png, dpi=120)
            print(f"wrote {ens_png}")
            fig, axes = plt.subplots(len(curves), 1, figsize=(8, 3.2 * len(curves)), sharex=True, squeeze=False)
            for ax, (key, (med, lo, hi)) in zip(axes[:, 0], curves.items()):
                ax.fill_between(b[:, 0], b[:, 1], b[:, 3], color="0.8", label="experiments, 2.5-97.5 % at each instant")
                ax.plot(b[:, 0], b[:, 2], color="k", lw=1, label="experiments, median at each instant")
                ax.fill_between(b[:, 0], lo, hi, color="tab:blue", alpha=0.25, lw=0, label=f"runs, range at each instant ({len(ensembles[key])} runs)")
                ax.plot(b[:, 0], med, color="tab:blue", lw=1, label="runs, median at each instant")
                ax.axvspan(*WINDOW, color="tab:blue", alpha=0.04)
                ax.set_xlim(2.3, 3.6)
                ax.set_ylim(-0.2, 3.0)
                ax.set_ylabel(f"p / (rho g H), {name(key)}")
                ax.legend(fontsize=7, loc="upper right")
            axes[-1, 0].set_xlabel("t / T,  T = sqrt(H/g)")
            fig.tight_layout()
            pw_png = png.with_name(png.stem + "-pointwise.png")
            fig.savefig(pw_png, dpi=120)
            print(f"wrote {pw_png}")


if __name__ == "__main__":
    main()

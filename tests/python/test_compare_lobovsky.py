"""scripts/compare-lobovsky.py end to end on a coarse run of cases/lobovsky-2d.toml (dp = H/20, to
t = 0.62 s; about 10 s on one core): its figures against the HDF5 file read here directly, and the
experiments' band means."""
import os
import re
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[2]
BIN = os.environ.get("DEBRIS_SPH_BIN", str(ROOT / "target/release/debris-sph"))


def test_compare_lobovsky_reports_the_run_against_the_band(tmp_path):
    subprocess.run([BIN, "run", str(ROOT / "cases/lobovsky-2d.toml"), "--dp", "0.015", "--t-end", "0.62",
                    "--threads", "1", "--out", str(tmp_path / "out")],
                   capture_output=True, text=True, check=True)
    run = tmp_path / "out" / "lobovsky-2d.h5"
    png = tmp_path / "sensor2.png"
    out = subprocess.run([sys.executable, str(ROOT / "scripts/compare-lobovsky.py"), f"{run}=coarse",
                          "--png", str(png), "--smooth", "5"],
                         capture_output=True, text=True, check=True).stdout
    # The experiments' 2.5 / 50 / 97.5 % curves averaged over t/T 2.8-3.5.
    whole = [float(x) for x in re.findall(r"whole ([\d.]+)", out)]
    assert whole == [0.706, 0.831, 0.949], out

    with h5py.File(run, "r") as f:
        t = f["gauges/time"][:] / np.sqrt(0.3 / 9.81)
        p = f["gauges/point/sensor2/pressure"][:] / (1000 * 9.81 * 0.3)
        fx = f["gauges/force/F_downstream_wall/force"][:, 0]
    w = (t >= 2.8) & (t <= 3.5)
    line = re.search(r"coarse: arrival t/T ([\d.]+), peak ([\d.]+) at t/T ([\d.]+), mean t/T 2.8-3.5 ([\d.]+) "
                     r"\(by tenths .*; (\d+) of (\d+) samples without a value; .*wall force Fx mean ([\d.-]+) N/m", out)
    assert line, out
    arrival, peak, t_peak, mean, missing, total, force = (float(x) for x in line.groups())
    assert arrival == round(float(t[np.argmax(np.nan_to_num(p) > 0.5)]), 3)
    assert peak == round(float(np.nanmax(p)), 3) and t_peak == round(float(t[np.nanargmax(p)]), 3)
    assert mean == round(float(np.nanmean(p[w])), 3)
    assert (missing, total) == (int(np.isnan(p[w]).sum()), int(w.sum()))
    assert force == round(float(fx[w].mean()), 1)
    # How long the pressure stays above the band's top (2.032) in the run of samples around the peak.
    top = np.loadtxt(ROOT / "tests/data/lobovsky2014/lobovsky2014_H300_sensor2_z15mm_percentiles.csv", delimiter=",", skiprows=3)[:, 3].max()
    above = float(re.search(r"coarse: .*above the peak band's top for ([\d.]+) ms around the peak", out).group(1))
    k = int(np.nanargmax(p))
    hot = np.nan_to_num(p, nan=-1.0) > top
    if hot[k]:
        edges = np.flatnonzero(np.diff(np.r_[0, hot.astype(int), 0]))
        first, last = next((a, b - 1) for a, b in zip(edges[::2], edges[1::2]) if a <= k < b)
        assert above == round(1000 * np.sqrt(0.3 / 9.81) * (t[last] - t[first]), 3), out
    else:
        assert above == 0.0, out
    # The corner diagnostics come from the snapshot nearest t = 0.6 s.
    assert re.search(r"t = 0\.6\d\d s: inflow at x = 1\.40 m depth [\d.]+ mm", out), out
    assert re.search(r"corner fluid \(x > 1\.59 m, z < 0\.02 m\) mean u [+-][\d.]+", out), out
    assert png.stat().st_size > 10_000
    # Two runs (here the same file twice): the ensemble line sums them up against the band.
    out = subprocess.run([sys.executable, str(ROOT / "scripts/compare-lobovsky.py"), f"{run}=a", f"{run}=b",
                          "--png", str(tmp_path / "two.png")],
                         capture_output=True, text=True, check=True).stdout
    ens = re.search(r"ensemble at dp = H/20, 2 runs: peak median ([\d.]+) \(([\d.]+) \.\. ([\d.]+)\), (\d) of 2 inside 1\.77\d-2\.03\d; "
                    r"mean t/T 2\.8-3\.5 median ([\d.]+) \(([\d.]+) \.\. ([\d.]+)\), (\d) of 2 inside 0\.706-0\.949", out)
    assert ens, out
    p_med, p_lo, p_hi, p_in, m_med, m_lo, m_hi, m_in = (float(x) for x in ens.groups())
    assert p_med == p_lo == p_hi == peak and p_in == (2 if 1.77 <= peak <= 2.03 else 0)
    assert m_med == m_lo == m_hi == mean and m_in == (2 if 0.706 <= mean <= 0.949 else 0)
    assert (tmp_path / "two-ensemble.png").stat().st_size > 10_000
    # The experiments' own statistic: the runs at each instant of the experiments' grid. A copy of
    # the run with half its pressure makes the median curve 3/4 of the run's, its range 1/2 to 1.
    half = tmp_path / "half.h5"
    half.write_bytes(run.read_bytes())
    with h5py.File(half, "r+") as f:
        f["gauges/point/sensor2/pressure"][...] = 0.5 * f["gauges/point/sensor2/pressure"][:]
    out = subprocess.run([sys.executable, str(ROOT / "scripts/compare-lobovsky.py"), f"{run}=a", f"{half}=b",
                          "--png", str(tmp_path / "pair.png")],
                         capture_output=True, text=True, check=True).stdout
    pw = re.search(r"pointwise at dp = H/20, 2 runs on the experiments' grid: median curve's peak ([\d.]+) at t/T ([\d.]+) "
                   r"\(experiments' median curve 1\.87\d at t/T 2\.599, band 1\.77\d-2\.03\d: (inside|outside)\); "
                   r"peaks of the smallest / largest curves ([\d.]+) / ([\d.]+); median curve's mean t/T 2\.8-3\.5 ([\d.-]+)", out)
    assert pw, out
    med_peak, med_t, _, lo_peak, hi_peak, med_mean = (float(x) if x[0].isdigit() or x[0] == "-" else x for x in pw.groups())
    grid = np.loadtxt(ROOT / "tests/data/lobovsky2014/lobovsky2014_H300_sensor2_z15mm_percentiles.csv", delimiter=",", skiprows=3)[:, 0]
    on = grid[(grid >= t[0]) & (grid <= t[-1])]
    q = np.interp(on, t, p)  # NaN samples make their neighbourhood NaN, as in the script
    top = np.nanmax(q)
    assert abs(med_peak - round(0.75 * top, 3)) <= 0.001 and med_t == round(float(on[np.nanargmax(q)]), 3), (out, top)
    assert abs(lo_peak - round(0.5 * top, 3)) <= 0.001 and abs(hi_peak - round(top, 3)) <= 0.001, (out, top)
    # A raw peak between two grid instants is cut by the interpolation, never raised.
    assert top <= peak + 5e-4
    wq = (on >= 2.8) & (on < 3.5) & np.isfinite(q)
    assert abs(med_mean - 0.75 * q[wq].mean()) <= 0.0015, (out, q[wq].mean())
    assert (tmp_path / "pair-pointwise.png").stat().st_size > 10_000
    # Over the impact (t/T 2.55-2.65). This coarse run has no probe value there (its kernel fills
    # later), and the line says so. Copies of it whose sensor reads a value at every sample,
    # rho g H (1.5 + 0.3 sin(60 t/T)) and half of it (and 3/4 of it, for the three runs below): the
    # median curve's mean of the first two is 3/4 of that signal's on the grid, the runs' own means
    # (raw samples) 1/2 and 1 of its mean, their median 3/4.
    assert re.search(r"impact at dp = H/20, 2 runs, t/T 2\.55-2\.65: median curve's mean nan .*; no run has a value there; "
                     r"the median curve's instants there inside the band -, under it -, above it -", out), out
    signal = 1.5 + 0.3 * np.sin(60.0 * t)
    moved = []
    for name, scale in (("full.h5", 1.0), ("full-half.h5", 0.5), ("full-three-quarters.h5", 0.75)):
        moved.append(tmp_path / name)
        moved[-1].write_bytes(run.read_bytes())
        with h5py.File(moved[-1], "r+") as f:
            f["gauges/point/sensor2/pressure"][...] = scale * signal * (1000 * 9.81 * 0.3)
    out = subprocess.run([sys.executable, str(ROOT / "scripts/compare-lobovsky.py"), f"{moved[0]}=a", f"{moved[1]}=b"],
                         capture_output=True, text=True, check=True).stdout
    imp = re.search(r"impact at dp = H/20, 2 runs, t/T 2\.55-2\.65: median curve's mean ([\d.]+) \(experiments' median 1\.8\d\d, "
                    r"their 2\.5 % curve 1\.7\d\d\); the runs' own means ([\d.]+) \(([\d.]+) \.\. ([\d.]+)\), 2 of 2 runs with a value there; "
                    # 3/4 of the signal (at most 1.35) is under the experiments' 2.5 % curve at every instant there.
                    r"the median curve's instants there inside the band 0 %, under it 100 %, above it 0 %", out)
    assert imp, out
    i_med, i_own, i_lo, i_hi = (float(x) for x in imp.groups())
    qe = np.interp(on, t, signal)
    wi = (on >= 2.55) & (on < 2.65)
    raw = (t >= 2.55) & (t < 2.65)
    assert abs(i_med - 0.75 * qe[wi].mean()) <= 0.0015, (out, qe[wi].mean())
    m = float(signal[raw].mean())
    assert abs(i_own - 0.75 * m) <= 0.0015 and abs(i_lo - 0.5 * m) <= 0.001 and abs(i_hi - m) <= 0.001, (out, m)
    assert re.search(rf"a: .*; mean over the impact t/T 2\.55-2\.65 {m:.3f}", out), (out, m)
    # Labels GROUP/NAME keep two formulations at one dp apart: one ensemble line per group.
    out = subprocess.run([sys.executable, str(ROOT / "scripts/compare-lobovsky.py"), f"{run}=x/a", f"{half}=x/b",
                          f"{moved[0]}=y/a", f"{moved[1]}=y/b"], capture_output=True, text=True, check=True).stdout
    assert re.search(r"^ensemble at dp = H/20 \(x\), 2 runs: peak median [\d.]+ \([\d.]+ \.\. [\d.]+\)", out, re.M), out
    assert re.search(r"^ensemble at dp = H/20 \(y\), 2 runs: ", out, re.M), out
    assert len(re.findall(r"^pointwise at dp = H/20 \([xy]\), 2 runs", out, re.M)) == 2, out
    y = re.search(r"^impact at dp = H/20 \(y\), 2 runs, t/T 2\.55-2\.65: median curve's mean ([\d.]+) ", out, re.M)
    assert y and float(y.group(1)) == i_med, out
    assert "ensemble at dp = H/20," not in out, out
    assert "leaving one run out" not in out, "two runs: no leave-one-out line"
    # Three copies at 1, 1/2 and 3/4 of the signal: without one of them the median curve is
    # 5/8, 7/8 or 3/4 of the signal on the grid (the median of two is their mean).
    # Drawn with replacement, three runs give a median curve of 1/2, 3/4 or the whole signal with
    # chances 7/27, 13/27 and 7/27: the draws' 2.5 / 50 / 97.5 % points are those three, and
    # only the whole signal's peak (1.8) lies inside the band.
    out = subprocess.run([sys.executable, str(ROOT / "scripts/compare-lobovsky.py"), f"{moved[0]}=a", f"{moved[1]}=b", f"{moved[2]}=c",
                          "--bootstrap", "400"], capture_output=True, text=True, check=True).stdout
    loo = re.search(r"^leaving one run out at dp = H/20, 3 runs: median curve's peak ([\d.]+) \.\. ([\d.]+)$", out, re.M)
    assert loo, out
    top_q = float(np.nanmax(qe))
    assert abs(float(loo.group(1)) - 0.625 * top_q) <= 0.001 and abs(float(loo.group(2)) - 0.875 * top_q) <= 0.001, (out, top_q)
    boot = re.search(r"^bootstrap at dp = H/20, 3 runs, 400 draws: median curve's peak 2\.5 / 50 / 97\.5 % ([\d.]+) / ([\d.]+) / ([\d.]+), "
                     r"inside the band in (\d+) % of draws$", out, re.M)
    assert boot, out
    b_lo, b_med, b_hi, b_in = (float(x) for x in boot.groups())
    assert abs(b_lo - 0.5 * top_q) <= 0.001 and abs(b_med - 0.75 * top_q) <= 0.001 and abs(b_hi - top_q) <= 0.001, (out, top_q)
    assert 1.771 <= top_q <= 2.032 and 15 <= b_in <= 37, (out, top_q)
    assert "bootstrap" not in subprocess.run([sys.executable, str(ROOT / "scripts/compare-lobovsky.py"), f"{moved[0]}=a", f"{moved[1]}=b",
                                              f"{moved[2]}=c"], capture_output=True, text=True, check=True).stdout, "no draws unless asked"
    bad = subprocess.run([sys.executable, str(ROOT / "scripts/compare-lobovsky.py"), f"{moved[0]}=a", "--bootstrap", "many"],
                         capture_output=True, text=True)
    assert bad.returncode != 0 and "--bootstrap takes the number of draws" in bad.stderr, (bad.returncode, bad.stderr)
    # Runs without a label are grouped by dp alone.
    out = subprocess.run([sys.executable, str(ROOT / "scripts/compare-lobovsky.py"), str(run), str(half)],
                         capture_output=True, text=True, check=True).stdout
    assert re.search(r"^ensemble at dp = H/20, 2 runs: ", out, re.M) and re.search(r"^impact at dp = H/20, 2 runs, ", out, re.M), out
    assert "ensemble" not in re.sub(r"wrote .*", "", subprocess.run(
        [sys.executable, str(ROOT / "scripts/compare-lobovsky.py"), f"{run}=one"], capture_output=True, text=True, check=True).stdout), \
        "one run is no ensemble"


def test_the_ensemble_script_runs_realisations_and_extends_them(tmp_path):
    """scripts/lobovsky-ensemble.sh: run k is the case with the CFL number 0.2·(1 + k·10⁻³); a
    larger N keeps the runs that finished and adds the others; the ensemble's figures come from
    every run's file."""
    env = dict(os.environ, DEBRIS_SPH_BIN=BIN, PYTHON=sys.executable)
    out = tmp_path / "ens"
    script = [str(ROOT / "scripts/lobovsky-ensemble.sh"), "0.015"]
    first = subprocess.run(["bash", *script, "2", str(out), "2"], capture_output=True, text=True, env=env, timeout=600)
    assert first.returncode == 0, first.stderr
    for k, cfl in [(0, "0.200000"), (1, "0.200200")]:
        assert f"\ncfl = {cfl}" in (out / f"lobovsky-2d-k{k}.toml").read_text()
    assert "ensemble at dp = H/20, 2 runs" in first.stdout, first.stdout
    peaks = {}
    for k in range(2):
        with h5py.File(out / f"k{k}" / f"lobovsky-2d-k{k}.h5", "r") as f:
            peaks[k] = float(np.nanmax(f["gauges/point/sensor2/pressure"][:])) / (1000 * 9.81 * 0.3)
        assert re.search(rf"^k{k}: arrival .*, peak {peaks[k]:.3f} at", first.stdout, re.M), (k, peaks[k], first.stdout)
    assert peaks[0] != peaks[1]  # a perturbation of 0.1 % in the time steps is a different realisation
    more = subprocess.run(["bash", *script, "3", str(out), "2"], capture_output=True, text=True, env=env, timeout=600)
    assert more.returncode == 0, more.stderr
    assert "run k0: finished before, kept" in more.stdout and "run k1: finished before, kept" in more.stdout, more.stdout
    assert "run k2: finished before" not in more.stdout and (out / "k2" / "lobovsky-2d-k2.h5").is_file()
    assert "ensemble at dp = H/20, 3 runs" in more.stdout, more.stdout

"""The comparison scripts in scripts/ on short runs: each reads what the run wrote and prints the
table its docstring promises, with the values the file holds."""
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("DEBRIS_SPH_BIN", ROOT / "target" / "release" / "debris-sph"))


def run_case(case, out, *args):
    proc = subprocess.run([str(BIN), "run", str(case), "--out", str(out), "--threads", "2", "--no-snapshots", *args],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    (h5,) = Path(out).glob("*.h5")
    return h5


def script(name, *args):
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / name), *map(str, args)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def table_rows(text, columns):
    """The cells of the markdown rows with `columns` cells, header and rule left out."""
    rows = [[c.strip() for c in line.split("|")[1:-1]] for line in text.splitlines() if line.startswith("| ")]
    return [r for r in rows if len(r) == columns and not r[0].startswith(("gauge", "t_shifted", "dp"))]


def test_compare_runs_gives_the_depth_differences_of_two_runs(tmp_path):
    case = ROOT / "tests" / "data" / "tiny-2d.toml"
    a = run_case(case, tmp_path / "a")
    b = run_case(case, tmp_path / "b", "--set", "formulation.alpha=0.1")
    (same,) = table_rows(script("compare-runs.py", a, a), 5)
    assert same[:3] == ["h_back", "0.0000", "0.0000"], same
    (diff,) = table_rows(script("compare-runs.py", a, b), 5)
    # B at A's sample times over the span both cover (the two runs' samples fall at their own steps).
    with h5py.File(a) as fa, h5py.File(b) as fb:
        ta, tb = fa["gauges/time"][()], fb["gauges/time"][()]
        da, db = fa["gauges/depth/h_back/depth"][()], fb["gauges/depth/h_back/depth"][()]
    t = ta[ta <= min(ta[-1], tb[-1])]
    want = np.abs(np.nan_to_num(np.interp(t, tb, db)) - np.nan_to_num(da[: len(t)])).max()
    assert diff[0] == "h_back" and float(diff[1]) == round(want, 4) and want > 1e-4, (diff, want)


def test_compare_cube_reads_the_cube_s_path_at_each_experimental_time(tmp_path):
    h5 = run_case(ROOT / "cases" / "dambreak-cube.toml", tmp_path, "--dp", "0.04", "--t-end", "1.0")
    out = script("compare-cube.py", h5, tmp_path / "cube.png")
    rows = table_rows(out, 5)
    with h5py.File(h5) as f:
        t, x = f["bodies/cube/time"][()], f["bodies/cube/position"][:, 0]
    lines = [l for l in open(ROOT / "cases" / "data" / "canelas_cube1_x_exp.csv") if not l.startswith("#")][1:]
    exp = np.array([[float(v) for v in l.split(",")] for l in lines])
    within = exp[(exp[:, 1] >= t[0]) & (exp[:, 1] <= t[-1])]
    assert len(rows) == len(within) >= 3, out
    for r, (_, ts, xe, err) in zip(rows, within):
        assert float(r[0]) == round(ts, 3) and abs(float(r[1]) - np.interp(ts, t, x)) <= 1e-4, (r, ts)
        assert r[4] == ("yes" if abs(float(r[1]) - xe) <= abs(err) else "no"), r
    inside = sum(r[4] == "yes" for r in rows)
    assert f"{inside} of {len(rows)} experimental points inside their error bars" in out, out
    assert (tmp_path / "cube.png").read_bytes()[:4] == b"\x89PNG"


def test_compare_cylinder_tables_the_run_and_leaves_out_what_it_did_not_reach(tmp_path):
    h5 = run_case(ROOT / "cases" / "floating-cylinder-2d.toml", tmp_path, "--dp", "0.2", "--t-end", "0.7")
    out = script("compare-cylinder.py", h5)
    points = table_rows(out, 7)
    assert [r[1] for r in points] == ["1", "2"], out  # the run ends at T = 0.7·√(g/R) = 2.19
    with h5py.File(h5) as f:
        t, z = f["bodies/cylinder/time"][()], f["bodies/cylinder/position"][:, 2]
        z0 = tomllib.loads(f.attrs["case_toml"])["body"][0]["centre"][2]
    for r in points:
        T = float(r[1])
        assert abs(float(r[2]) - (np.interp(T / np.sqrt(9.81), t, z) - z0)) <= 1e-3, r
    (errors,) = table_rows(out, 6)
    dz_rms, dz_rms_4 = errors[3].split(" / ")
    assert 0.0 < float(dz_rms) < 0.1 and dz_rms_4 == "–", errors
    assert "the run ends at T = 2.19" in out, out

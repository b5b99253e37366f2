"""The command line on a tiny case writes an HDF5 file that h5py reads, with its XDMF sidecar."""
import csv
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("DEBRIS_SPH_BIN", ROOT / "target" / "release" / "debris-sph"))
CASE = ROOT / "tests" / "data" / "tiny-2d.toml"
# The scheme a run without `formulation.pairs` uses: DEBRIS_SPH_PAIRS's, else the gather.
EXPECTED_PAIRS = "symmetric" if os.environ.get("DEBRIS_SPH_PAIRS") == "symmetric" else "gather"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    proc = subprocess.run([str(BIN), "run", str(CASE), "--out", str(out), "--threads", "2"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    return out, proc.stdout


def test_summary_is_printed(run):
    out, stdout = run
    assert "particle-steps/s" in stdout
    assert "removed         0 fluid particles" in stdout
    # The summary gives the file's size.
    line = next(l for l in stdout.splitlines() if l.startswith("output"))
    mb = float(line.split("(")[1].split(" MB")[0])
    h5 = next(Path(out).glob("*.h5"))
    assert mb == pytest.approx(h5.stat().st_size / 1e6, abs=0.06), line


def test_h5py_reads_the_run(run):
    out, _ = run
    with h5py.File(out / "tiny-2d.h5", "r") as f:
        assert f.attrs["status"] == "finished"
        assert "t_end = 0.1" in f.attrs["case_toml"]
        assert f["parameters"].attrs["dp"] == pytest.approx(0.01)
        names = [n.decode() if isinstance(n, bytes) else n for n in f["objects/name"][:]]
        assert names == ["water", "tank"]
        snaps = sorted(f["snapshots"].keys())
        assert len(snaps) == 6
        times = [f["snapshots"][k].attrs["time"] for k in snaps]
        assert times[0] == 0.0 and times[-1] >= 0.1
        s = f["snapshots"][snaps[-1]]
        pos, kind = s["position"][:], s["kind"][:]
        assert pos.shape[1] == 3 and len(kind) == len(pos)
        fluid = pos[kind == 0]
        assert len(fluid) == 200
        # The column collapsed and spread along the floor.
        assert fluid[:, 0].max() > 0.15
        assert fluid[:, 2].max() < 0.2
        assert np.isfinite(s["pressure"][:]).all()
        assert s["position"].compression == "gzip"
        t = f["gauges/time"][:]
        depth = f["gauges/depth/h_back/depth"][:]
        assert len(t) == len(depth) > 40
        assert depth[0] == pytest.approx(0.2, abs=0.01) and depth[-1] < depth[0]
        assert f["gauges/force/F_tank/force"].shape == (len(t), 3)
        assert f["run"].attrs["steps"] > 0
        assert f["run"].attrs["backend"] == "cpu"
        assert f["run"].attrs["pairs"] == EXPECTED_PAIRS
        assert f["run"].attrs["simd"] in ("baseline", "avx2", "avx512")


def test_xdmf_sidecar_points_into_the_file(run):
    out, _ = run
    root = ET.parse(out / "tiny-2d.xdmf").getroot()
    grids = root.findall("./Domain/Grid/Grid")
    assert len(grids) == 6
    item = grids[-1].find("./Geometry/DataItem").text.strip()
    path, dataset = item.split(":")
    with h5py.File(out / path, "r") as f:
        assert f[dataset].shape[1] == 3


def test_bad_case_gives_a_message_not_a_traceback(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(CASE.read_text().replace("dp = 0.01", "dp = -0.01"))
    proc = subprocess.run([str(BIN), "run", str(bad), "--out", str(tmp_path)], capture_output=True, text=True)
    assert proc.returncode == 1
    assert "line 4" in proc.stderr and "`dp`" in proc.stderr and "panicked" not in proc.stderr


def test_a_missing_case_file_is_named_with_its_cause_once(tmp_path):
    missing = tmp_path / "no-such-case.toml"
    proc = subprocess.run([str(BIN), "run", str(missing), "--out", str(tmp_path)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1
    line = proc.stderr.strip()
    assert line.startswith("error: cannot read case file") and str(missing) in line, line
    # The I/O error's text once: the case error spells it out and also gives it as its source.
    assert line.count("No such file or directory") == 1, line


def test_set_overrides_a_key_and_the_file_records_it(run, tmp_path):
    """`--set formulation.pairs=symmetric`: each pair computed once. The file records the key as
    overridden and the scheme that ran; the run matches the gather's to rounding."""
    env = {k: v for k, v in os.environ.items() if k != "DEBRIS_SPH_PAIRS"}
    proc = subprocess.run([str(BIN), "run", str(CASE), "--out", str(tmp_path), "--threads", "2", "--no-snapshots",
                           "--set", "formulation.pairs=symmetric"], capture_output=True, text=True, timeout=600, env=env)
    assert proc.returncode == 0, proc.stderr
    out, _ = run
    with h5py.File(tmp_path / "tiny-2d.h5", "r") as f, h5py.File(out / "tiny-2d.h5", "r") as g:
        assert f["run"].attrs["pairs"] == "symmetric"
        assert "formulation.pairs from --set" in f.attrs["case_overrides"]
        steps, base_steps = f["run"].attrs["steps"], g["run"].attrs["steps"]
        assert abs(int(steps) - int(base_steps)) <= 0.02 * int(base_steps), (steps, base_steps)
        d, d0 = f["gauges/depth/h_back/depth"][:], g["gauges/depth/h_back/depth"][:]
        n = min(len(d), len(d0))
        assert np.abs(d[:n] - d0[:n]).max() < 0.1 * 0.01  # a tenth of dp


def test_bad_set_names_the_key(tmp_path):
    for item, words in [("formulation.pairs=sideways", ["--set", "formulation.pairs", "expected `gather` or `symmetric`"]),
                        ("formulation.pairz=gather", ["--set", "unknown field `pairz`"]),
                        ("formulation.pairs", ["--set", "has no '='"])]:
        proc = subprocess.run([str(BIN), "run", str(CASE), "--out", str(tmp_path), "--set", item],
                              capture_output=True, text=True, timeout=60)
        assert proc.returncode == 1, (item, proc.stderr)
        assert all(w in proc.stderr for w in words), (item, proc.stderr)
        assert "panicked" not in proc.stderr


def test_a_negative_dp_or_t_end_is_refused_by_name(tmp_path):
    """`--dp -0.01` is a value the case refuses, not an unknown flag `-0`."""
    for args, words in [(["--dp", "-0.01"], ["--dp", "`dp`", "positive"]),
                        (["--t-end", "-1"], ["--t-end", "`time.t_end`", "positive"])]:
        for command in (["info", str(CASE)], ["run", str(CASE), "--out", str(tmp_path)]):
            proc = subprocess.run([str(BIN), *command, *args], capture_output=True, text=True, timeout=60)
            assert proc.returncode == 1, (args, proc.stderr)
            assert all(w in proc.stderr for w in words), (args, proc.stderr)
            assert "unexpected argument" not in proc.stderr and "panicked" not in proc.stderr


def test_report_writes_its_markdown_and_plots(run, tmp_path):
    """`debris-sph report RUN.h5`: report.md with the run's line and the gauges' tables, and a
    plot per kind of gauge, drawn by this interpreter (which has h5py, numpy, matplotlib)."""
    out, _ = run
    rep = tmp_path / "report"
    env = dict(os.environ, DEBRIS_SPH_PYTHON=sys.executable)
    proc = subprocess.run([str(BIN), "report", str(out / "tiny-2d.h5"), "--out", str(rep)],
                          capture_output=True, text=True, timeout=300, env=env)
    assert proc.returncode == 0, proc.stderr
    text = (rep / "report.md").read_text()
    with h5py.File(out / "tiny-2d.h5", "r") as f:
        steps = int(f["run"].attrs["steps"])
    assert text.startswith("# Report: tiny-2d") and f"{steps} steps" in text, text
    assert "## Water depth" in text and "| h_back |" in text, text
    for png in ["depth.png", "fluid_forces.png"]:
        assert (rep / png).stat().st_size > 10_000, png
        assert (rep / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", png


def test_report_of_a_file_that_is_not_a_run_says_so(tmp_path):
    text = tmp_path / "notes.h5"
    text.write_text("not a run\n")
    proc = subprocess.run([str(BIN), "report", str(text)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1
    assert "not an HDF5 file" in proc.stderr and "Traceback" not in proc.stderr, proc.stderr
    proc = subprocess.run([str(BIN), "report", str(tmp_path / "missing.h5")], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1 and "no such run file" in proc.stderr, proc.stderr


def test_the_main_job_s_summary_reads_the_run(run, tmp_path):
    """scripts/summarize.py, which the README's main job (scripts/run-dambreak.sh) ends with: the
    run's statistics and every gauge's extreme, and the gauges' plot."""
    out, _ = run
    png = tmp_path / "gauges.png"
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "summarize.py"), str(out / "tiny-2d.h5"), "--png", str(png)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    with h5py.File(out / "tiny-2d.h5", "r") as f:
        steps = int(f["run"].attrs["steps"])
        gauges = [name for kind in ("depth", "point", "force") for name in f["gauges"].get(kind, {})]
    assert f"in {steps} steps" in proc.stdout and "removed    0 fluid particles" in proc.stdout, proc.stdout
    lines = {l.split()[1]: l for l in proc.stdout.splitlines() if l.startswith("gauge ")}
    assert sorted(lines) == sorted(gauges) == ["F_tank", "h_back", "p_wall"], proc.stdout
    assert " max " in lines["h_back"] and " max " in lines["F_tank"], proc.stdout
    # The probe at the far wall is dry for the whole 0.1 s: said, not left out.
    assert "no fluid in reach" in lines["p_wall"], proc.stdout
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000


def test_the_position_study_moves_the_structure_and_tables_each_impact(tmp_path):
    """`debris-sph study positions`: the structure at d_i/4, d_i/2 and d_i from the body (here a
    0.1 m box at x = 1.0 m pushed by a bore into a block whose face is at x = 1.5 m, so
    d_i = 0.45 m), one run each, and a table of the three impacts."""
    case = ROOT / "cases" / "impact-2d.toml"
    out = tmp_path / "positions"
    proc = subprocess.run([str(BIN), "study", "positions", str(case), "--structure", "block", "--dp", "0.02",
                           "--t-end", "0.75", "--threads", "2", "--out", str(out)], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    rows = [l.split("|")[1:-1] for l in (out / "positions.md").read_text().splitlines()[2:]]
    assert [r[0].strip() for r in rows] == ["d_i/4", "d_i/2", "d_i"], rows
    fronts = [float(r[1]) for r in rows]
    assert fronts == pytest.approx([1.5 - 0.75 * 0.45, 1.5 - 0.5 * 0.45, 1.5], abs=1e-4), fronts
    times = [float(r[3]) for r in rows]
    assert all(0.0 < t < 0.75 for t in times) and times == sorted(times), times  # the nearer, the sooner
    assert all(float(r[6]) > 0.0 and r[5].strip() == "face" for r in rows), rows
    for label in ["d_i_4", "d_i_2", "d_i"]:
        assert (out / label / "impact-2d.h5").is_file(), label
    proc = subprocess.run([str(BIN), "study", "positions", str(case), "--structure", "pier", "--out", str(out)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1 and "no obstacle named 'pier'" in proc.stderr, proc.stderr


def test_the_convergence_study_from_the_command_line_writes_its_table_csv_and_plot(tmp_path):
    """`debris-sph study convergence`: a run per dp and variant, the table (markdown and CSV) with
    each run's cost and error against the finest run of its variant, and the Pareto plot."""
    out = tmp_path / "conv"
    env = dict(os.environ, DEBRIS_SPH_PYTHON=sys.executable)
    proc = subprocess.run([str(BIN), "study", "convergence", str(CASE), "--dps", "0.02,0.01", "--t-end", "0.05",
                           "--variant", "a5: formulation.alpha=0.05", "--threads", "2", "--out", str(out)],
                          capture_output=True, text=True, timeout=600, env=env)
    assert proc.returncode == 0, proc.stderr
    with open(out / "convergence.csv") as f:
        rows = list(csv.DictReader(f))
    assert [(r["variant"], float(r["dp_m"])) for r in rows] == [("case", 0.02), ("case", 0.01), ("a5", 0.02), ("a5", 0.01)], rows
    assert all(int(r["steps"]) > 0 and int(r["particle_steps"]) > 0 and not r["failure"] for r in rows), rows
    # Each variant's finest run is its own reference; the coarser one differs from it.
    assert [float(r["error"]) for r in rows][1::2] == [0.0, 0.0] and all(float(r["error"]) > 0 for r in rows[0::2]), rows
    md = (out / "convergence.md").read_text()
    assert "| a5 | formulation.alpha = 0.05 |" in md and "observed order" in md, md
    assert (out / "pareto.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_info_into_a_closed_pipe_ends_quietly():
    """`debris-sph info CASE | head -1`: the reader is gone before the output is written. The
    process ends as other tools do (SIGPIPE), not with a panic."""
    read, write = os.pipe()
    os.close(read)
    try:
        proc = subprocess.run([str(BIN), "info", str(CASE)], stdout=write, stderr=subprocess.PIPE, text=True,
                              timeout=60)
    finally:
        os.close(write)
    assert "panicked" not in proc.stderr, proc.stderr
    assert proc.returncode == -13, (proc.returncode, proc.stderr)

"""The Python package `debris_sph`: load / override / run, CLI parity, progress, errors,
Ctrl-C, ensembles on Dask."""
import os
import subprocess
import tomllib
import warnings
from pathlib import Path

import h5py
import numpy as np
import pytest

import debris_sph as ds

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("DEBRIS_SPH_BIN", ROOT / "target" / "release" / "debris-sph"))
TINY = ROOT / "tests" / "data" / "tiny-2d.toml"
BODY = ROOT / "tests" / "data" / "tiny-body-2d.toml"


def test_load_override_run_round_trip(tmp_path):
    case = ds.Case.load(TINY)
    assert case.name == "tiny-2d" and case.t_end == pytest.approx(0.1)
    fine = case.with_(dp=0.008, formulation={"alpha": 0.02}, time__t_end=0.05)
    assert fine.overrides() == [("dp", "Python"), ("formulation.alpha", "Python"), ("time.t_end", "Python")]
    assert case.t_end == pytest.approx(0.1), "with_ must not change the original"
    info = fine.info()
    assert info["dp"] == pytest.approx(0.008)
    assert info["particles"] > ds.Case.load(TINY).info()["particles"]
    assert [o["name"] for o in info["objects"]] == ["water", "tank"]
    # The output file's size: its snapshot count and each one's uncompressed bound.
    assert info["snapshots"] >= 2
    assert 51 * info["particles"] < info["snapshot_bytes_uncompressed"] < 51 * info["particles"] + 65536
    # And its checkpoint's: 47 bytes per particle, the case text and HDF5's metadata.
    assert 47 * info["particles"] + 65536 < info["checkpoint_bytes"] < 47 * info["particles"] + 65536 + 16384
    # The TOML text reads back to the same case.
    again = ds.Case.from_toml(fine.to_toml(), "again")
    assert again.to_toml() == fine.to_toml()
    result = ds.run(fine, threads=2, out=tmp_path, progress=False)
    assert result.finished
    assert result.stats["sim_time"] == pytest.approx(0.05, abs=1e-3)
    assert result.parameters["dp"] == pytest.approx(0.008)
    h = result.gauges["h_back"]
    assert h["time"].shape == h["depth"].shape and h["depth"][0] == pytest.approx(0.2, abs=0.01)
    snap = result.snapshots[-1]
    assert snap["position"].shape == (snap.particles, 3)
    assert len(result.snapshots) in (info["snapshots"], info["snapshots"] + 1)
    reopened = ds.open(result.path)
    np.testing.assert_array_equal(reopened.gauges["p_wall"]["pressure"], result.gauges["p_wall"]["pressure"])


def test_the_pair_scheme_is_a_key_and_the_result_says_which_ran(tmp_path):
    case = ds.Case.load(TINY).with_(formulation__pairs="symmetric", time__t_end=0.02)
    assert 'pairs = "symmetric"' in case.to_toml()
    result = ds.run(case, threads=2, out=tmp_path, progress=False)
    # DEBRIS_SPH_PAIRS, when set, takes precedence over the key.
    assert result.stats["pairs"] == os.environ.get("DEBRIS_SPH_PAIRS", "symmetric")
    with pytest.raises(ds.CaseError, match="formulation.pairs"):
        ds.Case.load(TINY).with_(formulation__pairs="twice")


def test_the_cli_and_python_give_identical_results(tmp_path):
    cli_out = tmp_path / "cli"
    proc = subprocess.run([str(BIN), "run", str(TINY), "--out", str(cli_out), "--threads", "2"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    py = ds.run(TINY, threads=2, out=tmp_path / "py", progress=False)
    cli = ds.open(cli_out / "tiny-2d.h5")
    assert cli.stats["steps"] == py.stats["steps"]
    for name in ("h_back", "p_wall", "F_tank"):
        for k, v in cli.gauges[name].items():
            if isinstance(v, np.ndarray):
                np.testing.assert_array_equal(v, py.gauges[name][k], err_msg=f"{name}.{k}")
    np.testing.assert_array_equal(cli.snapshots[-1]["position"], py.snapshots[-1]["position"])


def test_the_progress_callback_is_called(tmp_path):
    seen = []
    ds.run(TINY, threads=1, out=tmp_path, progress=seen.append, every=0.0)
    assert len(seen) > 10
    assert seen[-1]["time"] == pytest.approx(seen[-1]["t_end"], rel=1e-3)
    assert all(a["steps"] < b["steps"] for a, b in zip(seen, seen[1:]))


def test_case_of_a_path_loads_it_and_anything_else_is_refused_at_once(tmp_path):
    assert ds.Case(TINY).to_toml() == ds.Case.load(TINY).to_toml()
    assert ds.Case(str(TINY)).name == ds.Case.load(TINY).name
    with pytest.raises(ds.CaseError, match=r"cannot read case file .*no-such\.toml"):
        ds.Case(tmp_path / "no-such.toml")
    with pytest.raises(TypeError, match=r"Case\.from_dict for a dict"):
        ds.Case({"dp": 0.01})


def test_a_bad_case_raises_with_the_message():
    with pytest.raises(ds.CaseError, match=r"formulation\.alphaa.*unknown field `alphaa`"):
        ds.Case.load(TINY).with_(formulation={"alphaa": 0.1})
    with pytest.raises(ds.CaseError, match=r"`dp`: must be a positive number"):
        ds.Case.load(TINY).with_(dp=-1.0)
    bad = TINY.read_text().replace("dp = 0.01", "dp = 0.01\nspin = 2")
    with pytest.raises(ds.CaseError, match=r"line 5(.|\n)*unknown field `spin`"):
        ds.Case.from_toml(bad, "bad.toml")


def test_an_instability_raises_a_simulation_error_and_leaves_a_readable_file(tmp_path):
    # A time step far above the CFL limit blows the density up within a few steps.
    case = ds.Case.load(TINY).with_(limits={"dt_fixed": 0.01})
    with pytest.raises(ds.SimulationError) as e:
        ds.run(case, threads=1, out=tmp_path, progress=False)
    assert "results up to t" in str(e.value)
    with h5py.File(tmp_path / "tiny-2d.h5", "r") as f:
        assert f.attrs["status"].startswith("failed")


def test_an_interrupt_stops_cleanly_and_leaves_a_readable_file(tmp_path):
    def interrupt(p):
        if p["time"] > 0.02:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        ds.run(TINY, threads=1, out=tmp_path, progress=interrupt, every=0.0)
    r = ds.open(tmp_path / "tiny-2d.h5")
    assert r.status.startswith("failed: interrupted") and "KeyboardInterrupt" in r.status
    assert 0.02 < r.stats["sim_time"] < 0.05
    assert len(r.gauges["h_back"]["time"]) > 5


def test_bodies_come_back_as_arrays(tmp_path):
    r = ds.run(BODY, threads=2, out=tmp_path, progress=False, snapshots=False)
    b = r.bodies["box"]
    assert b["position"].shape == (len(b["time"]), 3) and b["quaternion"].shape == (len(b["time"]), 4)
    assert b["position"][-1, 0] > 0.41, "the surge pushed the box"
    assert b["mass"] == pytest.approx(400.0 * 0.05 * 0.1 * 0.05)
    assert "tank" in b["contact_force"]
    assert r.summary["bodies"][0]["impact_force_x"] == pytest.approx(b["impact_force_x"])


def test_an_ensemble_on_a_local_cluster_is_reproducible(tmp_path):
    pytest.importorskip("dask.distributed")
    vary = {"body[0].centre[0]": ("normal", 0.4, 0.01), "material[1].friction": ("uniform", 0.1, 0.3)}
    a = ds.ensemble(BODY, vary=vary, n=4, seed=7, out=tmp_path / "a", n_workers=2)
    b = ds.ensemble(BODY, vary=vary, n=4, seed=7, out=tmp_path / "b", n_workers=2)
    assert len(a) == 4 and list(a["member"]) == [0, 1, 2, 3]
    assert (a["status"] == "finished").all(), a["status"].tolist()
    cols = ["body[0].centre[0]", "material[1].friction", "impact_force_x", "impact_time", "impact_yaw_deg", "steps"]
    assert a[cols].equals(b[cols])
    assert a["body[0].centre[0]"].nunique() == 4
    c = ds.ensemble(BODY, vary=vary, n=4, seed=8, out=tmp_path / "c", n_workers=2)
    assert not c["body[0].centre[0]"].equals(a["body[0].centre[0]"])


def test_a_case_built_from_a_dict_runs(tmp_path):
    spec = {
        "name": "dict-tank", "dimensions": 2, "dp": 0.02, "time": {"t_end": 0.02},
        "fluid": [{"name": "water", "min": [0, 0, 0], "max": [0.2, 0, 0.1]}],
        "wall": [{"name": "tank", "min": [0, 0, 0], "max": [0.2, 0, 0.2], "faces": ["bottom", "left", "right"], "layers": 2}],
    }
    case = ds.Case.from_dict(spec)
    assert case.info()["fluid_particles"] == 10 * 5
    r = ds.run(case, threads=1, out=tmp_path, progress=False)
    assert r.finished
    with pytest.raises(ds.CaseError, match="dp"):
        ds.Case.from_dict({**spec, "dp": 0})


def test_keys_that_need_each_other_pass_in_either_order():
    """mDBC walls need three layers in 3D: the two keys pass in either order, two layers fail."""
    cube = ds.Case.load(ROOT / "cases" / "dambreak-cube.toml")
    for keys in [{"formulation.boundary": "mdbc", "wall[0].layers": 3}, {"wall[0].layers": 3, "formulation.boundary": "mdbc"}]:
        text = tomllib.loads(cube.with_(keys).to_toml())
        assert text["wall"][0]["layers"] == 3 and text["formulation"]["boundary"] == "mdbc"
    with pytest.raises(ds.CaseError, match="at least 3 layers"):
        cube.with_({"formulation.boundary": "mdbc", "wall[0].layers": 2})


SIGINT_SCRIPT = r'''
import signal, sys, debris_sph as ds
# As in an interactive Python: a process started in the background inherits SIGINT ignored.
signal.signal(signal.SIGINT, signal.default_int_handler)
case = ds.Case.load(sys.argv[1]).with_(time={"t_end": 20.0})
print("started", flush=True)
try:
    ds.run(case, threads=1, out=sys.argv[2], progress=False, every=0.05)
except KeyboardInterrupt:
    print("interrupted", flush=True)
    sys.exit(3)
'''


def test_ctrl_c_stops_a_run_and_leaves_a_readable_file(tmp_path):
    import signal
    import sys
    import time

    script = tmp_path / "long_run.py"
    script.write_text(SIGINT_SCRIPT)
    proc = subprocess.Popen([sys.executable, str(script), str(TINY), str(tmp_path / "out")], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "started"
    time.sleep(2.0)
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=60)
    assert proc.returncode == 3 and "interrupted" in out
    r = ds.open(tmp_path / "out" / "tiny-2d.h5")
    assert r.status.startswith("failed: interrupted") and "KeyboardInterrupt" in r.status
    assert 0.0 < r.stats["sim_time"] < 20.0


def test_the_particles_of_a_case_come_back_as_numpy_arrays():
    case = ds.Case.load(BODY)
    p = case.particles()
    info = case.info()
    n = info["particles"]
    assert p["position"].shape == (n, 3) and p["position"].dtype == np.float64
    assert p["velocity"].shape == (n, 3) and p["density"].shape == (n,)
    kinds = np.bincount(p["kind"], minlength=3)
    assert list(kinds) == [info["fluid_particles"], info["boundary_particles"], info["floating_particles"]]
    box = p["position"][p["kind"] == 2]
    assert np.allclose(box.mean(axis=0), [0.4, 0.0, 0.025], atol=1e-9)


def test_an_interrupted_run_resumes_to_the_same_bits(tmp_path, capfd):
    full, cut = tmp_path / "full", tmp_path / "cut"
    ds.run(TINY, threads=2, out=full, progress=False)

    def interrupt(p):
        if p["time"] > 0.03:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        ds.run(TINY, threads=2, out=cut, progress=interrupt, every=0.0)
    assert (cut / "tiny-2d.checkpoint.h5").exists()
    capfd.readouterr()
    r = ds.resume(cut, threads=2)
    assert r.status == "finished" and not (cut / "tiny-2d.checkpoint.h5").exists()
    # progress=True (the default): a tqdm bar whose length, t_end = 0.1 s, came from the checkpoint.
    assert "0.1000/0.1000 s" in capfd.readouterr().err
    with h5py.File(full / "tiny-2d.h5") as a, h5py.File(cut / "tiny-2d.h5") as b:
        assert a["run"].attrs["steps"] == b["run"].attrs["steps"]
        assert sorted(a["snapshots"]) == sorted(b["snapshots"])
        for k in a["snapshots"]:
            for d in ("position", "velocity", "density", "id"):
                assert np.array_equal(a["snapshots"][k][d][()], b["snapshots"][k][d][()]), (k, d)
        assert np.array_equal(a["gauges/time"][()], b["gauges/time"][()])


def test_resume_without_a_checkpoint_says_so(tmp_path):
    with pytest.raises(ds.SimulationError, match="no checkpoint"):
        ds.resume(tmp_path)


def test_a_convergence_study_from_python_with_variants_and_its_files(tmp_path):
    seen = []

    def cb(p):
        if p["time"] == 0.0:
            seen.append((p["variant"], p["dp"], p["run"], p["runs"]))

    # A key set on the case holds for every variant; the base variant's settings say so.
    case = ds.Case.load(TINY).with_(formulation__pairs="symmetric")
    study = ds.convergence(case, [0.01, 0.02], measure="h_back", variants={"alpha": {"formulation.alpha": 0.05}}, out=tmp_path, progress=cb)
    assert seen == [("case", 0.02, 1, 4), ("case", 0.01, 2, 4), ("alpha", 0.02, 3, 4), ("alpha", 0.01, 4, 4)]
    assert study["measure"] == "h_back" and study["reference"] is None
    assert all(r["failure"] is None for r in study["rows"])
    rows = study["rows"]
    assert [r["variant"] for r in rows] == ["case", "case", "alpha", "alpha"]
    assert rows[1]["error"] == 0.0 and rows[0]["error"] > 0.0
    assert rows[0]["error"] != rows[2]["error"], "the variant changes the physics"
    assert study["variants"][0]["settings"] == "formulation.pairs from Python"
    assert study["variants"][1]["settings"] == "formulation.alpha = 0.05"
    assert (tmp_path / "convergence.md").read_text().startswith("Measure `h_back`")
    assert len((tmp_path / "convergence.csv").read_text().splitlines()) == 5
    assert (tmp_path / "pareto.png").stat().st_size > 1000
    with pytest.raises(ValueError, match="no gauge named 'nope'"):
        ds.convergence(case, [0.02, 0.01], measure="nope", progress=False)
    with pytest.raises(ds.CaseError, match="alhpa"):
        ds.convergence(case, [0.02, 0.01], variants=["typo: formulation.alhpa=1"], progress=False)


def test_an_exception_in_the_study_callback_stops_it(tmp_path):
    def cb(p):
        if p["run"] == 2:
            raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        ds.convergence(ds.Case.load(TINY), [0.02, 0.01], progress=cb)


def test_the_gpu_backend_writes_the_same_result_file(tmp_path):
    # lavapipe (software Vulkan) in CI: real shaders, the same HDF5 layout as a CPU run.
    case = ds.Case.load(TINY).with_(time={"t_end": 0.02})
    gpu = ds.run(case, backend="gpu", out=tmp_path / "gpu", progress=False)
    cpu = ds.run(case, backend="cpu", out=tmp_path / "cpu", progress=False)
    assert gpu.summary["backend"].startswith("gpu: ") and cpu.summary["backend"] == "cpu"
    assert gpu.finished and gpu.stats["steps"] == cpu.stats["steps"]
    np.testing.assert_allclose(gpu.gauges["h_back"]["depth"], cpu.gauges["h_back"]["depth"], atol=1e-4)
    assert len(gpu.snapshots) == len(cpu.snapshots)
    np.testing.assert_allclose(gpu.snapshots[-1]["density"], cpu.snapshots[-1]["density"], atol=2e-2)
    with pytest.raises(ValueError, match="'cpu' or 'gpu'"):
        ds.run(case, backend="cuda", out=tmp_path / "x")


def test_a_run_whose_snapshots_cannot_fit_warns_after_its_first_step(tmp_path):
    # 1e10 snapshots of this case's particles take far more than any disk holds, so the run
    # warns as the CLI does; the callback stops it at its first report.
    case = ds.Case.load(TINY).with_(time={"t_end": 10.0, "output_interval": 1e-9})

    class Stop(Exception):
        pass

    def stop(p):
        raise Stop

    with pytest.warns(UserWarning, match=r"snapshots of \d+ particles take up to .* are free on") as seen:
        with pytest.raises(Stop):
            ds.run(case, threads=1, out=tmp_path, progress=stop, every=0.0)
    assert len([w for w in seen if issubclass(w.category, UserWarning)]) == 1
    # Resumed from the checkpoint the stop left, the run warns of the snapshots it still writes.
    with pytest.warns(UserWarning, match=r"^\d+ more snapshots of \d+ particles take up to .* `debris_sph.resume\(out\)` continues it") as seen:
        with pytest.raises(Stop):
            ds.resume(tmp_path, threads=1, progress=stop, every=0.0)
    assert len([w for w in seen if issubclass(w.category, UserWarning)]) == 1
    assert seen[0].filename == __file__
    # Without snapshots, or with the case's own interval, no warning.
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)
        with pytest.raises(Stop):
            ds.run(case, threads=1, out=tmp_path / "none", progress=stop, every=0.0, snapshots=False)
        ds.run(TINY, threads=1, out=tmp_path / "own", progress=False)

"""scripts/compare-dualsphysics.py end to end, with a stand-in for the DualSPHysics binary (none
ships with the project): a Python command that spends CPU time and writes a Run.out with the lines
DualSPHysics 5.4 prints at the end of a run."""
import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BIN = os.environ.get("DEBRIS_SPH_BIN", str(ROOT / "target/release/debris-sph"))

RUN_OUT = """[Simulation finished  14-12-2026 23:00:00]
Particles of simulation (initial): 1,234
DTs adjusted to DtMin............: 0
Excluded particles...............: 0
Total Runtime....................: 0.500000 sec.
Simulation Runtime...............: 0.400000 sec.
Steps of simulation..............: 100
PART files.......................: 2
Finished execution (code=0).
"""


def test_compare_reports_both_codes_and_their_ratio(tmp_path):
    run_out = tmp_path / "Run.out"
    stand_in = (f"import time; t = time.process_time(); x = 0\n"
                f"while time.process_time() - t < 0.3: x += 1\n"
                f"open({str(run_out)!r}, 'w').write({RUN_OUT!r})")
    (tmp_path / "standin.py").write_text(stand_in)
    out = subprocess.run(
        [sys.executable, str(ROOT / "scripts/compare-dualsphysics.py"),
         "--dsph-cmd", f"{sys.executable} {tmp_path / 'standin.py'}", "--dsph-run-out", str(run_out),
         "--case", str(ROOT / "cases/dambreak-2d.toml"), "--dp", "0.02", "--t-end", "0.005", "--threads", "1",
         "--bin", BIN],
        cwd=tmp_path, capture_output=True, text=True, check=True).stdout
    dsph = re.search(r"DualSPHysics\s+(\d+)\s+(\d+)\s+([\d.]+)\s+([\d.]+)\s+([\d.e+-]+)", out)
    ours = re.search(r"debris-sph\s+(\d+)\s+(\d+)\s+([\d.]+)\s+([\d.]+)\s+([\d.e+-]+)", out)
    assert dsph and ours, out
    assert (int(dsph[1]), int(dsph[2])) == (1234, 100)
    # The stand-in's CPU time is accounted (it spins for 0.3 s of CPU).
    assert 0.25 < float(dsph[4]) < 5.0, out
    # (CPU seconds are printed to 0.01 s.)
    assert abs(float(dsph[5]) - 1234 * 100 / float(dsph[4])) / float(dsph[5]) < 0.05
    assert int(ours[1]) > 100 and int(ours[2]) > 0 and float(ours[4]) > 0
    ratio = float(re.search(r"per CPU-second: ([\d.]+)x", out)[1])
    assert abs(ratio - float(ours[5]) / float(dsph[5])) / ratio < 0.02

#!/usr/bin/env python3
"""Compare debris-sph with a DualSPHysics binary on the same case, per CPU-second.

The project ships no DualSPHysics code or binary: bring your own build and case. The script runs
your DualSPHysics command, then `debris-sph run` on the equivalent case file, each as a child
process whose user + system CPU time the kernel accounts (os.wait4), and prints particles, steps,
wall and CPU seconds and particle-steps per CPU-second of both, and their ratio.

Example (DualSPHysics' CaseDambreak at dp = 0.015, 0.1 s, against cases/dambreak-3d.toml):

    GenCase CaseDambreak_Def CaseDambreak_out/CaseDambreak -save:all
    .venv/bin/python scripts/compare-dualsphysics.py \\
        --dsph-cmd "DualSPHysics5.4CPU_linux64 CaseDambreak_out/CaseDambreak CaseDambreak_out -svres -cpu -ompthreads:2" \\
        --dsph-run-out CaseDambreak_out/Run.out \\
        --case cases/dambreak-3d.toml --dp 0.015 --t-end 0.1 --threads 2

Set TimeMax (and dp) in the DualSPHysics XML to the same values. The particle count and step
count are read from DualSPHysics' Run.out ("Particles of simulation (initial)", "Steps of
simulation"); check that both codes ran the same number of particles and about the same steps.
"""
import argparse
import os
import re
import resource
import shlex
import subprocess
import sys
import time
from pathlib import Path


def run_accounted(cmd, cwd=None):
    """Run `cmd` (a list) to completion; return (its output, wall s, user + system CPU s), the CPU
    time as the kernel accounted it to the reaped child."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    proc = subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    wall = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        sys.exit(f"command failed (exit {proc.returncode}): {' '.join(cmd)}\n{proc.stdout[-3000:]}")
    cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    return proc.stdout, wall, cpu


def number(text, pattern, what, source):
    m = re.search(pattern, text)
    if not m:
        sys.exit(f"could not find {what} in {source} (pattern {pattern!r})")
    return float(m.group(1).replace(",", ""))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dsph-cmd", required=True, help="the DualSPHysics command line, quoted")
    ap.add_argument("--dsph-run-out", required=True, type=Path, help="the Run.out that command writes")
    ap.add_argument("--dsph-cwd", default=None, help="directory to run the DualSPHysics command in")
    ap.add_argument("--case", required=True, type=Path, help="the debris-sph case file")
    ap.add_argument("--dp", type=float, required=True)
    ap.add_argument("--t-end", type=float, required=True)
    ap.add_argument("--threads", type=int, default=os.cpu_count())
    ap.add_argument("--bin", default=os.environ.get("DEBRIS_SPH_BIN", "target/release/debris-sph"), help="the debris-sph binary")
    a = ap.parse_args()

    _, dsph_wall, dsph_cpu = run_accounted(shlex.split(a.dsph_cmd), cwd=a.dsph_cwd)
    run_out = a.dsph_run_out.read_text(errors="replace")
    dsph_np = number(run_out, r"Particles of simulation \(initial\)\s*:\s*([\d,]+)", "the particle count", a.dsph_run_out)
    dsph_steps = number(run_out, r"Steps of simulation\.*\s*:\s*([\d,]+)", "the step count", a.dsph_run_out)

    out, ours_wall, ours_cpu = run_accounted([a.bin, "run", str(a.case), "--dp", str(a.dp), "--t-end", str(a.t_end),
                                        "--threads", str(a.threads), "--no-snapshots", "--out", "out/compare-dualsphysics"])
    ours_np = number(out, r"particles\s+(\d+) at start", "the particle count", "debris-sph's summary")
    ours_steps = number(out, r"simulated\s+[\d.e+-]+ s in (\d+) steps", "the step count", "debris-sph's summary")

    rows = [("DualSPHysics", dsph_np, dsph_steps, dsph_wall, dsph_cpu), ("debris-sph", ours_np, ours_steps, ours_wall, ours_cpu)]
    print(f"{'code':<14}{'particles':>11}{'steps':>8}{'wall s':>10}{'CPU s':>10}{'ps/CPU-s':>12}")
    rate = []
    for name, n, s, w, c in rows:
        r = n * s / c if c > 0 else float("nan")
        rate.append(r)
        print(f"{name:<14}{n:>11.0f}{s:>8.0f}{w:>10.2f}{c:>10.2f}{r:>12.3e}")
    print(f"debris-sph / DualSPHysics per CPU-second: {rate[1] / rate[0]:.2f}x;"
          f" steps {100 * (ours_steps / dsph_steps - 1):+.1f} %, particles {100 * (ours_np / dsph_np - 1):+.1f} %")


if __name__ == "__main__":
    main()

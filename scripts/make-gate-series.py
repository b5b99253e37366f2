#!/usr/bin/env python3
"""Writes the assumed swing-gate opening series of cases/stolle2018.toml.

The experimental opening series of the Stolle et al. (2018) swing gate is not public. What bounds
it (../shared/reference-data/stolle2018_container_target/PROVENANCE.md): the gate opens "very
fast"; a removal counts as instantaneous below a small multiple of sqrt(h0/g) (0.2-0.3 s for
h0 = 0.4 m); a plausible range is 0.1-0.5 s. Assumption shipped: the gate swings through 90 deg
about its top hinge in T_open with the smooth S-shaped profile
    theta(t) = 90 deg * (6 s^5 - 15 s^4 + 10 s^3),  s = t / T_open,
(zero speed and acceleration at both ends, as a driven gate that starts and stops smoothly),
for T_open = 0.3 s (the default) and 0.1, 0.2, 0.5 s (the sensitivity runs).

    python3 scripts/make-gate-series.py            # writes cases/data/stolle_swing_gate_T*.csv
"""
from pathlib import Path

OUT = Path(__file__).resolve().parent.parent / "cases" / "data"


def write(t_open: float, dt: float = 0.002) -> Path:
    path = OUT / f"stolle_swing_gate_T{t_open:.2f}s.csv"
    n = int(round(t_open / dt))
    with open(path, "w") as f:
        f.write(f"# Assumed swing-gate opening (the experimental series is not public): 90 deg in T_open = {t_open} s,\n")
        f.write("# theta = 90*(6s^5 - 15s^4 + 10s^3), s = t/T_open; written by scripts/make-gate-series.py.\n")
        f.write("t_s,angle_deg\n")
        for i in range(n + 1):
            s = i / n
            f.write(f"{i * dt:.4f},{90.0 * (6 * s**5 - 15 * s**4 + 10 * s**3):.6f}\n")
    return path


if __name__ == "__main__":
    for t in (0.1, 0.2, 0.3, 0.5):
        print(write(t))

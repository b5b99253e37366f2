"""A report of one run: PNG plots and a markdown page.

    python -m debris_sph.report RUN.h5 [--out DIR]        (also: debris-sph report RUN.h5)

Needs h5py, numpy and matplotlib only (it does not import the compiled module), so the command
line can run it with any Python that has them. It plots every depth gauge as h/h0 against the
Ritter (1892) dry-bed solution for the case's reservoir depth (analytical, not data) and gives
the study's nRMSE_l against it; each body's x(t), y(t), v_x, v_y and yaw; the forces on it with
the impact marked; and, for the Stolle et al. (2018) scene, the impact force against the
study's 111.7 N (simulated) and 153.79 N (experimental mean).
"""
import argparse
import math
import os
import re
import sys
from pathlib import Path

os.environ.setdefault("HDF5_USE_FILE_LOCKING", "FALSE")
import h5py  # noqa: E402
import numpy as np  # noqa: E402

G = 9.81
STOLLE_SIMULATED_N = 111.7
STOLLE_EXPERIMENT_N = 153.79


def ritter(x, t, h0):
    """Ritter (1892): depth at x (m) and t (s) after an instantaneous dam break at x = 0 with a
    reservoir of depth h0 at x < 0, dry bed, no friction."""
    c0 = math.sqrt(G * h0)
    t = np.maximum(np.asarray(t, dtype=float), 1e-12)
    h = np.where(x <= -c0 * t, h0, np.where(x >= 2 * c0 * t, 0.0, (4.0 / (9.0 * G)) * (c0 - x / (2.0 * t)) ** 2))
    return h


def reservoir_depth(case_toml):
    """h0: the height of the first fluid block of the case."""
    try:
        import tomllib  # Python 3.11+
        case = tomllib.loads(case_toml)
        f = case["fluid"][0]
        return float(f["max"][2]) - float(f["min"][2])
    except Exception:
        m = re.search(r"\[\[fluid\]\][^\[]*?min\s*=\s*\[([^\]]*)\][^\[]*?max\s*=\s*\[([^\]]*)\]", case_toml, re.S)
        if not m:
            return None
        lo = [float(v) for v in m.group(1).split(",")]
        hi = [float(v) for v in m.group(2).split(",")]
        return hi[2] - lo[2]


def attrs(obj):
    out = {}
    for k, v in obj.attrs.items():
        if isinstance(v, bytes):
            v = v.decode()
        elif isinstance(v, np.generic):
            v = v.item()
        out[k] = v
    return out


def yaw_deg(q):
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    return np.degrees(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))


def orientation(yaw):
    """'face' when a face meets the structure (within 15° of square), else 'corner'."""
    r = abs(((yaw + 45.0) % 90.0) - 45.0)
    return "face" if r < 15.0 else "corner"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run", type=Path, help="the run's HDF5 file")
    ap.add_argument("--out", type=Path, help="folder of the report [default: RUN_report beside the file]")
    args = ap.parse_args(argv)
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("report: matplotlib is needed for the plots (pip install matplotlib)", file=sys.stderr)
        return 2
    out = args.out or args.run.with_name(args.run.stem + "_report")
    out.mkdir(parents=True, exist_ok=True)
    lines = []
    with h5py.File(args.run, "r") as f:
        top = attrs(f)
        run = attrs(f["run"])
        par = attrs(f["parameters"])
        name = top["case_name"]
        h0 = reservoir_depth(top["case_toml"])
        lines += [f"# Report: {name}", "", f"- file: `{args.run}`", f"- status: {top['status']}",
                  f"- dp = {par['dp']} m, {run['particles_now']} particles, {run['steps']} steps, "
                  f"{run['sim_time']:.4f} s simulated in {run['wall_time_s']:.1f} s wall time ({run['threads']} threads)",
                  f"- overrides: {top.get('case_overrides') or 'none'}", ""]
        t = f["gauges/time"][()]
        depth = f["gauges"].get("depth")
        if depth is not None and len(depth):
            fig, axes = plt.subplots(len(depth), 1, figsize=(8, 2.4 * len(depth)), sharex=True, squeeze=False)
            lines += ["## Water depth", "", f"h0 = {h0} m (the reservoir). Ritter (1892) is the analytical dry-bed solution, not data.", "",
                      "| gauge | x [m] | max h/h0 | arrival (h > 0.01 h0) [s] | Ritter arrival [s] | nRMSE_l against Ritter |", "|---|---|---|---|---|---|"]
            for ax, (g, grp) in zip(axes[:, 0], depth.items()):
                a = attrs(grp)
                h = grp["depth"][()]
                x = float(a["x"])
                ax.plot(t, h / h0 if h0 else h, label="debris-sph")
                arrival = t[np.argmax(h > 0.01 * h0)] if h0 and np.any(h > 0.01 * h0) else float("nan")
                if h0:
                    hr = ritter(x, t, h0)
                    ax.plot(t, hr / h0, "--", label="Ritter (analytical)")
                    ok = np.isfinite(h)
                    nrmse = float(np.sqrt(np.mean((h[ok] - hr[ok]) ** 2)) / h0)
                    c0 = math.sqrt(G * h0)
                    r_arr = x / (2 * c0) if x > 0 else 0.0
                else:
                    nrmse, r_arr = float("nan"), float("nan")
                ax.set_ylabel(f"{g}: h/h0")
                ax.set_title(f"{g} at x = {x} m", fontsize=9)
                ax.grid(alpha=0.3)
                ax.legend(fontsize=8)
                lines.append(f"| {g} | {x} | {np.nanmax(h) / h0:.3f} | {arrival:.3f} | {r_arr:.3f} | {nrmse:.3f} |")
            axes[-1, 0].set_xlabel("t [s]")
            fig.tight_layout()
            fig.savefig(out / "depth.png", dpi=110)
            plt.close(fig)
            lines += ["", "![depth](depth.png)", ""]
        force_gauges = f["gauges"].get("force")
        bodies = f.get("bodies")
        if bodies is not None:
            for b, grp in bodies.items():
                ba = attrs(grp)
                tb = grp["time"][()]
                if len(tb) < 2:
                    continue
                pos, vel, q = grp["position"][()], grp["velocity"][()], grp["quaternion"][()]
                two_d = int(par.get("dimensions", 3)) == 2
                # In 2D the body turns about y only: plot that angle (a yaw would flip 0/180°).
                yaw = np.degrees(2.0 * np.arctan2(q[:, 2], q[:, 0])) if two_d else yaw_deg(q)
                angle_label = "rotation about y [deg]" if two_d else "yaw [deg]"
                fig, axes = plt.subplots(5, 1, figsize=(8, 10), sharex=True)
                for ax, (series, label) in zip(axes, [(pos[:, 0], "x [m]"), (pos[:, 1], "y [m]"), (vel[:, 0], "v_x [m/s]"), (vel[:, 1], "v_y [m/s]"), (yaw, angle_label)]):
                    ax.plot(tb, series)
                    ax.set_ylabel(label)
                    ax.grid(alpha=0.3)
                axes[-1].set_xlabel("t [s]")
                axes[0].set_title(f"{b}: trajectory")
                fig.tight_layout()
                fig.savefig(out / f"{b}_trajectory.png", dpi=110)
                plt.close(fig)
                t_imp = ba.get("impact_force_x_time", float("nan"))
                f_imp = ba.get("impact_force_x", float("nan"))
                f_s = ba.get("impact_force_x_sampled", float("nan"))
                k = int(np.argmin(np.abs(tb - t_imp))) if t_imp == t_imp else len(tb) - 1
                lines += [f"## Body `{b}` (m = {ba['mass']:.4g} kg)", "",
                          f"- impact force m·max|a_x| (every contact substep): **{f_imp:.2f} N** at t = {t_imp:.4f} s; "
                          f"from the 1 kHz velocity samples: {f_s:.2f} N",
                          (f"- at that time: x = {pos[k, 0]:.4f} m, rotation about y = {yaw[k]:.1f}°" if two_d else
                           f"- at that time: x = {pos[k, 0]:.4f} m, y = {pos[k, 1]:.4f} m, yaw = {yaw[k]:.1f}° ({orientation(yaw[k])} first)"),
                          f"- final position: x = {pos[-1, 0]:.4f} m, y = {pos[-1, 1]:.4f} m, z = {pos[-1, 2]:.4f} m", ""]
                fig, ax = plt.subplots(figsize=(8, 3.5))
                cf = grp.get("contact_force")
                peaks = []
                if cf is not None:
                    for partner, ds in cf.items():
                        mag = np.linalg.norm(ds[()], axis=1)
                        if np.any(mag > 0):
                            ax.plot(tb, mag, label=f"contact from {partner}")
                            peaks.append((partner, attrs(ds).get("peak", float("nan")), attrs(ds).get("peak_time", float("nan"))))
                ax.plot(tb, np.linalg.norm(grp["fluid_force"][()], axis=1), label="fluid force", alpha=0.7)
                if t_imp == t_imp:
                    ax.axvline(t_imp, color="k", ls=":", label=f"impact, {f_imp:.1f} N")
                ax.set_xlabel("t [s]")
                ax.set_ylabel("|F| [N] (sampled at 1 kHz)")
                ax.grid(alpha=0.3)
                ax.legend(fontsize=8)
                fig.tight_layout()
                fig.savefig(out / f"{b}_forces.png", dpi=110)
                plt.close(fig)
                if peaks:
                    lines += ["| partner | peak contact force [N] | at t [s] |", "|---|---|---|"] + [f"| {p} | {v:.2f} | {tt:.4f} |" for p, v, tt in peaks] + [""]
                lines += [f"![trajectory]({b}_trajectory.png)", "", f"![forces]({b}_forces.png)", ""]
                if "stolle" in name:
                    fig, ax = plt.subplots(figsize=(6, 3.2))
                    labels = ["debris-sph\nevery substep", "debris-sph\n1 kHz samples", "study\n(DualSPHysics+Chrono)", "experiment\n(mean)"]
                    vals = [f_imp, f_s, STOLLE_SIMULATED_N, STOLLE_EXPERIMENT_N]
                    ax.bar(labels, vals, color=["C0", "C0", "C1", "k"])
                    ax.set_ylabel("impact force F_x = m·max a_x [N]")
                    ax.grid(alpha=0.3, axis="y")
                    fig.tight_layout()
                    fig.savefig(out / "impact_force.png", dpi=110)
                    plt.close(fig)
                    lines += ["| impact force | N |", "|---|---|", f"| debris-sph, every substep | {f_imp:.2f} |", f"| debris-sph, 1 kHz samples | {f_s:.2f} |",
                              f"| Stolle et al. study (DualSPHysics + CHRONO) | {STOLLE_SIMULATED_N} |", f"| experimental mean | {STOLLE_EXPERIMENT_N} |", "",
                              "![impact force](impact_force.png)", ""]
        if force_gauges is not None and len(force_gauges):
            fig, ax = plt.subplots(figsize=(8, 3.2))
            for g, grp in force_gauges.items():
                ax.plot(t, grp["force"][()][:, 0], label=f"{g}: fluid F_x on {attrs(grp).get('object')}")
            ax.set_xlabel("t [s]")
            ax.set_ylabel("F_x [N] (N/m in 2D)")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
            fig.tight_layout()
            fig.savefig(out / "fluid_forces.png", dpi=110)
            plt.close(fig)
            lines += ["## Fluid force on the solids", "", "![fluid forces](fluid_forces.png)", ""]
    (out / "report.md").write_text("\n".join(lines) + "\n")
    print(f"report: {out / 'report.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

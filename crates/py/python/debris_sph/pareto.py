"""The Pareto plot of a convergence study: error against wall time, one line per variant.

    python pareto.py convergence.csv pareto.png "title"

The error is the one against the case's reference data where the study had some, else the one
against the finest run of each variant (whose own point is then left out).
"""
import csv
import math
import sys


def draw(csv_path, png_path, title=""):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = list(csv.DictReader(open(csv_path)))
    with_reference = any(math.isfinite(float(r["reference_error"])) for r in rows)
    key = "reference_error" if with_reference else "error"
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for name in dict.fromkeys(r["variant"] for r in rows):
        mine = [r for r in rows if r["variant"] == name and math.isfinite(float(r[key])) and float(r[key]) > 0]
        if not mine:
            continue
        xs = [float(r["wall_s"]) for r in mine]
        ys = [float(r[key]) for r in mine]
        ax.loglog(xs, ys, "o-", label=name)
        for r, x, y in zip(mine, xs, ys):
            ax.annotate(f"dp {r['dp_m']}", (x, y), textcoords="offset points", xytext=(4, 4), fontsize=7)
    ax.set_xlabel("wall time [s]")
    ax.set_ylabel("error against the reference data" if with_reference else "error against the finest run")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    draw(sys.argv[1], sys.argv[2], sys.argv[3] if len(sys.argv) > 3 else "")

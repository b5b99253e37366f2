"""The speed–accuracy study from Python (`debris-sph study convergence`)."""
from __future__ import annotations

import os
from typing import Any, Callable, Dict, Iterable, Optional, Sequence, Union

from . import _native
from ._case import Case


def convergence(
    case: Union[Case, str, "os.PathLike[str]"],
    dps: Sequence[float],
    measure: Optional[str] = None,
    variants: Union[Dict[str, Dict[str, Any]], Iterable[str]] = (),
    threads: Optional[int] = None,
    out: "str | os.PathLike[str] | None" = None,
    progress: Union[bool, Callable[[Dict[str, Any]], Any]] = True,
    every: float = 0.5,
) -> Dict[str, Any]:
    """Run `case` at each of `dps` (and in each variant) and compare a measure.

    measure: a gauge's name, ``"front_x"`` (the surge front) or ``"body:NAME:x"`` (a body's
        centre); default the measure of the case's first ``[[reference]]``, else its first gauge.
    variants: ``{"mdbc": {"formulation.boundary": "mdbc"}, ...}`` or strings
        ``"mdbc: formulation.boundary=mdbc"``; the case as it is always runs first, as ``"case"``.
    out: a folder for ``convergence.md``, ``convergence.csv`` and ``pareto.png`` (the plot needs
        matplotlib).
    progress: ``True`` prints each run as it starts; a callable gets a dict (variant, dp, run,
        runs, time, t_end, particles) at every run's start and every `every` seconds.

    Returns a dict: measure, quantity, reference (name or None), rows (one dict per run: variant,
    dp, particles, steps, wall_s, particle_steps, error, reference_error, reference_deviation,
    peak, failure: None or why the run stopped), variants (name, settings, observed_order, peak_extrapolated), markdown, csv.
    Ctrl-C stops the study after the current step and raises KeyboardInterrupt.
    """
    if not isinstance(case, Case):
        case = Case.load(case)
    if isinstance(variants, dict):
        specs = [f"{name}: " + "; ".join(f"{k}={_toml(v)}" for k, v in keys.items()) for name, keys in variants.items()]
    else:
        specs = list(variants)
    callback = None
    if callable(progress):
        callback = progress
    elif progress:

        def callback(p: Dict[str, Any]) -> None:
            if p["time"] == 0.0:
                print(f"debris-sph: convergence study, run {p['run']}/{p['runs']}: variant {p['variant']}, dp = {p['dp']} m, {p['particles']} particles", flush=True)

    study = _native.convergence(case._native, [float(d) for d in dps], measure=measure, variants=specs, threads=threads, callback=callback, every=every)
    if out is not None:
        os.makedirs(out, exist_ok=True)
        with open(os.path.join(out, "convergence.md"), "w") as f:
            f.write(study["markdown"])
        csv_path = os.path.join(out, "convergence.csv")
        with open(csv_path, "w") as f:
            f.write(study["csv"])
        try:
            from .pareto import draw
        except ImportError:
            pass
        else:
            try:
                draw(csv_path, os.path.join(out, "pareto.png"), f"{case.name}: {study['measure']} ({study['quantity']})")
            except ImportError:
                pass  # no matplotlib: the tables are written
    return study


def _toml(v: Any) -> str:
    """A Python value as TOML text."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    return repr(float(v)) if isinstance(v, float) else str(v)

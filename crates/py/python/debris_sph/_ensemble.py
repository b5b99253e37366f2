"""Ensembles: n perturbed copies of a case, run on Dask, one row per member."""
from __future__ import annotations

import math
import os
from typing import Any, Callable, Dict, Mapping, Optional

import numpy as np

from ._case import Case


def _draw(spec: Any, rng: np.random.Generator) -> Any:
    """One value of a distribution: ("normal", mean, sd), ("uniform", lo, hi), a list of
    choices, a callable(rng), or anything with ``rvs(random_state=...)`` (scipy.stats)."""
    if callable(spec) and not hasattr(spec, "rvs"):
        return spec(rng)
    if hasattr(spec, "rvs"):
        return float(spec.rvs(random_state=rng))
    if isinstance(spec, tuple) and spec and isinstance(spec[0], str):
        kind, a, b = spec
        if kind == "normal":
            return float(rng.normal(a, b))
        if kind == "uniform":
            return float(rng.uniform(a, b))
        raise ValueError(f"unknown distribution {kind!r}: use 'normal' or 'uniform'")
    if isinstance(spec, (list, tuple)):
        return spec[int(rng.integers(len(spec)))]
    raise ValueError(f"cannot draw from {spec!r}")


def _yaw_deg(q: np.ndarray) -> float:
    w, x, y, z = q
    return math.degrees(math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))


def _member(toml_text: str, origin: str, base_dir: Optional[str], params: Dict[str, Any], out: str, threads: int) -> Dict[str, Any]:
    """Run one member (on a Dask worker) and reduce it to a row."""
    from ._run import run

    case = Case.from_toml(toml_text, origin, base_dir).with_(params)
    row: Dict[str, Any] = dict(params)
    try:
        result = run(case, threads=threads, out=out, progress=False, snapshots=False)
    except Exception as e:  # a failed member is a row that says why
        row.update(status=f"failed: {e}", impact_force_x=math.nan, impact_time=math.nan, impact_yaw_deg=math.nan)
        return row
    s = result.summary
    row.update(status=result.status, steps=s["steps"], wall_time_s=s["wall_time_s"], particles=s["particles_initial"], output=s["output"])
    best = None
    for name, b in result.bodies.items():
        f = b.get("impact_force_x", math.nan)
        if best is None or (f == f and f > best[1]):
            best = (name, f, b)
    if best is None:
        row.update(impact_force_x=math.nan, impact_time=math.nan, impact_yaw_deg=math.nan)
    else:
        name, f, b = best
        t_imp = b.get("impact_force_x_time", math.nan)
        yaw = math.nan
        if len(b["time"]) and t_imp == t_imp:
            k = int(np.argmin(np.abs(b["time"] - t_imp)))
            yaw = _yaw_deg(b["quaternion"][k])
        row.update(body=name, impact_force_x=f, impact_time=t_imp, impact_yaw_deg=yaw,
                   impact_force_x_sampled=b.get("impact_force_x_sampled", math.nan))
    return row


def ensemble(
    case: "Case | str | os.PathLike[str]",
    vary: Mapping[str, Any],
    n: int,
    seed: Optional[int] = None,
    client: Any = None,
    out: "str | os.PathLike[str] | None" = None,
    threads: int = 1,
    n_workers: int = 2,
):
    """Run `n` perturbed copies of `case` on Dask and return a pandas DataFrame, one row per
    member: the drawn parameters, status, steps, wall time, and the largest impact force
    (m·max|a_x|) of any body with its time and the body's yaw then (the impact angle).

    vary: key path → distribution, e.g. ``{"body[0].centre[1]": ("normal", -0.0225, 0.005),
        "body[0].rotation_deg[2]": ("uniform", -5, 5)}``; see `_draw` for the forms.
    seed: the draws come from ``numpy.random.default_rng(seed)``: the same seed gives the same
        members, and (same `threads`) the same results.
    client: a ``dask.distributed.Client`` (a cluster of any size); default a LocalCluster of
        `n_workers` workers running as threads of this process (the runs release the GIL),
        closed at the end.
    threads: solver threads per member.
    """
    import pandas as pd
    from dask.distributed import Client, LocalCluster

    if not isinstance(case, Case):
        case = Case.load(case)
    rng = np.random.default_rng(seed)
    members = [{k: _draw(spec, rng) for k, spec in vary.items()} for _ in range(n)]
    # Refuse a bad key or value here, before any worker starts.
    for p in members[:1]:
        case.with_(p)
    out_root = os.fspath(out) if out is not None else os.path.join("out", f"{case.name}-ensemble")
    toml_text, origin = case.to_toml(), case.origin
    base_dir = case._native.base_dir
    own = client is None
    cluster = None
    if own:
        # Workers as threads of this process: the runs release the GIL, and a script needs no
        # `if __name__ == "__main__"` guard (worker processes would re-import it).
        cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=False, dashboard_address=None)
        client = Client(cluster)
    try:
        futures = [
            client.submit(_member, toml_text, origin, base_dir, p, os.path.abspath(os.path.join(out_root, f"member-{i:04d}")), threads, key=f"debris-sph-member-{i}-{seed}", pure=False)
            for i, p in enumerate(members)
        ]
        rows = client.gather(futures)
    finally:
        if own:
            client.close()
            cluster.close()
    frame = pd.DataFrame(rows)
    frame.insert(0, "member", range(n))
    return frame

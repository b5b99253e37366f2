"""Results of a run, read from its HDF5 file (layout: docs/output-format.md)."""
from __future__ import annotations

import os
from typing import Any, Dict, Iterator, List, Optional, Sequence

import numpy as np

# The run file may still be open for writing by another process (a run in progress).
os.environ.setdefault("HDF5_USE_FILE_LOCKING", "FALSE")
import h5py  # noqa: E402


def _attrs(obj) -> Dict[str, Any]:
    out = {}
    for k, v in obj.attrs.items():
        if isinstance(v, bytes):
            v = v.decode()
        elif isinstance(v, np.ndarray) and v.size == 1 and v.ndim == 0:
            v = v.item()
        elif isinstance(v, np.generic):
            v = v.item()
        out[k] = v
    return out


class Snapshot:
    """One particle snapshot; its arrays are read when first asked for."""

    def __init__(self, path: str, group: str):
        self._path = path
        self._group = group
        with h5py.File(path, "r") as f:
            a = _attrs(f[group])
        self.time: float = a["time"]
        self.step: int = a["step"]
        self.particles: int = a["particles"]
        self._cache: Dict[str, np.ndarray] = {}

    def __getitem__(self, name: str) -> np.ndarray:
        """`position` (N×3, m), `velocity` (N×3, m/s), `density`, `pressure`, `kind`, `object`, `id`."""
        if name not in self._cache:
            with h5py.File(self._path, "r") as f:
                self._cache[name] = f[self._group][name][()]
        return self._cache[name]

    def keys(self) -> List[str]:
        with h5py.File(self._path, "r") as f:
            return list(f[self._group].keys())

    def __repr__(self) -> str:
        return f"Snapshot(t={self.time:.4f} s, {self.particles} particles)"


class _Snapshots(Sequence):
    def __init__(self, path: str):
        self._path = path
        with h5py.File(path, "r") as f:
            self._groups = [f"/snapshots/{k}" for k in sorted(f["snapshots"].keys())] if "snapshots" in f else []

    def __len__(self) -> int:
        return len(self._groups)

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [Snapshot(self._path, g) for g in self._groups[i]]
        return Snapshot(self._path, self._groups[i])

    def times(self) -> np.ndarray:
        return np.array([Snapshot(self._path, g).time for g in self._groups])


class Result:
    """A run's results: gauges and bodies as numpy arrays, statistics, lazy snapshots.

    ``gauges[name]`` is a dict with ``time`` and that gauge's series (depth: ``depth``,
    ``surface_z``; point: ``pressure``, ``density``, ``velocity``; force: ``force``,
    ``force_viscous``). ``bodies[name]`` holds ``time``, ``position``, ``quaternion``,
    ``velocity``, ``angular_velocity``, ``acceleration``, ``fluid_force``, ``fluid_torque``,
    ``contact_force_total``, ``contact_force`` (a dict per partner) and the attributes
    ``mass``, ``impact_force_x``, ``impact_force_x_time``.
    """

    def __init__(self, path: "str | os.PathLike[str]", summary: Optional[Dict[str, Any]] = None):
        self.path = os.fspath(path)
        self.summary = summary
        with h5py.File(self.path, "r") as f:
            self.status: str = _attrs(f)["status"]
            self.case_toml: str = _attrs(f)["case_toml"]
            self.parameters: Dict[str, Any] = _attrs(f["parameters"])
            self.stats: Dict[str, Any] = _attrs(f["run"])
            self.gauges: Dict[str, Dict[str, np.ndarray]] = {}
            time = f["gauges/time"][()]
            for kind in ("depth", "point", "force"):
                if kind not in f["gauges"]:
                    continue
                for name, g in f["gauges"][kind].items():
                    series = {"time": time}
                    series.update({k: g[k][()] for k in g.keys()})
                    series["kind"] = kind
                    self.gauges[name] = series
            self.bodies: Dict[str, Dict[str, Any]] = {}
            if "bodies" in f:
                for name, g in f["bodies"].items():
                    b: Dict[str, Any] = {k: g[k][()] for k in g.keys() if isinstance(g[k], h5py.Dataset)}
                    b["contact_force"] = {k: v[()] for k, v in g["contact_force"].items()}
                    b.update(_attrs(g))
                    self.bodies[name] = b
        self.snapshots = _Snapshots(self.path)

    @property
    def finished(self) -> bool:
        return self.status == "finished"

    def __repr__(self) -> str:
        return f"Result({self.path!r}, status={self.status!r}, {self.stats.get('steps')} steps, {len(self.snapshots)} snapshots)"


def open(path: "str | os.PathLike[str]") -> Result:  # noqa: A001 (mirrors h5py.File)
    """Open the HDF5 file of a finished (or stopped) run."""
    return Result(path)

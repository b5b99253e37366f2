"""Cases: load, override any key, inspect, write back as TOML."""
from __future__ import annotations

import os
from typing import Any, Dict, Mapping

from ._native import NativeCase


def _flatten(prefix: str, value: Any, out: Dict[str, Any]) -> None:
    if isinstance(value, Mapping):
        for k, v in value.items():
            _flatten(f"{prefix}.{k}" if prefix else str(k), v, out)
    else:
        out[prefix] = value


class Case:
    """A validated case (the TOML case format, docs/case-format.md).

    ``Case(path)`` is :meth:`load`. Cases are immutable: :meth:`with_` returns a new case with
    the overrides applied and validated, so a bad value is refused at once with a
    :class:`CaseError` naming the key.
    """

    def __init__(self, source: "str | os.PathLike[str] | NativeCase"):
        if isinstance(source, NativeCase):
            self._native = source
        elif isinstance(source, (str, os.PathLike)):
            self._native = NativeCase.load(os.fspath(source))
        else:
            raise TypeError(f"Case() takes the path of a case file, not {type(source).__name__} "
                            "(Case.from_toml for TOML text, Case.from_dict for a dict)")

    @staticmethod
    def load(path: "str | os.PathLike[str]") -> "Case":
        """Load and validate a case file (relative paths in it are read from its folder)."""
        return Case(path)

    @staticmethod
    def from_toml(text: str, origin: str = "<text>", base_dir: "str | os.PathLike[str] | None" = None) -> "Case":
        """A case from TOML text; `origin` names it in messages."""
        return Case(NativeCase.from_toml(text, origin, None if base_dir is None else os.fspath(base_dir)))

    @staticmethod
    def from_dict(value: Mapping[str, Any], origin: str = "<dict>", base_dir: "str | os.PathLike[str] | None" = None) -> "Case":
        """A case built in Python: a dict of the case format (docs/case-format.md), e.g.
        ``{"name": "tank", "dimensions": 2, "dp": 0.01, "time": {"t_end": 1.0},
        "fluid": [{"name": "water", "min": [0, 0, 0], "max": [0.5, 0, 0.3]}], ...}``."""
        return Case(NativeCase.from_dict(dict(value), origin, None if base_dir is None else os.fspath(base_dir)))

    def with_(self, overrides: "Mapping[str, Any] | None" = None, **keys: Any) -> "Case":
        """A copy with keys overridden.

        Keys are dotted paths with list items by index — ``"formulation.alpha"``,
        ``"body[0].centre[1]"`` — given as a mapping, as keyword arguments (``dp=0.01``; a
        double underscore for a dot: ``formulation__alpha=0.02``), or as nested dicts
        (``formulation={"alpha": 0.02}``).
        """
        flat: Dict[str, Any] = {}
        for k, v in dict(overrides or {}).items():
            _flatten(k, v, flat)
        for k, v in keys.items():
            _flatten(k.replace("__", "."), v, flat)
        native = NativeCase.from_toml(self._native.to_toml(), self._native.origin, self._native.base_dir)
        # Checked after each key, in whichever order passes (mDBC walls and their layers).
        native.set_many(list(flat.items()))
        # Keep the record of what was overridden, earlier overrides included.
        case = Case(native)
        case._overrides = self.overrides() + [(k, "Python") for k in flat]
        return case

    def overrides(self) -> list:
        """The keys overridden from Python so far."""
        return list(getattr(self, "_overrides", []))

    @property
    def name(self) -> str:
        return self._native.name

    @property
    def t_end(self) -> float:
        """Simulated time, s."""
        return self._native.t_end

    @property
    def origin(self) -> str:
        return self._native.origin

    def info(self) -> Dict[str, Any]:
        """Generate the particles and describe the case: particles per kind, h, c0, domain,
        objects, and for the output file the number of ``snapshots`` and the bound of each one's
        size, ``snapshot_bytes_uncompressed`` (51 bytes per particle and the metadata; a run's
        compressed snapshots take less), and the bound of its checkpoint, ``checkpoint_bytes``
        (47 bytes per particle and the rest; a run holds up to two while it replaces one)."""
        return self._native.info()

    def particles(self) -> Dict[str, Any]:
        """Generate the particles and return them as numpy arrays (``position`` N×3 m,
        ``velocity``, ``density``, ``kind`` 0 fluid / 1 boundary / 2 body, ``object``), to look at
        the case before running it."""
        return self._native.particles()

    def to_toml(self) -> str:
        """The case as TOML text, every default written out."""
        return self._native.to_toml()

    def __repr__(self) -> str:
        return f"Case({self.name!r} from {self.origin})"

"""Running a case."""
from __future__ import annotations

import os
from typing import Any, Callable, Dict, Optional, Union

from . import _native
from ._case import Case
from ._result import Result

Progress = Dict[str, Any]


def _tqdm_callback(t_end: Optional[float]):
    """A callback that draws a tqdm bar over simulated time, and the function that closes the
    bar; with `t_end` None (a resumed run, whose t_end is in its checkpoint) the bar starts at
    the first report, which gives its length. (None, None) without tqdm."""
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None, None
    bars = []

    def start(total: float) -> None:
        bar_format = "{l_bar}{bar}| {n:.4f}/{total:.4f} s [{elapsed}<{remaining}]"
        bars.append(tqdm(total=total, unit="s", unit_scale=True, desc="simulated", bar_format=bar_format))

    if t_end is not None:
        start(t_end)

    def update(p: Progress) -> None:
        if not bars:
            start(p["t_end"])
        bar = bars[0]
        bar.n = min(p["time"], bar.total)
        bar.set_postfix(steps=p["steps"], particles=p["particles"], refresh=False)
        bar.refresh()

    def close() -> None:
        for bar in bars:
            bar.close()

    return update, close


def _progress(progress: Union[bool, Callable[[Progress], Any]], t_end: Optional[float]):
    """The native callback for `progress` (a callable as given, a tqdm bar for True, none for
    False) and the function that closes its bar, or None."""
    if callable(progress):
        return progress, None
    if progress:
        return _tqdm_callback(t_end)
    return None, None


def run(
    case: Union[Case, str, "os.PathLike[str]"],
    backend: str = "cpu",
    threads: Optional[int] = None,
    out: "str | os.PathLike[str] | None" = None,
    progress: Union[bool, Callable[[Progress], Any]] = True,
    snapshots: bool = True,
    every: float = 0.2,
) -> Result:
    """Run a case to its t_end and return its :class:`Result`.

    case: a :class:`Case` or the path of a case file.
    backend: ``"cpu"``, or ``"gpu"`` (sph-gpu through Vulkan: DBC and mDBC walls, fixed or
        moving, floating bodies; the same output file and checkpoints).
    threads: worker threads (default: all cores).
    out: output folder (default ``out/<case name>``).
    progress: ``True`` for a tqdm bar when tqdm is installed, ``False`` for none, or a callable
        called every `every` seconds (wall) with a dict: time, t_end, steps, particles, dt, wall_s.
        An exception it raises stops the run cleanly and is raised again.
    snapshots: write particle snapshots (gauges, bodies and statistics are always written).
        After the first step a ``UserWarning`` says so where those still to write, with the
        run's checkpoints, may not fit in the output folder's free space (the checkpoints alone
        without snapshots).

    The GIL is released while it runs. Ctrl-C stops it, flushes the file (readable, its
    ``status`` says interrupted) and raises KeyboardInterrupt.
    """
    if not isinstance(case, Case):
        case = Case.load(case)
    if backend not in ("cpu", "gpu"):
        raise ValueError(f"backend {backend!r}: 'cpu' or 'gpu'")
    out_dir = os.fspath(out) if out is not None else os.path.join("out", case.name)
    callback, close = _progress(progress, case.t_end)
    try:
        summary = _native.run(case._native, out_dir, threads=threads, snapshots=snapshots, callback=callback, every=every, backend=backend)
    finally:
        if close is not None:
            close()
    return Result(summary["output"], summary=summary)



def resume(
    out: "str | os.PathLike[str]",
    threads: Optional[int] = None,
    progress: Union[bool, Callable[[Progress], Any]] = True,
    every: float = 0.2,
) -> Result:
    """Continue the interrupted run in the output folder `out` from its checkpoint and return its
    :class:`Result`.

    Every run writes ``<out>/<name>.checkpoint.h5`` at each output interval and when it is
    interrupted (Ctrl-C, SIGTERM, an exception from the progress callback), floating bodies'
    rapier state included; a GPU run continues on the GPU. The run continues in the same file; on the same thread count its
    results equal an uninterrupted run's bit for bit. `threads`, `progress`, `every` as in
    :func:`run`; as :func:`run` does, it warns (``UserWarning``) after its first step where the
    snapshots and checkpoints it still writes may not fit in the folder's free space.
    """
    callback, close = _progress(progress, None)
    try:
        summary = _native.resume(os.fspath(out), threads=threads, callback=callback, every=every)
    finally:
        if close is not None:
            close()
    return Result(summary["output"], summary=summary)

"""debris-sph from Python: cases, runs and results.

    import debris_sph as ds
    case = ds.Case.load("cases/dambreak-2d.toml").with_(dp=0.01, time={"t_end": 0.5})
    result = ds.run(case, threads=2)
    t, depth = result.gauges["h_back_wall"]["time"], result.gauges["h_back_wall"]["depth"]

A run releases the GIL; progress goes to a tqdm bar (if tqdm is installed) or to your callback;
Ctrl-C stops it cleanly and leaves a readable HDF5 file. Errors from the solver arrive as
:class:`CaseError` (a bad key, its line) or :class:`SimulationError` (an instability, with the
cause) carrying the same message as the command line's.
"""
from ._native import CaseError, SimulationError, version as _rust_version
from ._case import Case
from ._result import Result, Snapshot, open
from ._run import resume, run
from ._ensemble import ensemble
from ._study import convergence

__version__ = _rust_version()
__all__ = ["Case", "CaseError", "Result", "SimulationError", "Snapshot", "convergence", "ensemble", "open", "resume", "run"]

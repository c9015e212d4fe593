"""Batch sweeps: many simulated sessions over a grid of configs, on a local process pool or a
Dask distributed cluster, deterministic and resumable.

    spec = load_spec("examples/sweep.toml")
    outcome = run_sweep(spec, "data", LocalEngine(workers=2))

`console.sweep.spec` reads the spec, `console.sweep.grid` expands it into cells and sessions (ids
and seeds), `console.sweep.engines` says what runs the sessions
(`local_pool`, `dask_engine`), `console.sweep.manifest` records how they
group into cells, `console.sweep.runner` ties it together. The sessions land in the ordinary
session store, so `export` and `analyze` read them like any others.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from console.sweep.dask_engine import DaskEngine
    from console.sweep.engines import Engine, InlineEngine
    from console.sweep.grid import Cell, SessionPlan, expand_grid, plan_sessions
    from console.sweep.local_pool import LocalEngine
    from console.sweep.runner import PreparedSweep, SweepOutcome, prepare_sweep, run_sweep
    from console.sweep.spec import SweepSpec, load_spec, parse_spec

# Each name is imported on first use, not with the package: a local pool's server must start
# before the heavy modules load (it loads them itself meanwhile, see `local_pool`), and
# `simulate` needs none of the sweep's runner, manifest or progress (pandas, rich).
_WHERE = {
    "DaskEngine": "dask_engine",
    "Engine": "engines",
    "InlineEngine": "engines",
    "LocalEngine": "local_pool",
    "Cell": "grid",
    "SessionPlan": "grid",
    "expand_grid": "grid",
    "plan_sessions": "grid",
    "PreparedSweep": "runner",
    "SweepOutcome": "runner",
    "prepare_sweep": "runner",
    "run_sweep": "runner",
    "SweepSpec": "spec",
    "load_spec": "spec",
    "parse_spec": "spec",
}


def __getattr__(name: str) -> Any:
    if name not in _WHERE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)


__all__ = [
    "Cell",
    "DaskEngine",
    "Engine",
    "InlineEngine",
    "LocalEngine",
    "PreparedSweep",
    "SessionPlan",
    "SweepOutcome",
    "SweepSpec",
    "expand_grid",
    "load_spec",
    "parse_spec",
    "plan_sessions",
    "prepare_sweep",
    "run_sweep",
]

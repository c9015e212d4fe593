"""`hmhe-console sweep SPEC.toml --data DIR [--workers W | --scheduler tcp://HOST:PORT]`.

Runs every session of a sweep spec (see `console.sweep.spec`, and `examples/sweep.toml`) that the
store does not hold complete yet, on a local process pool (default: one worker per core) or a Dask
distributed cluster. Running it again resumes: finished sessions are skipped, interrupted ones
continue. Exit status 0 when every session is complete, 1 when some failed (listed, and logged in
DATA/sweeps/<name>/failures.jsonl), 2 on bad input (nothing runs).
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import time
from collections.abc import Callable
from typing import TYPE_CHECKING

from console.commands.paths import path_option

if TYPE_CHECKING:  # the command's imports wait until it runs (console/cli.py loads it lazily)
    from rich.console import Console

    from console.sweep import DaskEngine, LocalEngine, PreparedSweep, SweepOutcome


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "spec", type=path_option("SPEC.toml"), metavar="SPEC.toml", help="the sweep spec"
    )
    parser.add_argument(
        "--data",
        type=path_option("--data"),
        default="data",
        help="session store folder (default ./data)",
    )
    engine = parser.add_mutually_exclusive_group()
    engine.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="W",
        help=f"local worker processes (default: one per core, here {_cores()})",
    )
    engine.add_argument(
        "--scheduler",
        metavar="tcp://HOST:PORT",
        help="run on this Dask distributed scheduler instead (workers share the --data path)",
    )
    parser.add_argument(
        "--dry-run", action="store_true", help="check the spec and show the plan; run nothing"
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument(
        "--report",
        type=path_option("--report"),
        metavar="DIR",
        help="then write the sweep's analysis (Fig. 6/7 per cell, ranking) to DIR/sweep-<name>/",
    )
    parser.add_argument(
        "--rank-by",
        default="mean_rating_final",
        metavar="MEASURE",
        help="what the report ranks cells by (default mean_rating_final; any <measure>_final "
        "or <measure>_mean of the generations table)",
    )


def run(args: argparse.Namespace) -> int:
    from rich.console import Console

    from console.sweep import load_spec, prepare_sweep, run_sweep

    out = Console(soft_wrap=True)
    spec = load_spec(args.spec)
    _check(args)
    # A local pool is made before the store is read: its server then loads what the sessions
    # need meanwhile (see console.sweep.local_pool).
    engine = None if args.dry_run else _engine(args)
    prepared = prepare_sweep(spec, args.data)
    n_done = len(prepared.plans) - len(prepared.to_run)
    out.print(
        f"sweep [bold]{spec.name}[/]: {len(prepared.cells)} cells, {len(prepared.plans)} sessions "
        f"({n_done} complete, {len(prepared.to_run)} to run) in {prepared.data_dir}"
    )
    if engine is None:
        _print_plan(out, prepared)
        return 0
    outcome = _run_stoppable(
        lambda: run_sweep(
            spec,
            args.data,
            engine,
            show_progress=not args.no_progress and sys.stderr.isatty(),
            prepared=prepared,
        ),
        engine,
        out,
    )
    _print_outcome(out, outcome, engine.description)
    if args.report is not None:
        from console.analysis.sweep_report import print_ranking, write_sweep_report

        _, ranking, files = write_sweep_report(
            prepared.data_dir, args.report, spec.name, rank_by=args.rank_by
        )
        print_ranking(out, spec.name, ranking, args.rank_by)
        out.print(f"report: {files[-1]}")
    if outcome.failures:
        log = outcome.directory / "failures.jsonl" if outcome.directory else "the sweep's folder"
        out.print(f"details in {log}; run the sweep again to retry")
        return 1
    return 0


def _check(args: argparse.Namespace) -> None:
    """The options' own rules, before anything is read or started."""
    from console.errors import ConsoleError

    if args.workers is not None and args.workers < 1:
        raise ConsoleError(f"--workers: must be at least 1, got {args.workers}")
    if args.scheduler is not None and not args.scheduler.startswith(("tcp://", "tls://")):
        raise ConsoleError(f"--scheduler: expected tcp://HOST:PORT, got {args.scheduler!r}")
    if args.report is not None:
        from console.analysis.sweep_cells import SUMMARIES

        if args.rank_by not in SUMMARIES:
            raise ConsoleError(f"--rank-by: {args.rank_by!r} is not one of: {', '.join(SUMMARIES)}")


def _engine(args: argparse.Namespace) -> DaskEngine | LocalEngine:
    from console.sweep import DaskEngine, LocalEngine

    if args.scheduler:
        return DaskEngine(args.scheduler)
    return LocalEngine(args.workers if args.workers is not None else _cores())


def _print_plan(out: Console, prepared: PreparedSweep) -> None:
    """--dry-run: each cell and how many of its sessions are complete or to resume."""
    from console.sweep.session_store import COMPLETE

    for cell in prepared.cells:
        states = [
            prepared.status[p.session_id] for p in prepared.plans if p.cell_id == cell.cell_id
        ]
        done = sum(state == COMPLETE for state in states)
        started = sum(state not in (None, COMPLETE) for state in states)
        out.print(
            f"  {cell.cell_id}  {cell.label()}  [{done}/{len(states)} complete"
            + (f", {started} to resume]" if started else "]"),
            markup=False,
        )


def _run_stoppable(
    sweep: Callable[[], SweepOutcome], engine: DaskEngine | LocalEngine, out: Console
) -> SweepOutcome:
    """Run the sweep with SIGTERM and SIGHUP (a dropped SSH link) stopping it as Ctrl-C does:
    the workers' sessions are interrupted cleanly and the next run resumes them."""
    from console.sweep import DaskEngine

    previous = {sig: signal.signal(sig, _interrupt) for sig in (signal.SIGTERM, signal.SIGHUP)}
    try:
        if isinstance(engine, DaskEngine):
            # Reach the scheduler before anything is written to the store.
            out.print(f"{engine.description}: {engine.workers()} worker threads")
        return sweep()
    finally:
        if isinstance(engine, DaskEngine):
            engine.close()
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _print_outcome(out: Console, outcome: SweepOutcome, engine: str) -> None:
    c = outcome.counts
    out.print(
        f"{c.done}/{c.total} sessions complete ({c.completed} run now, {outcome.resumed} of "
        f"them resumed; {c.skipped} already complete), {c.failed} failed on the {engine}"
    )
    ran = [r for r in outcome.results if r.outcome in ("completed", "resumed")]
    if ran:
        elapsed = time.monotonic() - c.started_at
        per = sum(r.seconds for r in ran) / len(ran)
        out.print(
            f"{len(ran)} sessions in {elapsed / 60:.1f} min ({60 * len(ran) / elapsed:.1f} per "
            f"minute; {per:.1f} s each on its worker)"
        )

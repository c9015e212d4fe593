"""`hmhe-console simulate`: whole sessions with simulated participants, on W worker processes.

    hmhe-console simulate --participants 8 --conditions hmhe,iec --generations 10 \
        --trial-seconds 100 --subject approacher --seed 1 --data data --workers 2 [--resume]

Every (participant, condition) pair is one session `<participant>_<condition>`, seeded by the
rule in `console.seeds`, so the tables are the same whatever `--workers`. The sessions are
tasks of the engine that runs sweeps (`console.sweep.engines`): with one worker, one after
another in this process; with more, a pool of worker processes (`console.sweep.local_pool`),
each running one session at a time and dying with the parent. SIGINT/SIGTERM/SIGHUP stop every
session at its next tick with its tables flushed and its status "interrupted"; `--resume`
continues them (and skips the complete ones).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from console.commands.paths import path_option
from console.errors import ConsoleError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--participants",
        default="2",
        help="a count N (S01..SN), a list P01,P02 or a range P01..P08 (default 2)",
    )
    parser.add_argument("--conditions", default="hmhe,iec", help="hmhe, iec or both (default)")
    parser.add_argument("--generations", type=int, help="override protocol.generations")
    parser.add_argument("--trial-seconds", type=float, help="override protocol.trial_seconds")
    parser.add_argument(
        "--subject",
        default="approacher",
        help="simulated participant: approacher, chaser, socialite, keeper, turncoat, fickle, "
        "midrange, watcher, anchorer or package.module:Class",
    )
    parser.add_argument("--seed", type=int, default=0, help="study seed (default 0)")
    parser.add_argument(
        "--data",
        type=path_option("--data"),
        default="data",
        help="session store folder (default ./data)",
    )
    parser.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    parser.add_argument(
        "--config", type=path_option("--config"), help="TOML config file (see config/example.toml)"
    )
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override one config key, e.g. evolution.pool_size=14 (TOML value; repeatable)",
    )
    parser.add_argument(
        "--resume", action="store_true", help="continue interrupted sessions, skip complete ones"
    )
    parser.add_argument(
        "--quiet", action="store_true", help="print nothing but failures (no progress, no table)"
    )


def parse_overrides(pairs: list[str]) -> dict[str, Any]:
    """`KEY=VALUE` strings to a dict; VALUE is read as TOML (bare words as strings)."""
    import tomllib

    out: dict[str, Any] = {}
    for pair in pairs:
        key, sep, raw = pair.partition("=")
        if not sep or not key.strip():
            raise ConsoleError(f"--set {pair!r}: expected KEY=VALUE")
        try:
            value = tomllib.loads(f"v = {raw}")["v"]
        except tomllib.TOMLDecodeError:
            value = raw
        out[key.strip()] = value
    return out


def _jobs(args: argparse.Namespace) -> tuple[list[tuple[str, str]], Any]:
    from console.config import check_condition, load_config
    from console.ids import expand_participants
    from console.run.headless import check_subject

    participants = expand_participants(args.participants)
    conditions = [c.strip() for c in args.conditions.split(",") if c.strip()]
    if not conditions:
        raise ConsoleError("--conditions: give hmhe, iec or both")
    for c in conditions:
        check_condition(c)
    if len(set(conditions)) != len(conditions):
        raise ConsoleError("--conditions: a condition is repeated")
    overrides = parse_overrides(args.set)
    # Every --set value is checked as given, before a flag of the same key replaces it: a bad
    # value is a mistake in the command line even when a flag makes it moot.
    load_config(args.config, overrides)
    if args.generations is not None:
        overrides["protocol.generations"] = args.generations
    if args.trial_seconds is not None:
        overrides["protocol.trial_seconds"] = args.trial_seconds
    config = load_config(args.config, overrides)
    check_subject(args.subject)
    return [(p, c) for p in participants for c in conditions], config


def _check_existing(folders: list[Path], args: argparse.Namespace, config: Any) -> None:
    """Sessions already in the store: refused without --resume; with it, each must be the
    session this run would start (same settings, and not a copy put in another's place)."""
    from console.run.headless import check_same_run
    from console.store import session_meta, session_status, sessions_dir

    existing = [folder for folder in folders if session_status(folder) is not None]
    if not args.resume:
        if existing:
            raise ConsoleError(
                f"{len(existing)} session(s) already in {sessions_dir(args.data)} "
                f"(e.g. {existing[0].name}); use --resume to continue them, or another --data"
            )
        return
    for folder in existing:
        check_same_run(folder, config, args.subject, args.seed)
        named = (session_meta(folder) or {}).get("session_id")
        if named != folder.name:  # a copy put in this one's place: its data are another's
            raise ConsoleError(
                f"{folder}: its session.json says it is session {named!r}; move it out of "
                f"{folder.parent} (resume it alone with `resume --allow-renamed`)"
            )


def _progress_bar(console: Any, quiet: bool) -> Any:
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    return Progress(
        TextColumn("simulate"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("ratings"),
        TimeElapsedColumn(),
        TextColumn("eta"),
        TimeRemainingColumn(),
        console=console,
        disable=quiet,
        transient=False,
    )


def _engine(workers: int) -> Any:
    """One session after another in this process, or a pool of worker processes (made first
    thing: the pool's server then loads what sessions need while the command checks)."""
    from console.sweep import InlineEngine, LocalEngine

    if workers < 1:
        raise ConsoleError("--workers: must be >= 1")
    return InlineEngine() if workers == 1 else LocalEngine(workers)


def run(args: argparse.Namespace) -> int:
    # Imported here: the console's other commands (and --help) do without the session runner.
    from rich.console import Console

    from console.run.signals import stop_on_signals
    from console.store import StoreError, sessions_dir
    from console.sweep.simulation import run_simulation, simulation_tasks

    engine = _engine(args.workers)
    jobs, config = _jobs(args)
    tasks = simulation_tasks(
        jobs, str(args.data), config.to_dict(), args.subject, args.seed, resume=args.resume
    )
    _check_existing([sessions_dir(args.data) / t.plan.session_id for t in tasks], args, config)
    per_session = config.protocol.generations * config.evolution.n_rated
    console = Console(stderr=True)
    started = time.perf_counter()
    with stop_on_signals() as stop, _progress_bar(console, args.quiet) as progress:
        bar = progress.add_task("ratings", total=per_session * len(tasks))
        done_by: dict[str, int] = {}

        def advance(sid: str, done: int, total: int = 0) -> None:
            done_by[sid] = done
            progress.update(bar, completed=sum(done_by.values()))

        def ended(result: Any) -> None:
            if result.status == "complete":  # a skipped one reports no ratings: fill it
                advance(result.session_id, per_session)

        outcome = run_simulation(
            tasks,
            engine,
            stop,
            on_progress=advance,
            on_session=ended,
            on_note=lambda message: console.print(message, markup=False, highlight=False),
        )
    if outcome.fatal is not None:
        raise StoreError(outcome.fatal)
    wall = time.perf_counter() - started
    if args.quiet:  # nothing but what went wrong
        for sid, message in outcome.failures:
            console.print(f"{sid}: {message}", markup=False, highlight=False)
        if stop:
            console.print(f"stopped by {stop.reason}, resume with --resume", markup=False)
    else:
        _summary(console, outcome.results, outcome.failures, wall, stop.reason)
    if stop:
        return 130
    failed = outcome.failures or any(r.status != "complete" for r in outcome.results)
    return 1 if failed else 0


def _summary(
    console: Any,
    results: list[Any],
    failures: list[tuple[str, str]],
    wall: float,
    stopped: str | None,
) -> None:
    from rich.table import Table

    table = Table(title="simulated sessions", title_justify="left")
    for col in (
        "session",
        "status",
        "ratings",
        "generations",
        "mean rating (last)",
        "max fitness (last)",
        "ticks",
        "wall s",
    ):
        table.add_column(col, justify="left" if col in ("session", "status") else "right")
    for r in sorted(results, key=lambda r: r.session_id):
        status = (
            "complete (skipped)" if r.skipped else r.status + (" (resumed)" if r.resumed else "")
        )
        table.add_row(
            r.session_id,
            status,
            str(r.ratings),
            str(r.generations),
            "" if r.mean_rating_last is None else f"{r.mean_rating_last:.3f}",
            "" if r.max_fitness_last is None else f"{r.max_fitness_last:.3f}",
            str(r.ticks),
            f"{r.wall_s:.1f}",
        )
    for sid, _message in failures:
        table.add_row(sid, "failed", "", "", "", "", "", "")
    console.print(table)
    for sid, message in failures:
        console.print(f"{sid}: {message}", markup=False, highlight=False)
    ticks = sum(r.ticks for r in results)
    console.print(
        f"{len(results)} session(s), {ticks} control ticks in {wall:.1f} s"
        + (f"; stopped by {stopped}, resume with --resume" if stopped else "")
    )

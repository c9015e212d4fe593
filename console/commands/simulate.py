"""`hmhe-console simulate`: whole sessions with simulated participants, on W worker processes.

    hmhe-console simulate --participants 8 --conditions hmhe,iec --generations 10 \
        --trial-seconds 100 --subject approacher --seed 1 --data data --workers 2 [--resume]

Every (participant, condition) pair is one session `<participant>_<condition>`, seeded by the
rule in `console.seeds`, so the tables are the same whatever `--workers`. Workers are separate
processes started with "spawn" (pybullet and fork do not mix); each runs one session at a time
and dies with the parent. SIGINT/SIGTERM/SIGHUP stop every session at its next tick with its
tables flushed and its status "interrupted"; `--resume` continues them (and skips the complete
ones).
"""

from __future__ import annotations

import argparse
import contextlib
import multiprocessing as mp
import queue as queue_module
import time
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path
from typing import Any

from console.commands.paths import path_option
from console.errors import ConsoleError

_worker_stop: Any = None
_worker_progress: Any = None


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
        help="simulated participant: approacher, chaser, socialite or package.module:Class",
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
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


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
    if args.workers < 1:
        raise ConsoleError("--workers: must be >= 1")
    overrides = parse_overrides(args.set)
    if args.generations is not None:
        overrides["protocol.generations"] = args.generations
    if args.trial_seconds is not None:
        overrides["protocol.trial_seconds"] = args.trial_seconds
    config = load_config(args.config, overrides)
    check_subject(args.subject)
    return [(p, c) for p in participants for c in conditions], config


def _init_worker(stop: Any, progress: Any) -> None:
    import signal

    global _worker_stop, _worker_progress
    _worker_stop, _worker_progress = stop, progress
    _die_with_parent()
    # The parent turns signals into `stop`; a worker must not die of the terminal's SIGINT
    # before it has flushed its session.
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, signal.SIG_IGN)


def _die_with_parent() -> None:
    """Linux: a worker whose parent was killed (SIGKILL leaves no time to stop it) dies too,
    instead of running on and holding its session's lock against the `--resume` that follows."""
    import ctypes
    import os
    import signal

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return
    if os.getppid() == 1:  # the parent was already gone before prctl took effect
        os._exit(1)


def _run_one(job: dict[str, Any]) -> Any:
    """One session (in a worker process, or in this one with --workers 1)."""
    from console.run.headless import run_session
    from console.run.signals import StopRequest

    stop = job.pop("stop", None)
    if stop is None:
        stop = StopRequest()
        if _worker_stop is not None:
            stop.also_watch(_worker_stop)
    on_rating = job.pop("on_rating", None)
    if on_rating is None and _worker_progress is not None:
        key = (job["participant_id"], job["condition"])

        def on_rating(done: int, total: int) -> None:
            _worker_progress.put((key, done, total))

    return run_session(stop=stop, on_rating=on_rating, **job)


def run(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    from console.run.headless import check_same_run, simulated_session_id
    from console.run.signals import stop_on_signals
    from console.store import StoreError, session_meta, session_status, sessions_dir

    jobs, config = _jobs(args)
    data = Path(args.data)
    folders = [sessions_dir(data) / simulated_session_id(p, c) for p, c in jobs]
    existing = [folder for folder in folders if session_status(folder) is not None]
    if args.resume:
        for folder in existing:
            check_same_run(folder, config, args.subject, args.seed)
            named = (session_meta(folder) or {}).get("session_id")
            if named != folder.name:  # a copy put in this one's place: its data are another's
                raise ConsoleError(
                    f"{folder}: its session.json says it is session {named!r}; move it out of "
                    f"{folder.parent} (resume it alone with `resume --allow-renamed`)"
                )
    elif existing:
        raise ConsoleError(
            f"{len(existing)} session(s) already in {sessions_dir(data)} "
            f"(e.g. {existing[0].name}); use --resume to continue them, or another --data"
        )
    per_session = config.protocol.generations * config.evolution.n_rated
    console = Console(stderr=True)
    results: list[Any] = []
    fatal: StoreError | None = None
    failures: list[tuple[str, str]] = []
    started = time.perf_counter()
    base = {
        "data_dir": str(data),
        "subject": args.subject,
        "config": config.to_dict(),
        "seed": args.seed,
        "resume": args.resume,
    }
    progress = Progress(
        TextColumn("simulate"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("ratings"),
        TimeElapsedColumn(),
        TextColumn("eta"),
        TimeRemainingColumn(),
        console=console,
        disable=args.quiet,
        transient=False,
    )
    with stop_on_signals() as stop, progress:
        bar = progress.add_task("ratings", total=per_session * len(jobs))
        done_by: dict[tuple[str, str], int] = {}

        def advance(key: tuple[str, str], done: int) -> None:
            done_by[key] = done
            progress.update(bar, completed=sum(done_by.values()))

        if args.workers == 1:
            for p, c in jobs:
                if stop:
                    break
                key = (p, c)
                job = {
                    **base,
                    "participant_id": p,
                    "condition": c,
                    "stop": stop,
                    "on_rating": lambda d, t, key=key: advance(key, d),
                }
                try:
                    results.append(_run_one(job))
                except StoreError as exc:
                    fatal = exc  # a full or failing disk: every further session would fail too
                    break
                except ConsoleError as exc:
                    failures.append((simulated_session_id(p, c), str(exc)))
                advance(
                    key,
                    per_session
                    if results and results[-1].status == "complete"
                    else done_by.get(key, 0),
                )
        else:
            ctx = mp.get_context("spawn")
            stop_event = ctx.Event()
            queue = ctx.Queue()  # per-rating progress from the workers
            with ProcessPoolExecutor(
                max_workers=args.workers,
                mp_context=ctx,
                initializer=_init_worker,
                initargs=(stop_event, queue),
            ) as pool:
                futures: dict[Future[Any], tuple[str, str]] = {
                    pool.submit(_run_one, {**base, "participant_id": p, "condition": c}): (p, c)
                    for p, c in jobs
                }
                pending = set(futures)
                while pending:
                    finished, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
                    with contextlib.suppress(queue_module.Empty):
                        while True:
                            key, done, _total = queue.get_nowait()
                            advance(key, done)
                    if stop and not stop_event.is_set():
                        stop_event.set()
                        for f in pending:
                            f.cancel()
                    for f in finished:
                        key = futures[f]
                        if f.cancelled():
                            continue
                        try:
                            result = f.result()
                            results.append(result)
                            if result.status == "complete":
                                advance(key, per_session)
                        except StoreError as exc:
                            fatal = fatal or exc
                            stop.set("a store error")
                        except ConsoleError as exc:
                            failures.append((f"{key[0]}_{key[1]}", str(exc)))
                        except Exception as exc:  # noqa: BLE001 - one session's crash is reported
                            failures.append((f"{key[0]}_{key[1]}", f"{type(exc).__name__}: {exc}"))
            queue.close()
    if fatal is not None:
        raise fatal
    _summary(console, results, failures, time.perf_counter() - started, stop.reason)
    if stop:
        return 130
    return 1 if failures or any(r.status != "complete" for r in results) else 0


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

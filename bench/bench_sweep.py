"""Batch sweeps and `simulate` on 1 and 2 local workers: scaling ratios measured in one run.

    .venv/bin/python bench/bench_sweep.py [--cells 2] [--replicates 4] [--generations 3]
        [--trial-seconds 3] [--repeat 3] [--probes 1000] [--no-simulate] [--no-dask]

Each ratio is against a baseline measured in the same run: the sweep on the local pool with one
worker, and the `simulate` command with `--workers 1`. The ratio is the baseline's wall time
over the two-worker run's (2.0 is perfect on 2 cores; the target is 1.8x). Each configuration
runs `--repeat` times, interleaved (1 worker, 2 workers, 1, 2, ...) so a change in the
machine's load falls on both; every pair's ratio is printed, then the median and the spread.

The grid: `--cells` values of `evolution.estimator` x `--replicates` replicates of
"approacher", HMHE, pool 14, `--generations` generations x 7 trials of `--trial-seconds`
simulated seconds (defaults: 2 x 4 = 8 short sessions, where starting the workers weighs most).
The sweep runs in this process (`run_sweep`), after the pool's server has been started once
(as a command does, overlapped with its checks); its "start" is the time from the call to the
first session starting on a worker (checks, manifest, and the workers' start-up). `simulate`
runs as the user runs it, a fresh `python -m console.cli simulate` process per run (imports
and all), with as many sessions (participants S01..SN, HMHE). Dask runs the sweep on a
LocalCluster of 2 single-thread worker processes on 127.0.0.1 (the cluster's own start
excluded, as a real cluster is already up). The engines' own cost per task is the slope of
wall time over probe tasks that run no session (`console.sweep.task:probe`), 2 workers. Every
run writes a fresh store in a temporary folder.

The machine may be shared, so each sweep line also says how much CPU the sessions got: their
summed CPU time over wall time x workers. A ratio below target with a low CPU share means other
processes held the cores, not that the pool failed to use them.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from console.sweep import DaskEngine, Engine, LocalEngine, parse_spec, run_sweep  # noqa: E402
from console.sweep.grid import SessionPlan  # noqa: E402
from console.sweep.spec import SweepSpec  # noqa: E402
from console.sweep.task import SessionTask, TaskResult  # noqa: E402

ESTIMATORS = ("paper", "idw", "nearest")


def sweep_spec(cells: int, replicates: int, generations: int, trial_seconds: float) -> SweepSpec:
    return parse_spec(
        {
            "sweep": {
                "name": "bench",
                "conditions": ["hmhe"],
                "subjects": ["approacher"],
                "replicates": replicates,
                "generations": generations,
                "trial_seconds": trial_seconds,
                "seed": 11,
            },
            "grid": {"evolution.pool_size": [14], "evolution.estimator": list(ESTIMATORS[:cells])},
        }
    )


@dataclass
class Timing:
    wall: float  # seconds, the whole run as the user waits for it
    start: float = 0.0  # seconds from the run's start to the first session starting
    session_wall: float = 0.0  # mean seconds per session on its worker
    session_cpu: float = 0.0  # mean CPU seconds per session


class Recording:
    """An engine that notes when each result reaches the caller."""

    def __init__(self, engine: Engine) -> None:
        self.engine = engine
        self.description = engine.description
        self.arrivals: list[tuple[float, TaskResult]] = []

    def workers(self) -> int:
        return self.engine.workers()

    def run(self, tasks: Sequence[SessionTask], on_result: Any, on_note: Any, **kw: Any) -> None:
        def record(result: TaskResult) -> None:
            self.arrivals.append((time.perf_counter(), result))
            on_result(result)

        self.engine.run(tasks, record, on_note, **kw)


def timed_sweep(spec: SweepSpec, engine: Engine) -> Timing:
    folder = tempfile.mkdtemp(prefix="bench-sweep-")
    recording = Recording(engine)
    try:
        start = time.perf_counter()
        outcome = run_sweep(spec, folder, recording, show_progress=False)
        wall = time.perf_counter() - start
        if outcome.failures:
            first = outcome.failures[0].error.splitlines()[0]
            raise SystemExit(f"bench: {len(outcome.failures)} sessions failed: {first}")
        arrivals = recording.arrivals
        return Timing(
            wall=wall,
            start=min(at - r.seconds for at, r in arrivals) - start,
            session_wall=statistics.fmean(r.seconds for _, r in arrivals),
            session_cpu=statistics.fmean(r.cpu_seconds for _, r in arrivals),
        )
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def timed_simulate(sessions: int, generations: int, trial_seconds: float, workers: int) -> Timing:
    folder = tempfile.mkdtemp(prefix="bench-simulate-")
    argv = [
        sys.executable, "-m", "console.cli", "simulate", "--participants", str(sessions),
        "--conditions", "hmhe", "--generations", str(generations),
        "--trial-seconds", str(trial_seconds), "--subject", "approacher", "--seed", "11",
        "--set", "evolution.pool_size=14", "--data", folder, "--workers", str(workers), "--quiet",
    ]  # fmt: skip
    try:
        start = time.perf_counter()
        proc = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, check=False)
        wall = time.perf_counter() - start
        if proc.returncode != 0:
            raise SystemExit(f"bench: simulate exited {proc.returncode}: {proc.stderr[-500:]}")
        return Timing(wall=wall)
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def probe_tasks(n: int, folder: str) -> list[SessionTask]:
    return [
        SessionTask(
            data_dir=folder,
            plan=SessionPlan(f"p{i}", f"p{i}", "c0", "hmhe", "approacher", 1, i),
            config={},
            runner="console.sweep.task:probe",
        )
        for i in range(n)
    ]


def probe_cost(engine: Engine, n: int) -> float:
    """Seconds per task of the engine itself: the slope of wall time over n and 10 + n probe
    tasks, so starting the workers cancels out."""

    def wall(count: int) -> float:
        folder = tempfile.mkdtemp(prefix="bench-probe-")
        try:
            done: list[object] = []
            start = time.perf_counter()
            engine.run(probe_tasks(count, folder), done.append, lambda note: None)
            assert len(done) == count
            return time.perf_counter() - start
        finally:
            shutil.rmtree(folder, ignore_errors=True)

    return (wall(10 + n) - wall(10)) / n


def pairs(
    repeat: int, one: Callable[[], Timing], two: Callable[[], Timing]
) -> list[tuple[Timing, Timing]]:
    """`repeat` (1-worker, 2-worker) pairs, run one after the other."""
    return [(one(), two()) for _ in range(repeat)]


def report(name: str, runs: list[tuple[Timing, Timing]], sessions: int, cpu: bool) -> float:
    """Print each pair and the ratios' median and spread; returns the median ratio."""
    ratios = [a.wall / b.wall for a, b in runs]
    print(f"  {name}")
    for k, (a, b) in enumerate(runs, 1):
        line = f"    run {k}: 1 worker {a.wall:6.2f} s, 2 workers {b.wall:6.2f} s"
        line += f" -> {ratios[k - 1]:.2f}x"
        if cpu:
            share_a = sessions * a.session_cpu / a.wall
            share_b = sessions * b.session_cpu / (2 * b.wall)
            line += (
                f" | start {a.start:.2f} / {b.start:.2f} s | per session {a.session_wall:.2f} /"
                f" {b.session_wall:.2f} s wall, {a.session_cpu:.2f} / {b.session_cpu:.2f} s CPU"
                f" | CPU got {share_a:.0%} of 1, {share_b:.0%} of 2"
            )
        print(line)
    median = statistics.median(ratios)
    print(
        f"    ratio median {median:.2f}x, spread {min(ratios):.2f}-{max(ratios):.2f}x "
        f"over {len(ratios)} runs (target >= 1.8x)"
    )
    return median


def dask_lines(
    spec: SweepSpec, repeat: int, probes: int, pool_wall: float, pool_cost: float
) -> None:
    from distributed import LocalCluster

    start = time.perf_counter()
    with LocalCluster(
        n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        cluster_start = time.perf_counter() - start
        engine = DaskEngine(cluster.scheduler_address)
        try:
            engine.workers()  # connect before timing
            walls = [timed_sweep(spec, engine).wall for _ in range(repeat)]
            cost = probe_cost(engine, probes)
        finally:
            engine.close()
    best = min(walls)
    print(
        f"  Dask LocalCluster, 2 workers: best {best:.2f} s ({pool_wall / best:.2f}x the 2-worker "
        f"pool's best); cluster start {cluster_start:.1f} s (excluded); cost per task "
        f"{1000 * cost:.2f} ms (pool {1000 * pool_cost:.2f} ms)"
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, default=2, choices=range(1, len(ESTIMATORS) + 1))
    parser.add_argument("--replicates", type=int, default=4)
    parser.add_argument("--generations", type=int, default=3)
    parser.add_argument("--trial-seconds", type=float, default=3.0)
    parser.add_argument("--repeat", type=int, default=3, help="1-worker/2-worker pairs per engine")
    parser.add_argument("--probes", type=int, default=1000)
    parser.add_argument("--no-simulate", action="store_true", help="skip the simulate command")
    parser.add_argument("--no-dask", action="store_true", help="skip the Dask LocalCluster")
    args = parser.parse_args()

    spec = sweep_spec(args.cells, args.replicates, args.generations, args.trial_seconds)
    n = args.cells * args.replicates
    print(
        f"sweep benchmark: {args.cells} cells x {args.replicates} replicates = {n} sessions of "
        f"{args.generations} generations x 7 trials of {args.trial_seconds:g} s (simulated), "
        f"{os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}"
    )
    # The pool's server starts once per process (a command pays it once, meanwhile checking the
    # store); started here before the timed runs, so that the first of them does not carry it.
    start = time.perf_counter()
    probe_cost(LocalEngine(1), 1)
    print(f"  pool server start and a first probe: {time.perf_counter() - start:.2f} s (excluded)")
    sweep_runs = pairs(
        args.repeat,
        lambda: timed_sweep(spec, LocalEngine(1)),
        lambda: timed_sweep(spec, LocalEngine(2)),
    )
    report("sweep, local pool (in this process)", sweep_runs, n, cpu=True)
    if not args.no_simulate:
        sim = [args.generations, args.trial_seconds]
        simulate_runs = pairs(
            args.repeat,
            lambda: timed_simulate(n, *sim, workers=1),  # type: ignore[arg-type]
            lambda: timed_simulate(n, *sim, workers=2),  # type: ignore[arg-type]
        )
        report("simulate command (a fresh process per run)", simulate_runs, n, cpu=False)
    cost = probe_cost(LocalEngine(2), args.probes)
    if not args.no_dask:
        best_pool = min(b.wall for _, b in sweep_runs)
        dask_lines(spec, args.repeat, args.probes, best_pool, cost)
    else:
        print(f"  local pool cost per task (slope over {args.probes} probes): {1000 * cost:.2f} ms")
    print(f"  load average after: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

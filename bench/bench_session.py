"""Simulated sessions: wall time, peak memory, and what the session costs beyond the world.

Each measurement is one whole simulated HMHE session (`console.run.headless.run_session`, the
"approacher" participant, questionnaire every 3 generations, telemetry on) in a fresh
subprocess, so its peak RSS is its own. Trials always run to the time limit
(`protocol.min_trial_seconds = trial_seconds`), so trial length is what is varied.

Inside the session the time is split by instrumenting, in the same run:
- world: `sim.World.step` (physics + sensors + Motor-Agent network + snapshot), the baseline;
- participant: the simulated participant's command / wants_to_rate / rate / answer;
- session: everything else: the protocol, telemetry streaming, behaviour features, the journal
  (fsync per answer), the Parquet tables, the evolutionary core (SOM, estimation, breeding).
"session overhead" = session / world (target < 10 %). Times are CPU seconds of the process
(pybullet DIRECT runs in it), steadier than wall time on a shared machine; wall time is given too.

Imports are done, and one world built, before the timing starts. Memory: peak RSS after that
(setup) and at the end of the session; flat
memory means the end figure does not grow with trial length or generation count.

Per generation (a series of 50 generations x 5 s trials in one session): the session's CPU
time in each generation beyond the world and the participant, and the pause after each
generation's last rating (wall time of that `submit_rating`: tell, journal, tables), for
generations 1..50, with the ratio of the last five to the first five, and the ratio of the
medians of generations 40-49 and 2-11 (steadier: no warm-up, no session end, the same number
of questionnaires).

    .venv/bin/python bench/bench_session.py         # overhead at 20 s and 100 s, 50-gen series
    .venv/bin/python bench/bench_session.py --full  # also the growth series (longer)
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from console.config import ExperimentConfig

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def one(generations: int, seconds: float) -> dict[str, float]:
    """Run one session in this process and measure it."""
    # Imported here: only the measuring subprocess (`--one`) loads the console.
    import resource

    from console.config import ExperimentConfig
    from console.run.headless import run_session

    timers = {"world": 0.0, "participant": 0.0}
    clock = time.process_time
    start = {"cpu": 0.0}  # the process time the session starts at, set below
    _time_world_and_participant(timers, clock)
    per_generation = _time_generations(timers, start, clock)
    config = ExperimentConfig().with_overrides(
        {
            "protocol.generations": generations,
            "protocol.trial_seconds": seconds,
            "protocol.min_trial_seconds": seconds,
        }
    )
    _warm_up(config)
    timers["world"] = 0.0
    setup_rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    with tempfile.TemporaryDirectory() as data:
        wall, cpu = time.perf_counter(), clock()
        start["cpu"] = cpu
        result = run_session(data, "B01", "hmhe", "approacher", config, seed=1)
        cpu, wall = clock() - cpu, time.perf_counter() - wall
        folder = result.path
        sizes = {p.name: p.stat().st_size for p in folder.iterdir() if p.is_file()}
        sizes["telemetry"] = sum(p.stat().st_size for p in folder.glob("telemetry/*.parquet"))
    peak_rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    session = cpu - timers["world"] - timers["participant"]
    return {
        "generations": generations,
        "trial_s": seconds,
        "ticks": result.ticks,
        "wall_s": wall,
        "cpu_s": cpu,
        "world_s": timers["world"],
        "participant_s": timers["participant"],
        "session_s": session,
        "overhead_pct": 100 * session / timers["world"],
        "overhead_with_participant_pct": 100 * (session + timers["participant"]) / timers["world"],
        "setup_rss_mb": setup_rss,
        "peak_rss_mb": peak_rss,
        "journal_mb": sizes.get("journal.jsonl", 0) / 2**20,
        "telemetry_mb": sizes["telemetry"] / 2**20,
        "per_generation": per_generation,
    }


def _time_world_and_participant(timers: dict[str, float], clock: Callable[[], float]) -> None:
    """Add the time spent in `sim.World.step` to timers["world"], and in the simulated
    participant's methods to timers["participant"], for every world and participant made from
    now on."""
    import console.run.player as player
    import sim
    import sim.participants as participants

    class TimedWorld(sim.World):
        def step(self, command=None):  # type: ignore[no-untyped-def]
            t = clock()
            try:
                return super().step(command)
            finally:
                timers["world"] += clock() - t

    def timed(method):  # type: ignore[no-untyped-def]
        def wrapper(*a, **k):  # type: ignore[no-untyped-def]
            t = clock()
            try:
                return method(*a, **k)
            finally:
                timers["participant"] += clock() - t

        return wrapper

    load = participants.load_participant

    def timed_load(spec: str, seed: int):  # type: ignore[no-untyped-def]
        p = load(spec, seed)
        for name in ("command", "wants_to_rate", "rate", "answer", "state_dict"):
            setattr(p, name, timed(getattr(p, name)))
        return p

    sim.World = TimedWorld  # run_session looks World up in sim when it is called
    # The session's player bound load_participant when it was imported: replace its name too.
    participants.load_participant = player.load_participant = timed_load


def _time_generations(
    timers: dict[str, float], start: dict[str, float], clock: Callable[[], float]
) -> list[dict[str, float]]:
    """A list that gets, at each generation's last rating, the session's CPU time in that
    generation beyond the world and the participant and the pause that rating took."""
    from console.protocol import ExperimentProtocol

    per_generation: list[dict[str, float]] = []
    mark = {"session": 0.0}
    submit = ExperimentProtocol.submit_rating

    def timed_submit(self, *a, **k):  # type: ignore[no-untyped-def]
        before = self.generation
        t = time.perf_counter()
        try:
            return submit(self, *a, **k)
        finally:
            if self.generation != before:  # this was the generation's last rating
                pause = time.perf_counter() - t
                spent = clock() - start["cpu"] - timers["world"] - timers["participant"]
                per_generation.append({"pause_s": pause, "session_s": spent - mark["session"]})
                mark["session"] = spent

    ExperimentProtocol.submit_rating = timed_submit  # type: ignore[method-assign]
    return per_generation


def _warm_up(config: ExperimentConfig) -> None:
    """Everything imported and one world built, so the session's figures are its own."""
    # pandas too: pyarrow loads it on its first conversion from Python objects.
    import numpy as np
    import pandas  # noqa: F401
    import pyarrow.ipc  # noqa: F401
    import pyarrow.parquet  # noqa: F401

    import hmhe  # noqa: F401
    import questionnaires  # noqa: F401
    import sim
    import sim.features  # noqa: F401

    with sim.World(config.world, seed=0) as w:
        w.reset(np.zeros(28))
        w.step(sim.HumanCommand())


def measure(generations: int, seconds: float) -> dict[str, float]:
    """`one` in a fresh subprocess (so peak RSS is the session's own)."""
    out = subprocess.run(
        [sys.executable, __file__, "--one", str(generations), str(seconds)],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def row(r: dict[str, float]) -> str:
    return (
        f"| {r['generations']:>3} | {r['trial_s']:>5.0f} | {r['ticks']:>7} | {r['wall_s']:>7.1f} "
        f"| {r['world_s']:>7.1f} | {r['participant_s']:>6.1f} | {r['session_s']:>6.2f} "
        f"| {r['overhead_pct']:>5.1f} % | {r['overhead_with_participant_pct']:>5.1f} % "
        f"| {r['setup_rss_mb']:>5.0f} | {r['peak_rss_mb']:>5.0f} | {r['journal_mb']:>5.2f} "
        f"| {r['telemetry_mb']:>5.1f} |"
    )


HEADER = (
    "| gens | trial s | ticks | wall s | world cpu s | participant cpu s | session cpu s "
    "| session / world | incl. participant | setup RSS MB | peak RSS MB | journal MB "
    "| telemetry MB |\n" + "|---" * 13 + "|"
)


def series(per_generation: list[dict[str, float]]) -> str:
    """The per-generation table (generations 1, 5, 10, ..., 50) and the last/first ratios."""
    lines = [
        "| generation | session cpu ms | pause after last rating ms |",
        "|---|---|---|",
    ]
    for g in sorted({1, *range(5, len(per_generation) + 1, 5)}):
        r = per_generation[g - 1]
        lines.append(f"| {g:>3} | {1e3 * r['session_s']:>7.1f} | {1e3 * r['pause_s']:>7.1f} |")

    def mean(key: str, part: list[dict[str, float]]) -> float:
        return sum(r[key] for r in part) / len(part)

    first, last = per_generation[:5], per_generation[-5:]
    lines.append(
        f"\nlast 5 / first 5 generations: session cpu x"
        f"{mean('session_s', last) / mean('session_s', first):.2f}, pause after the last rating x"
        f"{mean('pause_s', last) / mean('pause_s', first):.2f}"
    )
    # Steadier on a shared machine: medians of ten generations each, without generation 1 (the
    # first of everything) and the last (it completes the session); generations 2-11 and 40-49
    # each hold three questionnaires (every 3 generations).
    if len(per_generation) >= 50:

        def median(key: str, part: list[dict[str, float]]) -> float:
            return statistics.median(r[key] for r in part)

        early, late = per_generation[1:11], per_generation[39:49]
        lines.append(
            "median of generations 40-49 / 2-11: session cpu x"
            f"{median('session_s', late) / median('session_s', early):.2f}, pause after the "
            f"last rating x{median('pause_s', late) / median('pause_s', early):.2f}"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--full", action="store_true", help="100 s trials, longer series")
    parser.add_argument(
        "--one", nargs=2, metavar=("GENERATIONS", "SECONDS"), help=argparse.SUPPRESS
    )
    args = parser.parse_args()
    if args.one:
        print(json.dumps(one(int(args.one[0]), float(args.one[1]))))
        return
    print("session overhead at 20 s and 100 s trials (pool 35, 7 rated)")
    print(HEADER)
    at20, at100 = measure(10, 20.0), measure(3, 100.0)
    print(row(at20), flush=True)
    print(row(at100), flush=True)
    print(
        f"session overhead beyond World.step: {at20['overhead_pct']:.1f} % at 20 s trials, "
        f"{at100['overhead_pct']:.1f} % at 100 s (target < 10 %)"
    )
    print("\ncost per generation, one session of 50 generations x 5 s trials")
    long = measure(50, 5.0)
    print(row(long))
    print(series(long["per_generation"]), flush=True)
    if not args.full:
        return
    headline = at20
    lengths = (25.0, 50.0, 100.0)
    gens = (2, 5, 10)
    base_s = lengths[0]
    print(f"\ngrowth with trial length (2 generations)\n{HEADER}")
    by_length = [measure(2, s) for s in lengths]
    for r in by_length:
        print(row(r), flush=True)
    print(f"\ngrowth with generations ({base_s:.0f} s trials)\n{HEADER}")
    by_gens = [measure(g, base_s) for g in gens]
    for r in by_gens:
        print(row(r), flush=True)
    span = by_length[-1]["ticks"] / by_length[0]["ticks"]
    print(
        f"\ntrial length x{lengths[-1] / lengths[0]:.0f} (ticks x{span:.1f}): wall "
        f"x{by_length[-1]['wall_s'] / by_length[0]['wall_s']:.2f}, peak RSS "
        f"x{by_length[-1]['peak_rss_mb'] / by_length[0]['peak_rss_mb']:.2f}; generations "
        f"x{gens[-1] / gens[0]:.0f}: wall x{by_gens[-1]['wall_s'] / by_gens[0]['wall_s']:.2f}, "
        f"peak RSS x{by_gens[-1]['peak_rss_mb'] / by_gens[0]['peak_rss_mb']:.2f}"
    )
    print(
        f"session overhead beyond World.step: {headline['overhead_pct']:.1f} % "
        f"(target < 10 %); with the simulated participant: "
        f"{headline['overhead_with_participant_pct']:.1f} %"
    )


if __name__ == "__main__":
    main()

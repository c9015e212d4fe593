"""Background behaviour runs (HMHE in behaviour space): do they keep up, and do they slow the
live world?

1. A generation's runs: the 28 unrated genes of a pool (and the whole pool of 35) run once each
   against the reactive partner (fitted to two played 60 s trials), at the paper's trial length
   (about 100 s per evaluation: 120 min / 10 generations / 7 ratings), in this one process on
   one core, as `console.behaviour.runs.run_request` runs them. Against the participant's
   rating time of the generation, 7 trials x the trial length: `runs / rating time` must stay
   below 1 (the runs finish within the generation they are for).
2. The live world with and without runs beside it, alternately alone and while a background
   process (`console.behaviour.runner.ProcessRunner`, niceness 10) runs a pool, `--repeats`
   times each: paced as the console runs (the world at 20 ticks/s, an 80x24 arena frame every
   40 ms): the frame rate achieved and the p95 lateness of a frame, whose ratio (with / without)
   must be at least 0.95; and unpaced (world step + frame as fast as they go, `--ticks`), a
   stress bound: any CPU the background takes from the live process shows there, where the
   console itself leaves most of its core idle.

    .venv/bin/python bench/bench_behaviour.py              # about 3 min
    .venv/bin/python bench/bench_behaviour.py --quick      # shorter trials, fewer repeats
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from render_pty import FOOTER_ROWS, HUD_COLS, print_machine  # noqa: E402

from console.behaviour.runner import ProcessRunner  # noqa: E402
from console.behaviour.runs import run_request  # noqa: E402
from console.protocol import BehaviourRequest  # noqa: E402
from console.render.scene import ArenaRenderer  # noqa: E402
from console.render.scene_model import ArenaGeometry, SceneEffects, SceneStyle  # noqa: E402
from console.store.telemetry import TelemetryWriter  # noqa: E402
from sim import GENOME_LENGTH, HumanCommand, World, WorldConfig  # noqa: E402
from sim.partners import fit_partner  # noqa: E402

TRIALS_PER_GENERATION = 7


def played_traces(folder: Path, world: World, genes: np.ndarray) -> tuple[str, ...]:
    """Two 60 s trials driven by the builtin partner, written as a session's telemetry."""
    partner = fit_partner("builtin", [])
    paths = []
    for k, genome in enumerate(genes[:2]):
        partner.reset(100 + k)
        snap = world.reset(genome, trial_seed=100 + k)
        writer = TelemetryWriter(folder, f"g000-t{k:02d}", {"generation": 0, "trial": k}, 1024)
        while snap.t < 60.0:
            snap = world.step(partner.command(snap.participant_view()))
            writer.append(snap)
        writer.close()
        writer.publish()
        paths.append(str(writer.final))
    return tuple(paths)


def request_for(genes: np.ndarray, seconds: float, traces: tuple[str, ...]) -> BehaviourRequest:
    return BehaviourRequest(
        generation=1,
        genes=genes,
        world_config=WorldConfig(),
        seconds=seconds,
        partner="reactive",
        seeds=tuple((1000 + i,) for i in range(len(genes))),
        traces=traces,
        step_id="g1/behaviour",
    )


def generation_runs(genes: np.ndarray, seconds: float, traces: tuple[str, ...]) -> None:
    print(f"\n1. a generation's runs at {seconds:.0f} s per run (one process, one core)")
    rating_time = TRIALS_PER_GENERATION * seconds
    print("| genes | wall s | CPU s | rating time s | runs / rating time |")
    print("|---|---|---|---|---|")
    for n in (28, 35):
        started = time.perf_counter()
        result = run_request(request_for(genes[:n], seconds, traces))
        wall = time.perf_counter() - started
        print(
            f"| {n} | {wall:.1f} | {result.cpu_s:.1f} | {rating_time:.0f} | "
            f"{wall / rating_time:.3f} |"
        )


def live_loop_rate(world: World, renderer: ArenaRenderer, genome: np.ndarray, ticks: int) -> float:
    """Ticks per second of world step + arena frame, unpaced."""
    effects = SceneEffects()
    snap = world.reset(genome, trial_seed=7)
    command = HumanCommand(vx=0.4, yaw_rate=0.5)
    started = time.perf_counter()
    for _ in range(ticks):
        snap = world.step(command)
        effects.observe(snap)
        renderer.render(snap, effects).text_rows()
    return ticks / (time.perf_counter() - started)


def paced_frame_rate(
    world: World, renderer: ArenaRenderer, genome: np.ndarray, seconds: float
) -> tuple[float, float]:
    """The console's own pace: the world at 20 ticks/s and a frame every 1/25 s, each drawn
    after the ticks due; (frames per second achieved, p95 lateness of a frame in ms)."""
    effects = SceneEffects()
    snap = world.reset(genome, trial_seed=7)
    command = HumanCommand(vx=0.4, yaw_rate=0.5)
    frame_dt, tick_dt = 1.0 / 25.0, world.control_dt
    start = time.perf_counter()
    frames, ticks, late = 0, 0, []
    while (now := time.perf_counter()) - start < seconds:
        due = start + (frames + 1) * frame_dt
        if now < due:
            time.sleep(due - now)
        while ticks * tick_dt <= time.perf_counter() - start:
            snap = world.step(command)
            effects.observe(snap)
            ticks += 1
        renderer.render(snap, effects).text_rows()
        late.append(max(0.0, time.perf_counter() - due))
        frames += 1
    return frames / (time.perf_counter() - start), 1000 * float(np.percentile(late, 95))


def live_with_background(genes: np.ndarray, ticks: int, repeats: int, traces) -> None:
    print(f"\n2. the live loop (world step + 80x24 arena frame), {ticks} ticks, unpaced")
    world = World(WorldConfig(), 3)
    renderer = ArenaRenderer(80 - HUD_COLS, 24 - FOOTER_ROWS - 2, ArenaGeometry(), SceneStyle())
    runner = ProcessRunner()
    long_pool = request_for(np.repeat(genes, 4, axis=0), 100.0, traces)  # outlasts the timing
    alone, beside, paced_alone, paced_beside = [], [], [], []
    try:
        live_loop_rate(world, renderer, genes[0], ticks // 4)  # warm-up
        for _ in range(repeats):
            alone.append(live_loop_rate(world, renderer, genes[0], ticks))
            paced_alone.append(paced_frame_rate(world, renderer, genes[0], 4.0))
            runner.start(long_pool)
            time.sleep(1.0)  # the worker has started and is running physics
            beside.append(live_loop_rate(world, renderer, genes[0], ticks))
            paced_beside.append(paced_frame_rate(world, renderer, genes[0], 4.0))
            runner.close()  # stop the helper process; the next alone run has the core back
            time.sleep(0.5)
    finally:
        runner.close()
        world.close()
    fa = statistics.median(f for f, _ in paced_alone)
    fb = statistics.median(f for f, _ in paced_beside)
    la = statistics.median(lt for _, lt in paced_alone)
    lb = statistics.median(lt for _, lt in paced_beside)
    print("\npaced as the console runs (20 ticks/s, a frame every 40 ms), 4 s each")
    print("| | frames/s | p95 frame lateness ms |")
    print("|---|---|---|")
    print(f"| alone | {fa:.2f} | {la:.2f} |")
    print(f"| with background runs | {fb:.2f} | {lb:.2f} |")
    print(f"frame rate ratio with / without: {fb / fa:.3f}")
    print("\nunpaced (every tick drawn as fast as it goes: a stress bound, not the console)")
    a, b = statistics.median(alone), statistics.median(beside)
    print("| | median ticks/s | all |")
    print("|---|---|---|")
    print(f"| alone | {a:.0f} | {', '.join(f'{x:.0f}' for x in alone)} |")
    print(f"| with background runs | {b:.0f} | {', '.join(f'{x:.0f}' for x in beside)} |")
    print(f"ratio with / without: {b / a:.3f} (the console needs 20 ticks/s and 25 frames/s)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--seconds", type=float, default=100.0)
    parser.add_argument("--ticks", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    if args.quick:
        args.seconds, args.ticks, args.repeats = 20.0, 600, 3
    print_machine()
    genes = np.random.default_rng(5).uniform(-1, 1, size=(35, GENOME_LENGTH))
    with tempfile.TemporaryDirectory() as tmp:
        with World(WorldConfig(), 1) as world:
            traces = played_traces(Path(tmp), world, genes)
        generation_runs(genes, args.seconds, traces)
        live_with_background(genes, args.ticks, args.repeats, traces)


if __name__ == "__main__":
    main()

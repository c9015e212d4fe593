"""What being watched costs a running session: its status file and its experimenter's channel.

A running console calls `SessionLink.serve(snapshot)` once per frame (25 fps): it publishes the
status file when due (every 0.5 s: a JSON dump of where the session stands plus the arena's
snapshot, written to a temporary file and renamed) and polls the control socket (a
non-blocking accept). This measures the CPU time of those calls over a stretch of a real trial,
with a monitor process reading the store every 0.25 s beside it, as in a study, and gives it
as a share of one core of the session's wall time (target < 2 %).

The baseline, measured in the same run, is the world itself: `sim.World.step` at the control
rate (20 Hz) over the same stretch, so "link / world" says what the monitor adds to the cheapest
thing a session does every second. CPU seconds of this process (`time.process_time`); the
session's time is simulated (a fake clock moves 1/25 s per frame), so the figure is what one
second of a real session would cost.

    .venv/bin/python bench/bench_monitor.py               # 30 s of session time, real time
    .venv/bin/python bench/bench_monitor.py --seconds 120
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

FPS = 25.0
READER = """
import sys, time
sys.path.insert(0, sys.argv[2])
from console.live.session_rows import scan_sessions
end = time.monotonic() + float(sys.argv[3])
reads = 0
while time.monotonic() < end:
    scan_sessions(sys.argv[1], time.time())
    reads += 1
    time.sleep(0.25)
print(reads)
"""


class FakeClock:
    def __init__(self) -> None:
        self.t = 1000.0

    def __call__(self) -> float:
        return self.t


def measure(seconds: float) -> dict[str, float]:
    import sim
    from console.config import ExperimentConfig
    from console.live.link import SessionLink
    from console.protocol import ExperimentProtocol

    config = ExperimentConfig().with_overrides({"protocol.trial_seconds": seconds + 10.0})
    with tempfile.TemporaryDirectory() as tmp:
        clock = FakeClock()
        proto = ExperimentProtocol.create(
            tmp, "P01", "hmhe", config, seed=1, clock=clock, wall_clock=time.time
        )
        step = proto.start_trial()
        link = SessionLink(proto, clock, time.time)
        reader = subprocess.Popen(
            [sys.executable, "-c", READER, tmp, str(ROOT), str(seconds * 3 + 30)],
            stdout=subprocess.PIPE,
            text=True,
        )
        world = sim.World(step.world_config, step.world_seed)
        snap = world.reset(step.genome, trial_seed=step.world_seed)
        command = sim.HumanCommand(vx=0.2, yaw_rate=0.3)
        world_cpu = link_cpu = 0.0
        frames = int(seconds * FPS)
        steps = publishes = 0
        wall0 = time.monotonic()
        for frame in range(1, frames + 1):
            clock.t += 1.0 / FPS
            due = int(frame / FPS / world.control_dt + 1e-9) - steps  # the pacer's rule
            t0 = time.process_time()
            for _ in range(due):
                snap = world.step(command)
                proto.record_tick(snap)
            steps += due
            t1 = time.process_time()
            before = link.publisher._last
            link.serve(snap)
            t2 = time.process_time()
            publishes += link.publisher._last != before
            world_cpu += t1 - t0
            link_cpu += t2 - t1
            # Real-time frames, so the reader process sees a live session as a monitor would.
            time.sleep(max(0.0, wall0 + frame / FPS - time.monotonic()))
        reader.kill()
        reader.wait()
        world.close()
        link.close()
        proto.close()
    return {
        "seconds": seconds,
        "frames": frames,
        "publishes": publishes,
        "world_cpu": world_cpu,
        "link_cpu": link_cpu,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=30.0, help="session time (default 30)")
    args = parser.parse_args()
    r = measure(args.seconds)
    s = r["seconds"]
    print(
        f"{s:.0f} s of session time, {r['frames']} frames at {FPS:g} fps, "
        f"{r['publishes']} status files published; a monitor read the store every 0.25 s"
    )
    print("| part | cpu s | share of one core | / world |")
    print("|---|---|---|---|")
    print(
        f"| world (World.step at 20 Hz, baseline) | {r['world_cpu']:.3f} | "
        f"{100 * r['world_cpu'] / s:.2f} % | 1.00 |"
    )
    print(
        f"| monitor link (status + channel poll) | {r['link_cpu']:.3f} | "
        f"{100 * r['link_cpu'] / s:.3f} % | {r['link_cpu'] / r['world_cpu']:.3f} |"
    )
    print(f"per publish: {1e3 * r['link_cpu'] / max(1, r['publishes']):.2f} ms (incl. polls)")


if __name__ == "__main__":
    main()

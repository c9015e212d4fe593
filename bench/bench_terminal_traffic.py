"""Benchmark of terminal traffic: `hmhe-console run` in a real pty (160x50 and 80x24) with the
real pybullet world, the participant driving and turning for the whole window; bytes the app
writes to the terminal per second, its CPU share (psutil, user+system over the window), and the
time from a key press to the HUD showing its effect (median and worst of 8 presses). At --fps 25
(the default) and 30; at 80x24 also on a terminal that answers the synchronized-output query
(so every update is wrapped in DEC mode 2026) and under LC_ALL=C with NO_COLOR (ASCII).

    .venv/bin/python bench/bench_terminal_traffic.py     # about two minutes
"""

from __future__ import annotations

import argparse

from render_pty import print_machine, pty_bench

# The terminal sizes, frame rates and terminals of the traffic table.
TRAFFIC_RUNS = (
    (160, 50, 25, "utf-8, colour"),
    (160, 50, 30, "utf-8, colour"),
    (80, 24, 30, "utf-8, colour"),
    (80, 24, 30, "utf-8, colour, sync"),
    (80, 24, 30, "LC_ALL=C, NO_COLOR"),
)


def traffic_bench(seconds: float, warmup: float) -> None:
    """The terminal traffic table: bytes/s, CPU share and key-to-screen time per run."""
    print(
        "\nreal pty, trial driving and turning            bytes/s    CPU share"
        "   key->screen (median, max)"
    )
    for cols, rows, fps, terminal in TRAFFIC_RUNS:
        r = pty_bench(cols, rows, fps, seconds, warmup, terminal)
        print(
            f"  {cols}x{rows} at {fps} fps, {terminal:20s} {r['bytes_per_s'] / 1e3:7.1f} KB/s"
            f"  {r['cpu']:8.1%}   {r['latency_s'] * 1e3:6.0f} ms,"
            f" {r['latency_max_s'] * 1e3:4.0f} ms"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="pty measuring window")
    parser.add_argument("--warmup", type=float, default=6.0)
    args = parser.parse_args()
    print_machine()
    traffic_bench(args.seconds, args.warmup)


if __name__ == "__main__":
    main()

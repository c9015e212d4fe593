"""`hmhe-console monitor [DATA] [--idle-seconds S]`: watch a store's sessions from a second
terminal (see `console.tui.monitor.app`)."""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("data", nargs="?", default="data", help="session store (default ./data)")
    parser.add_argument(
        "--idle-seconds",
        type=float,
        default=60.0,
        metavar="S",
        help="flag a running session whose participant gave no input for S seconds (default 60)",
    )


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from console.errors import ConsoleError
    from console.store import sessions_dir

    if args.idle_seconds <= 0:
        raise ConsoleError("monitor: --idle-seconds must be above 0")
    if not Path(args.data).is_dir():
        raise ConsoleError(f"data folder {args.data!r} does not exist")
    if not sessions_dir(args.data).is_dir():
        raise ConsoleError(f"{args.data!r} holds no sessions folder: is it a session store?")
    from console.render.terminal_caps import detect_caps
    from console.tui.monitor.app import run_monitor

    return run_monitor(args.data, idle_after_s=args.idle_seconds, caps=detect_caps())

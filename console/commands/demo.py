"""`hmhe-console demo`: watch a simulated participant drive, rate and answer, in real time.

The demo is a real session of the protocol, stored under DATA/demo so it never mixes with a
study's sessions.
"""

from __future__ import annotations

import argparse

from console.commands.paths import path_option
from console.display import add_view_argument, view_override
from console.errors import ConsoleError
from console.input.options import add_display_arguments, display_caps


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--subject",
        default="socialite",
        help="simulated participant: approacher, chaser, socialite, keeper, turncoat, fickle, "
        "midrange, watcher, anchorer or package.module:Class",
    )
    parser.add_argument("--condition", choices=("hmhe", "iec"), default="hmhe")
    parser.add_argument("--generations", type=int, default=3)
    parser.add_argument("--trial-seconds", type=float, default=20.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument(
        "--data",
        type=path_option("--data"),
        default="data",
        help="store folder; demos go in DATA/demo",
    )
    add_display_arguments(parser)
    add_view_argument(parser)


def run(args: argparse.Namespace) -> int:
    from console.commands.run import require_terminal, run_app
    from console.config import load_config
    from console.run.opening import DemoSettings
    from sim.participants import load_participant

    demo = DemoSettings(subject=args.subject, condition=args.condition, seed=args.seed)
    demo.overrides.update(
        {"protocol.generations": args.generations, "protocol.trial_seconds": args.trial_seconds}
    )
    demo.overrides.update(view_override(args.view))
    load_config(None, demo.overrides)  # bad values are refused here, naming the key
    try:
        load_participant(args.subject, args.seed)
    except (ImportError, ValueError, KeyError, AttributeError) as exc:
        raise ConsoleError(f"--subject: {exc}") from None
    require_terminal()
    return run_app(data_dir=args.data, demo=demo, caps=display_caps(args))

"""`hmhe-console run`: start a session straight away in the console.

Every argument is checked before any screen opens (participant id, condition, the study plan and
the participant's earlier sessions, config file and its keys, the gamepad, the terminal); a bad
one is a one-line error.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from console.commands.paths import path_option
from console.display import add_view_argument, view_override
from console.errors import ConsoleError
from console.input.options import add_input_arguments, display_caps, open_gamepad


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--participant", required=True, metavar="ID", help="participant id")
    parser.add_argument("--condition", required=True, choices=("hmhe", "iec"))
    parser.add_argument(
        "--config",
        type=path_option("--config"),
        metavar="FILE",
        default=None,
        help="experiment TOML file",
    )
    parser.add_argument(
        "--data",
        type=path_option("--data"),
        default="data",
        help="session store folder (default ./data)",
    )
    parser.add_argument("--seed", type=int, default=None, help="session seed (default: fresh)")
    parser.add_argument(
        "--force",
        action="store_true",
        help="run even if the participant has this condition already or the plan says otherwise",
    )
    add_input_arguments(parser)
    add_view_argument(parser)


def require_terminal() -> None:
    if not (sys.stdin.isatty() and sys.stdout.isatty()):
        raise ConsoleError("the console needs a terminal (for scripted runs use `simulate`)")


def run(args: argparse.Namespace) -> int:
    from console.config import load_config
    from console.ids import check_participant_id
    from console.plan.study_plan import check_new_session
    from console.protocol import ExperimentProtocol

    check_participant_id(args.participant)
    check_new_session(args.data, args.participant, args.condition, force=args.force)
    config = load_config(args.config, view_override(args.view))
    gamepad = open_gamepad(args)
    require_terminal()
    protocol = ExperimentProtocol.create(
        args.data, args.participant, args.condition, config, args.seed
    )
    caps = display_caps(args)
    return run_app(protocol=protocol, data_dir=args.data, gamepad=gamepad, fps=args.fps, caps=caps)


def run_app(**kwargs: Any) -> int:
    """Run the console (`create_app(**kwargs)`) until it exits; SIGTERM/SIGHUP interrupt the
    session with everything saved. `resume` may call this with a reopened protocol.

    No screen uses the mouse, so mouse tracking stays off: with it on, every move of a mouse
    over the window is traffic on an SSH link. A terminal without colour (`caps`, e.g.
    `--colour none`) gets what NO_COLOR gives: Textual's monochrome rendering; colours asked
    for explicitly (`--colour 256` under NO_COLOR) win, as in `detect_caps`."""
    import os

    from console.run.signals import stop_on_signals
    from console.tui.app import create_app

    caps = kwargs.get("caps")
    if caps is not None:  # NO_COLOR is read by Textual's App when it is built
        if caps.has_colour:
            os.environ.pop("NO_COLOR", None)
        else:
            os.environ.setdefault("NO_COLOR", "1")
    with stop_on_signals() as stop:
        app = create_app(stop=stop, **kwargs)
        try:
            result = app.run(mouse=False)
        finally:
            if app.protocol is not None:
                app.protocol.close()
    if app.exit_note:
        print(app.exit_note)
    # An error that escaped a handler ends the app with return_code 1 and no result: the
    # console must then exit non-zero (the session is saved as interrupted above).
    if app.return_code:
        return int(app.return_code)
    return int(result or 0)

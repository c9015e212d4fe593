"""Command-line options for participant input (shared by `run` and `tui`) and for what the
participant's terminal shows (also `demo` and `resume`)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from console.errors import ConsoleError

if TYPE_CHECKING:
    from console.input.gamepad import GamepadReader
    from console.render.terminal_caps import TerminalCaps

DEFAULT_GAMEPAD = "/dev/input/js0"


def add_display_arguments(parser: argparse.ArgumentParser) -> None:
    """--charset and --colour: what the terminal shows, detected by default
    (`console.render.terminal_caps`: the locale for UTF-8, NO_COLOR/TERM/COLORTERM for colour)."""
    from console.render.terminal_caps import CHARSETS, COLOUR_MODES

    parser.add_argument(
        "--charset",
        choices=CHARSETS,
        default="auto",
        help="braille and box drawing (unicode) or plain ASCII (default: from the locale)",
    )
    parser.add_argument(
        "--colour",
        "--color",
        dest="colour",
        choices=COLOUR_MODES,
        default="auto",
        help="colours, or none (default: none under NO_COLOR or TERM=dumb)",
    )


def display_caps(args: argparse.Namespace) -> TerminalCaps:
    """What the terminal shows, by the options; a fallback to ASCII that the locale decided is
    said on stderr (it stays on the terminal above the console's screen, and after it)."""
    import sys

    from console.render.terminal_caps import detect_caps

    charset = getattr(args, "charset", "auto")
    caps = detect_caps(None, charset, getattr(args, "colour", "auto"))
    if charset == "auto" and not caps.unicode:
        print(
            "note: the locale is not UTF-8, so the console draws in ASCII "
            "(--charset unicode if the terminal shows UTF-8 all the same)",
            file=sys.stderr,
        )
    return caps


def add_input_arguments(parser: argparse.ArgumentParser) -> None:
    add_display_arguments(parser)
    parser.add_argument(
        "--fps",
        type=int,
        default=25,
        choices=range(10, 61),
        metavar="N",
        help="screen redraws per second, 10-60 (default 25; the world's rate is its own)",
    )
    parser.add_argument(
        "--input",
        choices=("keyboard", "gamepad"),
        default=None,
        help="how the participant drives (default keyboard; gamepad when --gamepad is given)",
    )
    parser.add_argument(
        "--gamepad",
        metavar="PATH",
        default=None,
        help=f"gamepad device, /dev/input/js* or /dev/input/event* (default {DEFAULT_GAMEPAD})",
    )
    parser.add_argument(
        "--gamepad-kind",
        choices=("auto", "js", "evdev"),
        default="auto",
        help="the device's kernel interface (default: from its name)",
    )


def open_gamepad(args: argparse.Namespace) -> GamepadReader | None:
    """The gamepad reader the options ask for (not started), or None for the keyboard.

    The device must exist when the console starts (a wrong path is an error now, not a silent
    keyboard session); once running, unplugging and replugging it is survived.
    """
    # Imported here: building the command line must not load the world (pybullet) for every
    # subcommand.
    from console.input.gamepad import GamepadReader, detect_kind

    choice = args.input or ("gamepad" if args.gamepad else "keyboard")
    if choice == "keyboard":
        if args.gamepad:
            raise ConsoleError("--gamepad given with --input keyboard; drop one of them")
        return None
    path = Path(args.gamepad or DEFAULT_GAMEPAD)
    if not path.exists():
        raise ConsoleError(f"--gamepad: {path} does not exist (is the gamepad plugged in?)")
    try:
        kind = detect_kind(path) if args.gamepad_kind == "auto" else args.gamepad_kind
    except ValueError as exc:
        raise ConsoleError(f"--gamepad: {exc}; name it with --gamepad-kind js|evdev") from None
    return GamepadReader(path, kind=kind)

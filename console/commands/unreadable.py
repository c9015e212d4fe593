"""The `--skip-unreadable` rule of the commands that read a whole store (export, analyze)."""

from __future__ import annotations

import argparse
from typing import Any

from console.errors import ConsoleError


def add_skip_unreadable(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--skip-unreadable",
        action="store_true",
        help="go on without sessions whose session.json does not read (named in the notes)",
    )


def refuse_unreadable(study: Any, args: argparse.Namespace) -> None:
    """A session folder whose session.json does not read is a session whose data would be
    silently missing: stop (one line, naming it), unless --skip-unreadable."""
    if study.unreadable and not args.skip_unreadable:
        more = f" (and {len(study.unreadable) - 1} more)" if len(study.unreadable) > 1 else ""
        raise ConsoleError(
            f"{study.unreadable[0]}{more}: fix it, or give --skip-unreadable to go on without it"
        )

"""`hmhe-console resume DATA/sessions/<id>`: continue an interrupted session from its journal.

A simulated session (its session.json names a `subject`) continues headless here. A session
with a real participant continues in the Textual console (which needs a terminal; nothing is
changed on disk before that is checked). A complete session is refused.

A session folder is its own identity: the session continues in the folder given, wherever it
is. A folder whose session.json names another session (a copy or a renamed folder: the original
may go on elsewhere) is refused unless `--allow-renamed` says it is meant; the data then keep
the session id in session.json. Everything that can refuse the resume (the folder, session.json,
its simulated participant) is checked before the journal is touched.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, Any

from console.input.options import add_display_arguments, display_caps

if TYPE_CHECKING:
    from console.render.terminal_caps import TerminalCaps


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("session", help="the session folder, DATA/sessions/<session_id>")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument(
        "--allow-renamed",
        action="store_true",
        help="resume a folder whose name is not the session id in its session.json "
        "(a copy or a renamed folder), in place",
    )
    add_display_arguments(parser)


def run(args: argparse.Namespace) -> int:
    from console.commands.paths import path_argument
    from console.errors import ConsoleError
    from console.store import session_meta

    path = path_argument(args.session, "session")
    meta = session_meta(path)
    if meta is None:
        raise ConsoleError(f"{path}: no session there")
    if meta["session_id"] != path.name and not args.allow_renamed:
        raise ConsoleError(
            f"{path}: its session.json says it is session {meta['session_id']!r} (a copy or a "
            "renamed folder?); resume the original, or pass --allow-renamed to resume this one"
        )
    if meta.get("status") == "complete":
        raise ConsoleError(f"{path}: session is complete; it cannot be resumed")
    if meta.get("subject"):
        from console.run.headless import check_subject

        check_subject(str(meta["subject"]), where=f"{path / 'session.json'}: subject")
    if not meta.get("subject"):
        return _resume_in_console(path, display_caps(args))
    return _resume_simulated(path, meta, quiet=args.quiet)


def _resume_in_console(path: Path, caps: TerminalCaps) -> int:
    """A participant's session continues in the Textual console, where it left off."""
    from console.commands.run import require_terminal, run_app
    from console.protocol import ExperimentProtocol

    require_terminal()
    protocol = ExperimentProtocol.reopen(path)
    return run_app(protocol=protocol, data_dir=path.parent.parent, caps=caps)


def _resume_simulated(path: Path, meta: dict[str, Any], *, quiet: bool) -> int:
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

    from console.run.headless import run_session
    from console.run.signals import stop_on_signals

    console = Console(stderr=True)
    progress = Progress(
        TextColumn(meta["session_id"]),
        BarColumn(),
        MofNCompleteColumn(),
        console=console,
        disable=quiet,
    )
    with stop_on_signals() as stop, progress:
        bar = progress.add_task("ratings", total=None)
        result = run_session(
            path.parent.parent,
            meta["participant_id"],
            meta["condition"],
            session_id=meta["session_id"],
            session_dir=path,
            resume=True,
            stop=stop,
            on_rating=lambda done, total: progress.update(bar, completed=done, total=total),
        )
    console.print(
        f"{result.session_id}: {result.status}, {result.ratings} ratings, "
        f"{result.generations} generations",
        highlight=False,
    )
    if stop:
        return 130
    return 0 if result.status == "complete" else 1

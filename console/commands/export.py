"""`hmhe-console export DATA --out DIR --format parquet|csv|psych-ds [--telemetry]`."""

from __future__ import annotations

import argparse

from console.commands.paths import add_data_and_out, path_option
from console.commands.unreadable import add_skip_unreadable, refuse_unreadable
from console.wording import count


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_skip_unreadable(parser)
    from console.export.writer import FORMATS

    add_data_and_out(parser)
    parser.add_argument("--format", choices=FORMATS, default="parquet", help="default parquet")
    parser.add_argument(
        "--telemetry", action="store_true", help="also export the per-tick telemetry (large)"
    )
    parser.add_argument(
        "--complete-only",
        action="store_true",
        help="leave out sessions that did not complete (by default they are exported, marked)",
    )
    parser.add_argument(
        "--study-id", help="study label for Psych-DS file names (default: from --name)"
    )
    parser.add_argument(
        "--force",
        action="store_true",
        help="write into a non-empty --out (an earlier export's files there are replaced)",
    )
    meta = parser.add_argument_group("Psych-DS dataset metadata (over the study plan's)")
    meta.add_argument("--name", help="the dataset's name")
    meta.add_argument("--description", help="what the dataset is, in a sentence or two")
    meta.add_argument(
        "--author", action="append", dest="authors", metavar="NAME", help="an author (repeat)"
    )
    meta.add_argument("--license", help="the licence, e.g. CC-BY-4.0")
    meta.add_argument(
        "--metadata",
        type=path_option("--metadata"),
        metavar="FILE.toml",
        help="TOML file whose [study] holds name, description, authors, license, keywords",
    )


def run(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from console.export import export_study
    from console.export.psychds import load_metadata_file
    from console.store.dataset import read_dataset

    metadata = load_metadata_file(args.metadata) if args.metadata else {}
    for key in ("name", "description", "authors", "license"):
        if getattr(args, key):
            metadata[key] = getattr(args, key)
    study = read_dataset(args.data)
    refuse_unreadable(study, args)
    result = export_study(
        study,
        args.out,
        args.format,
        telemetry=args.telemetry,
        complete_only=args.complete_only,
        study_id=args.study_id,
        force=args.force,
        metadata=metadata,
    )
    console = Console()
    console.print(
        f"exported {count(result.sessions, 'session')} as {result.format} to {result.out}",
        soft_wrap=True,
    )
    table = Table()
    table.add_column("table")
    table.add_column("rows", justify="right")
    for name, rows in result.rows.items():
        table.add_row(name, str(rows))
    console.print(table)
    if result.incomplete:
        listed = ", ".join(f"{sid} ({status})" for sid, status in result.incomplete)
        console.print(
            f"[yellow]note:[/] {count(len(result.incomplete), 'incomplete session')} exported, "
            f"marked in session_status: {listed}",
            soft_wrap=True,
        )
    for note in result.notes:
        console.print(f"[yellow]note:[/] {note}", soft_wrap=True)
    return 0

"""`hmhe-console analyze DATA --out DIR`: report.md, PNG figures and a CSV for every number. DATA
is a session store or an export folder (Parquet, CSV or Psych-DS) that `export` wrote.
"""

from __future__ import annotations

import argparse

from console.commands.paths import add_data_and_out
from console.commands.unreadable import add_skip_unreadable, refuse_unreadable


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_skip_unreadable(parser)
    add_data_and_out(parser)
    parser.add_argument(
        "--include-incomplete",
        action="store_true",
        help="also analyse sessions that did not complete (left out by default, with a note)",
    )
    parser.add_argument(
        "--band",
        type=float,
        default=0.05,
        metavar="M_PER_S",
        help="approach/evade threshold on the robot's speed towards the participant (0.05)",
    )
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    parser.add_argument(
        "--force", action="store_true", help="write into a non-empty --out (replacing its files)"
    )
    parser.add_argument(
        "--elite-trials",
        type=int,
        default=3,
        metavar="N",
        help="seeded headless re-runs of each final elite of a simulated participant with a "
        "score, for its true score and its spread (default 3; 0 skips the re-runs)",
    )
    parser.add_argument(
        "--estimate-truth",
        type=int,
        default=0,
        metavar="N",
        help="seeded headless re-runs of every gene HMHE estimated, for the true score its "
        "estimates are judged against (default 0: none; costly, every estimate of every "
        "generation runs the physics)",
    )


def run(args: argparse.Namespace) -> int:
    import math

    from rich.console import Console

    from console.analysis import analyze_study
    from console.analysis.terminal import print_analysis
    from console.errors import ConsoleError
    from console.store.dataset import read_dataset

    if not math.isfinite(args.band) or args.band < 0:
        raise ConsoleError(f"--band must be a non-negative number of m/s, got {args.band}")
    if args.elite_trials < 0:
        raise ConsoleError(f"--elite-trials must be 0 or more, got {args.elite_trials}")
    if args.estimate_truth < 0:
        raise ConsoleError(f"--estimate-truth must be 0 or more, got {args.estimate_truth}")
    study = read_dataset(args.data)  # a store, or an export a collaborator was sent
    refuse_unreadable(study, args)
    analysis = analyze_study(
        study,
        args.out,
        include_incomplete=args.include_incomplete,
        band=args.band,
        figures=not args.no_figures,
        force=args.force,
        elite_trials=args.elite_trials,
        estimate_truth=args.estimate_truth,
    )
    console = Console()
    print_analysis(analysis, console)
    # A store written by `sweep` also gets each sweep's per-cell report (Fig. 6/7 by grid cell).
    from console.analysis.sweep_report import write_sweep_reports

    for path in write_sweep_reports(args.data, args.out, console, study):
        if path.suffix == ".md":
            console.print(f"sweep report: {path}", soft_wrap=True)
    return 0

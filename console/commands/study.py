"""`hmhe-console study init|show|next`: the counterbalanced study plan (`console.plan`)."""

from __future__ import annotations

import argparse

from console.commands.paths import path_option


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--data",
        type=path_option("--data"),
        default="data",
        help="session store folder (default ./data)",
    )
    sub = parser.add_subparsers(dest="action", metavar="ACTION", required=True)
    init = sub.add_parser("init", help="write a counterbalanced plan (AB/BA)")
    init.add_argument("--participants", required=True, help="P01..P08 or P01,P02,...")
    init.add_argument("--conditions", default="hmhe,iec", help="conditions (default hmhe,iec)")
    init.add_argument("--force", action="store_true", help="replace an existing plan")
    sub.add_parser("show", help="the plan and each participant's progress")
    nxt = sub.add_parser("next", help="print a participant's next condition")
    nxt.add_argument("--participant", required=True)
    for p in sub.choices.values():
        p.add_argument(
            "--data", type=path_option("--data"), default=argparse.SUPPRESS, help=argparse.SUPPRESS
        )


def run(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from console.ids import expand_participants
    from console.plan.study_plan import StudyPlan, next_condition, status_rows, write_plan

    console = Console()
    if args.action == "init":
        participants = expand_participants(args.participants)
        conditions = [c.strip() for c in args.conditions.split(",") if c.strip()]
        plan = StudyPlan.counterbalanced(participants, conditions)
        path = write_plan(args.data, plan, force=args.force)
        console.print(f"study plan for {len(participants)} participant(s) written to {path}")
        for pid, order in plan.orders.items():
            console.print(f"  {pid}: {' then '.join(order)}", highlight=False)
        return 0
    if args.action == "next":
        condition = next_condition(args.data, args.participant)
        print(condition or "done")
        return 0
    rows = status_rows(args.data)
    table = Table(title=f"study plan ({args.data})", title_justify="left")
    for col in rows[0]:
        table.add_column(col)
    for row in rows:
        table.add_row(*(str(v) for v in row.values()))
    console.print(table)
    return 0

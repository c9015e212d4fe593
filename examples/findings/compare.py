"""The method comparison of docs/findings.md, from a store filled by this folder's sweep specs.

    .venv/bin/python examples/findings/compare.py findings tune --out findings-report
    .venv/bin/python examples/findings/compare.py findings held --out findings-report

Writes OUT/<sweep>-measures.csv (one row per session), -summary.csv (per method), -by-subject.csv
and -vs-<baseline>.csv (paired tests against plain IEC and against the no-selection controls),
and prints them as markdown tables. Re-runs each session's top 3 final elites for their true
score (`--elite-trials`, default 2 seeded trials each, as docs/findings.md was computed).

`--ratings-to-reach` also re-runs the top 3 elites of every generation (once each) and writes
OUT/<sweep>-elite-trajectory.csv, -ratings-to-reach.csv (per session: the ratings given before
its elites' true score reached plain IEC's final one) and -ratings-to-reach-summary.csv (per
method: median and share of participants reached); `console/analysis/ratings_to_reach.py`
defines them. It costs generations x 3 re-runs per session.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from console.analysis.method_comparison import (
    compare_to,
    measures_and_summaries,
    reach_measures,
    sweep_study,
    write_tables,
)
from console.export.writer import write_frame_csv

BASELINES = ("iec no_selection=False", "iec no_selection=True", "hmhe no_selection=True")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("data")
    parser.add_argument("sweep")
    parser.add_argument("--out", required=True)
    parser.add_argument("--elite-trials", type=int, default=2)
    parser.add_argument(
        "--ratings-to-reach",
        action="store_true",
        help=f"ratings each method needed to reach {BASELINES[0]!r}'s final true score",
    )
    args = parser.parse_args()
    study = sweep_study(args.data, args.sweep)
    out = Path(args.out)
    measures, tables = measures_and_summaries(study, out, args.sweep, args.elite_trials)
    for baseline in BASELINES:
        tables[f"vs-{baseline.replace(' ', '_')}"] = compare_to(measures, baseline)
    if args.ratings_to_reach:
        reach = reach_measures(study, BASELINES[0])
        write_frame_csv(reach.trajectory, out / f"{args.sweep}-elite-trajectory.csv")
        tables["ratings-to-reach"] = reach.reach
        tables["ratings-to-reach-summary"] = reach.summary
        for note in reach.notes:
            print(f"note: {note}")
    write_tables(tables, out, args.sweep)


if __name__ == "__main__":
    main()

"""The comparison of behaviour-space HMHE in docs/findings.md, from a store filled by this
folder's sweep specs (one sweep name per participant set: "btune", "bheld").

    .venv/bin/python examples/behaviour/compare.py DATA btune --out behaviour-report
    .venv/bin/python examples/behaviour/compare.py DATA bheld --out behaviour-report \\
        --ratings-to-reach --estimate-truth 1

Per session (`-measures.csv`): the true score of the top 3 final elites, each re-run
`--elite-trials` times (default 3) with its spread, diversity, the last generation's mean rating.
Per method: their means (`-summary.csv`, `-by-subject.csv`). Paired over participants against
`--baseline` (default plain IEC) and against the no-selection control (`-vs-*.csv`): Wilcoxon
signed-rank (R's convention, exact where R is), paired t, d_z; Holm's correction over the
final-elite rows of each table (`wilcoxon_p_holm`: the family is "does any method differ from
this baseline on the primary measure"). Accuracy of the estimates (`-accuracy.csv`): per
method, Spearman rho and mean absolute error of the estimates as run and of the paper's
genome-space estimate of the same genes, against the later rating of the same gene and (with
`--estimate-truth N`) the participant's true score of every estimated gene re-run N times.
`--ratings-to-reach`: ratings each method needed before its elites reached the baseline's final
true score (`console/analysis/ratings_to_reach.py`).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

from console.analysis.estimate_accuracy import estimate_accuracy
from console.analysis.method_comparison import (
    compare_to,
    measures_and_summaries,
    reach_measures,
    session_methods,
    sweep_study,
    write_tables,
)
from console.analysis.paired import holm
from console.export.writer import write_frame_csv

CONTROL = "hmhe no_selection=True"
PRIMARY = "final_elite_score"


def with_holm(table: pd.DataFrame) -> pd.DataFrame:
    """Holm over the primary measure's rows (NaN elsewhere)."""
    if table.empty:
        return table
    table = table.copy()
    primary = table["measure"] == PRIMARY
    table["wilcoxon_p_holm"] = float("nan")
    table.loc[primary, "wilcoxon_p_holm"] = holm(table.loc[primary, "wilcoxon_p"].to_numpy(float))
    return table


def accuracy_by_method(study, truth_runs: int) -> pd.DataFrame:
    accuracy = estimate_accuracy(study, truth_runs=truth_runs)
    methods = session_methods(study)[["session_id", "method"]]
    frame = accuracy.sessions.merge(methods, on="session_id")
    grouped = frame.groupby(["method", "reference", "estimator"], sort=True)
    out = grouped[["spearman_rho", "mean_abs_error", "n_pairs"]].mean()
    out["sessions"] = grouped.size()
    return out.reset_index()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("data")
    parser.add_argument("sweep")
    parser.add_argument("--out", required=True)
    parser.add_argument("--baseline", default="iec")
    parser.add_argument("--elite-trials", type=int, default=3)
    parser.add_argument("--ratings-to-reach", action="store_true")
    parser.add_argument("--estimate-truth", type=int, default=0)
    args = parser.parse_args()
    study = sweep_study(args.data, args.sweep)
    out = Path(args.out)
    measures, tables = measures_and_summaries(study, out, args.sweep, args.elite_trials)
    tables |= {
        "vs-baseline": with_holm(compare_to(measures, args.baseline)),
        "vs-control": with_holm(compare_to(measures, CONTROL)),
        "accuracy": accuracy_by_method(study, args.estimate_truth),
    }
    if args.ratings_to_reach:
        reach = reach_measures(study, args.baseline)
        write_frame_csv(reach.trajectory, out / f"{args.sweep}-elite-trajectory.csv")
        tables["ratings-to-reach"] = reach.reach
        tables["ratings-to-reach-summary"] = reach.summary
    write_tables(tables, out, args.sweep)


if __name__ == "__main__":
    main()

"""Comparing methods across sweep cells: true score of the final elites and diversity.

A *method* is a session's condition plus the overrides of its sweep cell (`session.json`
`sweep.overrides`), e.g. "iec", "iec no_selection=True", "hmhe estimator=gp ...". Several sweep
specs that share one sweep name put the same simulated participants (participant id, seed) into
every method, so methods are compared paired over participants.

Per session (`method_measures`):

    final_elite_score   true score of the final elites, re-run (`console.analysis.ground_truth`)
    final_elite_score_sd, final_elite_runs
                        the SD (ddof 1) over those re-runs and their number; reported beside
                        the measures, not tested (`method_summary`: the mean of the SDs)
    rated_true_score    true score of the last generation's rated trials
    final_rating        mean rating of the last generation
    rated_gene_sd       diversity of the last generation's rated genes (paper Fig. 6)
    pool_gene_sd        diversity of the last generation's whole pool

`compare_to(measures, baseline)`: for every other method and measure, the paired difference
method - baseline over the participants both ran, with `console.analysis.paired.paired_tests`
(Wilcoxon signed-rank as R computes it; paired t; d_z; rank-biserial r), uncorrected across
methods and measures (the findings say how many tests there are).

`reach_measures(study, baseline)`: the ratings each method needed to reach the baseline's (plain
IEC's) final true score, from the true score of every generation's elites
(`console.analysis.ratings_to_reach`, which defines it); optional, it re-runs the physics.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from console.analysis.generations import generation_measures
from console.analysis.ground_truth import DEFAULT_TRIALS_PER_ELITE, SPREAD_COLUMNS, ground_truth
from console.analysis.paired import paired_tests
from console.analysis.ratings_to_reach import elite_trajectory, ratings_to_reach, reach_summary
from console.store.dataset import Dataset, read_dataset

MEASURES = (
    "final_elite_score",
    "rated_true_score",
    "final_rating",
    "rated_gene_sd",
    "pool_gene_sd",
)
SUMMARISED = (*MEASURES, *SPREAD_COLUMNS)


def method_label(condition: str, overrides: dict[str, Any] | None) -> str:
    """The method's name: "condition key=value ...", evolution. prefix dropped, cell order."""
    parts = [condition]
    for key, value in (overrides or {}).items():
        parts.append(f"{str(key).removeprefix('evolution.')}={value}")
    return " ".join(parts)


def session_methods(study: Dataset) -> pd.DataFrame:
    """One row per session: session_id, participant_id, subject, method, and the pairing keys
    `sweep` (the sweep's name, empty outside one) and `study_seed` (the seed run_session was
    given: a participant's sessions share it)."""
    rows = []
    for s in study.sessions:
        given = s.meta.get("sweep")
        sweep: dict[str, Any] = given if isinstance(given, dict) else {}
        rows.append(
            {
                "session_id": s.session_id,
                "participant_id": s.participant_id,
                "subject": s.meta.get("subject"),
                "method": method_label(s.condition, sweep.get("overrides")),
                "sweep": str(sweep.get("sweep", "")),
                "study_seed": s.meta.get("study_seed"),
            }
        )
    columns = ["session_id", "participant_id", "subject", "method", "sweep", "study_seed"]
    return pd.DataFrame(rows, columns=columns)


def method_measures(
    study: Dataset,
    *,
    trials_per_elite: int = DEFAULT_TRIALS_PER_ELITE,
    seconds: float | None = None,
) -> pd.DataFrame:
    """One row per session: method, subject, participant, pairing keys, `MEASURES` and the
    final elites' spread."""
    truth = ground_truth(study, trials_per_elite=trials_per_elite, seconds=seconds).sessions
    measures = generation_measures(study)
    last = measures[
        measures["generation"] == measures.groupby("session_id")["generation"].transform("max")
    ].set_index("session_id")
    frame = session_methods(study)
    for column, source in (
        ("final_rating", "mean_rating"),
        ("rated_gene_sd", "rated_gene_sd"),
        ("pool_gene_sd", "pool_gene_sd"),
    ):
        frame[column] = frame["session_id"].map(last[source]).astype(float)
    keep = truth[["session_id", "final_elite_score", "rated_true_score", *SPREAD_COLUMNS]]
    return frame.merge(keep, on="session_id", how="left")


def method_summary(measures: pd.DataFrame, by: tuple[str, ...] = ("method",)) -> pd.DataFrame:
    """Mean of every measure (and of the final elites' per-session SD and runs, where given)
    per method (and subject, if asked) and the number of sessions."""
    grouped = measures.groupby(list(by), sort=True)
    out = grouped[[m for m in SUMMARISED if m in measures]].mean()
    out["n"] = grouped.size()
    return out.reset_index()


def compare_to(measures: pd.DataFrame, baseline: str) -> pd.DataFrame:
    """Paired differences of every method against `baseline` (see the module doc)."""
    rows = []
    for measure in MEASURES:
        wide = measures.pivot_table(
            index="participant_id", columns="method", values=measure, aggfunc="mean"
        )
        if baseline not in wide:
            continue
        for method in wide.columns:
            if method == baseline:
                continue
            both = wide[[method, baseline]].dropna()
            if len(both) < 2:
                continue
            tests = paired_tests(both[method].to_numpy(float), both[baseline].to_numpy(float))
            rows.append(
                {
                    "measure": measure,
                    "method": method,
                    "baseline": baseline,
                    "n_pairs": len(both),
                    "mean_method": float(both[method].mean()),
                    "mean_baseline": float(both[baseline].mean()),
                    "wins": int((both[method] > both[baseline]).sum()),
                    **{k: v for k, v in tests.items() if k != "n_pairs"},
                }
            )
    return pd.DataFrame(rows)


@dataclass
class ReachMeasures:
    """Per session and generation the elites' true score (`trajectory`), per session the
    ratings to reach the baseline's final score (`reach`), per method their summary."""

    trajectory: pd.DataFrame
    reach: pd.DataFrame
    summary: pd.DataFrame
    notes: list[str] = field(default_factory=list)


def reach_measures(
    study: Dataset,
    baseline: str,
    *,
    trials: int = 1,
    seconds: float | None = None,
) -> ReachMeasures:
    """The elites' true score after every generation (re-run `trials` seeded trials each) and
    the ratings every method needed to reach BASELINE's final one, paired over participants
    (`console.analysis.ratings_to_reach`)."""
    trajectory, notes = elite_trajectory(study, trials=trials, seconds=seconds)
    trajectory = session_methods(study).merge(trajectory, on="session_id", how="inner")
    reach = ratings_to_reach(trajectory, baseline)
    if trajectory.empty or not (trajectory["method"] == baseline).any():
        notes.append(f"ratings_to_reach: no session of the baseline method {baseline!r}")
    return ReachMeasures(trajectory, reach, reach_summary(reach), notes)


def sweep_study(data_dir: str | Path, sweep: str) -> Dataset:
    """The sessions of the store at `data_dir` that one sweep name ran (all its specs)."""
    store = read_dataset(data_dir).select()
    return store.only(
        s.session_id
        for s in store.sessions
        if isinstance(s.meta.get("sweep"), dict) and s.meta["sweep"].get("sweep") == sweep
    )


def measures_and_summaries(
    study: Dataset, out: Path, prefix: str, trials_per_elite: int
) -> tuple[pd.DataFrame, dict[str, pd.DataFrame]]:
    """Per-session measures (written as OUT/PREFIX-measures.csv) and their summaries per
    method and per subject and method, the tables every comparison script starts from."""
    from console.export.writer import write_frame_csv

    out.mkdir(parents=True, exist_ok=True)
    measures = method_measures(study, trials_per_elite=trials_per_elite)
    write_frame_csv(measures, out / f"{prefix}-measures.csv")
    return measures, {
        "summary": method_summary(measures),
        "by-subject": method_summary(measures, ("subject", "method")),
    }


def write_tables(tables: dict[str, pd.DataFrame], out: Path, prefix: str) -> None:
    """Each table as OUT/PREFIX-NAME.csv, and printed as markdown."""
    from console.analysis.report_text import markdown_table
    from console.export.writer import write_frame_csv

    for name, frame in tables.items():
        write_frame_csv(frame, out / f"{prefix}-{name}.csv")
        print(f"\n### {prefix}: {name}\n")
        print(markdown_table(frame) if not frame.empty else "(empty)")

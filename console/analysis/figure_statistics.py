"""Paired tests of the paper's two main claims: Fig. 6 (diversity) and Fig. 7 (fitness).

One summary number per participant, condition and claim, then the paired comparison of
`console.analysis.paired` over the participants who did both conditions, Holm-corrected within
the figure:

Fig. 6  diversity_mean: the mean over generations of rated_gene_sd (the diversity of the genes
        the participant rated; the paper's claim: higher with HMHE).
Fig. 7  final_<m>: the final generation's value, and auc_<m>: the area under the curve over
        generations (trapezoid rule, one unit per generation), for m in mean_fitness,
        max_fitness, mean_rating, max_rating (8 comparisons).

Decisions:
- A session's curve is its generations table; a participant's summary in a condition is the mean
  over their sessions in it (normally one).
- The two conditions of a participant are compared over the generations both reached (all of
  them for complete sessions): "final" is the last generation both have, and both areas span the
  same generations, so an included incomplete session never compares a short curve with a long
  one. The note of a figure says when that shortened a pair.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from console.analysis.generations import FITNESS
from console.analysis.paired import TEST_COLUMNS, compare, policy_columns

FIG6_SUMMARIES: dict[str, tuple[str, str]] = {
    "diversity_mean": ("rated_gene_sd", "mean"),
}
FIG7_SUMMARIES: dict[str, tuple[str, str]] = {
    **{f"final_{m}": (m, "final") for m in FITNESS},
    **{f"auc_{m}": (m, "auc") for m in FITNESS},
}
DESCRIPTIONS: dict[str, str] = {
    "mean": "mean over generations",
    "final": "value in the final generation both conditions reached",
    "auc": "area under the curve over generations (trapezoid, 1 per generation)",
}
SCORE_COLUMNS = ["participant_id", "condition", "summary", "measure", "value", "generations"]


@dataclass
class FigureTests:
    """A figure's per-participant summaries and their paired tests."""

    figure: str
    participant_scores: pd.DataFrame  # SCORE_COLUMNS
    tests: pd.DataFrame  # figure, summary, measure, description, TEST_COLUMNS
    notes: list[str] = field(default_factory=list)


def _summarise(values: np.ndarray, how: str) -> float:
    if values.size == 0:
        return float("nan")
    if how == "mean":
        return float(values.mean())
    if how == "final":
        return float(values[-1])
    if values.size < 2:
        return 0.0
    return float(np.sum((values[1:] + values[:-1]) / 2))


def _common_generations(frame: pd.DataFrame) -> tuple[pd.DataFrame, set[str]]:
    """FRAME restricted, per participant, to the generations every condition of theirs has;
    the participants whose curves were shortened."""
    have = frame.groupby(["participant_id", "condition"])["generation"].apply(set)
    keep = []
    shortened = set()
    for participant, part in frame.groupby("participant_id", sort=True):
        sets = list(have.loc[participant])
        common = set.intersection(*sets)
        if any(s != common for s in sets):
            shortened.add(str(participant))
        keep.append(part[part["generation"].isin(common)])
    out = pd.concat(keep, ignore_index=True) if keep else frame.iloc[0:0]
    return out, shortened


def participant_summaries(
    measures: pd.DataFrame, summaries: dict[str, tuple[str, str]]
) -> tuple[pd.DataFrame, set[str]]:
    """SCORE_COLUMNS: one row per participant, condition and summary."""
    if measures.empty:
        return pd.DataFrame(columns=SCORE_COLUMNS), set()
    frame, shortened = _common_generations(measures)
    rows = []
    for (session, participant, condition), part in frame.groupby(
        ["session_id", "participant_id", "condition"], sort=True
    ):
        part = part.sort_values("generation")
        for name, (measure, how) in summaries.items():
            values = part[measure].to_numpy(dtype=float)
            values = values[~np.isnan(values)]
            rows.append(
                {
                    "session_id": session,
                    "participant_id": participant,
                    "condition": condition,
                    "summary": name,
                    "measure": measure,
                    "value": _summarise(values, how),
                    "generations": int(values.size),
                }
            )
    per_session = pd.DataFrame(rows)
    per_participant = (
        per_session.groupby(["participant_id", "condition", "summary", "measure"], sort=True)
        .agg(value=("value", "mean"), generations=("generations", "max"))
        .reset_index()
    )
    order = {name: i for i, name in enumerate(summaries)}
    per_participant = per_participant.sort_values(
        ["summary", "participant_id", "condition"],
        key=lambda c: c.map(order) if c.name == "summary" else c,
        kind="stable",
    )
    return per_participant[SCORE_COLUMNS].reset_index(drop=True), shortened


def figure_tests(
    figure: str, measures: pd.DataFrame, summaries: dict[str, tuple[str, str]]
) -> FigureTests:
    """The per-participant summaries and paired tests of one figure."""
    scores, shortened = participant_summaries(measures, summaries)
    notes = []
    if shortened:
        notes.append(
            f"{figure} tests: compared over the generations both conditions reached for "
            f"{', '.join(sorted(shortened))}"
        )
    rows = compare(scores, ["summary", "measure"], [(n, m) for n, (m, _) in summaries.items()])
    for r in rows:
        r["description"] = DESCRIPTIONS[summaries[str(r["summary"])][1]]
    columns = ["summary", "measure", "description", *TEST_COLUMNS]
    tests = pd.DataFrame(rows, columns=columns)
    tests = tests.assign(**policy_columns(f"Holm over the {len(summaries)} {figure} comparisons"))
    return FigureTests(figure, scores, tests, notes)


def fig6_tests(measures: pd.DataFrame) -> FigureTests:
    return figure_tests("Fig. 6", measures, FIG6_SUMMARIES)


def fig7_tests(measures: pd.DataFrame) -> FigureTests:
    return figure_tests("Fig. 7", measures, FIG7_SUMMARIES)

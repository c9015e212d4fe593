"""The paper's Fig. 8: questionnaire category scores by condition, with paired tests.

Scoring. Each administration (a session's answers after one generation) is scored by its
instrument, found by the id and version stored in the rows, with the questionnaires package's own
scorer (`questionnaires.analysis.category_scores`: reverse keys, the instrument's rule - Haga: a
category is the sum of its two items, 0..200 - and its checks of wording and key). When that is
impossible (the stored version is not installed here, or the rows disagree with it) the stored
`category` column is used and the category's items are summed, with a note saying why. Either way
a category with a missing item is missing for that administration, never a partial sum.

Levels. A session's score for a category is the mean over its administrations; a participant's
score in a condition is the mean over their sessions in it (normally one; a note says when there
are more). Condition means and SDs are over participants (sample SD, ddof = 1).

Paired comparison, for each pair of conditions (hmhe vs iec when both are present; every pair
when there are more), over the participants with a score in both: the statistics policy of
`console.analysis.paired` (signed-rank test as R's wilcox.test, V = R+, paired t, d_z,
rank-biserial r), Holm-corrected across the categories of an instrument. Fewer than 2 pairs, or
every difference 0, leaves the test's cells empty with `testable` FALSE and a note; the condition
means are still given.

Generations: `after_generation` is the number of generations the participant had finished when
the questionnaire was given, as they counted them (the one after the third generation is 3; the
stored 0-based `generation` is 2).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import pandas as pd

from console.analysis.aggregate import across_sessions
from console.analysis.paired import TEST_COLUMNS, compare, policy_columns

#: the fewest pairs for which an exact two-sided Wilcoxon p can be below 0.05 (2 / 2^6)
MIN_PAIRS_FOR_5_PERCENT = 6
_ADMIN = ["session_id", "participant_id", "condition", "generation", "instrument"]
FIG8_COLUMNS = [
    "instrument",
    "category",
    "label",
    "scale_min",
    "scale_max",
    *TEST_COLUMNS,
]
nan = float("nan")


@dataclass
class Fig8:
    """Everything the questionnaire analysis produced."""

    scores: pd.DataFrame  # one row per administration and category
    participant_scores: pd.DataFrame  # participant, condition, instrument, category, score
    comparison: pd.DataFrame  # FIG8_COLUMNS
    by_generation: pd.DataFrame  # instrument, category, condition, generation, after_generation,
    # mean, sd, se, n
    notes: list[str] = field(default_factory=list)


def _score_with_instrument(group: pd.DataFrame) -> pd.DataFrame:
    """The instrument's own scoring (`questionnaires.analysis.category_scores`); ValueError when
    the stored version is not installed or the rows disagree with it."""
    from questionnaires.analysis import category_scores

    scored = category_scores(group, by=_ADMIN)
    return scored.rename(columns={"scale": "category"})[[*_ADMIN, "category", "score"]]


def _score_by_category_column(group: pd.DataFrame) -> pd.DataFrame:
    items_per_category = group.groupby("category")["item"].nunique()
    grouped = group.groupby([*_ADMIN, "category"], sort=True)
    scored = grouped.agg(score=("score", "sum"), answered=("score", "count")).reset_index()
    complete = scored["answered"].to_numpy() == scored["category"].map(items_per_category)
    scored["score"] = scored["score"].where(complete)
    return scored.drop(columns=["answered"])


def after_generation(frame: pd.DataFrame) -> pd.Series:
    """Generations finished when the questionnaire was given, as the participant counted them
    (1-based): the stored 0-based `generation` + 1."""
    return (frame["generation"].astype("int64") + 1).rename("after_generation")


def administration_scores(questionnaire: pd.DataFrame, notes: list[str]) -> pd.DataFrame:
    """session keys, generation, after_generation, instrument, instrument_version, category,
    score."""
    columns = [*_ADMIN, "instrument_version", "category", "score"]
    if questionnaire.empty or "score" not in questionnaire:
        empty = pd.DataFrame(columns=columns)
        empty.insert(4, "after_generation", pd.Series(dtype="int64"))
        return empty
    q = questionnaire.copy()
    if "instrument_version" not in q:
        q["instrument_version"] = ""
    q["instrument_version"] = q["instrument_version"].astype(str)
    q["score"] = pd.to_numeric(q["score"], errors="coerce")
    parts = []
    for (instrument_id, version), group in q.groupby(["instrument", "instrument_version"]):
        try:
            scored = _score_with_instrument(group)
        except ValueError as exc:
            if "category" not in group:
                notes.append(f"questionnaire {instrument_id} {version} not scored: {exc}")
                continue
            notes.append(
                f"questionnaire {instrument_id} version {version} not scored by its instrument "
                f"({exc}): categories summed from the stored category column"
            )
            scored = _score_by_category_column(group)
        scored["instrument_version"] = version
        parts.append(scored)
    if not parts:
        return pd.DataFrame(columns=columns)
    scores = pd.concat(parts, ignore_index=True)[columns]
    scores.insert(
        scores.columns.get_loc("generation") + 1, "after_generation", after_generation(scores)
    )
    missing = scores["score"].isna().sum()
    if missing:
        notes.append(f"{missing} category scores left missing: an item of theirs had no answer")
    return scores.sort_values(["session_id", "generation", "instrument"], kind="stable")


def category_labels(instrument_id: str, categories: list[str]) -> dict[str, str]:
    """Each category's label in the installed instrument of that id (the words participants and
    readers know), or its id with spaces when the instrument or the category is not installed."""
    from questionnaires import load

    try:
        instrument = load(instrument_id)
        known = dict(instrument.category_labels)
    except ValueError:
        known = {}
    return {c: known.get(c) or c.replace("_", " ") for c in categories}


def category_scale(instrument_id: str) -> dict[str, tuple[float, float]]:
    """Each category's possible score range under the installed instrument of that id (empty
    when it is not installed)."""
    from questionnaires import load
    from questionnaires.analysis import category_ranges

    try:
        return category_ranges(load(instrument_id))
    except ValueError:
        return {}


def fig8_questionnaire(questionnaire: pd.DataFrame) -> Fig8:
    """Score, summarise and compare the questionnaire (see the module docs)."""
    notes: list[str] = []
    scores = administration_scores(questionnaire, notes)
    per_participant = _participant_scores(scores, notes)
    by_generation = across_sessions(
        scores,
        ["score"],
        by=("instrument", "category", "condition", "generation", "after_generation"),
    ).drop(columns=["measure"])
    rows = []
    if per_participant.empty:
        notes.append("no questionnaire answers: Fig. 8 not computed")
    elif per_participant["condition"].nunique() < 2:
        only = ", ".join(sorted(set(per_participant["condition"])))
        notes.append(f"only one condition ({only}): no paired comparison, condition means only")
    for instrument, frame in per_participant.groupby("instrument", sort=True):
        rows.extend(_compare_instrument(str(instrument), frame, notes))
    comparison = pd.DataFrame(rows, columns=FIG8_COLUMNS).assign(
        **policy_columns("Holm across the categories of each instrument")
    )
    return Fig8(scores, per_participant, comparison, by_generation, notes)


def _participant_scores(scores: pd.DataFrame, notes: list[str]) -> pd.DataFrame:
    """participant, condition, instrument, category, score: the mean over the participant's
    sessions in the condition of each session's mean over its administrations."""
    per_session = (
        scores.groupby(
            ["session_id", "participant_id", "condition", "instrument", "category"], sort=True
        )["score"]
        .mean()
        .reset_index()
    )
    counts = per_session.groupby(["participant_id", "condition", "instrument", "category"]).size()
    if (counts > 1).any():
        twice = sorted({f"{p} ({c})" for p, c, _, _ in counts[counts > 1].index})
        notes.append(f"more than one session in a condition, their mean used: {', '.join(twice)}")
    return (
        per_session.groupby(["participant_id", "condition", "instrument", "category"], sort=True)[
            "score"
        ]
        .mean()
        .reset_index()
    )


def _compare_instrument(
    instrument: str, frame: pd.DataFrame, notes: list[str]
) -> list[dict[str, object]]:
    """The paired comparison rows of one instrument's categories (FIG8_COLUMNS), with notes on
    the pairs too few to test and the categories no test can be made of."""
    categories = list(dict.fromkeys(frame["category"]))
    block = compare(
        frame.rename(columns={"score": "value"}), ["category"], [(c,) for c in categories]
    )
    labels = category_labels(instrument, categories)
    scale = category_scale(instrument)
    for r in block:
        r["instrument"] = instrument
        r["label"] = labels[str(r["category"])]
        r["scale_min"], r["scale_max"] = scale.get(str(r["category"]), (nan, nan))
    for a, b in {(r["condition_a"], r["condition_b"]) for r in block if r["condition_b"]}:
        n_pairs = max(
            int(str(r["n_pairs"])) for r in block if (r["condition_a"], r["condition_b"]) == (a, b)
        )
        if n_pairs < 2:
            notes.append(
                f"{instrument}: {n_pairs} participants did both {a} and {b}: paired tests "
                "need at least 2, condition means only"
            )
        elif n_pairs < MIN_PAIRS_FOR_5_PERCENT:
            # The exact two-sided signed-rank p is at least 2 / 2^n: 0.0625 for n = 5.
            notes.append(
                f"{instrument}: only {n_pairs} pairs ({a} vs {b}): the two-sided Wilcoxon "
                f"p cannot fall below {2 / 2**n_pairs:.3g}, whatever the data"
            )
    untestable = [
        labels[str(r["category"])]
        for r in block
        if r["condition_b"] and int(str(r["n_pairs"])) >= 2 and not r["testable"]
    ]
    if untestable:
        notes.append(
            f"{instrument}: not testable (every participant's difference is 0): "
            + ", ".join(untestable)
        )
    return block

"""Category scores and totals from a long table of item answers (pandas), long and wide.

The long table is the console's questionnaire table: one row per item answer, with
``session_id, participant_id, condition, generation, instrument, instrument_version, item,
item_text, category, score, rt_s``. Only ``instrument, instrument_version, item, score`` are
required; the administration (one participant answering one instrument once) is identified by
whichever of ``session_id, participant_id, condition, generation, instrument,
instrument_version`` are present, or by the columns given as `by`.

Scoring is the instrument's own (`Instrument.score` and these helpers run the same rule code),
so reverse keys, sums, means and TLX totals agree everywhere. The instrument of each row group is
the one passed in `instruments` with that id and version, else the built-in of that id if its
version is the stored one; anything else is refused, because scoring data under another version's
key would be silently wrong. To score old data, load the file of that version and pass it.

Decisions:
- A missing answer (no row, or a NaN score) makes the scales it feeds missing (NaN), never a
  partial sum; `n_answered` says how many of `n_items` were there.
- A duplicate answer (same administration and item twice) or an out-of-scale score is an error
  naming the administration and the item: the table is wrong and guessing would hide it.
- The stored `item_text`, when present, must be the instrument's wording, and the stored
  `category` column must agree with the key used for scoring
  (`key="instrument"`, the default) - a disagreement means the file's key changed without a
  version bump. `key="stored"` scores with the stored column instead (the key used when the
  answers were given); a mapping {category: [item ids]} scores with an alternative key, e.g. to
  test how much a conclusion depends on Haga's inferred key.
- NASA-TLX's weighted score needs the pairwise tallies: `weights` is a frame with the
  administration columns, ``category`` (the subscale) and ``weight``; administrations without
  weights get a missing weighted score.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from typing import Any

import numpy as np
import pandas as pd

from questionnaires.answer_checks import (
    Key,
    check_items,
    checked_scores,
    refuse_duplicates,
    where,
    with_key,
)
from questionnaires.instrument import Instrument
from questionnaires.loader import load
from questionnaires.rules import check_weights

ADMINISTRATION = (
    "session_id",
    "participant_id",
    "condition",
    "generation",
    "instrument",
    "instrument_version",
)
REQUIRED = ("instrument", "instrument_version", "item", "score")
SCORE_COLUMNS = ("scale", "kind", "score", "n_items", "n_answered")


def _catalogue(
    instruments: Instrument | Iterable[Instrument] | None,
) -> dict[tuple[str, str], Instrument]:
    if instruments is None:
        return {}
    if isinstance(instruments, Instrument):
        instruments = [instruments]
    return {(i.id, str(i.version)): i for i in instruments}


def _resolve(catalogue: dict[tuple[str, str], Instrument], iid: str, version: str) -> Instrument:
    if (iid, version) in catalogue:
        return catalogue[(iid, version)]
    try:
        builtin = load(iid)
    except ValueError:
        builtin = None
    if builtin is not None and str(builtin.version) == version:
        return builtin
    have = f" (built in: version {builtin.version})" if builtin is not None else ""
    raise ValueError(
        f"no instrument {iid!r} version {version!r} to score with{have}; "
        "pass instruments=[questionnaires.load(path_of_that_version)]"
    )


def _weight_matrix(
    weights: pd.DataFrame | None, index: pd.Index, instrument: Instrument, by: list[str]
) -> np.ndarray | None:
    if weights is None or not instrument.rule.weighted:
        return None
    missing = [c for c in (*by, "category", "weight") if c not in weights]
    if missing:
        raise ValueError(f"weights: missing column {missing[0]!r}")
    mine = weights[(weights["instrument"] == instrument.id)] if "instrument" in by else weights
    if "instrument_version" in by:
        mine = mine[mine["instrument_version"].astype(str) == str(instrument.version)]
    names = list(instrument.rule.categories)
    table = mine.pivot(index=by, columns="category", values="weight")
    unknown = [c for c in table.columns if c not in names]
    if unknown:
        raise ValueError(f"weights: unknown subscale {unknown[0]!r}")
    table = table.reindex(index=index, columns=names)
    w: np.ndarray = table.to_numpy(dtype=float)
    for row, values in zip(table.index, w, strict=True):
        if np.isnan(values).all():
            continue  # no comparisons for this administration: weighted score missing
        try:
            check_weights(dict(zip(names, values.tolist(), strict=True)), tuple(names))
        except ValueError as exc:
            raise ValueError(f"weights ({where(by, row)}): {exc}") from None
    return w


def _answer_matrix(
    group: pd.DataFrame, instrument: Instrument, by: list[str]
) -> tuple[pd.Index, np.ndarray]:
    """(administrations, (m, n_items) answers in item order, NaN where missing)."""
    group = group.assign(score=checked_scores(group, instrument, by))
    wide = group.pivot(index=by, columns="item", values="score")
    wide = wide.reindex(columns=instrument.item_ids)
    return wide.index, wide.to_numpy(dtype=float)


def _score_group(
    group: pd.DataFrame,
    instrument: Instrument,
    by: list[str],
    weights: pd.DataFrame | None,
) -> pd.DataFrame:
    index, x = _answer_matrix(group, instrument, by)
    w = _weight_matrix(weights, index, instrument, by)
    values = instrument.rule.score_matrix(instrument.keyed(x), w)
    names = instrument.scale_names(w is not None)
    n_categories = len(instrument.rule.categories)
    member = instrument.rule.member
    n_totals = len(names) - n_categories
    answered_items = (~np.isnan(x)).astype(int)
    answered = np.hstack(
        [
            answered_items @ member.astype(int),
            np.repeat(answered_items.sum(axis=1, keepdims=True), n_totals, axis=1),
        ]
    )
    n_items = np.concatenate([member.sum(axis=0), np.full(n_totals, len(instrument.items))])
    m, k = values.shape
    keys = index.to_frame(index=False).loc[np.repeat(np.arange(m), k)].reset_index(drop=True)
    return keys.assign(
        scale=np.tile(names, m),
        kind=np.tile(["category"] * n_categories + ["total"] * n_totals, m),
        score=values.ravel(),
        n_items=np.tile(n_items, m),
        n_answered=answered.ravel(),
    )


def _consistency(x: np.ndarray) -> tuple[int, float, float]:
    """(n complete rows, Cronbach's alpha, mean inter-item r) of the columns of x."""
    x = x[~np.isnan(x).any(axis=1)]
    n, k = x.shape
    if k < 2 or n < 2:
        return n, np.nan, np.nan
    item_var = x.var(axis=0, ddof=1)
    total_var = x.sum(axis=1).var(ddof=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        alpha = k / (k - 1) * (1.0 - item_var.sum() / total_var) if total_var > 0 else np.nan
        r = np.corrcoef(x, rowvar=False) if (item_var > 0).all() else np.full((k, k), np.nan)
    return n, float(alpha), float(r[~np.eye(k, dtype=bool)].mean())


def _by(answers: pd.DataFrame, by: Sequence[str] | None) -> list[str]:
    missing = [c for c in REQUIRED if c not in answers]
    if missing:
        raise ValueError(f"answers: missing column {missing[0]!r}")
    cols = [c for c in ADMINISTRATION if c in answers] if by is None else list(by)
    for c in ("instrument", "instrument_version"):
        if c not in cols:
            cols.append(c)
    absent = [c for c in cols if c not in answers]
    if absent:
        raise ValueError(f"answers: missing column {absent[0]!r}")
    return cols


def _instrument_groups(
    answers: pd.DataFrame,
    instruments: Instrument | Iterable[Instrument] | None,
    key: Key,
) -> Iterator[tuple[Any, str, pd.DataFrame, Instrument]]:
    """(instrument id, version, its rows, the checked instrument under `key`) per instrument
    version in `answers`, in sorted order."""
    frame = answers.assign(instrument_version=answers["instrument_version"].astype(str))
    catalogue = _catalogue(instruments)
    for (iid, version), group in frame.groupby(
        ["instrument", "instrument_version"], sort=True, dropna=False
    ):
        instrument = _resolve(catalogue, str(iid), str(version))
        check_items(group, instrument)
        yield iid, version, group, with_key(instrument, group, key)


def category_scores(
    answers: pd.DataFrame,
    instruments: Instrument | Iterable[Instrument] | None = None,
    *,
    key: Key = "instrument",
    weights: pd.DataFrame | None = None,
    by: Sequence[str] | None = None,
    form: str = "long",
) -> pd.DataFrame:
    """Category scores and totals of every administration in `answers`.

    ``form="long"``: one row per administration and scale (its categories, then its totals),
    with the administration columns, then ``scale`` (category or total name), ``kind``
    (``"category"`` or ``"total"``), ``score``, ``n_items``, ``n_answered``; administrations in
    sorted order, scales in the instrument's order.
    ``form="wide"``: one row per administration, one column per scale (see `to_wide`).
    """
    if form not in ("long", "wide"):
        raise ValueError(f"form must be 'long' or 'wide', got {form!r}")
    by = _by(answers, by)
    parts = [
        _score_group(group, instrument, by, weights)
        for _, _, group, instrument in _instrument_groups(answers, instruments, key)
    ]
    if parts:
        scores = pd.concat(parts, ignore_index=True)
    else:
        scores = pd.DataFrame(columns=[*by, *SCORE_COLUMNS])
    return to_wide(scores) if form == "wide" else scores


def category_reliability(
    answers: pd.DataFrame,
    instruments: Instrument | Iterable[Instrument] | None = None,
    *,
    key: Key = "instrument",
    by: Sequence[str] | None = None,
) -> pd.DataFrame:
    """Internal consistency of each category over the administrations in `answers`.

    One row per instrument version and category: ``n_items``, ``n`` (administrations that
    answered every item of the category), ``cronbach_alpha`` and ``mean_inter_item_r`` (for two
    items, their correlation), on reverse-keyed answers. NaN for one-item categories (TLX
    subscales), fewer than two administrations or no variance. For Haga's inferred key this is
    the check that the paired items go together. Repeated administrations of one participant
    are not independent: read the figures as descriptive, not as a test.
    """
    by = _by(answers, by)
    rows = []
    for iid, version, group, instrument in _instrument_groups(answers, instruments, key):
        _, x = _answer_matrix(group, instrument, by)
        x = instrument.keyed(x)
        for c, name in enumerate(instrument.rule.categories):
            cols = instrument.rule.member[:, c]
            n, alpha, r = _consistency(x[:, cols])
            rows.append(
                {
                    "instrument": iid,
                    "instrument_version": version,
                    "scale": name,
                    "n_items": int(cols.sum()),
                    "n": n,
                    "cronbach_alpha": alpha,
                    "mean_inter_item_r": r,
                }
            )
    columns = ["instrument", "instrument_version", "scale", "n_items", "n", "cronbach_alpha"]
    return pd.DataFrame(rows, columns=[*columns, "mean_inter_item_r"])


def to_wide(scores: pd.DataFrame) -> pd.DataFrame:
    """A long `category_scores` result in wide form: one row per administration, one column per
    scale in the instruments' order. With several instruments in one table, each administration
    has values only in its own instrument's columns."""
    return _scores_wide(scores, [c for c in scores.columns if c not in SCORE_COLUMNS], "scale")


def answers_wide(answers: pd.DataFrame, by: Sequence[str] | None = None) -> pd.DataFrame:
    """Item answers in wide form: one row per administration, one column per item (e.g. for
    reliability analysis). A duplicate answer is refused as in `category_scores`."""
    cols = _by(answers, by)
    refuse_duplicates(answers, cols)
    return _scores_wide(answers, cols, "item")


def _scores_wide(table: pd.DataFrame, index: list[str], column: str) -> pd.DataFrame:
    """`score` pivoted to one row per `index` and one column per value of `column`, in order of
    first appearance."""
    order = list(dict.fromkeys(table[column]))
    wide = table.pivot(index=index, columns=column, values="score").reindex(columns=order)
    wide.columns.name = None
    return wide.reset_index()


def category_ranges(instrument: Instrument) -> dict[str, tuple[float, float]]:
    """The lowest and highest score each category can take under the instrument's own rule
    (every item at its minimum, then at its maximum, reverse keys applied): e.g. 0..200 for a
    Haga category (the sum of two 0..100 items). Figures use it for one y range per scale."""
    lows = np.array([[item.min for item in instrument.items]], dtype=float)
    highs = np.array([[item.max for item in instrument.items]], dtype=float)
    a = instrument.rule.score_matrix(instrument.keyed(lows))[0]
    b = instrument.rule.score_matrix(instrument.keyed(highs))[0]
    names = instrument.rule.categories
    return {name: (float(min(a[i], b[i])), float(max(a[i], b[i]))) for i, name in enumerate(names)}

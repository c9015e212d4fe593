"""Checks of a long table of item answers against the instrument that scores it.

What `questionnaires.analysis` refuses before it scores (its module docstring gives the
decisions): items the instrument does not have, wording or stored categories that are not the
instrument's, an item answered twice in one administration, a score that is not a number or
lies outside its item's scale. Each error names the administration and the item.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from questionnaires.instrument import Instrument

Key = str | Mapping[str, Sequence[str]]


def _shown(value: Any) -> str:
    """repr of a value as the user typed it (np.float64(3.0) shows as 3.0)."""
    return repr(value.item() if isinstance(value, np.generic) else value)


def where(by: Sequence[str], values: Any) -> str:
    """An administration as `column=value, ...`, for error messages."""
    values = values if isinstance(values, tuple) else (values,)
    return ", ".join(f"{k}={_shown(v)}" for k, v in zip(by, values, strict=True))


def with_key(instrument: Instrument, group: pd.DataFrame, key: Key) -> Instrument:
    """The instrument scoring `group` under `key` (see `questionnaires.analysis`), refusing
    stored categories that disagree with it."""
    if isinstance(key, Mapping):
        return instrument.with_categories(key)
    if key == "stored":
        if "category" not in group:
            raise ValueError("key='stored' needs a category column")
        per_item = group.groupby("item")["category"].nunique()
        if (per_item > 1).any():
            raise ValueError(
                f"key='stored': item {per_item[per_item > 1].index[0]!r} is stored in several "
                f"categories under {instrument.id} {instrument.version}"
            )
        stored = group.drop_duplicates("item").set_index("item")["category"]
        if stored.isna().any():
            raise ValueError(
                f"key='stored': item {stored[stored.isna()].index[0]!r} has no category"
            )
        categories: dict[str, list[str]] = {}
        for item_id in instrument.item_ids:
            if item_id in stored.index:
                categories.setdefault(str(stored[item_id]), []).append(item_id)
        return instrument.with_categories(categories)
    if key != "instrument":
        raise ValueError(f"key must be 'instrument', 'stored' or a mapping, got {key!r}")
    if "category" in group:
        expected = group["item"].map({i: instrument.category_of(i) for i in instrument.item_ids})
        wrong = group[expected != group["category"]]
        if not wrong.empty:
            row = wrong.iloc[0]
            raise ValueError(
                f"{instrument.id} {instrument.version}: item {row['item']!r} is stored in "
                f"category {row['category']!r} but the instrument's key puts it in "
                f"{instrument.category_of(row['item'])!r}; score with key='stored' or load the "
                "instrument file the data were collected with"
            )
    return instrument


def check_items(group: pd.DataFrame, instrument: Instrument) -> None:
    """Refuse an item the instrument does not have, or stored wording that is not its own."""
    unknown = group.loc[~group["item"].isin(instrument.item_ids), "item"]
    if not unknown.empty:
        raise ValueError(f"{instrument.id} {instrument.version}: unknown item {unknown.iloc[0]!r}")
    if "item_text" in group:
        texts = group["item"].map({item.id: item.text for item in instrument.items})
        wrong = group[group["item_text"].notna() & (group["item_text"] != texts)]
        if not wrong.empty:
            row = wrong.iloc[0]
            wording = instrument.item(row["item"]).text
            raise ValueError(
                f"{instrument.id} {instrument.version}: item {row['item']!r} was asked as "
                f"{row['item_text']!r}, the instrument words it {wording!r}; "
                "load the instrument file the data were collected with"
            )


def refuse_duplicates(answers: pd.DataFrame, by: list[str]) -> None:
    """Refuse an item answered twice in one administration (the columns `by`)."""
    twice = answers[answers.duplicated([*by, "item"], keep=False)]
    if not twice.empty:
        row = twice.iloc[0]
        raise ValueError(
            f"item {row['item']!r} answered twice in one administration "
            f"({where(by, tuple(row[c] for c in by))})"
        )


def checked_scores(group: pd.DataFrame, instrument: Instrument, by: list[str]) -> pd.Series:
    """The rows' scores as floats, refusing duplicates, non-numbers and scores outside their
    item's scale."""
    refuse_duplicates(group, by)
    try:
        score = pd.to_numeric(group["score"], errors="raise").astype(float)
    except (ValueError, TypeError):
        bad = group.loc[
            pd.to_numeric(group["score"], errors="coerce").isna() & group["score"].notna()
        ]
        row = bad.iloc[0]
        raise ValueError(
            f"item {row['item']!r}: score {_shown(row['score'])} is not a number"
        ) from None
    lo = group["item"].map({i.id: i.min for i in instrument.items})
    hi = group["item"].map({i.id: i.max for i in instrument.items})
    outside = group[(score < lo) | (score > hi)]
    if not outside.empty:
        row = outside.iloc[0]
        item = instrument.item(row["item"])
        raise ValueError(
            f"item {item.id!r}: score {_shown(row['score'])} is outside its scale "
            f"{item.min}..{item.max} ({where(by, tuple(row[c] for c in by))})"
        )
    return score

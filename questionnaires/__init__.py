"""Questionnaire instruments as data (Haga 14-item workload, NASA-TLX), validation and scoring.

    >>> import questionnaires
    >>> haga = questionnaires.load("haga-workload")
    >>> scores = haga.score([50] * 14)          # {category: 0..200}
    >>> questionnaires.is_due(completed_generations=3, every=3)
    True

Instruments live as TOML files under `questionnaires/instruments/`; a lab's own file loads by
path. The pandas helpers for long tables of answers are in `questionnaires.analysis`
(`category_scores` long or wide, `category_reliability`, `answers_wide`), imported on first
use so that loading an instrument does not pay for pandas.
"""

from __future__ import annotations

from typing import Any

from questionnaires.errors import InstrumentError
from questionnaires.instrument import Instrument
from questionnaires.item import Item
from questionnaires.loader import available, load, parse
from questionnaires.rules import (
    RAW_TLX,
    RULES,
    WEIGHTED_TLX,
    check_weights,
    weights_from_comparisons,
)
from questionnaires.schedule import due_generations, is_due, item_order, pair_order

__all__ = [
    "RAW_TLX",
    "RULES",
    "WEIGHTED_TLX",
    "Instrument",
    "InstrumentError",
    "Item",
    "answers_wide",
    "available",
    "category_reliability",
    "category_scores",
    "check_weights",
    "due_generations",
    "is_due",
    "item_order",
    "load",
    "pair_order",
    "parse",
    "to_wide",
    "weights_from_comparisons",
]

_LAZY = {"answers_wide", "category_reliability", "category_scores", "to_wide"}


def __getattr__(name: str) -> Any:
    # pandas costs a noticeable import time; only analysis needs it.
    if name in _LAZY:
        from questionnaires import analysis

        return getattr(analysis, name)
    raise AttributeError(f"module 'questionnaires' has no attribute {name!r}")

"""Scoring rules, chosen by name in an instrument file (`[scoring] rule = "..."`).

A rule scores a matrix of answers, one row per administration and one column per item in the
instrument's order, so the same code scores one participant's answers and a whole study's long
table. A missing answer (NaN) makes every scale it feeds NaN and no other.

Every rule here requires the categories to partition the items (each item in exactly one
category), so a response's category is always one name: the long table keeps one category
column per item answer.

- ``category-sum``: a category's score is the sum of its items (the Haga questionnaire: two items
  of 0..100 give 0..200).
- ``category-mean``: a category's score is the mean of its items (for a lab's own instrument).
- ``tlx``: NASA-TLX. Every category is one subscale holding one item; the totals are the raw TLX
  (mean of the subscales) and, when the pairwise comparisons are given, the weighted TLX
  (sum of weight x rating over the number of pairs, 15 for six subscales).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

RAW_TLX = "raw_tlx"
WEIGHTED_TLX = "weighted_tlx"


def pair_count(n: int) -> int:
    """Pairwise comparisons of n subscales, n(n-1)/2 (also what their weights sum to)."""
    return n * (n - 1) // 2


def category_sums(x: np.ndarray, member: np.ndarray) -> np.ndarray:
    """(m, n_items) answers x (n_items, n_categories) membership -> (m, n_categories) sums.

    Not a matrix product: 0 x NaN is NaN, and a missing item must not spoil other categories.
    """
    sums: np.ndarray = np.where(member[None, :, :], x[:, :, None], 0.0).sum(axis=1)
    return sums


@dataclass(frozen=True, eq=False)
class ScoringRule:
    """A named scoring rule bound to an instrument's categories.

    `member[i, c]` is True when item i belongs to category c (items in instrument order,
    categories in file order).
    """

    name: ClassVar[str] = ""
    #: extra keys this rule reads from the file's [scoring] table (besides `rule`)
    options: ClassVar[frozenset[str]] = frozenset()
    #: whether items may be reverse-keyed under this rule
    allows_reverse: ClassVar[bool] = True
    #: whether the rule takes pairwise-comparison weights
    weighted: ClassVar[bool] = False

    categories: tuple[str, ...]
    member: np.ndarray

    def structure_problem(self) -> tuple[str, str] | None:
        """(field, problem) if the categories do not fit this rule, else None."""
        return None

    def totals(self, weighted: bool = False) -> tuple[str, ...]:
        """Names of the scores that summarise the whole instrument, after the categories."""
        return ()

    def scale_names(self, weighted: bool = False) -> tuple[str, ...]:
        return self.categories + self.totals(weighted)

    def score_matrix(self, x: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
        """(m, n_items) answers (already reverse-keyed) -> (m, len(scale_names)) scores."""
        raise NotImplementedError


@dataclass(frozen=True, eq=False)
class CategorySum(ScoringRule):
    name: ClassVar[str] = "category-sum"

    def score_matrix(self, x: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
        return category_sums(x, self.member)


@dataclass(frozen=True, eq=False)
class CategoryMean(ScoringRule):
    name: ClassVar[str] = "category-mean"

    def score_matrix(self, x: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
        means: np.ndarray = category_sums(x, self.member) / self.member.sum(axis=0)
        return means


@dataclass(frozen=True, eq=False)
class TaskLoadIndex(ScoringRule):
    name: ClassVar[str] = "tlx"
    options: ClassVar[frozenset[str]] = frozenset({"pairwise_instructions"})
    allows_reverse: ClassVar[bool] = False
    weighted: ClassVar[bool] = True

    def structure_problem(self) -> tuple[str, str] | None:
        sizes = self.member.sum(axis=0)
        for c, size in enumerate(sizes):
            if size != 1:
                return (
                    f"categories[{c}].items",
                    f"the tlx rule needs one item per subscale, {self.categories[c]!r} has {size}",
                )
        if len(self.categories) < 2:
            return "categories", "the tlx rule needs at least two subscales"
        return None

    @property
    def n_pairs(self) -> int:
        return pair_count(len(self.categories))

    def pairs(self) -> list[tuple[str, str]]:
        """The pairwise comparisons in canonical order (file order of the subscales)."""
        return list(itertools.combinations(self.categories, 2))

    def totals(self, weighted: bool = False) -> tuple[str, ...]:
        return (RAW_TLX, WEIGHTED_TLX) if weighted else (RAW_TLX,)

    def score_matrix(self, x: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
        subscales = category_sums(x, self.member)
        raw = subscales.mean(axis=1, keepdims=True)
        if weights is None:
            return np.hstack([subscales, raw])
        weighted = np.einsum("mc,mc->m", weights, subscales)[:, None] / self.n_pairs
        return np.hstack([subscales, raw, weighted])


RULES: dict[str, type[ScoringRule]] = {
    rule.name: rule for rule in (CategorySum, CategoryMean, TaskLoadIndex)
}


def weights_from_comparisons(
    comparisons: Mapping[tuple[str, str], str] | Iterable[tuple[str, str, str]],
    subscales: tuple[str, ...],
) -> dict[str, int]:
    """Tally the pairwise comparisons: how often each subscale was chosen (0..n-1).

    `comparisons` is either a mapping ``{(a, b): chosen}`` or an iterable of ``(a, b, chosen)``;
    every unordered pair of subscales must appear exactly once and `chosen` must be one of its
    two members. Raises ValueError naming the offending pair.
    """
    if isinstance(comparisons, Mapping):
        entries = [(*pair, chosen) for pair, chosen in comparisons.items()]
    else:
        entries = [tuple(entry) for entry in comparisons]
    known = set(subscales)
    tally = dict.fromkeys(subscales, 0)
    seen: set[frozenset[str]] = set()
    for entry in entries:
        if len(entry) != 3:
            raise ValueError(f"comparison {entry!r}: expected (a, b, chosen)")
        a, b, chosen = entry
        pair = frozenset((a, b))
        for name in (a, b):
            if name not in known:
                raise ValueError(f"comparison ({a!r}, {b!r}): unknown subscale {name!r}")
        if len(pair) != 2:
            raise ValueError(f"comparison ({a!r}, {b!r}): a subscale compared with itself")
        if pair in seen:
            raise ValueError(f"comparison ({a!r}, {b!r}): this pair is given twice")
        if chosen not in pair:
            raise ValueError(f"comparison ({a!r}, {b!r}): chosen {chosen!r} is not in the pair")
        seen.add(pair)
        tally[chosen] += 1
    missing = [p for p in itertools.combinations(subscales, 2) if frozenset(p) not in seen]
    if missing:
        a, b = missing[0]
        raise ValueError(
            f"comparison ({a!r}, {b!r}) is missing ({len(missing)} of "
            f"{pair_count(len(subscales))} pairs missing)"
        )
    return tally


def check_weights(weights: Mapping[str, int], subscales: tuple[str, ...]) -> dict[str, int]:
    """Validate a tally of pairwise comparisons given directly (not as the comparisons).

    Each weight is a whole number 0..n-1, they sum to n(n-1)/2, and the tally must be one a set
    of pairwise choices can produce (Landau's condition: the k smallest weights sum to at least
    k(k-1)/2), so a transcription error such as 5, 5, 5, 0, 0, 0 is caught.
    """
    n = len(subscales)
    unknown = [k for k in weights if k not in subscales]
    if unknown:
        raise ValueError(f"weight for unknown subscale {unknown[0]!r}")
    out: dict[str, int] = {}
    for name in subscales:
        if name not in weights:
            raise ValueError(f"subscale {name!r} has no weight")
        w = weights[name]
        if isinstance(w, bool) or not float(w).is_integer() or not 0 <= w <= n - 1:
            raise ValueError(f"subscale {name!r}: weight {w!r} is not a whole number 0..{n - 1}")
        out[name] = int(w)
    total = sum(out.values())
    if total != pair_count(n):
        raise ValueError(f"weights sum to {total}, pairwise comparisons give {pair_count(n)}")
    smallest = np.cumsum(sorted(out.values()))
    k = np.arange(1, n + 1)
    if np.any(smallest < k * (k - 1) // 2):
        raise ValueError(f"weights {list(out.values())} cannot come from pairwise comparisons")
    return out

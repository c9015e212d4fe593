"""An instrument (its items, categories and scoring rule) and the checking of answers."""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from questionnaires.item import Item
from questionnaires.rules import ScoringRule, check_weights, weights_from_comparisons
from questionnaires.spec import instrument_fields

Answers = Sequence[float] | Mapping[str, float] | np.ndarray


@dataclass(frozen=True, eq=False)
class Instrument:
    """A questionnaire loaded from its data file (see `questionnaires.load`).

    The file's `version` covers everything in it, the category key included: the console stores
    it with every response, so answers scored under different keys stay distinguishable.
    `digest` is the SHA-256 of the file's content (not its comments or layout), for spotting a
    file that was edited without a version bump.
    """

    id: str
    version: str
    title: str
    language: str
    instructions: str
    items: tuple[Item, ...]
    category_items: tuple[tuple[str, tuple[str, ...]], ...]
    category_labels: tuple[tuple[str, str], ...]
    rule: ScoringRule
    randomize: bool = False
    source: str = ""
    notes: str = ""
    scoring_options: tuple[tuple[str, Any], ...] = ()
    origin: str = ""
    digest: str = ""
    # The file's content as canonical JSON: immutable, and what `digest` hashes.
    spec_json: str = field(default="{}", repr=False)

    @classmethod
    def from_spec(cls, data: Mapping[str, Any], source: str) -> Instrument:
        """An instrument from the parsed content of a file; `source` names it in errors."""
        return cls(**instrument_fields(data, source))

    def __post_init__(self) -> None:
        index = {item.id: i for i, item in enumerate(self.items)}
        category = {i: name for name, ids in self.category_items for i in ids}
        object.__setattr__(self, "_index", index)
        object.__setattr__(self, "_category", category)

    @property
    def item_ids(self) -> list[str]:
        return [item.id for item in self.items]

    @property
    def categories(self) -> dict[str, list[str]]:
        """Category name -> its item ids, in file order (a fresh dict: edit it freely)."""
        return {name: list(ids) for name, ids in self.category_items}

    @property
    def rule_name(self) -> str:
        return self.rule.name

    def item(self, item_id: str) -> Item:
        try:
            return self.items[self._index[item_id]]  # type: ignore[attr-defined]
        except KeyError:
            raise KeyError(f"{self.id} has no item {item_id!r}") from None

    def category_of(self, item_id: str) -> str:
        """The one category `item_id` belongs to (the rules make categories a partition)."""
        category: dict[str, str] = self._category  # type: ignore[attr-defined]
        try:
            return category[item_id]
        except KeyError:
            raise KeyError(f"{self.id} has no item {item_id!r}") from None

    def label_of(self, category: str) -> str:
        return dict(self.category_labels)[category]

    def scale_names(self, weighted: bool = False) -> tuple[str, ...]:
        """The keys of `score()`: the categories in file order, then the totals, if any."""
        return self.rule.scale_names(weighted)

    @property
    def pairwise_comparisons(self) -> list[tuple[str, str]]:
        """The pairs a participant compares for weighted scoring ([] if the rule has none)."""
        return self.rule.pairs() if self.rule.weighted else []  # type: ignore[attr-defined]

    def validate_answers(self, answers: Answers) -> dict[str, float]:
        """Answers as {item id: float} in item order; ValueError naming the first bad item.

        `answers` is a sequence in the order of `items` (the file's order, not a shuffled
        presentation order) or a mapping by item id.
        """
        return dict(zip(self.item_ids, self.answer_vector(answers).tolist(), strict=True))

    def answer_vector(self, answers: Answers) -> np.ndarray:
        """Answers as a float vector in item order (checked as in `validate_answers`)."""
        if isinstance(answers, str | bytes):
            raise ValueError(f"{self.id}: answers must be numbers, got a string")
        if isinstance(answers, Mapping):
            unknown = [k for k in answers if k not in self._index]  # type: ignore[attr-defined]
            if unknown:
                raise ValueError(f"{self.id}: answer for unknown item {unknown[0]!r}")
            values = [item.check(answers.get(item.id)) for item in self.items]
        else:
            given = list(answers)
            if len(given) < len(self.items):
                first = self.items[len(given)].id
                raise ValueError(
                    f"item {first!r} has no answer: {len(given)} answers for "
                    f"{len(self.items)} items of {self.id}"
                )
            if len(given) > len(self.items):
                raise ValueError(
                    f"{self.id}: {len(given)} answers for {len(self.items)} items "
                    f"(the last item is {self.items[-1].id!r})"
                )
            values = [item.check(v) for item, v in zip(self.items, given, strict=True)]
        return np.array(values, dtype=float)

    def keyed(self, x: np.ndarray) -> np.ndarray:
        """Answers (..., n_items) with reverse-keyed items turned round, ready for the rule."""
        rev = np.array([item.reverse for item in self.items])
        if not rev.any():
            return x
        span = np.array([item.min + item.max for item in self.items], dtype=float)
        return np.where(rev, span - x, x)

    def weight_vector(
        self,
        comparisons: Mapping[tuple[str, str], str] | Iterable[tuple[str, str, str]] | None = None,
        weights: Mapping[str, int] | None = None,
    ) -> np.ndarray | None:
        """Pairwise-comparison weights in category order, or None when neither is given."""
        if comparisons is None and weights is None:
            return None
        if not self.rule.weighted:
            raise ValueError(f"{self.id}: the {self.rule.name} rule takes no pairwise weights")
        if comparisons is not None and weights is not None:
            raise ValueError(f"{self.id}: give the comparisons or their weights, not both")
        names = self.rule.categories
        tally = (
            weights_from_comparisons(comparisons, names)
            if comparisons is not None
            else check_weights(weights or {}, names)
        )
        return np.array([tally[name] for name in names], dtype=float)

    def score(
        self,
        answers: Answers,
        *,
        comparisons: Mapping[tuple[str, str], str] | Iterable[tuple[str, str, str]] | None = None,
        weights: Mapping[str, int] | None = None,
    ) -> dict[str, float]:
        """Score one administration: {scale name: score}, categories first, then totals.

        For NASA-TLX pass the 15 pairwise `comparisons` (``{(a, b): chosen}`` or
        ``[(a, b, chosen), ...]``) or their tally as `weights` to get the weighted TLX too.
        Raises ValueError naming the item for a missing, unknown, non-numeric, NaN or
        out-of-scale answer.
        """
        x = self.keyed(self.answer_vector(answers))[None, :]
        w = self.weight_vector(comparisons, weights)
        values = self.rule.score_matrix(x, None if w is None else w[None, :])[0]
        return dict(zip(self.scale_names(w is not None), values.tolist(), strict=True))

    def to_dict(self) -> dict[str, Any]:
        """The file's content as plain data: `parse(instrument.to_dict(), ...)` rebuilds it.

        For keeping the exact instrument (items, key, scales) beside the data it scored.
        """
        spec: dict[str, Any] = json.loads(self.spec_json)
        return spec

    def with_categories(
        self, categories: Mapping[str, Sequence[str]], version: str | None = None
    ) -> Instrument:
        """This instrument with another category key (e.g. to test an alternative key).

        The key is validated as a file's would be. Give a new `version` if its scores will be
        stored: the version is what tells keys apart in the data.
        """
        spec = self.to_dict()
        spec["categories"] = [
            {"name": name, "label": dict(self.category_labels).get(name, name), "items": list(ids)}
            for name, ids in categories.items()
        ]
        if version is not None:
            spec["version"] = version
        return Instrument.from_spec(spec, f"{self.origin or self.id} (with another key)")

    def response_rows(
        self, answers: Answers, rt_s: Sequence[float] | None = None
    ) -> list[dict[str, Any]]:
        """One row per item for a long table: instrument, instrument_version, item, item_text,
        category, score (and rt_s when given), in item order. The caller adds its session keys.
        """
        values = self.validate_answers(answers)
        if rt_s is not None and len(rt_s) != len(self.items):
            raise ValueError(f"{self.id}: {len(rt_s)} response times for {len(self.items)} items")
        rows = []
        for i, item in enumerate(self.items):
            row = {
                "instrument": self.id,
                "instrument_version": self.version,
                "item": item.id,
                "item_text": item.text,
                "category": self.category_of(item.id),
                "score": values[item.id],
            }
            if rt_s is not None:
                row["rt_s"] = float(rt_s[i])
            rows.append(row)
        return rows

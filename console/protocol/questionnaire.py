"""One administration of the questionnaire: its items in their order, the answers so far, and
the scores of a completed one."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from console.protocol.steps import (
    ComparisonStep,
    QuestionnaireStep,
    comparison_step_id,
    item_step_id,
)


@dataclass
class Administration:
    """The questionnaire given after `generation` (phase "questionnaire")."""

    generation: int
    instrument: Any  # questionnaires.Instrument
    items: tuple[Any, ...]  # in presentation order
    answers: dict[str, float] = field(default_factory=dict)  # in answering order
    visits: int = 0  # items shown so far (answers and goings back): the step's identity
    # The answer an item had when the participant went back to it (shown again, to nudge).
    withdrawn: dict[str, float] = field(default_factory=dict)
    # A weighted instrument's pairwise comparisons, asked after its items (NASA-TLX).
    pairs: tuple[tuple[str, str], ...] = ()
    comparisons: dict[tuple[str, str], str] = field(default_factory=dict)

    @classmethod
    def in_order(
        cls,
        generation: int,
        instrument: Any,
        order: list[str],
        pairs: list[tuple[str, str]] | None = None,
    ) -> Administration:
        by_id = {str(item.id): item for item in instrument.items}
        return cls(
            generation=generation,
            instrument=instrument,
            items=tuple(by_id[i] for i in order),
            pairs=tuple((str(a), str(b)) for a, b in pairs or ()),
        )

    @property
    def done(self) -> bool:
        return len(self.answers) == len(self.items) and len(self.comparisons) == len(self.pairs)

    def step(self) -> QuestionnaireStep | ComparisonStep:
        """The item (or, after the items, the pairwise comparison) to ask now."""
        if len(self.answers) == len(self.items):
            n = len(self.comparisons)
            a, b = self.pairs[n]
            label = getattr(self.instrument, "label_of", None)
            return ComparisonStep(
                generation=self.generation,
                instrument=self.instrument,
                pair=(a, b),
                labels=(label(a), label(b)) if label else (a, b),
                position=n,
                n_pairs=len(self.pairs),
                answers=dict(self.answers),
                step_id=comparison_step_id(self.generation, n),
            )
        position = len(self.answers)
        return QuestionnaireStep(
            generation=self.generation,
            instrument=self.instrument,
            item=self.items[position],
            position=position,
            items=self.items,
            answers=dict(self.answers),
            step_id=item_step_id(self.generation, self.visits),
            given=self.withdrawn.get(str(self.items[position].id)),
        )

    def back(self) -> tuple[str, float] | None:
        """Reopen the last answered item (its answer stops counting until it is answered
        again); returns (item id, the answer it had), None at the first item."""
        if not self.answers:
            return None
        item_id = next(reversed(self.answers))
        self.withdrawn[item_id] = value = self.answers.pop(item_id)
        return item_id, value

    def item(self, item_id: str) -> Any:
        return next(i for i in self.items if str(i.id) == item_id)

    def scores(self) -> dict[str, float]:
        """The instrument's scores of the answers (empty when it cannot score them)."""
        if self.pairs and len(self.comparisons) == len(self.pairs):
            return score(self.instrument, self.answers, self.comparisons)
        return score(self.instrument, self.answers)


def item_order(instrument: Any, shuffle: bool, seed: int) -> list[str]:
    """Item ids in the instrument's order, or a shuffle seeded by `seed`."""
    import questionnaires

    if shuffle:
        return [str(i) for i in questionnaires.item_order(instrument, seed)]
    return [str(item.id) for item in instrument.items]


def score(
    instrument: Any,
    answers: Mapping[str, float],
    comparisons: Mapping[tuple[str, str], str] | None = None,
) -> dict[str, float]:
    try:
        if comparisons:
            scored = instrument.score(dict(answers), comparisons=dict(comparisons))
        else:
            scored = instrument.score(dict(answers))
    except (TypeError, ValueError):
        return {}
    if isinstance(scored, Mapping):
        return {str(k): float(v) for k, v in scored.items() if _is_number(v)}
    cats = getattr(scored, "categories", None)
    if isinstance(cats, Mapping):
        return {str(k): float(v) for k, v in cats.items() if _is_number(v)}
    return {}


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)

"""The questionnaire's rules: when an administration opens, its answers, going back, the
pairwise comparisons of a weighted instrument, and its close with the scores."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import questionnaires
from console.protocol.input import check_finite, slider_changes
from console.protocol.moment import Prompt
from console.protocol.questionnaire import item_order
from console.protocol.stale_input import StaleInputRule
from console.protocol.steps import ComparisonStep, QuestionnaireStep
from console.seeds import derive_seed


class QuestionnaireRules(StaleInputRule):
    """The questionnaire's part of `ExperimentProtocol`."""

    def submit_answer(
        self,
        item_id: str,
        score: float,
        rt_s: float | None = None,
        *,
        step_id: str | None = None,
        slider: Sequence[Sequence[Any]] | None = None,
        frontend_state: Any = None,
    ) -> bool:
        """Record the answer to the questionnaire item now asked; durable before returning.

        Items are answered in the order `QuestionnaireStep` gives them. Returns False, with the
        input journalled as ignored, when `step_id` (or `item_id`) is not the item asked now,
        no questionnaire is due, the session is paused, or the answer comes sooner than
        `protocol.settle_seconds` after the item appeared. score must be finite and within the
        item's scale (ValueError). rt_s None measures from the item's appearance, pauses
        excluded; slider as for `submit_rating`.
        """
        q = self._state.questionnaire
        step = q.step() if q is not None else None
        if not isinstance(step, QuestionnaireStep):
            step = None  # a comparison is due, not an item
        due = step.step_id if step is not None else None
        if step is not None and step_id is None and str(item_id) != str(step.item.id):
            step_id = f"item {item_id}"  # an item not asked now is as stale as an old step
        prompt = self._item_prompt()
        if not self._accept("answer", step_id, due, prompt.start):
            return False  # stale input is dropped before its value is looked at
        assert q is not None and step is not None
        item = step.item
        value = check_finite(score, f"answer to {item.id}")
        if not float(item.min) <= value <= float(item.max):
            raise ValueError(f"answer to {item.id}: must be in [{item.min}, {item.max}]")
        self._journal(
            "answer",
            generation=q.generation,
            item=str(item.id),
            position=step.position,
            score=value,
            rt_s=self._response_time(rt_s, prompt.start),
            slider=slider_changes(slider, prompt.shown) if self._measured else None,
            frontend_state=frontend_state,
        )
        self._next_item()
        return True

    def questionnaire_back(self, step_id: str | None = None) -> bool:
        """Go back to the previous item to answer it again, before the questionnaire closes.

        Its answer stops counting (the replaced answer stays in the journal and in the events
        table as `answer_replaced`); the item is asked again and its new answer counts. False
        (journalled as ignored input) at the first item, for a stale step, or while paused.
        """
        q = self._state.questionnaire
        due = q.step().step_id if q is not None else None
        if not self._accept("back", step_id, due, self._item_prompt().start):
            return False
        assert q is not None
        if not q.answers or len(q.answers) == len(q.items):
            # Nothing before the first item; the comparisons come after the items are closed.
            self.ignore_input(step_id, "back", "first item" if not q.answers else "comparisons")
            return False
        item_id = next(reversed(q.answers))
        self._journal(
            "answer_withdrawn", generation=q.generation, item=item_id, score=q.answers[item_id]
        )
        self._moment.item = Prompt(self._clock())
        return True

    def submit_comparison(
        self, chosen: str, rt_s: float | None = None, *, step_id: str | None = None
    ) -> bool:
        """Record the participant's choice in the pairwise comparison now asked (a weighted
        instrument, after its items); False, journalled as ignored input, as for
        `submit_answer`. `chosen` must be one of the pair (ValueError otherwise). After the
        last comparison the questionnaire is scored with its weights and closes."""
        q = self._state.questionnaire
        step = q.step() if q is not None else None
        if not isinstance(step, ComparisonStep):
            step = None
        prompt = self._item_prompt()
        if not self._accept("comparison", step_id, getattr(step, "step_id", None), prompt.start):
            return False  # stale input is dropped before its value is looked at
        assert q is not None and step is not None
        if str(chosen) not in step.pair:
            raise ValueError(f"comparison {step.pair}: chosen {chosen!r} is not in the pair")
        self._journal(
            "comparison",
            generation=q.generation,
            pair=list(step.pair),
            chosen=str(chosen),
            position=step.position,
            rt_s=self._response_time(rt_s, prompt.start),
        )
        self._next_item()
        return True

    def _item_prompt(self) -> Prompt:
        """The item on screen (a placeholder when no questionnaire is open: nothing is due)."""
        return self._moment.item or Prompt(0.0)

    def _next_item(self) -> None:
        """The next item's prompt appears now; after the last the questionnaire closes."""
        self._moment.item = Prompt(self._clock())
        q = self._state.questionnaire
        if q is not None and q.done:
            self._complete_questionnaire()

    def _open_questionnaire(self, g: int) -> None:
        """Open the administration after generation g. A weighted instrument (NASA-TLX) also
        asks its pairwise comparisons after the items, in the TLX procedure's shuffled order and
        sides (`questionnaires.pair_order`, seeded per administration and journalled), so every
        administration's weighted score has its own weights."""
        instrument = self._instrument
        seed = derive_seed(self.seed, "questionnaire", g)
        order = item_order(instrument, self.config.questionnaire.shuffle_items, seed)
        pairs: list[list[str]] = []
        if instrument.pairwise_comparisons:
            pair_seed = derive_seed(self.seed, "comparisons", g)
            pairs = [list(p) for p in questionnaires.pair_order(instrument, pair_seed)]
        extra: dict[str, Any] = {"pairs": pairs} if pairs else {}
        self._journal(
            "questionnaire_started",
            generation=g,
            instrument=instrument.id,
            version=str(instrument.version),
            order=list(order),
            **extra,
        )
        self._moment.item = Prompt(self._clock())

    def _complete_questionnaire(self) -> None:
        """Score and close the questionnaire whose every item is answered."""
        q = self._state.questionnaire
        assert q is not None and q.done
        self._journal("questionnaire_completed", generation=q.generation, scores=q.scores())
        self._moment.item = None
        self._write_tables()
        if self.generation >= self.n_generations:
            self._complete()

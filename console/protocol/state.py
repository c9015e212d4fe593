"""A session's state as its journal says it is: `SessionState.apply(record)` folds one record in.

Live play and replay are the same fold. A live rule of the protocol checks itself, journals a
record and applies that record here; a reopen applies every record of the journal to a fresh
state (`console.protocol.replay`). Nothing else changes a SessionState, so a reopened session
stands where the uninterrupted one stood by construction, as `console.store.tables.SessionTables`
does for the table rows.

What the journal does not hold is not here: the trial being recorded (its ticks), the prompt on
screen and its clock, open telemetry files. That is the protocol's `Moment`
(`console.protocol.moment`), which a kill loses and a reopen starts afresh.

Kinds: every kind the protocol journals is folded by `_FOLDS`; the kinds that say nothing about
where the session stands (ignored input, a stop, a repair) fold to no change, and so does a kind
this version does not know (the tables ignore it the same way), so a note in the journal never
stops a session from being reopened.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from console.config import ExperimentConfig
from console.errors import ConsoleError
from console.protocol.questionnaire import Administration
from console.protocol.steps import RatingStep, rating_step_id
from hmhe import EvolutionConfig, EvolutionStrategy


class StrategyFactory(Protocol):
    """What makes and restores the evolution strategies (the `hmhe` package)."""

    def make_strategy(
        self, condition: str, config: EvolutionConfig | None = ..., seed: int | None = ...
    ) -> EvolutionStrategy: ...

    def strategy_from_state_dict(self, state: dict[str, Any]) -> EvolutionStrategy: ...


@dataclass
class BegunTrial:
    """A trial (or the practice) whose start is journalled and that is not yet rated."""

    generation: int
    trial: int
    practice: bool = False
    ended: bool = False  # trial_ended journalled: the rating is due, its record comes with it


@dataclass
class RatingAgain:
    """A retracted rating's trial, to be rated again (the journal holds its whole record)."""

    step: RatingStep
    trial_record: dict[str, Any]


@dataclass(eq=False)
class SessionState:
    """Where the session stands; change it only through `apply`."""

    config: ExperimentConfig
    condition: str
    instrument: Any  # questionnaires.Instrument
    strategy_factory: StrategyFactory
    strategy: EvolutionStrategy | None = None
    history: list[dict[str, Any]] = field(default_factory=list)  # as journalled, oldest first
    asked: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    ratings: list[float] = field(default_factory=list)  # this generation's, presentation order
    rated: list[Mapping[str, Any]] = field(default_factory=list)  # their rating records
    begun: BegunTrial | None = None
    rating_again: RatingAgain | None = None
    questionnaire: Administration | None = None
    questionnaire_due: int | None = None  # a generation told whose questionnaire is not begun
    paused: bool = False
    pause_reason: str = ""
    restarts: dict[tuple[int, int], int] = field(default_factory=dict)
    retractions: dict[tuple[int, int], int] = field(default_factory=dict)
    frontend_state: Any = None
    practice_done: bool = False
    # Why the next trial needs a ready screen first (None: it does not).
    ready: str | None = None

    @property
    def n_generations(self) -> int:
        return self.config.protocol.generations

    @property
    def generation(self) -> int:
        """The generation in progress; `n_generations` once all are told."""
        return self.the_strategy.generation

    @property
    def the_strategy(self) -> EvolutionStrategy:
        if self.strategy is None:
            raise ConsoleError("journal has no session_started record")
        return self.strategy

    @property
    def playing(self) -> bool:
        """A trial or the practice is begun and has not ended."""
        return self.begun is not None and not self.begun.ended

    @property
    def behaviour_wait(self) -> bool:
        """The session waits for the pool's behaviour features: before the generation's first
        trial (selection needs them) or after its last rating (estimation does)."""
        strategy = self.the_strategy
        return (
            strategy.generation < self.n_generations
            and strategy.behaviour_due
            and (not len(self.asked) or self.generation_rated)
        )

    @property
    def generation_rated(self) -> bool:
        """Every trial asked this generation is rated (the strategy is told next)."""
        return bool(len(self.asked)) and len(self.ratings) == len(self.asked)

    def apply(self, record: Mapping[str, Any]) -> None:
        """Fold one journal record into the state (an unknown kind changes nothing)."""
        fold = _FOLDS.get(str(record["kind"]))
        if fold is not None:
            fold(self, record)

    def _load_strategy(self, record: Mapping[str, Any]) -> None:
        """The strategy the record holds: its state, its history as the records journalled so
        far (a record holding the whole history replaces them)."""
        state = dict(record["strategy_state"])
        if "history_added" in record:
            self.history.extend(record["history_added"])
            state["history"] = list(self.history)
        else:
            self.history = list(state.get("history", []))
        strategy = self.strategy_factory.strategy_from_state_dict(state)
        if strategy.condition != self.condition:
            raise ConsoleError(
                f"the journal holds a {strategy.condition} strategy for a {self.condition} session"
            )
        self.strategy = strategy

    def _next_generation(self) -> None:
        """The generation now in progress is asked for, or after the last nothing is."""
        strategy = self.the_strategy
        if strategy.generation < self.n_generations and not strategy.behaviour_before_ask:
            self.asked = np.asarray(strategy.ask(), dtype=int)
        else:
            self.asked = np.zeros(0, dtype=int)
        self.ratings, self.rated = [], []

    def _session_started(self, record: Mapping[str, Any]) -> None:
        self._load_strategy(record)
        self._next_generation()
        self.ready = "session_start"

    def _generation_completed(self, record: Mapping[str, Any]) -> None:
        g = int(record["generation"])
        self._load_strategy(record)
        due = self.config.questionnaire.due_after(g, self.n_generations)
        self.questionnaire_due = g if due else None
        self._next_generation()

    def _behaviour_observed(self, record: Mapping[str, Any]) -> None:
        """The pool's features: the strategy keeps them; a selection that waited for them is
        made now."""
        strategy = self.the_strategy
        strategy.observe_behaviour(record["features"], record["names"])
        if not len(self.asked):
            self._next_generation()

    def _trial_started(self, record: Mapping[str, Any]) -> None:
        self.begun = BegunTrial(int(record["generation"]), int(record["trial"]))
        self.ready = None

    def _practice_started(self, record: Mapping[str, Any]) -> None:
        self.begun = BegunTrial(0, 0, practice=True)
        self.ready = None

    def _trial_ended(self, record: Mapping[str, Any]) -> None:
        if self.begun is not None:
            self.begun.ended = True

    def _practice_ended(self, record: Mapping[str, Any]) -> None:
        self.begun, self.practice_done, self.ready = None, True, "practice"

    def _rating(self, record: Mapping[str, Any]) -> None:
        self.ratings.append(float(record["rating"]))
        self.rated.append(record)
        self.begun = self.rating_again = None
        self._keep_frontend_state(record)

    def _trial_restarted(self, record: Mapping[str, Any]) -> None:
        self._count_restart(int(record["generation"]), int(record["trial"]))
        self.begun = None

    def _rating_retracted(self, record: Mapping[str, Any]) -> None:
        """The retracted rating's trial awaits its rating again; a next trial begun is dropped
        (and counted as restarted)."""
        self.ratings.pop()
        trial_record = dict(self.rated.pop()["trial_record"])
        g, k = int(trial_record["generation"]), int(trial_record["trial"])
        # The new prompt is a new step: an input meant for the retracted one is stale.
        self.retractions[(g, k)] = again = self.retractions.get((g, k), 0) + 1
        if record.get("dropped_trial") is not None:
            self._count_restart(int(record["generation"]), int(record["dropped_trial"]))
        step = RatingStep(
            generation=g,
            trial=k,
            n_trials=len(self.asked),
            individual=int(trial_record["individual"]),
            ended_by=str(trial_record["ended_by"]),
            duration_s=float(trial_record["duration_s"]),
            features=dict(trial_record["features"]),
            step_id=f"{rating_step_id(g, k)}/again{again}",
        )
        self.begun, self.rating_again = None, RatingAgain(step, trial_record)

    def _count_restart(self, g: int, k: int) -> None:
        self.restarts[(g, k)] = self.restarts.get((g, k), 0) + 1

    def _keep_frontend_state(self, record: Mapping[str, Any]) -> None:
        if record.get("frontend_state") is not None:
            self.frontend_state = record["frontend_state"]

    def _questionnaire_started(self, record: Mapping[str, Any]) -> None:
        self.questionnaire = Administration.in_order(
            int(record["generation"]),
            self.instrument,
            [str(i) for i in record["order"]],
            [(str(a), str(b)) for a, b in record.get("pairs") or ()],
        )
        self.questionnaire_due = None

    def _open(self) -> Administration:
        if self.questionnaire is None:
            raise ConsoleError("journal: a questionnaire record with no questionnaire open")
        return self.questionnaire

    def _answer(self, record: Mapping[str, Any]) -> None:
        q = self._open()
        q.answers[str(record["item"])] = float(record["score"])
        q.visits += 1
        self._keep_frontend_state(record)

    def _answer_withdrawn(self, record: Mapping[str, Any]) -> None:
        """The last answered item is asked again (the tables move its answer to the events
        table themselves, from the same record)."""
        q = self._open()
        q.back()
        q.visits += 1

    def _comparison(self, record: Mapping[str, Any]) -> None:
        a, b = record["pair"]
        self._open().comparisons[(str(a), str(b))] = str(record["chosen"])

    def _questionnaire_completed(self, record: Mapping[str, Any]) -> None:
        self.questionnaire, self.ready = None, "questionnaire"

    def _pause(self, record: Mapping[str, Any]) -> None:
        self.paused, self.pause_reason = True, str(record.get("reason", ""))
        if not self.playing:
            # After a pause outside a trial the next trial starts from a ready screen (a pause
            # inside one ends with the front end's ready screen).
            self.ready = "pause"

    def _resume(self, record: Mapping[str, Any]) -> None:
        self.paused = False

    def _session_resumed(self, record: Mapping[str, Any]) -> None:
        """A process that takes the session up again plays nothing and is not paused: a trial
        cut short was restarted before this record, a practice cut short is given again."""
        self.paused, self.begun, self.ready = False, None, "resume"


_Fold = Callable[[SessionState, Mapping[str, Any]], None]

_FOLDS: dict[str, _Fold] = {
    "session_started": SessionState._session_started,
    "generation_completed": SessionState._generation_completed,
    "behaviour_observed": SessionState._behaviour_observed,
    "trial_started": SessionState._trial_started,
    "practice_started": SessionState._practice_started,
    "trial_ended": SessionState._trial_ended,
    "practice_ended": SessionState._practice_ended,
    "rating": SessionState._rating,
    "rating_retracted": SessionState._rating_retracted,
    "trial_restarted": SessionState._trial_restarted,
    "questionnaire_started": SessionState._questionnaire_started,
    "answer": SessionState._answer,
    "answer_withdrawn": SessionState._answer_withdrawn,
    "comparison": SessionState._comparison,
    "questionnaire_completed": SessionState._questionnaire_completed,
    "pause": SessionState._pause,
    "resume": SessionState._resume,
    "session_resumed": SessionState._session_resumed,
}

#: Kinds the protocol journals that change nothing of where the session stands (the tables and
#: the events table keep them).
NO_CHANGE_KINDS = frozenset(
    {
        "ignored_input",
        "session_completed",
        "session_aborted",
        "session_interrupted",
        "journal_repaired",
        "telemetry_set_aside",
    }
)


def strategy_fields(strategy: EvolutionStrategy, journalled: int) -> dict[str, Any]:
    """A strategy's state for the journal; its history only as the records added since the
    `journalled` ones, so the journal grows by one generation per generation (not
    quadratically). `SessionState._load_strategy` reads it back."""
    state = strategy.state_dict(history_since=journalled)
    added = state.get("history")
    if not isinstance(added, list):
        return {"strategy_state": state}
    return {
        "strategy_state": {k: v for k, v in state.items() if k != "history"},
        "history_added": added,
    }


#: Kinds that move the session on (each folded by its own rule above).
FOLDED_KINDS = frozenset(_FOLDS)

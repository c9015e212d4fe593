"""What every rule of a session stands on: its journal, its state and moment, and what a front
end reads (the step due now among them).

`ProtocolCore._journal` is the one way a rule changes the session's state: it journals a record
and applies it to the tables and to the `SessionState`, the same folds a reopen replays. The
rules are the layers above, each a module: `stale_input`, `questionnaire_rules`, `trial_rules`,
`interruptions`, then the lifecycle in `experiment`.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

import hmhe
from console.config import ExperimentConfig
from console.protocol.moment import Moment
from console.protocol.practice import PRACTICE_STEP_ID, practice_genome
from console.protocol.state import SessionState, StrategyFactory
from console.protocol.steps import (
    STATUS_COMPLETE,
    STATUS_RUNNING,
    BehaviourRequest,
    BehaviourWait,
    Clock,
    ProtocolError,
    SessionDone,
    Step,
    TrialStep,
    behaviour_step_id,
    trial_step_id,
)
from console.seeds import derive_seed
from console.store import SessionStore, iso_time
from console.store.tables import SessionTables
from console.store.telemetry import key_of, telemetry_files
from hmhe import EvolutionStrategy, GenerationRecord


class ProtocolCore:
    """A session's journal, state and moment. Build an `ExperimentProtocol` with `create` or
    `reopen`, never directly."""

    def __init__(
        self,
        store: SessionStore,
        config: ExperimentConfig,
        *,
        clock: Clock,
        wall_clock: Clock,
        instrument: Any,
        strategy_factory: StrategyFactory = hmhe,
    ) -> None:
        self._store = store
        self.config = config
        meta = store.meta
        self.session_id: str = meta["session_id"]
        self.participant_id: str = meta["participant_id"]
        self.condition: str = meta["condition"]
        self.seed: int = int(meta["seed"])
        self._clock = clock
        self._wall = wall_clock
        self._instrument = instrument
        self._state = SessionState(config, self.condition, instrument, strategy_factory)
        self._moment = Moment()
        # Rows from every journalled record, as it is journalled (see `_journal`).
        self._tables = SessionTables(instrument, self.n_generations)
        self._closed = False
        # A person's session measures response times and holds answers to the settle time; a
        # simulated participant's has no response time to measure (they are stored as null).
        self._measured = meta.get("subject") is None

    @property
    def state(self) -> SessionState:
        """Where the session stands, as its journal says (read it, never change it)."""
        return self._state

    @property
    def session_dir(self) -> Path:
        return self._store.path

    @property
    def meta(self) -> Mapping[str, Any]:
        """session.json as it stands (read-only by convention)."""
        return self._store.meta

    @property
    def generation(self) -> int:
        """The generation in progress (0-based); equals `n_generations` once all are done."""
        return self._state.generation

    @property
    def n_generations(self) -> int:
        return self.config.protocol.generations

    @property
    def status(self) -> str:
        return str(self._store.meta["status"])

    @property
    def paused(self) -> bool:
        return self._state.paused

    @property
    def strategy(self) -> EvolutionStrategy:
        """The HMHE / PlainIEC object (read it, never tell it: the protocol does)."""
        return self._state.the_strategy

    @property
    def history(self) -> list[GenerationRecord]:
        """The strategy's GenerationRecords so far (for summaries and plots)."""
        return list(self._state.the_strategy.history)

    @property
    def frontend_state(self) -> Any:
        """The last `frontend_state` passed with a rating or answer (restored on reopen)."""
        return self._state.frontend_state

    @property
    def trial_time_s(self) -> float:
        """Simulated seconds into the trial in progress (0 when none)."""
        trial = self._moment.recording
        return trial.last_t if trial is not None else 0.0

    @property
    def trial_in_progress(self) -> bool:
        """Whether a trial has started and not yet ended."""
        return self._moment.recording is not None

    @property
    def progress(self) -> tuple[int, int]:
        """(ratings given, ratings in the whole session)."""
        per = int(self.config.evolution.n_rated)
        return self.generation * per + len(self._state.ratings), self.n_generations * per

    def next_step(self) -> Step:
        """What the front end must do now. Calling it twice gives the same answer."""
        state, moment = self._state, self._moment
        if state.questionnaire is not None:
            return state.questionnaire.step()
        if moment.rating is not None:
            return moment.rating.step
        if self.generation >= self.n_generations:
            return SessionDone(self.session_id, self.n_generations)
        if moment.recording is not None:
            return moment.recording.step
        if self._practice_due:
            return self._practice_step()
        if state.behaviour_wait:
            return BehaviourWait(self.generation, ending=state.generation_rated)
        return self._trial_step()

    def behaviour_request(self) -> BehaviourRequest | None:
        """The runs due now (the same request until `submit_behaviour`), or None."""
        state = self._state
        strategy = state.the_strategy
        g = self.generation
        if g >= self.n_generations or not strategy.behaviour_due:
            return None
        b = self.config.behaviour
        pool = np.array(strategy.population, dtype=float)
        seeds = tuple(
            tuple(derive_seed(self.seed, "behaviour", g, i, r) for r in range(b.runs))
            for i in range(len(pool))
        )
        return BehaviourRequest(
            generation=g,
            genes=pool,
            world_config=self.config.world,
            seconds=float(b.trial_seconds),
            partner=b.partner,
            seeds=seeds,
            traces=self._traces_before(g),
            step_id=behaviour_step_id(g),
        )

    def _traces_before(self, generation: int) -> tuple[str, ...]:
        """Published telemetry of the rated trials of earlier generations, in play order."""
        good, _damaged = telemetry_files(self.session_dir)
        keep = []
        for path in good:
            key = key_of(path)
            if key is not None and int(key[1:4]) < generation:
                keep.append(str(path))
        return tuple(keep)

    @property
    def _practice_due(self) -> bool:
        """The practice comes before the first generation's first trial, once."""
        return (
            self.config.protocol.practice_seconds > 0
            and not self._state.practice_done
            and self.generation == 0
            and not self._state.ratings
        )

    def _practice_step(self) -> TrialStep:
        return TrialStep(
            generation=0,
            trial=0,
            n_trials=1,
            individual=-1,
            genome=practice_genome(),
            world_config=self.config.world,
            world_seed=derive_seed(self.seed, "practice"),
            time_limit_s=float(self.config.protocol.practice_seconds),
            min_trial_s=0.0,
            step_id=PRACTICE_STEP_ID,
            ready=self._state.ready,
            practice=True,
        )

    def _trial_step(self) -> TrialStep:
        state = self._state
        g, k = self.generation, len(state.ratings)
        individual = int(state.asked[k])
        return TrialStep(
            generation=g,
            trial=k,
            n_trials=len(state.asked),
            individual=individual,
            genome=np.array(state.the_strategy.population[individual], dtype=float),
            world_config=self.config.world,
            world_seed=derive_seed(self.seed, "world", g, k),
            time_limit_s=self.config.protocol.trial_seconds,
            min_trial_s=self.config.protocol.min_trial_s,
            restarts=state.restarts.get((g, k), 0),
            step_id=trial_step_id(g, k),
            ready=state.ready
            or ("between_trials" if self.config.protocol.ready_between_trials else None),
        )

    def _journal(self, kind: str, *, durable: bool = True, **fields: Any) -> dict[str, Any]:
        """Journal one record and fold it into the tables and the state, live as on replay."""
        record = self._store.journal.append(
            kind, durable=durable, at=iso_time(self._wall()), **fields
        )
        self._tables.apply(record)
        self._state.apply(record)
        return record

    def _require_running(self, what: str) -> None:
        if self._closed or self.status != STATUS_RUNNING:
            raise ProtocolError(f"{what}: the session is {self.status}")

    def _where(self) -> dict[str, Any]:
        """Where the session is, for a record of something that happened at no step."""
        state, moment = self._state, self._moment
        trial = moment.recording
        t: float | None = None
        if trial is not None:
            g, k, t, phase = trial.step.generation, trial.step.trial, trial.last_t, "trial"
        elif moment.rating is not None:
            g, k, phase = moment.rating.step.generation, moment.rating.step.trial, "rating"
        elif state.questionnaire is not None:
            g, k, phase = state.questionnaire.generation, None, "questionnaire"
        else:
            g, k, phase = self.generation, None, "between"
        if state.questionnaire is not None:
            phase = "questionnaire"
        return {"generation": g, "trial": k, "t_trial": t, "phase": phase}

    def _complete(self) -> None:
        self._journal("session_completed")
        self._write_tables()
        self._store.update_meta(status=STATUS_COMPLETE, ended_at=iso_time(self._wall()))

    def _write_tables(self) -> None:
        self._store.write_tables(
            self._tables.by_table(),
            {
                "session_id": self.session_id,
                "participant_id": self.participant_id,
                "condition": self.condition,
            },
        )

"""`ExperimentProtocol`, the state machine front ends drive, and its lifecycle: a session is
created, reopened from its journal, and closed.

The rules are listed in `console.protocol`; each layer of them is its own module (`core`, then
`questionnaire_rules`, `trial_rules`, `interruptions`), the state they keep is
`console.protocol.state`, the replay of the journal `console.protocol.replay`.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from console.config import ExperimentConfig, check_condition
from console.errors import ConsoleError
from console.ids import check_participant_id, check_session_id
from console.protocol.interruptions import Interruptions
from console.protocol.moment import Prompt
from console.protocol.replay import fold_journal
from console.protocol.state import strategy_fields
from console.protocol.steps import (
    RESUMABLE,
    STATUS_COMPLETE,
    STATUS_RUNNING,
    Clock,
    RefusedAction,
)
from console.seeds import derive_seed
from console.store import SessionStore

__all__ = ["ExperimentProtocol", "RefusedAction"]


class ExperimentProtocol(Interruptions):
    """One session of the experiment. Build with `create` or `reopen`, never directly."""

    @classmethod
    def create(
        cls,
        data_dir: str | Path,
        participant_id: str,
        condition: str,
        config: ExperimentConfig,
        seed: int | None = None,
        *,
        session_id: str | None = None,
        subject: str | None = None,
        extra_meta: Mapping[str, Any] | None = None,
        clock: Clock = time.monotonic,
        wall_clock: Clock = time.time,
    ) -> ExperimentProtocol:
        """Start a new session under `data_dir/sessions/<session_id>/`.

        participant_id is checked before anything is written. seed None draws a fresh one (it is
        stored). session_id defaults to `<participant>_<condition>_<UTC yyyymmddThhmmss>`.
        subject names the simulated participant ("approacher", "module:Class") or None for a
        person. Raises ConsoleError if the session folder exists.
        """
        check_participant_id(participant_id)
        check_condition(condition)
        if session_id is not None:
            check_session_id(session_id)
        if seed is None:
            entropy = np.random.SeedSequence().entropy
            assert isinstance(entropy, int)  # a fresh SeedSequence draws one int
            seed = entropy % (2**63)
        seed = int(seed)
        now = wall_clock()
        if session_id is None:
            stamp = time.strftime("%Y%m%dT%H%M%S", time.gmtime(now))
            session_id = f"{participant_id}_{condition}_{stamp}"
        instrument = config.load_instrument()
        meta = {
            "session_id": session_id,
            "participant_id": participant_id,
            "condition": condition,
            "seed": seed,
            "subject": subject,
            "generations": config.protocol.generations,
            "config": config.to_dict(),
            "instrument": {"id": instrument.id, "version": str(instrument.version)},
            **dict(extra_meta or {}),
        }
        store = SessionStore.create(data_dir, session_id, meta, now=now)
        proto = cls(store, config, clock=clock, wall_clock=wall_clock, instrument=instrument)
        strategy = proto.state.strategy_factory.make_strategy(
            condition, config.evolution_for(condition), derive_seed(seed, "evolution")
        )
        strategy.ask()  # the first selection is part of the journalled state
        proto._journal("session_started", **strategy_fields(strategy, 0))
        return proto

    @classmethod
    def reopen(
        cls,
        session_dir: str | Path,
        *,
        clock: Clock = time.monotonic,
        wall_clock: Clock = time.time,
    ) -> ExperimentProtocol:
        """Continue an interrupted or aborted session from its journal.

        The same next trial, population and RNG state as if it had never stopped; an unrated trial
        in progress is run again. A torn last journal line is repaired (and the repair journalled);
        damage anywhere else, or a session that completed, is a ConsoleError.
        """
        store = SessionStore.open(session_dir, now=wall_clock())
        try:
            status = store.meta.get("status")
            if status == STATUS_COMPLETE:
                raise ConsoleError(f"{store.path}: session is complete; it cannot be resumed")
            if status not in RESUMABLE:
                raise ConsoleError(f"{store.path}: unknown session status {status!r}")
            proto = cls._from_store(store, clock, wall_clock)
            fold_journal(store.records, proto._state, proto._tables, store.path)
            completed = [r for r in store.records if r["kind"] == "session_completed"]
            if completed:
                # Killed after its last record, before session.json said so: a complete
                # session is final, so nothing is journalled; its files are brought in line.
                proto._write_tables()
                store.update_meta(status=STATUS_COMPLETE, ended_at=completed[-1]["at"])
                return proto
            proto._complete_unfinished()
        except BaseException:
            store.close()
            raise
        if store.repaired:
            proto._journal("journal_repaired", dropped_bytes=store.repaired)
        proto._journal("session_resumed", previous_status=status)
        store.update_meta(
            status=STATUS_RUNNING,
            ended_at=None,
            reason=None,
            resumed=int(store.meta.get("resumed", 0)) + 1,
        )
        if proto._state.questionnaire is None and proto.generation >= proto.n_generations:
            try:
                proto._complete()
            except BaseException as exc:
                # Nothing holds the session after this raise: it must not stay "running".
                with contextlib.suppress(Exception):
                    proto.interrupt(f"{type(exc).__name__}: {exc}")
                with contextlib.suppress(Exception):
                    proto.close()
                raise
        return proto

    @classmethod
    def _from_store(
        cls, store: SessionStore, clock: Clock, wall_clock: Clock
    ) -> ExperimentProtocol:
        """The protocol of a stored session, its state still empty; the questionnaire must be
        the version the session began with."""
        config = ExperimentConfig.from_dict(store.meta["config"])
        instrument = config.load_instrument()
        started_with = store.meta.get("instrument", {}).get("version")
        if started_with is not None and str(instrument.version) != started_with:
            raise ConsoleError(
                f"{store.path}: the questionnaire {instrument.id} is now version "
                f"{instrument.version}, the session began with {started_with}"
            )
        return cls(store, config, clock=clock, wall_clock=wall_clock, instrument=instrument)

    def _complete_unfinished(self) -> None:
        """Complete what a kill cut in two, journalling what it does: a questionnaire due but
        not begun, a generation rated but not told, a trial begun and never rated (run again),
        telemetry of no rated trial, a questionnaire answered but not closed. Then the prompts
        the fold left due appear now."""
        state = self._state
        if state.questionnaire_due is not None:  # generation told, questionnaire not begun
            self._open_questionnaire(state.questionnaire_due)
        if state.generation_rated:
            self._end_generation()  # last rating journalled, tell not yet
        begun = state.begun
        if begun is not None and not begun.practice:
            self._journal("trial_restarted", generation=begun.generation, trial=begun.trial)
        for line in self._store.discard_partial_telemetry(self._tables.rated_keys()):
            self._journal("telemetry_set_aside", detail=line)  # reported; the session goes on
        q = state.questionnaire
        if q is not None and q.done:
            self._complete_questionnaire()  # last answer journalled, completion not yet
        elif q is not None:
            self._moment.item = Prompt(self._clock())
        if state.rating_again is not None:
            self._prompt_rating_again()

    def close(self) -> None:
        """Release files. A session that is neither complete nor stopped is marked interrupted."""
        if self._closed:
            return
        try:
            if self.status == STATUS_RUNNING:
                self.interrupt("closed before the end")
        finally:
            self._store.close()
            self._closed = True

    def __enter__(self) -> ExperimentProtocol:
        return self

    def __exit__(self, exc_type: object, exc: object, tb: object) -> None:
        if exc is not None and self.status == STATUS_RUNNING and not self._closed:
            self.interrupt(f"{type(exc).__name__}: {exc}".strip(": "))
        self.close()

"""The rules of trials and ratings: starting a trial, its ticks and time limit, its end, the
rating, and after a generation's last rating the strategy's `tell`."""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import Any

import numpy as np

from console.protocol.input import TIME_EPS, check_unit, slider_changes
from console.protocol.moment import PendingRating, Prompt
from console.protocol.questionnaire_rules import QuestionnaireRules
from console.protocol.state import strategy_fields
from console.protocol.steps import (
    ENDED_BY_PARTICIPANT,
    ENDED_BY_TIME_LIMIT,
    ProtocolError,
    RatingStep,
    TrialStep,
    rating_step_id,
)
from console.protocol.trial import TrialRecording
from console.store import iso_time
from sim.types import Snapshot


class TrialRules(QuestionnaireRules):
    """The trials' and ratings' part of `ExperimentProtocol`."""

    @property
    def can_end_trial(self) -> bool:
        """Whether the participant may end the trial in progress now: not paused, after its
        first tick and `protocol.min_trial_seconds` (see ProtocolConfig.min_trial_s)."""
        return self._end_trial_refusal() is None

    def _end_trial_refusal(self) -> str | None:
        """Why the participant may not end the trial now (an ignored_input reason), or None."""
        trial = self._moment.recording
        if trial is None:
            return "no trial in progress"
        if self.paused:
            return "paused"
        if not trial.snapshots or trial.last_t + TIME_EPS < trial.step.min_trial_s:
            return "before protocol.min_trial_seconds"
        return None

    def start_trial(
        self, step_id: str | None = None, *, ready_s: float | None = None
    ) -> TrialStep | None:
        """Begin the next trial (its telemetry file opens); returns the same TrialStep.

        step_id: the trial step the participant started (from its ready screen); a stale one is
        ignored (journalled as ignored input) and None returned. ready_s: how long the ready
        screen waited for the participant (recorded with the trial's start, never trial time).
        """
        step = self.next_step()
        playing = self._moment.recording is not None
        if step_id is not None and (
            not isinstance(step, TrialStep) or step.step_id != step_id or playing
        ):
            self.ignore_input(step_id, "start_trial", "stale")
            return None
        if not isinstance(step, TrialStep) or playing:
            raise ProtocolError(f"start_trial: the protocol expects {type(step).__name__}")
        self._require_running("start_trial")
        trial = TrialRecording(
            step=step, started_clock=self._clock(), started_at=iso_time(self._wall())
        )
        if self.config.protocol.telemetry and not step.practice:
            trial.telemetry = self._store.telemetry_writer(
                step.generation,
                step.trial,
                {
                    "session_id": self.session_id,
                    "participant_id": self.participant_id,
                    "condition": self.condition,
                    "generation": step.generation,
                    "trial": step.trial,
                    "individual": step.individual,
                },
                row_group=self.config.protocol.telemetry_row_group,
            )
        self._moment.recording = trial
        ready = {} if step.ready is None else {"ready": step.ready, "ready_s": ready_s}
        # A trial's start and end are made durable by its rating's fsync (the rating holds the
        # whole trial record): one fsync per trial instead of three.
        self._journal(
            "practice_started" if step.practice else "trial_started",
            durable=False,
            generation=step.generation,
            trial=step.trial,
            individual=step.individual,
            world_seed=step.world_seed,
            **ready,
        )
        return step

    def record_tick(self, snapshot: Snapshot) -> bool:
        """Log one control tick of the trial in progress (the reset snapshot included).

        Returns True while the trial goes on, False when this tick reached the time limit (the
        trial has then ended with ended_by "time_limit" and a RatingStep is next).
        """
        trial = self._moment.recording
        if trial is None:
            raise ProtocolError("record_tick: no trial in progress")
        if self.paused:
            raise ProtocolError("record_tick: the session is paused; the world must not step")
        trial.tick(snapshot)
        if trial.last_t + TIME_EPS >= trial.step.time_limit_s:
            self._finish_trial(trial, ENDED_BY_TIME_LIMIT)
            return False
        return True

    def end_trial(self, step_id: str | None = None) -> RatingStep | None:
        """The participant chose to rate: end the trial in progress; a RatingStep is next.

        Refused (None returned, and journalled as ignored input) for a trial that is not the
        one in progress (`step_id`), while paused, before its first tick or before
        `protocol.min_trial_seconds`: a participant's key never raises.
        """
        trial = self._moment.recording
        reason = self._end_trial_refusal()
        if reason is None and step_id is not None and trial and step_id != trial.step.step_id:
            reason = "stale"
        if reason is not None or trial is None:
            self.ignore_input(step_id, "end_trial", reason or "no trial in progress")
            return None
        return self._finish_trial(trial, ENDED_BY_PARTICIPANT)

    def _finish_trial(self, trial: TrialRecording, ended_by: str) -> RatingStep | None:
        """The trial ends: the practice's end is journalled; a trial's rating is due next."""
        step = trial.step
        if step.practice:
            self._journal(
                "practice_ended",
                duration_s=trial.last_t,
                ticks=len(trial.snapshots),
                wall_duration_s=max(0.0, self._clock() - trial.started_clock - trial.paused_s),
                ended_by=ended_by,
            )
            self._moment.recording = None
            return None
        if trial.telemetry is not None:
            trial.telemetry.close()  # fsynced: the telemetry is complete before the rating
        features = trial.features()
        now = self._clock()
        record = trial.record(ended_by, iso_time(self._wall()), now, features)
        self._journal(
            "trial_ended",
            durable=False,
            **{k: record[k] for k in ("generation", "trial", "ended_by", "duration_s", "ticks")},
        )
        self._moment.recording = None
        rating = RatingStep(
            generation=step.generation,
            trial=step.trial,
            n_trials=step.n_trials,
            individual=step.individual,
            ended_by=ended_by,
            duration_s=trial.last_t,
            features=features,
            step_id=rating_step_id(step.generation, step.trial),
        )
        self._moment.rating = PendingRating(rating, record, Prompt(now), trial.telemetry)
        return rating

    def submit_rating(
        self,
        rating: float,
        rt_s: float | None = None,
        *,
        step_id: str | None = None,
        slider: Sequence[Sequence[Any]] | None = None,
        frontend_state: Any = None,
        participant_score: float | None = None,
    ) -> bool:
        """Record the rating of the trial that just ended; durable (fsynced) before returning.

        Returns True when recorded, False when the input was ignored (journalled as
        `ignored_input`, nothing else changes): `step_id` names a step that is no longer the one
        due (a second Enter of a burst), no rating is due, the session is paused, or the rating
        comes sooner than `protocol.settle_seconds` after its prompt.
        rating: finite, in [0, 1] (ValueError otherwise, nothing recorded: a front end's bug, not
        a participant's key). rt_s: the response time as the front end measured it; None
        measures it with the protocol's clock from the end of the trial, pauses excluded (null
        in a simulated participant's session: nothing was measured). slider: the slider's
        changes as (clock time, value, key), kept as the slider table. frontend_state: any
        JSON-able value the front end needs back after a resume; kept in the journal.
        participant_score: a simulated participant's ground truth of this trial (its
        `score(features)`, finite, in [0, 1]) or None; journalled and stored as
        `trials.participant_score` for evaluation only: nothing the protocol decides (what is
        asked, estimated, bred) ever reads it. After the generation's last rating the strategy
        is told and the tables are written.
        """
        pending = self._moment.rating
        open_q = self._state.questionnaire is not None
        due = pending.step.step_id if pending is not None and not open_q else None
        value = check_unit(rating, "rating")
        score = None
        if participant_score is not None:
            score = check_unit(participant_score, "participant_score")
        prompt = pending.prompt.start if pending is not None else 0.0
        if not self._accept("rating", step_id, due, prompt):
            return False
        assert pending is not None
        step = pending.step
        self._journal(
            "rating",
            generation=step.generation,
            trial=step.trial,
            individual=step.individual,
            rating=value,
            rt_s=self._response_time(rt_s, prompt),
            slider=slider_changes(slider, pending.prompt.shown) if self._measured else None,
            trial_record=pending.record,
            frontend_state=frontend_state,
            participant_score=score,
        )
        self._moment.rating = None
        if pending.telemetry is not None:
            pending.telemetry.publish()
        if self._state.generation_rated:
            self._end_generation()
        return True

    def _end_generation(self) -> None:
        """Tell the strategy the generation's ratings, journal what it became, then the
        questionnaire if one is due after it, the tables, and after the last the end."""
        state = self._state
        if state.the_strategy.behaviour_due:
            return  # the pool's features come first (`submit_behaviour` ends the generation)
        g = state.generation
        # `tell` breeds in place (with the strategy's per-generation seeded RNG), so a copy is
        # told: the record gets its state, and applying the record installs that strategy, the
        # one a replay of the record rebuilds. The state itself changes only in `apply`.
        told = copy.deepcopy(state.the_strategy)
        told.tell(np.asarray(state.ratings, dtype=float))
        if told.generation < self.n_generations and not told.behaviour_before_ask:
            told.ask()  # the next selection goes in the journalled state
        self._journal(
            "generation_completed", generation=g, **strategy_fields(told, len(state.history))
        )
        if state.questionnaire_due is not None:
            self._open_questionnaire(state.questionnaire_due)
        self._write_tables()
        if state.questionnaire is None and self.generation >= self.n_generations:
            self._complete()

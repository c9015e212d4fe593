"""What stops or corrects the flow: pause and resume, the experimenter's retraction of a rating,
abort and interrupt (everything saved, the session resumable)."""

from __future__ import annotations

from typing import Any

from console.protocol.behaviour_rules import BehaviourRules
from console.protocol.moment import PendingRating, Prompt
from console.protocol.steps import (
    STATUS_ABORTED,
    STATUS_INTERRUPTED,
    STATUS_RUNNING,
    RatingStep,
    RefusedAction,
)
from console.store import StoreError, iso_time


class Interruptions(BehaviourRules):
    """Pauses, retractions and stops: their part of `ExperimentProtocol`."""

    def pause(self, reason: str = "experimenter") -> None:
        """Pause (the experimenter's break). The world must not step until `resume()`."""
        if self.paused:
            return
        self._require_running("pause")
        self._moment.pause_clock = self._clock()
        self._journal("pause", reason=reason, **self._where())

    def resume(self, *, ready_s: float | None = None, note: str | None = None) -> float:
        """End the pause; returns its length in seconds (logged, not counted as trial time).

        ready_s: how long of it the participant's ready screen waited (a pause within a trial
        ends when the participant presses space there); recorded with the resume. `note`: why
        it ends (the experimenter's reason, from the monitor), journalled with it.
        """
        moment = self._moment
        if moment.pause_clock is None:
            return 0.0
        length = max(0.0, self._clock() - moment.pause_clock)
        moment.pause_clock = None
        if moment.recording is not None:
            moment.recording.paused_s += length
        for prompt in moment.prompts():
            prompt.paused_s += length
        extra: dict[str, Any] = {} if ready_s is None else {"ready_s": float(ready_s)}
        if note:
            extra["note"] = note
        self._journal(
            "resume", paused_s=length, reason=self._state.pause_reason, **extra, **self._where()
        )
        return length

    def retract_rating(self, reason: str) -> RatingStep:
        """Retract the last confirmed rating of the open generation: that trial is rated again.

        For a wrong key press the experimenter saw: allowed while the generation is open (the
        last rating of a generation closes it: the strategy has been told), not while paused,
        and not while the participant is giving the next rating (let them confirm it, then
        retract that one). A next trial in progress is dropped, as a trial cut short is, and run
        again after the new rating. The journal keeps the original rating and a
        `rating_retracted` record (time, reason, the value retracted); so does the events
        table (`rating`, `rating_retracted`, then the new `rating`), while the trials table
        holds the rating that counts. Raises RefusedAction (one line) when not allowed.
        """
        self._require_running("retract_rating")
        state, moment = self._state, self._moment
        if self.paused:
            raise RefusedAction("the session is paused: resume it first")
        if state.questionnaire is not None or not state.rated:
            raise RefusedAction("no rating of the open generation to retract")
        if moment.rating is not None:
            step = moment.rating.step
            raise RefusedAction(
                f"trial {step.trial + 1} is being rated: wait for the rating, then retract it"
            )
        last = state.rated[-1]
        dropped = None
        if moment.recording is not None:
            if moment.recording.telemetry is not None:
                moment.recording.telemetry.discard()  # the dropped trial is run again: not data
            dropped = moment.recording.step.trial
            moment.recording = None
        self._journal(
            "rating_retracted",
            generation=int(last["generation"]),
            trial=int(last["trial"]),
            individual=int(last["individual"]),
            rating=float(last["rating"]),
            rated_at=last["at"],
            reason=reason,
            dropped_trial=dropped,
        )
        rating = self._prompt_rating_again()
        self._write_tables()
        return rating

    def _prompt_rating_again(self) -> RatingStep:
        """The retracted rating's prompt appears now (its response time counts from here)."""
        again = self._state.rating_again
        assert again is not None
        self._moment.rating = PendingRating(again.step, again.trial_record, Prompt(self._clock()))
        return again.step

    def abort(self, reason: str = "experimenter") -> None:
        """Stop the session with everything saved; status "aborted" (it may be resumed)."""
        self._stop(STATUS_ABORTED, "session_aborted", reason)

    def interrupt(self, reason: str) -> None:
        """Save and mark "interrupted" (a signal, a crash caught by the front end)."""
        self._stop(STATUS_INTERRUPTED, "session_interrupted", reason)

    def _stop(self, status: str, kind: str, reason: str) -> None:
        if self._closed or self.status != STATUS_RUNNING:
            return
        if self._moment.pause_clock is not None:
            self.resume()
        where = self._where()  # a stop during a trial is journalled as in that trial
        trial = self._moment.recording
        if trial is not None:
            # The unrated trial will be run again; its partial telemetry is not data.
            if trial.telemetry is not None:
                trial.telemetry.discard()
            self._moment.recording = None
        # A stop is often the aftermath of a failed write (a full disk): the space kept for it
        # is freed, and the status is written even if the record or the tables cannot be, so
        # the session never stays "running" with no one running it. The journal stays the
        # truth; the tables are rebuilt from it on resume.
        self._store.release_reserve()
        failure: StoreError | None = None
        try:
            self._journal(kind, reason=reason, **where)
        except StoreError as exc:
            failure = exc
        self._store.update_meta(status=status, ended_at=iso_time(self._wall()), reason=reason)
        try:
            self._write_tables()
        except StoreError as exc:
            failure = failure or exc
        if failure is not None:
            raise failure

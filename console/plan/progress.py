"""Where a study plan stands: each participant's conditions in their order, and who is next.

Each condition of a participant is `done` (a complete session), `interrupted` (an unfinished
session: running, interrupted or aborted; resume it), `next` (the participant's first condition
with no session yet) or `to come`. The study's next session is the first participant, in the
plan's order, with a condition not done: that condition, to resume or to start. Read from
`DATA/study.json` and the sessions' session.json; no Textual.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from console.errors import ConsoleError
from console.plan.study_plan import load_plan, sessions_of
from console.store.sessions import COMPLETE, UNFINISHED

DONE, INTERRUPTED, NEXT, TO_COME = "done", "interrupted", "next", "to come"


@dataclass(frozen=True)
class ParticipantProgress:
    participant_id: str
    conditions: tuple[tuple[str, str], ...]  # (condition, state) in the plan's order

    @property
    def upcoming(self) -> tuple[str, str] | None:
        """The first condition not done, with its state (next or interrupted)."""
        return next(((c, s) for c, s in self.conditions if s != DONE), None)


@dataclass(frozen=True)
class PlanProgress:
    participants: tuple[ParticipantProgress, ...]

    @property
    def next_session(self) -> tuple[str, str, str] | None:
        """(participant, condition, state) of the study's next session; None when all done."""
        for p in self.participants:
            if p.upcoming is not None:
                return (p.participant_id, *p.upcoming)
        return None

    @property
    def done(self) -> tuple[int, int]:
        """(conditions done, conditions in the plan)."""
        states = [s for p in self.participants for _, s in p.conditions]
        return sum(s == DONE for s in states), len(states)


def plan_progress(data_dir: str | Path) -> PlanProgress | None:
    """The plan's progress, or None when the store has no plan (or it cannot be read)."""
    try:
        plan = load_plan(data_dir)
    except (ConsoleError, OSError, ValueError):
        return None  # a broken plan is reported where it is used (Next from study plan)
    if plan is None:
        return None
    rows = []
    for pid, order in plan.orders.items():
        sessions = sessions_of(data_dir, pid)
        states: list[tuple[str, str]] = []
        for condition in order:
            statuses = {m.get("status") for m in sessions if m.get("condition") == condition}
            if COMPLETE in statuses:
                state = DONE
            elif statuses & set(UNFINISHED):
                state = INTERRUPTED
            elif all(s == DONE for _, s in states):
                state = NEXT
            else:
                state = TO_COME
            states.append((condition, state))
        rows.append(ParticipantProgress(pid, tuple(states)))
    return PlanProgress(tuple(rows))

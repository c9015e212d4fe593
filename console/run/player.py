"""The simulated participant's policy: how a `sim` participant drives, rates and answers.

One policy for every front end that lets a simulated participant take part: the headless runner
submits its values at once, the demo shows them on the screens' sliders first. A `Driver` is what
steps a trial's world (`command`) and asks to rate (`wants_to_rate`), both from a
`sim.types.ParticipantView` (what a person perceives of the last tick); a person's front end gives
its own (keyboard, gamepad), a simulated participant's is `SimulatedPlayer.driver_for(step)`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Protocol

from console.protocol import ComparisonStep, QuestionnaireStep, RatingStep, TrialStep
from sim.participants import SimulatedParticipant, load_participant
from sim.types import HumanCommand, ParticipantView


class Driver(Protocol):
    """What drives one trial: the command for the next tick, and whether to end it and rate."""

    def command(self, view: ParticipantView) -> HumanCommand: ...
    def wants_to_rate(self, view: ParticipantView) -> bool: ...


class StillDriver:
    """The participant's robot stands still and the trial runs its whole time."""

    def command(self, view: ParticipantView) -> HumanCommand:
        return HumanCommand()

    def wants_to_rate(self, view: ParticipantView) -> bool:
        return False


@dataclass(frozen=True)
class Rating:
    """A simulated participant's rating of a trial, with its ground truth and its state."""

    value: float
    participant_score: float | None  # the noise-free liking in force when it rated
    frontend_state: dict[str, Any]


@dataclass(frozen=True)
class Answer:
    """A simulated participant's answer to one questionnaire item."""

    value: float  # on the item's own scale and step
    frontend_state: dict[str, Any] | None  # with the administration's last item only


class SimulatedPlayer:
    """A `sim.participants.SimulatedParticipant` taking part in a session of the protocol."""

    def __init__(self, participant: SimulatedParticipant) -> None:
        self.participant = participant
        self._answers: dict[int, list[float]] = {}  # generation -> its administration's answers

    @classmethod
    def load(
        cls, subject: str, seed: int, state: Mapping[str, Any] | None = None
    ) -> SimulatedPlayer:
        """The participant `subject` (see `sim.participants.load_participant`) with `seed`,
        restored from the `frontend_state` a resumed session gives back."""
        participant = load_participant(subject, seed)
        if state is not None:
            participant.load_state_dict(state)
        return cls(participant)

    def driver_for(self, step: TrialStep) -> Driver:
        """The driver of this trial. A simulated participant has nothing to learn from the
        practice: its robot stands still there and its state is untouched."""
        if step.practice:
            return StillDriver()
        self.participant.begin_trial(step.generation, step.trial)
        return self.participant

    def rating(self, step: RatingStep) -> Rating:
        # The ground truth first: the taste in force when this trial is rated.
        truth = self.participant.score(step.features)
        value = float(self.participant.rate(step.features))
        return Rating(
            value=value,
            participant_score=None if truth is None else float(truth),
            frontend_state=self.participant.state_dict(),
        )

    def answer(self, step: QuestionnaireStep) -> Answer:
        # One answer() call per administration (it draws from the participant's RNG); after a
        # resume mid-questionnaire the restored state gives the same answers.
        if step.generation not in self._answers:
            given = self.participant.answer(step.items)
            # on each item's own step, as a participant's slider gives them
            self._answers[step.generation] = [
                float(item.snap(a)) for item, a in zip(step.items, given, strict=True)
            ]
        last = step.position == step.n_items - 1
        return Answer(
            value=self._answers[step.generation][step.position],
            frontend_state=self.participant.state_dict() if last else None,
        )

    def choice(self, step: ComparisonStep) -> str:
        """The subscale it rated higher contributed more (the first of the pair on a tie)."""
        a, b = step.pair
        return a if step.answers.get(a, 0.0) >= step.answers.get(b, 0.0) else b

    def state_dict(self) -> dict[str, Any]:
        return self.participant.state_dict()

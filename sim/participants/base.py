"""The interface every simulated participant offers the experiment protocol.

The protocol drives a participant through a session with these calls, in this order:

1. `begin_trial(generation, trial)` when a trial starts (before its first view);
2. `command(view)` at every control tick, to drive the participant's robot, and
   `wants_to_rate(view)` after each tick, until it says True or the protocol's time limit ends
   the trial. `view` is the last tick's `sim.types.ParticipantView`: what a person in the arena
   perceives (both robots' poses, the program robot's head, eyes and battery, their own command,
   contact through force feedback), never the program robot's sensors or Motor-Agent outputs;
3. `rate(features)` once, with the trial's `sim.features.behaviour_features`: the rating in
   [0, 1]. This also closes the trial in the participant's memory (boredom, time on task);
4. `answer(items)` when a questionnaire is due, between trials;
5. `state_dict()` whenever the protocol saves its own state (at least after every `rate` and
   `answer`); `load_state_dict(d)` on a freshly loaded participant of the same spec continues it
   bit-identically.

Optional, for evaluation only: `score(features)`, the participant's noise-free, drift-free
liking of a trial with these behaviour features (the ground truth a rating is a noisy reading
of), or None when the participant has none (the default). It is stored with every trial as
`trials.participant_score` and used by `analyze` to judge what the evolution found; it must
never change the participant's state or draw from its random streams, and the protocol's
decisions (selection, estimation, breeding) never see it.

The plug-in contract (a lab's own participant, ``"package.module:Class"``):

- subclass this class and implement every abstract method; `begin_trial` and `score` are
  optional hooks (the defaults do nothing and return None);
- `Class(seed=...)` with the seed as its only required argument; deterministic given that seed
  and the calls above (no clock, no global random state);
- `state_dict()` is JSON-serialisable and `load_state_dict` restores it exactly: a resumed
  session continues the participant from the state saved with the last rating or answer;
- the module must be importable by the console and by every worker process it starts
  (`simulate --workers`, `sweep`, a Dask cluster): install it in the console's environment or
  put its folder on PYTHONPATH for all of them; it is imported by name, never from a file path;
- it imports nothing from `console` (it sees only `sim` data: views, features, items).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from typing import Any, Protocol

from sim.types import HumanCommand, ParticipantView


class QuestionnaireItem(Protocol):
    """What a participant needs to know of a questionnaire item (duck-typed)."""

    @property
    def id(self) -> str: ...
    @property
    def text(self) -> str: ...
    @property
    def min(self) -> float: ...
    @property
    def max(self) -> float: ...


class SimulatedParticipant(ABC):
    """A scripted stand-in for a participant: drives, decides when to rate, rates, answers.

    A dry-run and test tool, never a model of a real person.
    """

    def __init__(self, seed: int) -> None:
        self.seed = seed

    def begin_trial(self, generation: int, trial: int) -> None:  # noqa: B027 (optional hook)
        """A new trial starts: `generation` is 0-based, `trial` the order within it."""

    def score(self, features: Mapping[str, float]) -> float | None:
        """Noise-free, drift-free liking in [0, 1] of a trial with these features, or None.

        For evaluation only (stored as `trials.participant_score`, read by `analyze`); must not
        change the participant's state. The default: no ground truth.
        """
        return None

    @abstractmethod
    def command(self, view: ParticipantView) -> HumanCommand:
        """How the participant drives their robot at this control tick, from what they see."""

    @abstractmethod
    def wants_to_rate(self, view: ParticipantView) -> bool:
        """Whether the participant has seen enough of this robot and wants to rate it now."""

    @abstractmethod
    def rate(self, features: Mapping[str, float]) -> float:
        """The rating in [0, 1] of the trial whose behaviour features are given."""

    @abstractmethod
    def answer(self, items: Sequence[QuestionnaireItem]) -> list[float]:
        """One answer per item, each within the item's [min, max]."""

    @abstractmethod
    def state_dict(self) -> dict[str, Any]:
        """Everything needed to continue this participant exactly, as JSON-serialisable data."""

    @abstractmethod
    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        """Continue from a `state_dict()` of a participant of the same class."""

"""What only the running process holds, beside the journal's `SessionState`: the trial being
recorded, the prompt on screen with its clock, the pause's start and the open telemetry files.

None of it is journalled as it happens (ticks go to telemetry, clocks measure response times),
so a kill loses it: a reopen starts a fresh `Moment`, the unrated trial is run again and every
prompt's response time counts from when the resumed session shows it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from console.protocol.steps import RatingStep
from console.protocol.trial import TrialRecording

if TYPE_CHECKING:
    from console.store.telemetry import TelemetryWriter


@dataclass
class Prompt:
    """A prompt on screen: when it appeared on the protocol's clock, and the pauses since."""

    shown: float
    paused_s: float = 0.0

    @property
    def start(self) -> float:
        """The clock its response time counts from (pauses excluded)."""
        return self.shown + self.paused_s


@dataclass
class PendingRating:
    """A trial that ended and awaits its rating (phase "rating")."""

    step: RatingStep
    record: dict[str, Any]  # the trial's record: the rating journals it as `trial_record`
    prompt: Prompt
    telemetry: TelemetryWriter | None = None  # published once the rating is journalled


@dataclass
class Moment:
    """The live part of a session (see the module's docstring)."""

    recording: TrialRecording | None = None  # the trial (or practice) being played
    rating: PendingRating | None = None
    item: Prompt | None = None  # the questionnaire's item or comparison on screen
    pause_clock: float | None = None  # when the pause in progress began

    def prompts(self) -> list[Prompt]:
        """The prompts on screen, whose response times a pause must not count."""
        shown = [self.rating.prompt] if self.rating is not None else []
        return shown + ([self.item] if self.item is not None else [])

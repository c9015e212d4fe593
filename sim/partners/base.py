"""`PartnerModel`: what stands in for the participant when a gene is run in the background.

The console runs every gene of the pool headless to read its behaviour features, and the robot's
behaviour depends on the partner it meets. A partner model drives the participant's robot in
those runs. It is fitted only to what the participant's own session shows of them (their
`PartnerTrace`s: commands and poses), never to a simulated participant's object, score or code,
so the same model serves a person and a simulated participant alike.

The contract: `reset(seed)` at the start of each background trial; `command(view)` at every
control tick, from the `ParticipantView` of the last tick (what a person there would see);
`describe()` the JSON-able fitted parameters, journalled with the runs. Deterministic: the same
traces and the same seed give the same commands.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, ClassVar

import numpy as np

from sim.participants.driving import DrivingPolicy, DrivingStyle
from sim.participants.randomness import spawn_streams
from sim.types import HumanCommand, ParticipantView

_PARTNER_KEY = 0x9A  # spawn-key tag: a partner's streams never coincide with a world's


class PartnerModel(ABC):
    """Drives the participant's robot in background trials (see the module doc)."""

    kind: ClassVar[str]

    @abstractmethod
    def reset(self, seed: int) -> None:
        """A background trial starts (its view's t counts from 0 again)."""

    @abstractmethod
    def command(self, view: ParticipantView) -> HumanCommand:
        """The command for the tick after `view`."""

    @abstractmethod
    def describe(self) -> dict[str, Any]:
        """The model's kind and fitted parameters, as JSON-able data."""


def partner_stream(seed: int, name: str) -> np.random.Generator:
    """The named random stream of a background trial with this seed (a non-negative int)."""
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ValueError(f"a partner seed must be a non-negative integer, got {seed!r}")
    return spawn_streams(int(seed), (name,), key=(_PARTNER_KEY,))[name]


class PolicyPartner(PartnerModel):
    """A partner that drives by `DrivingPolicy` with a given style, from its own seeded stream."""

    def __init__(self, style: DrivingStyle) -> None:
        self.style = style
        self.policy = DrivingPolicy(style)
        self.reset(0)

    def reset(self, seed: int) -> None:
        self._rng = partner_stream(seed, "drive")
        self.policy.reset(self._rng)

    def command(self, view: ParticipantView) -> HumanCommand:
        return self.policy.command(view, self._rng)

    def describe(self) -> dict[str, Any]:
        return {"kind": self.kind, "style": self.style.to_dict()}

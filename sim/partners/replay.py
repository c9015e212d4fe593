"""The "replay" partner: one of the participant's recorded trials, played back open-loop.

At each background trial's `reset(seed)` the seed picks one of the traces; `command(view)` then
gives the command the participant gave at the same time of their trial (the row that ended one
tick after `view.t`), whatever the robot does now. A background trial longer than the trace
loops it. The participant's own commands carry their speeds, button habits and rhythm exactly,
but none of their reaction to this robot. Without traces it is the builtin partner, and
`describe()` says so.
"""

from __future__ import annotations

import bisect
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

from sim.partners.base import PartnerModel, partner_stream
from sim.partners.builtin import BuiltinPartner
from sim.partners.trace import PartnerTrace
from sim.types import HumanCommand, ParticipantView


class ReplayPartner(PartnerModel):
    """Replays a recorded command stream, time-aligned by t and looped."""

    kind: ClassVar[str] = "replay"

    def __init__(self, traces: Sequence[PartnerTrace]) -> None:
        self.traces = tuple(traces)
        self._tapes = [_Tape.of(tr) for tr in self.traces]
        self._fallback = None if self.traces else BuiltinPartner()
        self.picked = 0
        self.reset(0)

    @classmethod
    def fit(cls, traces: Sequence[PartnerTrace]) -> ReplayPartner:
        return cls(traces)

    def reset(self, seed: int) -> None:
        if self._fallback is not None:
            self._fallback.reset(seed)
            return
        self.picked = int(partner_stream(seed, "replay").integers(len(self.traces)))

    def command(self, view: ParticipantView) -> HumanCommand:
        if self._fallback is not None:
            return self._fallback.command(view)
        tape = self._tapes[self.picked]
        local = tape.start + float(view.t) % tape.duration
        # The row that ends one tick after `local`; half a tick absorbs rounding, and an index
        # past the last row is the next loop's first.
        row = bisect.bisect_left(tape.t, local + tape.half_tick)
        return tape.commands[row % len(tape.commands)]

    def describe(self) -> dict[str, Any]:
        if self._fallback is not None:
            return {**self._fallback.describe(), "kind": self.kind, "traces": 0,
                    "fallback": BuiltinPartner.kind}  # fmt: skip
        return {
            "kind": self.kind,
            "traces": len(self.traces),
            "seconds": [round(tr.duration, 6) for tr in self.traces],
            "ticks": [len(tr) for tr in self.traces],
        }


@dataclass(frozen=True)
class _Tape:
    """One trace as the replay reads it at every tick: plain lists, no numpy per call."""

    t: list[float]
    start: float
    duration: float
    half_tick: float
    commands: list[HumanCommand]

    @classmethod
    def of(cls, trace: PartnerTrace) -> _Tape:
        tr = trace
        columns = (tr.cmd_vx, tr.cmd_vy, tr.cmd_yaw_rate, tr.cmd_sound, tr.cmd_charge)
        # Python floats and bools, as a driver gives them: the world applies them unchanged.
        commands = [HumanCommand(*row) for row in zip(*(c.tolist() for c in columns), strict=True)]
        return cls(trace.t.tolist(), trace.start, trace.duration, 0.5 * trace.dt, commands)

"""A driving style of sudden bursts: the participant mostly sits still, then darts off briefly.

`BurstStyle` adds three fields to `DrivingStyle`; its `BurstPolicy` drives as `DrivingPolicy`
(keep a distance, circle, face, sound, charge) and, after exponentially distributed pauses (mean
`burst_gap_s`), adds a burst: `burst_speed` m/s in a direction drawn uniformly at random, for
`burst_s` seconds, before the speed limit (walls still push back). With slow gains and no
circling the rest of the time, the participant's robot stands still between bursts. All draws
come from the trial's driving stream handed in, as for `DrivingPolicy`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from sim.participants.driving import DrivingPolicy, DrivingStyle, decode_time, encode_time


@dataclass(frozen=True)
class BurstStyle(DrivingStyle):
    """A driving style with sudden bursts (metres, seconds)."""

    KIND: ClassVar[str] = "driving style"

    burst_gap_s: float = 15.0
    burst_s: float = 1.2
    burst_speed: float = 0.7

    def policy(self) -> BurstPolicy:
        return BurstPolicy(self)


class BurstPolicy(DrivingPolicy):
    """`DrivingPolicy` plus the burst timers and the current burst's velocity."""

    style: BurstStyle

    def __init__(self, style: BurstStyle) -> None:
        super().__init__(style)
        self.next_burst_t = math.inf
        self.burst_until_t = -math.inf
        self.burst_vx = 0.0
        self.burst_vy = 0.0

    def reset(self, rng: np.random.Generator) -> None:
        super().reset(rng)
        self.next_burst_t = self._interval(rng, self.style.burst_gap_s)
        self.burst_until_t = -math.inf
        self.burst_vx = self.burst_vy = 0.0

    def extra_velocity(self, t: float, rng: np.random.Generator) -> tuple[float, float] | None:
        s = self.style
        if t >= self.next_burst_t:
            heading = float(rng.uniform(0.0, 2.0 * math.pi))
            self.burst_vx = s.burst_speed * math.cos(heading)
            self.burst_vy = s.burst_speed * math.sin(heading)
            self.burst_until_t = t + s.burst_s
            self.next_burst_t = self.burst_until_t + self._interval(rng, s.burst_gap_s)
        if t < self.burst_until_t:
            return self.burst_vx, self.burst_vy
        return None

    def state_dict(self) -> dict[str, Any]:
        return super().state_dict() | {
            "next_burst_t": encode_time(self.next_burst_t),
            "burst_until_t": encode_time(self.burst_until_t),
            "burst_vx": self.burst_vx,
            "burst_vy": self.burst_vy,
        }

    def load_state_dict(self, d: Mapping[str, Any]) -> None:
        super().load_state_dict(d)
        self.next_burst_t = decode_time(d["next_burst_t"], math.inf)
        self.burst_until_t = decode_time(d["burst_until_t"], -math.inf)
        self.burst_vx = float(d["burst_vx"])
        self.burst_vy = float(d["burst_vy"])

"""How a simulated participant drives: keep a preferred distance, circle, make noise, charge.

The policy steers the participant's robot (omnidirectional, commands in its own frame) so that
interaction happens:

- radial: towards the program robot at `approach_gain` per metre beyond `preferred_distance`
  (backing off at `retreat_gain` per metre when closer: 0 means it never backs away and lets the
  robot come);
- tangential: circles the robot at `orbit_speed`, switching direction after exponentially
  distributed intervals (mean `orbit_switch_s`);
- walls: pushed back inside `arena_half - wall_margin` (the arena's half-size is a style field,
  since the view does not carry it);
- heading: turns to face the robot (proportional, limited to `max_yaw_rate`);
- sound: presses the button at random (Poisson, `sound_rate` presses per second), holding it for
  `sound_hold_s`;
- charge: when the robot's battery is below `charge_below`, closes in to within `charge_range`
  and fires the charging gun while facing it within `charge_aim` radians.

Speeds are clipped to `max_speed` (the world clips again to its own limits). All randomness comes
from the generator handed in, so the commands are a function of the views (`ParticipantView`:
what the participant sees) and that stream.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any, ClassVar

import numpy as np

from sim.angles import wrap_angle
from sim.participants.params import PlainParams, non_negative
from sim.types import HumanCommand, ParticipantView


@dataclass(frozen=True)
class DrivingStyle(PlainParams):
    """The parameters of the driving policy (metres, seconds, radians)."""

    KIND: ClassVar[str] = "driving style"

    preferred_distance: float = 1.5
    approach_gain: float = 0.6
    retreat_gain: float = 0.3
    orbit_speed: float = 0.2
    orbit_switch_s: float = 15.0
    max_speed: float = 0.8
    max_yaw_rate: float = 1.2
    yaw_gain: float = 2.0
    sound_rate: float = 0.05
    sound_hold_s: float = 0.3
    charge_below: float = 0.3
    charge_range: float = 1.5
    charge_aim: float = 0.3
    arena_half: float = 4.0
    wall_margin: float = 0.8

    def __post_init__(self) -> None:
        self.require((f.name for f in fields(self)), non_negative, "finite and >= 0")
        if self.arena_half <= self.wall_margin:
            raise ValueError("driving style arena_half must exceed wall_margin")

    @property
    def sound_gap_s(self) -> float:
        """Mean seconds between sound presses (inf when the participant never presses)."""
        return 1.0 / self.sound_rate if self.sound_rate > 0 else math.inf

    def policy(self) -> DrivingPolicy:
        """A fresh policy driving in this style (a style with more fields may drive otherwise)."""
        return DrivingPolicy(self)


class DrivingPolicy:
    """The driving policy's per-trial state: circling direction and button timers."""

    def __init__(self, style: DrivingStyle) -> None:
        self.style = style
        self.orbit_dir = 1.0
        self.next_switch_t = math.inf
        self.next_sound_t = math.inf
        self.sound_until_t = -math.inf

    def reset(self, rng: np.random.Generator) -> None:
        """Start a trial: t counts from 0 again."""
        self.orbit_dir = 1.0 if rng.random() < 0.5 else -1.0
        self.next_switch_t = self._interval(rng, self.style.orbit_switch_s)
        self.next_sound_t = self._interval(rng, self.style.sound_gap_s)
        self.sound_until_t = -math.inf

    @staticmethod
    def _interval(rng: np.random.Generator, mean: float) -> float:
        # Always one draw, so the stream advances the same way whatever the style.
        draw = float(rng.exponential(1.0))
        return draw * mean if math.isfinite(mean) and mean > 0 else math.inf

    def command(self, view: ParticipantView, rng: np.random.Generator) -> HumanCommand:
        """The command for the tick after `view`, drawing timers from `rng`."""
        s = self.style
        me, it = view.human, view.robot
        t = view.t
        if t >= self.next_switch_t:
            self.orbit_dir = -self.orbit_dir
            self.next_switch_t = t + self._interval(rng, s.orbit_switch_s)
        if t >= self.next_sound_t:
            self.sound_until_t = t + s.sound_hold_s
            self.next_sound_t = t + self._interval(rng, s.sound_gap_s)
        sound = t < self.sound_until_t

        # Scalar math: this runs at every control tick, where numpy on 2-vectors costs more
        # than the arithmetic.
        dx, dy = it.x - me.x, it.y - me.y
        distance = math.hypot(dx, dy)
        if distance > 1e-9:
            ux, uy = dx / distance, dy / distance
        else:
            ux, uy = math.cos(me.yaw), math.sin(me.yaw)
        wants_charge = it.battery < s.charge_below
        target = s.preferred_distance
        if wants_charge:
            target = min(target, 0.6 * s.charge_range)
        gap = distance - target
        radial = (s.approach_gain if gap > 0 else s.retreat_gain) * gap
        orbit = self.orbit_dir * s.orbit_speed
        inside = s.arena_half - s.wall_margin
        vx_w = radial * ux - orbit * uy + _wall_push(me.x, inside)
        vy_w = radial * uy + orbit * ux + _wall_push(me.y, inside)
        extra = self.extra_velocity(t, rng)
        if extra is not None:
            vx_w, vy_w = vx_w + extra[0], vy_w + extra[1]
        speed = math.hypot(vx_w, vy_w)
        if speed > s.max_speed:
            vx_w, vy_w = vx_w * s.max_speed / speed, vy_w * s.max_speed / speed

        heading_error = wrap_angle(math.atan2(uy, ux) - me.yaw)
        yaw_rate = min(max(s.yaw_gain * heading_error, -s.max_yaw_rate), s.max_yaw_rate)
        charge = wants_charge and distance <= s.charge_range and abs(heading_error) <= s.charge_aim

        cos_y, sin_y = math.cos(me.yaw), math.sin(me.yaw)
        return HumanCommand(
            vx=cos_y * vx_w + sin_y * vy_w,
            vy=-sin_y * vx_w + cos_y * vy_w,
            yaw_rate=yaw_rate,
            sound=sound,
            charge=charge,
        )

    def extra_velocity(self, t: float, rng: np.random.Generator) -> tuple[float, float] | None:
        """A world-frame velocity added before the speed limit, or None (this policy: never)."""
        return None

    def state_dict(self) -> dict[str, Any]:
        return {
            "orbit_dir": self.orbit_dir,
            "next_switch_t": encode_time(self.next_switch_t),
            "next_sound_t": encode_time(self.next_sound_t),
            "sound_until_t": encode_time(self.sound_until_t),
        }

    def load_state_dict(self, d: Mapping[str, Any]) -> None:
        self.orbit_dir = float(d["orbit_dir"])
        self.next_switch_t = decode_time(d["next_switch_t"], math.inf)
        self.next_sound_t = decode_time(d["next_sound_t"], math.inf)
        self.sound_until_t = decode_time(d["sound_until_t"], -math.inf)


def encode_time(x: float) -> float | None:
    """A policy timer for JSON, which has no inf: None stands for "never"."""
    return x if math.isfinite(x) else None


def decode_time(x: float | None, never: float) -> float:
    """The timer `encode_time` stored, with `never` (+inf or -inf) for None."""
    return never if x is None else float(x)


def _wall_push(position: float, inside: float) -> float:
    """Velocity back towards the centre, 2 m/s per metre beyond `inside` on one axis."""
    excess = abs(position) - inside
    return -math.copysign(2.0 * excess, position) if excess > 0 else 0.0

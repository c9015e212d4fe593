"""The rating model of the built-in simulated participants: taste, drift, boredom, noise.

A trial's behaviour features are first squashed into a few *cues*, each roughly in [0, 1] (or
[-1, 1] where the sign means something), so that tastes are weights on comparable scales:

    closeness    exp(-mean_distance / 1.5 m)              1 when touching, 0.26 at 2 m
    approach     tanh(robot_approach_speed / 0.15 m/s)    +1 the robot comes, -1 it flees
    liveliness   tanh(activity / 0.3 m/s)                 how much the robot moves
    gaze         gaze_on_partner                          fraction of time it looks at you
    gaze_motion  tanh(gaze_activity / 0.5 rad/s)          how lively its eyes and head are
    sound        tanh(sound_response / 0.3 rad/s)         it reacts to the sound button (0: none)
    touch        tanh(contacts_per_minute / 2)            bumping into each other
    stillness    time_stopped                             flat battery, a dead robot

The rating of a trial is

    rating = logistic(bias + sum_c w_c cue_c - boredom * (1 - exp(-F / 2)) + noise)

- `w` (the taste) drifts: w = w0 + z, with z an Ornstein-Uhlenbeck walk advanced once per trial,
  z <- (1 - drift_rate) z + drift_sd * N(0, 1): criteria wander and partly return.
- F is the familiarity of this behaviour: sum over the last `memory_length` rated trials j of
  memory_decay^age_j * exp(-|cue - cue_j|^2 / (2 boredom_width^2)), age 0 for the latest. A
  behaviour like those just seen is rated lower, the more so the more often it was seen
  (the paper's discussion: criteria change through boredom).
- noise ~ N(0, noise^2) in logit units, so the rating stays inside [0, 1] without clipping.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from sim.participants.params import PlainParams, non_negative, positive, unit_interval

CUE_NAMES: tuple[str, ...] = (
    "closeness",
    "approach",
    "liveliness",
    "gaze",
    "gaze_motion",
    "sound",
    "touch",
    "stillness",
)

# The behaviour features the cues read; a rating needs all of them.
CUE_FEATURES: tuple[str, ...] = (
    "mean_distance",
    "robot_approach_speed",
    "activity",
    "gaze_on_partner",
    "gaze_activity",
    "sound_response",
    "contacts_per_minute",
    "time_stopped",
)


def cue_vector(features: Mapping[str, float]) -> np.ndarray:
    """The cues of a trial, in `CUE_NAMES` order, from its behaviour features."""
    missing = [name for name in CUE_FEATURES if name not in features]
    if missing:
        raise ValueError(f"behaviour features missing for a rating: {', '.join(missing)}")
    f = np.array([float(features[name]) for name in CUE_FEATURES])
    if not np.isfinite(f).all():
        bad = [n for n, v in zip(CUE_FEATURES, f, strict=True) if not np.isfinite(v)]
        raise ValueError(f"behaviour features not finite: {', '.join(bad)}")
    distance, approach, activity, gaze, gaze_speed, sound, contacts, stopped = f
    return np.array(
        [
            np.exp(-max(distance, 0.0) / 1.5),
            np.tanh(approach / 0.15),
            np.tanh(activity / 0.3),
            gaze,
            np.tanh(gaze_speed / 0.5),
            np.tanh(sound / 0.3),
            np.tanh(contacts / 2.0),
            stopped,
        ]
    )


def familiarity(cue: np.ndarray, memory: np.ndarray, decay: float, width: float) -> float:
    """F: decayed sum of Gaussian similarities of `cue` to remembered cues (latest row last)."""
    if memory.size == 0:
        return 0.0
    ages = np.arange(memory.shape[0])[::-1]
    sq = np.einsum("ij,ij->i", memory - cue, memory - cue)
    return float(np.sum(decay**ages * np.exp(-sq / (2.0 * width**2))))


@dataclass(frozen=True)
class RatingModel(PlainParams):
    """A participant's taste and how it changes. Weights are logit units per cue."""

    KIND: ClassVar[str] = "rating model"

    weights: dict[str, float] = field(default_factory=dict)
    bias: float = 0.0
    noise: float = 0.3
    drift_rate: float = 0.05
    drift_sd: float = 0.2
    boredom: float = 2.0
    boredom_width: float = 0.5
    memory_decay: float = 0.8
    memory_length: int = 12

    def __post_init__(self) -> None:
        unknown = sorted(set(self.weights) - set(CUE_NAMES))
        if unknown:
            raise ValueError(f"unknown cue(s) in taste: {', '.join(unknown)}")
        bad = [k for k, w in self.weights.items() if not math.isfinite(w)]
        if bad:
            raise ValueError(f"taste weight(s) not finite: {', '.join(bad)}")
        self.require(("bias",), math.isfinite, "finite")
        self.require(("noise", "drift_sd", "boredom"), non_negative, "finite and >= 0")
        self.require(("drift_rate", "memory_decay"), unit_interval, "within [0, 1]")
        self.require(("boredom_width",), positive, "finite and > 0")
        self.require(("memory_length",), lambda n: n >= 0 and n == int(n), "a whole number >= 0")

    @property
    def base_weights(self) -> np.ndarray:
        """w0 in `CUE_NAMES` order (cues not named weigh 0)."""
        return np.array([self.weights.get(name, 0.0) for name in CUE_NAMES])

    def familiarity_level(self, cue: np.ndarray, memory: np.ndarray) -> float:
        """1 - exp(-F / 2) in [0, 1): how familiar this behaviour is after what was seen."""
        return float(
            1.0 - np.exp(-familiarity(cue, memory, self.memory_decay, self.boredom_width) / 2.0)
        )

    def taste(self, cue: np.ndarray, offset: np.ndarray | None = None) -> float:
        """The liking in logit units, before boredom and noise: bias + (w0 + offset) . cue, with
        no drift offset when `offset` is None (the ground truth). Subclasses may shape it."""
        weights = self.base_weights if offset is None else self.base_weights + offset
        return float(weights @ cue) + self.bias

    def utility(self, cue: np.ndarray, offset: np.ndarray, memory: np.ndarray) -> float:
        """The logit before noise: taste (with drift offset) minus the boredom penalty."""
        return self.taste(cue, offset) - self.boredom * self.familiarity_level(cue, memory)


def logistic(x: float) -> float:
    """1 / (1 + e^-x), without overflow."""
    return float(0.5 * (1.0 + np.tanh(0.5 * x)))

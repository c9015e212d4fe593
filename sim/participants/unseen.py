"""Participants for a final, held-out evaluation: written before any comparison of methods was run
on them, and unlike the ones methods are tuned on, so a method tuned elsewhere cannot suit them
by accident.

- `Midrange` likes a robot that keeps a middle distance (about 1.7 m): a taste that peaks
  (`sim.participants.peaked`) in closeness, in the robot's approach (neither coming nor going
  best, rushing in or fleeing worst) and in its liveliness (moving some, not frantic); dislikes
  touching. Drives to that distance and backs off quickly when the robot comes closer; decides
  fast (45 s) and tires sooner than the others.
- `Watcher` likes a robot whose eyes and head are lively, that comes over to nudge them and
  answers the sound button, and dislikes being stared at: weights on gaze_motion, touch and
  sound, a negative one on gaze. Sits still about 3 m away, never circles, presses the sound
  button often and now and then darts off in a short burst (`sim.participants.bursts`);
  patient (90 s), tires slowly.
- `Anchorer` likes a calm robot that keeps its distance, moves little, holds its eyes and head
  steady and turns them when the sound button calls it. Its ratings are inconsistent in a way
  the others' are not: each is pulled towards the previous rating (`ANCHOR`), compressed
  towards the middle of the scale (`COMPRESSION`), and shifted by a mood that wanders slowly
  from trial to trial (an AR(1) walk in logit units, `MOOD_KEEP`, `MOOD_SD`); its questionnaire
  answers scatter more. The ground truth `score` is the stable taste alone: no anchor,
  compression, mood, drift or boredom.

All dislike a robot standing still with a flat battery and grow bored of behaviour like what
they have just seen (`sim.participants.rating`). Dry-run and test tools, never models of real
people; and hand-written like the others, so doing well on them shows only that a method is
not tuned to those others, never that it suits people.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np

from sim.participants.bursts import BurstStyle
from sim.participants.driving import DrivingStyle
from sim.participants.fatigue import FatigueModel
from sim.participants.modelled import ModelledParticipant
from sim.participants.peaked import PeakedRatingModel
from sim.participants.randomness import generator_state, restore_generator, spawn_streams
from sim.participants.rating import RatingModel

_MOOD_KEY = 0xA  # spawn-key tag of the mood stream, apart from the machinery's streams


class Midrange(ModelledParticipant):
    """Likes a robot that keeps a middle distance, neither rushing in nor fleeing, moving some."""

    RATING: ClassVar[RatingModel] = PeakedRatingModel(
        weights={"touch": -1.0, "stillness": -1.5},
        bias=-4.0,
        # closeness 0.33 is exp(-1.66 m / 1.5 m); liveliness 0.5 is an activity of 0.16 m/s.
        peaks={"closeness": 3.0, "approach": 1.5, "liveliness": 1.5},
        centres={"closeness": 0.33, "approach": 0.0, "liveliness": 0.5},
        widths={"closeness": 0.1, "approach": 0.3, "liveliness": 0.25},
    )
    DRIVING: ClassVar[DrivingStyle] = DrivingStyle(
        preferred_distance=1.6,
        approach_gain=0.5,
        retreat_gain=0.8,
        orbit_speed=0.15,
        orbit_switch_s=20.0,
        max_speed=0.7,
        sound_rate=0.04,
    )
    FATIGUE: ClassVar[FatigueModel] = FatigueModel(trials_scale=70.0, seconds_scale=4000.0)
    TRIAL_SECONDS: ClassVar[float] = 45.0


class Watcher(ModelledParticipant):
    """Likes lively eyes, answers to sound and being nudged; dislikes being stared at."""

    RATING: ClassVar[RatingModel] = RatingModel(
        weights={
            "gaze_motion": 2.0,
            "sound": 1.0,
            "touch": 2.0,
            "gaze": -2.0,
            "stillness": -1.5,
        },
        bias=-1.5,
    )
    DRIVING: ClassVar[DrivingStyle] = BurstStyle(
        preferred_distance=3.0,
        approach_gain=0.15,
        retreat_gain=0.0,
        orbit_speed=0.0,
        max_speed=0.8,
        max_yaw_rate=0.6,
        sound_rate=0.15,
        burst_gap_s=15.0,
        burst_s=1.2,
        burst_speed=0.7,
    )
    FATIGUE: ClassVar[FatigueModel] = FatigueModel(trials_scale=150.0, seconds_scale=8000.0)
    TRIAL_SECONDS: ClassVar[float] = 90.0


class Anchorer(ModelledParticipant):
    """Likes a calm robot that keeps away and turns when called; rates anchored and moody."""

    RATING: ClassVar[RatingModel] = RatingModel(
        weights={
            "gaze_motion": -2.0,
            "liveliness": -1.5,
            "closeness": -1.5,
            "sound": 1.0,
            "stillness": -2.5,
        },
        bias=1.0,
        noise=0.5,
    )
    DRIVING: ClassVar[DrivingStyle] = DrivingStyle(
        preferred_distance=1.8,
        approach_gain=0.5,
        retreat_gain=0.5,
        orbit_speed=0.35,
        orbit_switch_s=6.0,
        max_speed=0.8,
        sound_rate=0.12,
    )
    FATIGUE: ClassVar[FatigueModel] = FatigueModel(answer_noise=0.12, base_sd=0.1)
    TRIAL_SECONDS: ClassVar[float] = 55.0
    ANCHOR: ClassVar[float] = 0.4  # weight of the previous rating in the next
    COMPRESSION: ClassVar[float] = 0.6  # how much of the scale around its middle is used
    MOOD_KEEP: ClassVar[float] = 0.9  # mood <- MOOD_KEEP * mood + MOOD_SD * N(0, 1), per trial
    MOOD_SD: ClassVar[float] = 0.25

    def __init__(self, seed: int, **models: Any) -> None:
        super().__init__(seed, **models)
        self._mood_rng = spawn_streams(self.seed, ("mood",), key=(_MOOD_KEY,))["mood"]
        self.mood = 0.0
        self.last_rating = 0.5  # the first rating is anchored to the middle of the scale

    def begin_trial(self, generation: int, trial: int) -> None:
        super().begin_trial(generation, trial)
        self.mood = self.MOOD_KEEP * self.mood + self.MOOD_SD * float(self._mood_rng.normal())

    def report(self, cue: np.ndarray) -> float:
        felt = self.felt(cue, shift=self.mood)
        compressed = 0.5 + self.COMPRESSION * (felt - 0.5)
        rating = self.ANCHOR * self.last_rating + (1.0 - self.ANCHOR) * compressed
        self.last_rating = rating
        return rating

    def state_dict(self) -> dict[str, Any]:
        return super().state_dict() | {
            "mood_rng": generator_state(self._mood_rng),
            "mood": self.mood,
            "last_rating": self.last_rating,
        }

    def _load(self, state: Mapping[str, Any]) -> None:
        super()._load(state)
        self._mood_rng = restore_generator(state["mood_rng"])
        self.mood = float(state["mood"])
        self.last_rating = float(state["last_rating"])


UNSEEN: dict[str, type[ModelledParticipant]] = {
    "midrange": Midrange,
    "watcher": Watcher,
    "anchorer": Anchorer,
}

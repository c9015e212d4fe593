"""`ModelledParticipant`: the built-in participants' machinery, ready to be given a taste.

It combines the driving policy (`driving`), the rating model (`rating`) and the fatigue model
(`fatigue`). A subclass sets the class attributes `RATING`, `DRIVING`, `FATIGUE` and
`TRIAL_SECONDS`; instances may override any of them by keyword. Hooks and their order are those of
`SimulatedParticipant`:

- `begin_trial(generation, trial)` advances the drifting criteria one step, restarts the driving
  policy with a stream derived from (seed, generation, trial) (so a re-run of the same trial drives
  the same way), and draws how long the participant will play: lognormal around `TRIAL_SECONDS`
  (sd of the log 0.3), shortened by up to 40 % as fatigue grows, at least 10 s.
- `wants_to_rate(view)` is True once the view's time reaches that length.
- `rate(features)` rates, then remembers the trial (boredom memory, time on task from
  `duration_s`, monotony, satisfaction).
- `answer(items)` reads the fatigue model; it draws only from its own stream.
- `score(features)` is the ground truth: logistic(bias + w0 · cue) of the taste in force, with
  no noise, no drift offset and no boredom penalty (boredom is about what was seen before, not
  about the robot). It reads state, never changes it, draws nothing.

Two optional class attributes make harder participants (all default off, so the built-ins are
unchanged): `LATER` (a second `RatingModel`) and `SWITCH_AFTER` (trials rated): from that trial
on the participant rates, and scores, with `LATER` — a change of criteria part-way through the
session, the paper's discussion's explanation of HMHE's advantage; and `NOISE_FATIGUE`: the
rating noise grows to noise * (1 + NOISE_FATIGUE * fatigue) as the session tires them.

Three hooks let a subclass go further without copying the machinery: the taste is
`RATING.taste(cue, offset)` (a `RatingModel` subclass may shape it, e.g. `peaked`), the driving
policy is `DRIVING.policy()` (a `DrivingStyle` subclass may drive otherwise, e.g. `bursts`), and
`report(cue)` turns what is felt (`felt(cue, shift)`) into the rating given (e.g. `unseen`'s
anchored ratings). A saved state is reloaded with the class's own model types.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import numpy as np

from sim.participants.base import QuestionnaireItem, SimulatedParticipant
from sim.participants.driving import DrivingStyle
from sim.participants.fatigue import CONSTRUCTS, FatigueModel, construct_levels, scale_answers
from sim.participants.randomness import (
    check_seed,
    generator_state,
    restore_generator,
    spawn_streams,
)
from sim.participants.rating import CUE_NAMES, RatingModel, cue_vector, logistic
from sim.types import HumanCommand, ParticipantView

STATE_VERSION = 1
_STREAMS = ("rate", "drift", "trial", "answer", "traits")
_MIN_TRIAL_S = 10.0
_DRIVE_KEY = 0xD  # spawn-key tag that keeps per-trial driving streams apart from the others


class ModelledParticipant(SimulatedParticipant):
    """A simulated participant with a taste, drifting criteria, boredom and fatigue.

    A dry-run and test tool, never a model of a real person.
    """

    RATING: ClassVar[RatingModel] = RatingModel()
    DRIVING: ClassVar[DrivingStyle] = DrivingStyle()
    FATIGUE: ClassVar[FatigueModel] = FatigueModel()
    TRIAL_SECONDS: ClassVar[float] = 60.0
    LATER: ClassVar[RatingModel | None] = None
    SWITCH_AFTER: ClassVar[int] = 0
    NOISE_FATIGUE: ClassVar[float] = 0.0

    def __init__(
        self,
        seed: int,
        *,
        rating: RatingModel | None = None,
        driving: DrivingStyle | None = None,
        fatigue: FatigueModel | None = None,
        trial_seconds: float | None = None,
    ) -> None:
        super().__init__(check_seed(seed))
        self.rating_model = rating or self.RATING
        self.driving_style = driving or self.DRIVING
        self.fatigue_model = fatigue or self.FATIGUE
        self.trial_seconds = float(self.TRIAL_SECONDS if trial_seconds is None else trial_seconds)
        if not (math.isfinite(self.trial_seconds) and self.trial_seconds > 0):
            raise ValueError(f"trial_seconds must be > 0, got {self.trial_seconds!r}")
        self._rng = spawn_streams(self.seed, _STREAMS)
        traits = self._rng["traits"]
        # Individual differences: where this participant's questionnaire answers start.
        self.construct_offsets = {
            name: float(traits.normal(0.0, self.fatigue_model.base_sd)) for name in CONSTRUCTS
        }
        self.taste_offset = np.zeros(len(CUE_NAMES))  # the drift z of the rating model
        self.memory = np.zeros((0, len(CUE_NAMES)))  # cues of recently rated trials, latest last
        self.trials_rated = 0
        self.seconds_on_task = 0.0
        self.monotony = 0.0
        self.satisfaction = 0.5
        self.generation = -1
        self.trial = -1
        self.policy = self.driving_style.policy()
        self._drive_rng = self._drive_stream(-1, -1)  # until the first begin_trial
        self.policy.reset(self._drive_rng)
        self.patience_s = self.trial_seconds

    def begin_trial(self, generation: int, trial: int) -> None:
        if generation < 0 or trial < 0:
            raise ValueError(f"generation and trial must be >= 0, got {generation}, {trial}")
        self.generation, self.trial = int(generation), int(trial)
        m = self.rating_model
        step = self._rng["drift"].normal(0.0, 1.0, size=len(CUE_NAMES))
        self.taste_offset = (1.0 - m.drift_rate) * self.taste_offset + m.drift_sd * step
        self._drive_rng = self._drive_stream(generation, trial)
        self.policy.reset(self._drive_rng)
        hurry = 1.0 - 0.4 * self.fatigue
        length = self.trial_seconds * hurry * math.exp(0.3 * self._rng["trial"].normal())
        self.patience_s = max(_MIN_TRIAL_S, length)

    def _drive_stream(self, generation: int, trial: int) -> np.random.Generator:
        """The driving stream of one trial: a function of (seed, generation, trial) alone."""
        key = (_DRIVE_KEY, generation + 1, trial + 1)
        return spawn_streams(self.seed, ("drive",), key=key)["drive"]

    def command(self, view: ParticipantView) -> HumanCommand:
        return self.policy.command(view, self._drive_rng)

    def wants_to_rate(self, view: ParticipantView) -> bool:
        return view.t >= self.patience_s

    @property
    def criteria(self) -> RatingModel:
        """The taste in force now: `LATER` once `SWITCH_AFTER` trials are rated, if set."""
        if self.LATER is not None and self.trials_rated >= self.SWITCH_AFTER:
            return self.LATER
        return self.rating_model

    def score(self, features: Mapping[str, float]) -> float:
        return logistic(self.criteria.taste(cue_vector(features)))

    def rate(self, features: Mapping[str, float]) -> float:
        cue = cue_vector(features)
        rating = self.report(cue)
        self._remember(cue, rating, float(features.get("duration_s", 0.0)))
        return rating

    def report(self, cue: np.ndarray) -> float:
        """The rating given for a trial with these cues (this class: what is felt, as felt)."""
        return self.felt(cue)

    def felt(self, cue: np.ndarray, shift: float = 0.0) -> float:
        """The liking felt now, in [0, 1]: the utility of the criteria in force (drift, boredom)
        plus `shift` (logit units), read with noise; one draw from the rating stream."""
        m = self.criteria
        utility = m.utility(cue, self.taste_offset, self.memory) + shift
        noise = m.noise * (1.0 + self.NOISE_FATIGUE * self.fatigue)
        return logistic(utility + noise * float(self._rng["rate"].normal()))

    def _remember(self, cue: np.ndarray, rating: float, duration_s: float) -> None:
        """Close the rated trial: monotony, satisfaction, boredom memory, time on task."""
        m, fm = self.criteria, self.fatigue_model
        seen = m.familiarity_level(cue, self.memory)
        self.monotony = fm.monotony_smoothing * self.monotony + (1 - fm.monotony_smoothing) * seen
        s = fm.satisfaction_smoothing
        self.satisfaction = s * self.satisfaction + (1 - s) * rating
        memory = np.vstack([self.memory, cue])
        self.memory = memory[max(0, len(memory) - m.memory_length) :]
        self.trials_rated += 1
        self.seconds_on_task += max(duration_s, 0.0)

    @property
    def fatigue(self) -> float:
        """f in [0, 1): the fatigue model's time-on-task term."""
        return self.fatigue_model.fatigue(self.trials_rated, self.seconds_on_task)

    def construct_levels(self) -> dict[str, float]:
        """Noise-free agreement levels of every construct now (for inspection and tests)."""
        return construct_levels(
            self.fatigue, self.monotony, self.satisfaction, self.construct_offsets
        )

    def answer(self, items: Sequence[QuestionnaireItem]) -> list[float]:
        noise = self._rng["answer"].normal(0.0, self.fatigue_model.answer_noise, size=len(items))
        return scale_answers(items, self.construct_levels(), noise)

    def state_dict(self) -> dict[str, Any]:
        return {
            "class": f"{type(self).__module__}:{type(self).__qualname__}",
            "version": STATE_VERSION,
            "seed": self.seed,
            "rating_model": self.rating_model.to_dict(),
            "driving_style": self.driving_style.to_dict(),
            "fatigue_model": self.fatigue_model.to_dict(),
            "trial_seconds": self.trial_seconds,
            "rng": {name: generator_state(g) for name, g in self._rng.items()},
            "drive_rng": generator_state(self._drive_rng),
            "policy": self.policy.state_dict(),
            "construct_offsets": dict(self.construct_offsets),
            "taste_offset": self.taste_offset.tolist(),
            "memory": self.memory.tolist(),
            "trials_rated": self.trials_rated,
            "seconds_on_task": self.seconds_on_task,
            "monotony": self.monotony,
            "satisfaction": self.satisfaction,
            "generation": self.generation,
            "trial": self.trial,
            "patience_s": self.patience_s,
        }

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        mine = f"{type(self).__module__}:{type(self).__qualname__}"
        if not isinstance(state, Mapping) or state.get("class") != mine:
            raise ValueError(f"participant state is for {state.get('class')!r}, not {mine!r}")
        if state.get("version") != STATE_VERSION:
            raise ValueError(
                f"participant state version {state.get('version')!r} is not {STATE_VERSION}"
            )
        before = self.state_dict()
        try:
            self._load(state)
        except (KeyError, TypeError, ValueError) as exc:
            self._load(before)  # a damaged state leaves the participant as it was
            raise ValueError(f"participant state for {mine} is damaged: {exc!r}") from exc

    def _load(self, state: Mapping[str, Any]) -> None:
        self.seed = check_seed(state["seed"])
        # Rebuilt as the class's own model types, which a subclass may have extended.
        self.rating_model = type(self.RATING).from_dict(state["rating_model"])
        self.driving_style = type(self.DRIVING).from_dict(state["driving_style"])
        self.fatigue_model = FatigueModel.from_dict(state["fatigue_model"])
        self.trial_seconds = float(state["trial_seconds"])
        self._rng = {name: restore_generator(state["rng"][name]) for name in _STREAMS}
        self._drive_rng = restore_generator(state["drive_rng"])
        self.policy = self.driving_style.policy()
        self.policy.load_state_dict(state["policy"])
        self.construct_offsets = {k: float(v) for k, v in state["construct_offsets"].items()}
        self.taste_offset = np.array(state["taste_offset"], dtype=float).reshape(len(CUE_NAMES))
        self.memory = np.array(state["memory"], dtype=float).reshape(-1, len(CUE_NAMES))
        self.trials_rated = int(state["trials_rated"])
        self.seconds_on_task = float(state["seconds_on_task"])
        self.monotony = float(state["monotony"])
        self.satisfaction = float(state["satisfaction"])
        self.generation = int(state["generation"])
        self.trial = int(state["trial"])
        self.patience_s = float(state["patience_s"])

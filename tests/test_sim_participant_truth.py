"""Ground truth of simulated participants (`score`) and the harder participants of `changing`."""

from __future__ import annotations

import numpy as np
import pytest

from sim.features import FEATURE_NAMES
from sim.participants import (
    BUILTIN,
    CHANGING,
    Approacher,
    SimulatedParticipant,
    Turncoat,
    load_participant,
)
from sim.participants.rating import cue_vector, logistic

LIKED = dict.fromkeys(FEATURE_NAMES, 0.0) | {
    "mean_distance": 0.8,
    "robot_approach_speed": 0.3,
    "gaze_on_partner": 0.9,
    "duration_s": 20.0,
}
FLED = LIKED | {"robot_approach_speed": -0.3, "activity": 0.6, "sound_response": 0.5}


@pytest.mark.parametrize("name", sorted({**BUILTIN, **CHANGING}))
def test_score_is_the_noise_free_drift_free_taste_and_touches_nothing(name: str) -> None:
    p = load_participant(name, 7)
    for g in range(3):  # drift has moved the taste offset by now
        p.begin_trial(g, 0)
        p.rate(LIKED)
    m = p.criteria
    expected = logistic(float(m.base_weights @ cue_vector(LIKED)) + m.bias)
    before = p.state_dict()
    assert p.score(LIKED) == pytest.approx(expected, abs=1e-15)
    assert p.score(LIKED) == p.score(LIKED)
    assert p.state_dict() == before  # no state, no random draw
    twin = load_participant(name, 7)
    twin.load_state_dict(before)
    p.begin_trial(3, 0)
    twin.begin_trial(3, 0)
    assert p.rate(FLED) == twin.rate(FLED)  # scoring did not shift the rating stream


def test_a_participant_without_ground_truth_scores_none() -> None:
    class Plain(SimulatedParticipant):
        def command(self, snapshot):  # pragma: no cover - not driven here
            raise NotImplementedError

        def wants_to_rate(self, snapshot):  # pragma: no cover
            return True

        def rate(self, features):
            return 0.5

        def answer(self, items):
            return []

        def state_dict(self):
            return {}

        def load_state_dict(self, state):
            pass

    assert Plain(seed=0).score(LIKED) is None


def test_turncoat_changes_criteria_after_three_generations() -> None:
    p = Turncoat(seed=1)
    assert p.score(LIKED) > p.score(FLED)  # likes being approached
    for trial in range(Turncoat.SWITCH_AFTER):
        p.begin_trial(trial // 7, trial % 7)
        assert p.criteria is Turncoat.RATING
        p.rate(LIKED)
    assert p.criteria is Turncoat.LATER
    assert p.score(FLED) > p.score(LIKED)  # now likes a robot that evades and hears them
    restored = Turncoat(seed=1)
    restored.load_state_dict(p.state_dict())
    assert restored.criteria is Turncoat.LATER


def test_rating_noise_grows_with_fatigue_when_asked_to() -> None:
    # Approacher: NOISE_FATIGUE 0, Keeper: 1. The spread of repeated ratings of one trial,
    # early against late in the session.
    def spread(name: str, trials_before: int) -> float:
        values = []
        for seed in range(150):
            p = load_participant(name, seed)
            p.trials_rated, p.seconds_on_task = trials_before, 60.0 * trials_before
            p.begin_trial(0, 0)
            values.append(p.rate(LIKED))
        return float(np.std(values))

    assert spread("keeper", 200) > 1.3 * spread("keeper", 0)
    assert spread("approacher", 200) == pytest.approx(spread("approacher", 0), rel=0.25)


def test_unknown_names_list_the_new_participants() -> None:
    with pytest.raises(ValueError, match="fickle, keeper, midrange, socialite, turncoat, watcher"):
        load_participant("nobody", 0)
    assert isinstance(load_participant("Keeper", 0), type(load_participant("keeper", 1)))
    assert not isinstance(load_participant("keeper", 0), Approacher)

"""The held-out participants of `sim.participants.unseen`: loading, determinism, resume, ground
truth in the documented direction, ratings and answers in range, and what sets each apart."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.stats import spearmanr

import questionnaires
from sim.participants import (
    UNSEEN,
    Anchorer,
    Approacher,
    BurstPolicy,
    BurstStyle,
    Chaser,
    Keeper,
    Midrange,
    ModelledParticipant,
    PeakedRatingModel,
    Watcher,
    load_participant,
)
from sim.participants.rating import cue_vector
from tests.test_sim_participants import (
    BASE,
    HAGA_ITEMS,
    TRIAL,
    Item,
    body,
    distance,
    drive,
    feed,
    finish,
    passing_by,
    random_features,
    reloaded,
    session,
)

NAMES = sorted(UNSEEN)

# -- behaviour to score ------------------------------------------------------------------------
MIDDLE = BASE | {"mean_distance": 1.7, "activity": 0.16, "gaze_on_partner": 0.4}
TOUCHING = MIDDLE | {
    "mean_distance": 0.5,
    "robot_approach_speed": 0.3,
    "activity": 0.35,
    "contacts_per_minute": 4.0,
}
FLEEING = MIDDLE | {"mean_distance": 3.5, "robot_approach_speed": -0.3, "activity": 0.5}
LIVELY_EYES = BASE | {
    "gaze_on_partner": 0.2,
    "gaze_activity": 0.8,
    "sound_response": 0.4,
    "contacts_per_minute": 1.5,
    "activity": 0.2,
}
STARING = LIVELY_EYES | {"gaze_on_partner": 0.9, "gaze_activity": 0.05, "sound_response": 0.0}
CALM = BASE | {
    "mean_distance": 3.0,
    "activity": 0.03,
    "gaze_activity": 0.05,
    "sound_response": 0.4,
}
BUSY = BASE | {"mean_distance": 0.8, "activity": 0.5, "gaze_activity": 0.8, "sound_response": 0.0}


def score(cls: type[ModelledParticipant], features: dict[str, float]) -> float:
    value = cls(seed=0).score(features)
    assert 0.0 <= value <= 1.0
    return value


# -- loading -----------------------------------------------------------------------------------
def test_loaded_by_name_and_by_path_and_listed_when_a_name_is_unknown() -> None:
    for name, cls in UNSEEN.items():
        assert type(load_participant(name, 0)) is cls
        assert type(load_participant(f"  {name.upper()} ", 0)) is cls
        assert type(load_participant(f"sim.participants.unseen:{cls.__name__}", 0)) is cls
    with pytest.raises(ValueError, match="anchorer, approacher") as info:
        load_participant("nobody", 0)
    assert all(name in str(info.value) for name in NAMES)


# -- determinism and resume --------------------------------------------------------------------
def whole_session(name: str, seed: int) -> list[object]:
    """Driving, wanting to rate, ratings of varied behaviour and questionnaire answers."""
    p, rng = load_participant(name, seed), np.random.default_rng(5)
    out: list[object] = []
    for k in range(12):
        p.begin_trial(k // 4, k % 4)
        out += [feed(p, TRIAL[:120]), p.rate(random_features(rng)), p.answer(HAGA_ITEMS)]
    return out


@pytest.mark.parametrize("name", NAMES)
def test_deterministic_given_the_seed(name: str) -> None:
    assert whole_session(name, 3) == whole_session(name, 3)
    assert whole_session(name, 3) != whole_session(name, 4)


@pytest.mark.parametrize("name", NAMES)
def test_state_round_trip_continues_bit_identically(name: str) -> None:
    expected = session(load_participant(name, 11), range(6))

    first = load_participant(name, 11)  # saved between trials
    got = session(first, range(3)) + session(reloaded(first, name), range(3, 6))
    assert got == expected

    first = load_participant(name, 11)  # saved in the middle of a trial's driving
    got = session(first, range(3))
    first.begin_trial(1, 0)
    got += [feed(first, TRIAL[:137])]
    second = reloaded(first, name)
    got[-1] += feed(second, TRIAL[137:])
    got += [finish(second, 3)] + session(second, range(4, 6))
    assert got == expected
    # The models come back as their own types, not as the plain ones.
    assert isinstance(second, ModelledParticipant)
    assert type(second.rating_model) is type(UNSEEN[name].RATING)
    assert type(second.driving_style) is type(UNSEEN[name].DRIVING)


def test_watcher_saved_in_the_middle_of_a_burst_keeps_bursting() -> None:
    snaps = passing_by(1200)
    expected = Watcher(seed=11)
    expected.begin_trial(0, 0)
    whole = feed(expected, snaps)
    first = Watcher(seed=11)
    first.begin_trial(0, 0)
    policy = first.policy
    assert isinstance(policy, BurstPolicy)
    k = 0
    while not policy.burst_until_t > snaps[k].t:  # drive until a burst is under way
        first.command(snaps[k])
        first.wants_to_rate(snaps[k])
        k += 1
    second = reloaded(first, "watcher")
    assert feed(second, snaps[k:]) == whole[k:]


def test_anchorer_state_damage_changes_nothing() -> None:
    p = Anchorer(seed=1)
    session(p, range(2))
    before = p.state_dict()
    damaged = {k: v for k, v in before.items() if k != "mood_rng"}
    with pytest.raises(ValueError, match="damaged"):
        p.load_state_dict(damaged)
    assert p.state_dict() == before


# -- ground truth ------------------------------------------------------------------------------
def test_midrange_likes_the_middle_better_than_either_extreme() -> None:
    assert score(Midrange, MIDDLE) > max(score(Midrange, TOUCHING), score(Midrange, FLEEING)) + 0.4
    # One cue at a time, the rest held: distance, the robot's approach, its liveliness.
    for feature, low, middle, high in (
        ("mean_distance", 0.4, 1.7, 3.5),
        ("robot_approach_speed", -0.3, 0.0, 0.3),
        ("activity", 0.0, 0.16, 0.6),
    ):
        at = {x: score(Midrange, MIDDLE | {feature: x}) for x in (low, middle, high)}
        assert at[middle] > max(at[low], at[high]) + 0.1, (feature, at)
    assert score(Midrange, MIDDLE | {"contacts_per_minute": 3.0}) < score(Midrange, MIDDLE)


def test_watcher_likes_lively_eyes_sound_and_nudges_and_dislikes_a_stare() -> None:
    assert score(Watcher, LIVELY_EYES) > score(Watcher, STARING) + 0.4
    for feature, more in (("gaze_activity", 0.8), ("sound_response", 0.4)):
        assert score(Watcher, STARING | {feature: more}) > score(Watcher, STARING) + 0.1
    no_contact = LIVELY_EYES | {"contacts_per_minute": 0.0}
    assert score(Watcher, LIVELY_EYES) > score(Watcher, no_contact) + 0.1
    # Where the robot is matters not at all to the watcher: distance and approach weigh 0.
    assert score(Watcher, LIVELY_EYES | {"mean_distance": 0.5}) == score(Watcher, LIVELY_EYES)


def test_anchorer_likes_a_calm_robot_that_keeps_away_and_turns_when_called() -> None:
    assert score(Anchorer, CALM) > score(Anchorer, BUSY) + 0.4
    assert score(Anchorer, CALM) > score(Anchorer, CALM | {"mean_distance": 0.6})
    assert score(Anchorer, CALM) > score(Anchorer, CALM | {"sound_response": 0.0})


@pytest.mark.parametrize("name", NAMES)
def test_score_is_the_stable_taste_and_never_touches_the_state(name: str) -> None:
    p, rng = load_participant(name, 2), np.random.default_rng(0)
    features = [random_features(rng) for _ in range(30)]
    fresh = [p.score(f) for f in features]
    assert all(0.0 <= s <= 1.0 for s in fresh)
    for k, f in enumerate(features):  # drift, boredom, fatigue, mood, anchor all move on
        p.begin_trial(k // 7, k % 7)
        p.rate(f | {"duration_s": 100.0})
    before = json.dumps(p.state_dict())
    assert [p.score(f) for f in features] == fresh
    assert json.dumps(p.state_dict()) == before
    # Everyone dislikes a robot that stands with a flat battery.
    for f in (MIDDLE, LIVELY_EYES, CALM):
        assert p.score(f | {"time_stopped": 0.9}) < p.score(f)


def test_tastes_rank_behaviour_unlike_the_participants_methods_are_tuned_on() -> None:
    rng = np.random.default_rng(8)
    features = [random_features(rng) for _ in range(600)]

    def scores(name: str) -> np.ndarray:
        p = load_participant(name, 0)
        return np.array([p.score(f) for f in features])

    for name in NAMES:
        for tuned in ("approacher", "chaser", "keeper"):
            rho = spearmanr(scores(name), scores(tuned)).statistic
            assert abs(rho) < 0.5, (name, tuned, rho)


def test_peaked_rating_model_checked_and_round_trips() -> None:
    model = Midrange.RATING
    assert PeakedRatingModel.from_dict(json.loads(json.dumps(model.to_dict()))) == model
    bump = {"peaks": {"gaze": 1.0}, "centres": {"gaze": 0.5}, "widths": {"gaze": 0.2}}
    with pytest.raises(ValueError, match="centres must name the cues of peaks"):
        PeakedRatingModel(**bump | {"centres": {}})
    with pytest.raises(ValueError, match="widths must be > 0"):
        PeakedRatingModel(**bump | {"widths": {"gaze": 0.0}})
    with pytest.raises(ValueError, match="unknown cue"):
        PeakedRatingModel(peaks={"charm": 1.0}, centres={"charm": 0.5}, widths={"charm": 0.1})
    with pytest.raises(ValueError, match="finite"):
        PeakedRatingModel(**bump | {"peaks": {"gaze": math.inf}})
    # Without peaks it is the linear taste.
    flat = PeakedRatingModel(weights={"gaze": 2.0}, bias=-1.0)
    cue = cue_vector(STARING)
    assert flat.taste(cue) == replace(Watcher.RATING, weights={"gaze": 2.0}, bias=-1.0).taste(cue)


# -- ratings and answers -----------------------------------------------------------------------
@pytest.mark.parametrize("name", NAMES)
def test_ratings_and_answers_in_range_through_a_long_session(name: str) -> None:
    p, rng = load_participant(name, 4), np.random.default_rng(1)
    likert = [Item(i.id, i.text, 1, 7) for i in HAGA_ITEMS]
    tlx = list(questionnaires.load("nasa-tlx").items)
    extreme = BASE | {"mean_distance": 0.0, "activity": 50.0, "sound_response": -9.0}
    for k in range(120):
        p.begin_trial(k // 7, k % 7)
        f = extreme if k % 10 == 0 else random_features(rng)
        rating = p.rate(f | {"duration_s": 90.0})
        assert isinstance(rating, float) and 0.0 <= rating <= 1.0
        if k % 21 == 20:
            for items in (HAGA_ITEMS, likert, tlx):
                answers = p.answer(items)
                assert all(i.min <= a <= i.max for a, i in zip(answers, items, strict=True))


def test_trial_lengths_plausible_and_each_its_own() -> None:
    def median_length(cls: type[ModelledParticipant]) -> float:
        lengths = []
        for seed in range(30):
            p = cls(seed=seed)
            p.begin_trial(0, 0)
            lengths.append(p.patience_s)
        return float(np.median(lengths))

    midrange, watcher, anchorer = (median_length(c) for c in (Midrange, Watcher, Anchorer))
    assert 20 < midrange < anchorer < watcher < 150


# -- what sets each apart ----------------------------------------------------------------------
def test_watcher_sits_still_and_far_and_darts_off_in_bursts() -> None:
    def speeds_and_gap(p: ModelledParticipant) -> tuple[np.ndarray, float, int]:
        p.begin_trial(0, 0)
        commands, snaps = drive(p, 120.0, body(1.0, 0.5))
        speed = np.array([math.hypot(c.vx, c.vy) for c in commands])
        gap = float(np.mean([distance(s) for s in snaps[len(snaps) // 2 :]]))
        return speed[len(speed) // 4 :], gap, sum(c.sound for c in commands)

    speed, gap, presses = speeds_and_gap(Watcher(seed=3))
    assert gap > 2.5
    assert np.mean(speed < 0.05) > 0.7  # mostly still
    assert np.sum(speed > 0.5) >= 10  # and some bursts
    assert presses > 5
    for cls in (Approacher, Chaser, Keeper):
        other, _, _ = speeds_and_gap(cls(seed=3))
        assert np.median(speed) < 0.5 * np.median(other), cls.__name__
    no_bursts = Watcher(seed=3, driving=replace(Watcher.DRIVING, burst_gap_s=0.0))
    assert np.max(speeds_and_gap(no_bursts)[0]) < 0.5
    with pytest.raises(ValueError, match="burst_speed"):
        BurstStyle(burst_speed=-1.0)


def test_midrange_drives_to_its_middle_distance() -> None:
    p = Midrange(seed=3)
    p.begin_trial(0, 0)
    _, snaps = drive(p, 60.0, body(1.0, 0.5))
    gap = np.mean([distance(s) for s in snaps[len(snaps) // 2 :]])
    assert abs(gap - p.driving_style.preferred_distance) < 0.3


def test_anchorer_ratings_pulled_to_the_last_compressed_and_moody() -> None:
    def second_rating(after: dict[str, float], seed: int) -> float:
        p = Anchorer(seed=seed)
        p.begin_trial(0, 0)
        p.rate(after)
        p.begin_trial(0, 1)
        return p.rate(MIDDLE)

    seeds = range(40)
    after_liked = np.mean([second_rating(CALM, s) for s in seeds])
    after_disliked = np.mean([second_rating(BUSY, s) for s in seeds])
    assert after_liked > after_disliked + 0.1  # the same robot, rated after another

    # Even noise-free, it uses only the middle of the scale: the best and worst robots
    # are rated closer together than its ground truth has them.
    calm = Anchorer(seed=0, rating=replace(Anchorer.RATING, noise=0.0, boredom=0.0))
    ratings = []
    for k in range(40):
        calm.begin_trial(k // 7, k % 7)
        ratings.append(calm.rate(CALM if k % 2 else BUSY))
    spread = np.mean(ratings[1::2]) - np.mean(ratings[0::2])
    assert 0 < spread < 0.5 * (calm.score(CALM) - calm.score(BUSY))
    assert min(ratings) > 0.15 and max(ratings) < 0.85

    # The mood wanders slowly: from one trial to the next it keeps most of itself.
    p = Anchorer(seed=5)
    moods = []
    for k in range(300):
        p.begin_trial(k // 7, k % 7)
        moods.append(p.mood)
    moods_a = np.array(moods)
    assert np.corrcoef(moods_a[:-1], moods_a[1:])[0, 1] > 0.7
    assert 0.3 < moods_a.std() < 1.0

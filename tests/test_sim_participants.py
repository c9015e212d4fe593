"""Simulated participants: tastes, boredom, drift, fatigue, driving, resume and loading."""

from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest

import questionnaires
from sim.features import FEATURE_NAMES
from sim.participants import (
    BUILTIN,
    Approacher,
    Chaser,
    DrivingStyle,
    FatigueModel,
    ModelledParticipant,
    RatingModel,
    SimulatedParticipant,
    Socialite,
    construct_of,
    load_participant,
)
from sim.types import HumanCommand, ParticipantView, RobotState

# -- behaviour to rate -------------------------------------------------------------------------
BASE = dict.fromkeys(FEATURE_NAMES, 0.0) | {"mean_distance": 2.0, "duration_s": 60.0}
APPROACHING = BASE | {
    "mean_distance": 1.1,
    "robot_approach_speed": 0.25,
    "activity": 0.25,
    "gaze_on_partner": 0.6,
}
EVADING = BASE | {
    "mean_distance": 3.2,
    "robot_approach_speed": -0.3,
    "activity": 0.45,
    "gaze_on_partner": 0.1,
    "contacts_per_minute": 1.0,
}
SOCIABLE = BASE | {"gaze_on_partner": 0.7, "gaze_activity": 0.6, "sound_response": 0.5}
DULL = BASE | {"gaze_on_partner": 0.05, "gaze_activity": 0.02, "sound_response": 0.0}


def random_features(rng: np.random.Generator) -> dict[str, float]:
    return BASE | {
        "mean_distance": rng.uniform(0.8, 4.0),
        "robot_approach_speed": rng.normal(0, 0.2),
        "activity": rng.uniform(0, 0.6),
        "gaze_on_partner": rng.uniform(0, 1),
        "gaze_activity": rng.uniform(0, 1),
        "sound_response": rng.normal(0, 0.3),
        "contacts_per_minute": rng.uniform(0, 4),
        "time_stopped": rng.uniform(0, 1) * (rng.random() < 0.3),
    }


def quiet(cls: type[ModelledParticipant], seed: int = 0, **rating: float) -> ModelledParticipant:
    """A participant of `cls` with rating noise (and anything else named) turned off."""
    return cls(seed=seed, rating=replace(cls.RATING, noise=0.0, **rating))


def first_rating(cls: type[ModelledParticipant], features: dict[str, float], seed: int) -> float:
    p = cls(seed=seed)
    p.begin_trial(0, 0)
    return p.rate(features)


# -- ratings -----------------------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(BUILTIN))
def test_ratings_in_unit_range_and_deterministic_per_seed(name: str) -> None:
    def session(seed: int) -> list[float]:
        p, rng = load_participant(name, seed), np.random.default_rng(7)
        out = []
        for k in range(40):
            p.begin_trial(k // 7, k % 7)
            out.append(p.rate(random_features(rng)))
        return out

    a = session(3)
    assert all(isinstance(r, float) and 0.0 <= r <= 1.0 for r in a)
    assert a == session(3)
    assert a != session(4)


def test_tastes_differ_in_the_expected_direction() -> None:
    for cls in BUILTIN.values():  # noise-free, first trial: the taste alone
        p, q = quiet(cls), quiet(cls)
        p.begin_trial(0, 0)
        q.begin_trial(0, 0)
        ratings = {"approach": p.rate(APPROACHING), "evade": q.rate(EVADING)}
        if cls is Approacher:
            assert ratings["approach"] > ratings["evade"] + 0.3
        if cls is Chaser:
            assert ratings["evade"] > ratings["approach"] + 0.3
    # With noise, over participants: the same split, and the socialite's taste for social gaze.
    seeds = range(20)

    def mean(cls: type[ModelledParticipant], f: dict[str, float]) -> float:
        return float(np.mean([first_rating(cls, f, s) for s in seeds]))

    assert mean(Approacher, APPROACHING) > mean(Approacher, EVADING) + 0.2
    assert mean(Chaser, EVADING) > mean(Chaser, APPROACHING) + 0.2
    assert mean(Socialite, SOCIABLE) > mean(Socialite, DULL) + 0.2
    # Everyone dislikes a robot that stands with a flat battery.
    for cls in BUILTIN.values():
        assert mean(cls, APPROACHING | {"time_stopped": 0.9}) < mean(cls, APPROACHING)


def test_boredom_lowers_ratings_for_repeated_similar_behaviour() -> None:
    bored = quiet(Approacher, drift_sd=0.0)
    repeated = []
    for k in range(6):
        bored.begin_trial(0, k)
        repeated.append(bored.rate(APPROACHING))
    assert all(b < a for a, b in zip(repeated, repeated[1:], strict=False))
    assert repeated[0] - repeated[-1] > 0.15

    # The same robot after varied ones is rated higher than after itself.
    varied = quiet(Approacher, drift_sd=0.0)
    others = [EVADING, SOCIABLE, DULL, BASE, EVADING | {"time_stopped": 1.0}]
    for k, f in enumerate(others):
        varied.begin_trial(0, k)
        varied.rate(f)
    varied.begin_trial(0, 5)
    assert varied.rate(APPROACHING) > repeated[-1] + 0.1

    # Without boredom the repeats are rated alike.
    flat = quiet(Approacher, drift_sd=0.0, boredom=0.0)
    ratings = []
    for k in range(4):
        flat.begin_trial(0, k)
        ratings.append(flat.rate(APPROACHING))
    assert max(ratings) - min(ratings) < 1e-12


def test_criteria_drift_over_trials_and_stay_put_without_drift() -> None:
    def ratings(**rating: float) -> np.ndarray:
        p = quiet(Socialite, seed=5, boredom=0.0, **rating)
        out = []
        for k in range(60):
            p.begin_trial(k // 6, k % 6)
            out.append(p.rate(SOCIABLE))
        return np.array(out)

    drifting = ratings()
    assert drifting.std() > 0.03
    assert abs(drifting[-10:].mean() - drifting[:10].mean()) > 0.01
    still = ratings(drift_sd=0.0)
    assert np.ptp(still) < 1e-12


def test_rating_refuses_missing_or_non_finite_features() -> None:
    p = load_participant("approacher", 0)
    p.begin_trial(0, 0)
    with pytest.raises(ValueError, match="gaze_on_partner"):
        p.rate({k: v for k, v in APPROACHING.items() if k != "gaze_on_partner"})
    with pytest.raises(ValueError, match="activity"):
        p.rate(APPROACHING | {"activity": math.nan})


# -- questionnaires ----------------------------------------------------------------------------
@dataclass(frozen=True)
class Item:
    id: str
    text: str
    min: float = 0.0
    max: float = 100.0


# The instrument as shipped: items q01..q14 in the paper's order.
HAGA_ITEMS = list(questionnaires.load("haga-workload").items)
HAGA = [item.text for item in HAGA_ITEMS]


def test_model_parameters_checked_and_round_trip() -> None:
    for model in (Chaser.RATING, Chaser.DRIVING, Chaser.FATIGUE):
        assert type(model).from_dict(model.to_dict()) == model
    with pytest.raises(ValueError, match="unknown rating model key"):
        RatingModel.from_dict({"taste": 1.0})
    with pytest.raises(ValueError, match="unknown cue"):
        RatingModel(weights={"charm": 1.0})
    with pytest.raises(ValueError, match="drift_rate must be within"):
        RatingModel(drift_rate=1.5)
    with pytest.raises(ValueError, match="driving style max_speed"):
        DrivingStyle(max_speed=-1.0)
    with pytest.raises(ValueError, match="fatigue model seconds_scale"):
        FatigueModel(seconds_scale=0.0)


def test_item_text_maps_to_the_construct_it_speaks_of() -> None:
    expected = [
        "demand",
        "accomplishment",
        "boredom",
        "tiredness",
        "sleepiness",
        "time_pressure",
        "boredom",
        "demand",
        "accomplishment",
        "concentration_difficulty",
        "tiredness",
        "sleepiness",
        "time_pressure",
        "disengagement",
    ]
    assert [construct_of(t) for t in HAGA] == expected
    tlx = {
        "How mentally demanding was the task?": "demand",
        "How physically demanding was the task?": "physical_demand",
        "How hurried or rushed was the pace of the task?": "time_pressure",
        "How successful were you in accomplishing what you were asked to do?": "accomplishment",
        "How hard did you have to work to accomplish your level of performance?": "effort",
        "How insecure, discouraged, irritated, stressed, and annoyed were you?": "frustration",
        "What colour is the sky?": "unknown",
    }
    assert {t: construct_of(t) for t in tlx} == tlx


def play(p: ModelledParticipant, trials: int, behaviour: list[dict[str, float]]) -> None:
    for k in range(trials):
        p.begin_trial(k // 7, k % 7)
        p.rate(behaviour[k % len(behaviour)] | {"duration_s": 100.0})


def test_fatigue_raises_tiredness_sleepiness_and_boredom_answers() -> None:
    fresh, tired = Chaser(seed=2), Chaser(seed=2)
    play(tired, 70, [APPROACHING])
    before, after = (np.array(p.answer(HAGA_ITEMS)) for p in (fresh, tired))
    rises = [
        3,
        4,
        6,
        9,
        10,
        11,
        13,
    ]  # rest, heavy-eyed, bored, not concentrate, stop, asleep, evade
    assert (after[rises] > before[rises] + 15).all(), (before, after)
    assert after[[1, 8]].mean() < before[[1, 8]].mean()  # accomplishment falls


def test_varied_behaviour_is_less_boring_to_answer_than_repeated() -> None:
    same, varied = Socialite(seed=4), Socialite(seed=4)
    play(same, 21, [DULL])
    play(varied, 21, [DULL, SOCIABLE, APPROACHING, EVADING])
    boredom_items = [HAGA_ITEMS[2], HAGA_ITEMS[6]]  # Haga items 3 and 7
    assert np.mean(same.answer(boredom_items)) > np.mean(varied.answer(boredom_items)) + 10
    assert same.construct_levels()["boredom"] > varied.construct_levels()["boredom"] + 0.1


def test_answers_within_each_items_own_scale() -> None:
    p = Approacher(seed=1)
    play(p, 50, [APPROACHING])
    likert = [Item(i.id, i.text, 1, 7) for i in HAGA_ITEMS]
    for answers, items in ((p.answer(likert), likert), (p.answer(HAGA_ITEMS), HAGA_ITEMS)):
        assert all(i.min <= a <= i.max for a, i in zip(answers, items, strict=True))
    with pytest.raises(ValueError, match="no usable scale"):
        p.answer([Item("bad", "You wanted to rest.", 5, 5)])


@dataclass(frozen=True)
class LabelledItem(Item):
    min_label: str = "Very low"
    max_label: str = "Very high"
    reverse: bool = False


def test_scale_direction_read_from_end_labels_not_from_reverse_keying() -> None:
    def answer(item: Item) -> float:
        p = Approacher(seed=1)
        play(p, 50, [APPROACHING])
        return p.answer([item])[0]

    text = "Performance: How successful were you in accomplishing what you were asked to do?"
    plain = answer(LabelledItem("perf", text))
    keyed = answer(LabelledItem("perf", text, reverse=True))  # the scorer turns it, not the rater
    against = answer(LabelledItem("perf", text, min_label="Perfect", max_label="Failure"))
    assert keyed == plain
    assert against == pytest.approx(100.0 - plain)
    haga = LabelledItem(
        "q04", "You wanted to rest.", min_label="Not at all", max_label="Completely"
    )
    assert answer(haga) == answer(Item("q04", "You wanted to rest."))


def test_real_instruments_every_item_understood_and_answer_accepted() -> None:
    """The shipped instruments, handed over as the protocol does."""
    fresh, worn = Socialite(seed=2), Socialite(seed=2)
    play(worn, 70, [DULL])
    for name in ("haga-workload", "nasa-tlx"):
        instrument = questionnaires.load(name)
        assert all(construct_of(item.text) != "unknown" for item in instrument.items), name
        for p in (fresh, worn):
            answers = p.answer(instrument.items)
            assert all(i.check(a) == a for i, a in zip(instrument.items, answers, strict=True))
    # TLX Performance runs Perfect..Failure: the worn-out, bored participant marks nearer Failure.
    performance = next(i for i in questionnaires.load("nasa-tlx").items if i.id == "performance")
    assert worn.answer([performance])[0] > fresh.answer([performance])[0] + 15


# -- driving -----------------------------------------------------------------------------------
def body(x: float, y: float, yaw: float = 0.0, battery: float = 1.0) -> RobotState:
    return RobotState(x, y, yaw, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, battery)


def drive(
    p: SimulatedParticipant, seconds: float, robot_at: RobotState, dt: float = 0.05
) -> tuple[list[HumanCommand], list[ParticipantView]]:
    """Close the loop with an ideal omnidirectional base around a program robot held still."""
    me = body(-2.5, -1.0)
    commands, snaps = [], []
    for k in range(int(seconds / dt)):
        snap = ParticipantView(k, k * dt, me, robot_at)
        cmd = p.command(snap)
        c, s = math.cos(me.yaw), math.sin(me.yaw)
        vx, vy = c * cmd.vx - s * cmd.vy, s * cmd.vx + c * cmd.vy
        me = RobotState(
            me.x + vx * dt, me.y + vy * dt, me.yaw + cmd.yaw_rate * dt, vx, vy, cmd.yaw_rate,
            0.0, 0.0, 0.0, 1.0,
        )  # fmt: skip
        commands.append(cmd)
        snaps.append(snap)
    return commands, snaps


def distance(s: ParticipantView) -> float:
    return math.hypot(s.robot.x - s.human.x, s.robot.y - s.human.y)


def test_driving_closes_in_circles_faces_and_makes_sounds() -> None:
    for cls in BUILTIN.values():
        p = cls(seed=3)
        p.begin_trial(0, 0)
        commands, snaps = drive(p, 60.0, body(1.0, 0.5))
        late = snaps[len(snaps) // 2 :]
        gap = np.array([distance(s) for s in late])
        preferred = p.driving_style.preferred_distance
        assert abs(gap.mean() - preferred) < 0.5, (cls.__name__, gap.mean())
        bearing = [math.atan2(s.robot.y - s.human.y, s.robot.x - s.human.x) for s in late]
        error = [abs((b - s.human.yaw + math.pi) % (2 * math.pi) - math.pi) for b, s in
                 zip(bearing, late, strict=True)]  # fmt: skip
        assert np.mean(error) < 0.2  # faces the robot
        angle = np.unwrap([math.atan2(s.human.y - 0.5, s.human.x - 1.0) for s in late])
        assert np.ptp(angle) > 0.3  # moved around it
        assert any(c.sound for c in commands)
        assert not any(c.charge for c in commands)  # its battery is full
    presses = {
        cls: sum(c.sound for c in drive(cls(seed=1), 120.0, body(1.0, 0.5))[0])
        for cls in BUILTIN.values()
    }
    assert presses[Socialite] > 2 * max(presses[Approacher], presses[Chaser])


def test_driving_fires_charger_only_when_battery_low_close_and_aimed() -> None:
    p = Approacher(seed=0)
    p.begin_trial(0, 0)
    commands, snaps = drive(p, 40.0, body(1.0, 0.5, battery=0.1))
    fired = [s for c, s in zip(commands, snaps, strict=True) if c.charge]
    assert fired, "never fired the charger at a flat robot"
    assert all(distance(s) <= p.driving_style.charge_range for s in fired)
    assert np.mean([distance(s) for s in snaps[-100:]]) < p.driving_style.charge_range


def test_driving_stays_inside_the_arena() -> None:
    p = Chaser(seed=0)
    p.begin_trial(0, 0)
    _, snaps = drive(p, 60.0, body(3.9, 3.9))  # the robot sits in a corner
    assert max(max(abs(s.human.x), abs(s.human.y)) for s in snaps) < 4.0


def test_wants_to_rate_after_its_patience_and_sooner_when_tired() -> None:
    def patience(p: ModelledParticipant) -> float:
        p.begin_trial(9, 0)
        at = p.patience_s

        def wants(t: float) -> bool:
            return p.wants_to_rate(ParticipantView(0, t, body(0, 0), body(2, 0)))

        assert not wants(at - 0.05) and wants(at) and wants(at + 100.0)
        return at

    fresh, tired = Approacher(seed=6), Approacher(seed=6)
    tired.trials_rated, tired.seconds_on_task = 70, 7000.0
    assert 10.0 <= patience(tired) < patience(fresh)
    lengths = [patience(Approacher(seed=s)) for s in range(30)]
    assert 40 < np.median(lengths) < 100 and np.std(lengths) > 5


# -- resume ------------------------------------------------------------------------------------
def passing_by(n: int) -> list[ParticipantView]:
    """An open-loop trial: the participant's robot circles a program robot whose battery is low,
    so driving, sound and the charger all draw on the participant's state."""
    return [
        ParticipantView(k, 0.05 * k,
                        body(2 * math.cos(0.01 * k), 2 * math.sin(0.01 * k), 0.01 * k),
                        body(0.0, 0.0, battery=0.2))
        for k in range(n)
    ]  # fmt: skip


TRIAL = passing_by(300)


def feed(p: SimulatedParticipant, snaps: list[ParticipantView]) -> list[object]:
    return [(p.command(s), p.wants_to_rate(s)) for s in snaps]


def finish(p: SimulatedParticipant, trial: int) -> list[object]:
    """The end of a trial and a questionnaire: the rating and the answers."""
    return [p.rate(BASE | {"mean_distance": 1.0 + 0.1 * trial}), p.answer(HAGA_ITEMS)]


def session(p: SimulatedParticipant, trials: range) -> list[object]:
    out: list[object] = []
    for k in trials:
        p.begin_trial(k // 3, k % 3)
        out += [feed(p, TRIAL), finish(p, k)]
    return out


def reloaded(p: SimulatedParticipant, name: str) -> SimulatedParticipant:
    """A fresh participant of another seed given p's state through JSON text."""
    saved = json.loads(json.dumps(p.state_dict()))
    fresh = load_participant(name, 999)
    fresh.load_state_dict(saved)
    assert fresh.state_dict() == saved
    return fresh


@pytest.mark.parametrize("name", sorted(BUILTIN))
def test_state_round_trip_continues_bit_identically(name: str) -> None:
    expected = session(load_participant(name, 11), range(6))

    # Saved between trials.
    first = load_participant(name, 11)
    got = session(first, range(3))
    got += session(reloaded(first, name), range(3, 6))
    assert got == expected

    # Saved in the middle of a trial's driving.
    first = load_participant(name, 11)
    got = session(first, range(3))
    first.begin_trial(1, 0)
    got += [feed(first, TRIAL[:137])]
    second = reloaded(first, name)
    got[-1] += feed(second, TRIAL[137:])
    got += [finish(second, 3)] + session(second, range(4, 6))
    assert got == expected


def test_driving_stream_depends_only_on_the_trial() -> None:
    """A trial re-run after a crash drives as it did, whatever came before it."""

    def drives(history: int, generation: int, trial: int) -> list[HumanCommand]:
        p = load_participant("socialite", 3)
        session(p, range(history))
        p.begin_trial(generation, trial)
        return [p.command(s) for s in TRIAL]

    assert drives(0, 5, 2) == drives(4, 5, 2)
    assert drives(0, 5, 2) != drives(0, 5, 3)


def test_load_state_refuses_another_participant_and_damage_changes_nothing() -> None:
    p = load_participant("chaser", 1)
    with pytest.raises(ValueError, match="Approacher"):
        p.load_state_dict(load_participant("approacher", 1).state_dict())
    before = p.state_dict()
    damaged = dict(before)
    del damaged["memory"]
    with pytest.raises(ValueError, match="damaged"):
        p.load_state_dict(damaged)
    assert p.state_dict() == before


# -- loading -----------------------------------------------------------------------------------
def test_load_by_name_and_by_import_path(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    assert type(load_participant("approacher", 0)) is Approacher
    assert type(load_participant(" Socialite ", 0)) is Socialite
    assert type(load_participant("sim.participants.builtin:Chaser", 0)) is Chaser
    (tmp_path / "lab_subjects.py").write_text(
        "from sim.participants import ModelledParticipant, RatingModel\n"
        "class Grumpy(ModelledParticipant):\n"
        "    RATING = RatingModel(weights={'liveliness': -2.0}, bias=-1.0)\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    p = load_participant("lab_subjects:Grumpy", 5)
    assert type(p).__name__ == "Grumpy" and p.seed == 5
    p.begin_trial(0, 0)
    assert 0.0 <= p.rate(APPROACHING) <= 1.0
    sys.modules.pop("lab_subjects", None)


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("wanderer", "unknown participant 'wanderer'"),
        ("", "must be a name"),
        ("no_such_module_xyz:Cls", "cannot be imported"),
        ("sim.participants.builtin:Nobody", "has no 'Nobody'"),
        ("json:JSONDecoder", "not a SimulatedParticipant subclass"),
        ("sim.participants:load_participant", "not a SimulatedParticipant subclass"),
        ("sim.participants.base:SimulatedParticipant", "abstract"),
        ("sim.participants.builtin:", "must look like"),
    ],
)
def test_bad_specs_refused_with_one_clear_line(spec: str, message: str) -> None:
    with pytest.raises(ValueError, match=message) as info:
        load_participant(spec, 0)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("seed", [-1, 1.5, "3", True])
def test_bad_seed_refused(seed: object) -> None:
    with pytest.raises(ValueError, match="seed"):
        load_participant("approacher", seed)  # type: ignore[arg-type]

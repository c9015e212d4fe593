"""End to end: the real World with hand-chosen genomes, the features of what it did, and the
simulated participants' ratings of it."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import replace

import numpy as np
import pytest

from sim.config import WorldConfig
from sim.features import behaviour_features
from sim.motor_agent import CONNECTIONS, genome_of
from sim.participants import Approacher, Chaser, ModelledParticipant, load_participant
from sim.types import HumanCommand, Snapshot
from sim.world import World

TICKS = 300  # 15 s at the default 20 Hz


# Drives forward while the front sonar sees something (slowing as σ falls off when close) and
# backs off a front bump.
APPROACHER = genome_of({("vehicle_x", "sonar_front"): 5.0, ("vehicle_x", "bump_front"): -3.0})
# Backs away from whatever its front sonar sees.
EVADER = genome_of({("vehicle_x", "sonar_front"): -5.0})
# Eyes and body turn towards a sound heard on the left ear (both eyes the same way, so the mean
# eye angle, and with it the gaze, moves).
LISTENER = genome_of(
    {
        ("eye_left", "ear_left"): 8.0,
        ("eye_right", "ear_left"): 8.0,
        ("vehicle_rotate", "ear_left"): 4.0,
    }
)


@pytest.fixture(scope="module")
def world() -> Iterator[World]:
    with World(WorldConfig(), seed=0) as w:
        yield w


def run(world: World, g: np.ndarray, drive: Callable[[Snapshot, int], HumanCommand]) -> list:
    snap = world.reset(g)
    snaps = []
    for k in range(TICKS):
        snap = world.step(drive(snap, k))
        snaps.append(snap)
    return snaps


def stand_still(snap: Snapshot, k: int) -> HumanCommand:
    return HumanCommand()


def participant_drive(spec: str) -> Callable[[Snapshot, int], HumanCommand]:
    p = load_participant(spec, 1)
    p.begin_trial(0, 0)
    return lambda snap, k: p.command(snap.participant_view())


def test_features_split_an_approaching_robot_from_an_evading_one(world: World) -> None:
    still = {name: behaviour_features(run(world, g, stand_still)) for name, g in
             (("approach", APPROACHER), ("evade", EVADER))}  # fmt: skip
    # The evader backs off until the participant leaves its sonar's range, then drifts to rest.
    assert still["approach"]["approach_trend"] < -0.02
    assert still["evade"]["approach_trend"] > 0.01
    assert still["approach"]["robot_approach_speed"] > 0.02
    assert still["evade"]["robot_approach_speed"] < -0.02
    assert still["approach"]["mean_distance"] < still["evade"]["mean_distance"] - 0.5

    # A chaser closes the gap on both robots: distance trends no longer tell them apart, the
    # robot's own approach speed still does, and the participant's approach is the chaser's.
    chased = {name: behaviour_features(run(world, g, participant_drive("chaser"))) for name, g in
              (("approach", APPROACHER), ("evade", EVADER))}  # fmt: skip
    assert chased["evade"]["approach_trend"] < 0
    assert chased["approach"]["robot_approach_speed"] > 0 > chased["evade"]["robot_approach_speed"]
    assert chased["evade"]["human_approach_speed"] > 0.05
    for f in (*still.values(), *chased.values()):
        assert all(np.isfinite(v) for v in f.values())


def test_features_see_a_robot_that_answers_sounds(world: World) -> None:
    def press_every_2s(snap: Snapshot, k: int) -> HumanCommand:
        return HumanCommand(sound=(k % 40) < 6)

    listener = behaviour_features(run(world, LISTENER, press_every_2s))
    deaf = behaviour_features(run(world, np.zeros(len(CONNECTIONS)), press_every_2s))
    assert listener["sound_events"] == deaf["sound_events"] == 8.0
    assert listener["sound_response"] > 0.1
    assert abs(deaf["sound_response"]) < 1e-6


def quiet(cls: type[ModelledParticipant]) -> ModelledParticipant:
    p = cls(seed=0, rating=replace(cls.RATING, noise=0.0))
    p.begin_trial(0, 0)
    return p


def test_participants_rate_the_real_behaviour_by_their_taste(world: World) -> None:
    """Each participant drives its own trial with each robot and rates it, noise off."""
    ratings = {}
    for cls in (Approacher, Chaser):
        for name, g in (("approach", APPROACHER), ("evade", EVADER)):
            p = quiet(cls)
            snaps = run(world, g, lambda snap, k, p=p: p.command(snap.participant_view()))
            ratings[cls.__name__, name] = p.rate(behaviour_features(snaps))
    assert ratings["Approacher", "approach"] > ratings["Approacher", "evade"]
    assert ratings["Chaser", "evade"] > ratings["Chaser", "approach"]

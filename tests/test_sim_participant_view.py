"""A participant sees only what a person could: `Snapshot.participant_view()`."""

from __future__ import annotations

import dataclasses

import numpy as np

from sim import World, WorldConfig, genome_of
from sim.participants import load_participant
from sim.types import HumanCommand, ParticipantView, Snapshot

# A robot that turns towards sounds and approaches what its front sonar sees: it moves, looks
# around and drains its battery, so every field of the view changes during the trial.
LIVELY = genome_of(
    {
        ("vehicle_x", "sonar_front"): 3.0,
        ("vehicle_rotate", "ear_left"): 4.0,
        ("eye_left", "ear_left"): 8.0,
        ("eye_right", "ear_left"): 8.0,
        ("neck", "vehicle_rotate"): 1.0,
    }
)
# A low battery, so the participant's charging gun is part of the drive too.
LOW_BATTERY = WorldConfig(battery_start=0.28)


def test_a_view_holds_what_a_person_perceives_and_nothing_of_the_robots_insides() -> None:
    with World(LOW_BATTERY, seed=0) as world:
        snap = world.reset(LIVELY)
        for _ in range(30):
            snap = world.step(HumanCommand(vx=0.8, sound=True, charge=True))
    view = snap.participant_view()
    assert isinstance(view, ParticipantView)
    assert not hasattr(view, "sensors") and not hasattr(view, "motor")
    assert not hasattr(view, "__dict__")  # slots: nothing can be attached to a view either
    names = [f.name for f in dataclasses.fields(ParticipantView)]
    hidden = ("sensors", "motor")
    assert names == [f.name for f in dataclasses.fields(Snapshot) if f.name not in hidden]
    for name in names:
        assert getattr(view, name) == getattr(snap, name), name
    assert view.events.sound and view.command.charge and view.events.charged > 0


def test_a_participant_given_views_drives_as_it_did_given_snapshots() -> None:
    """What a modelled participant drives by is all in the view: fed the whole snapshot (as the
    contract was) or its view, it gives the same commands and asks to rate at the same tick."""
    commands, asked = [], []
    for name in ("chaser", "socialite"):
        seeing, knowing = load_participant(name, 5), load_participant(name, 5)
        seeing.begin_trial(0, 1)
        knowing.begin_trial(0, 1)
        seeing.patience_s = knowing.patience_s = 12.0  # type: ignore[attr-defined]
        with World(LOW_BATTERY, seed=3) as world:
            snap = world.reset(LIVELY)
            for _ in range(300):
                cmd = seeing.command(snap.participant_view())
                assert cmd == knowing.command(snap)  # type: ignore[arg-type]
                commands.append(cmd)
                snap = world.step(cmd)
                asked.append(seeing.wants_to_rate(snap.participant_view()))
                assert asked[-1] == knowing.wants_to_rate(snap)  # type: ignore[arg-type]
    # The drive used every part of the view: battery (charge), clock (sound, rating), poses.
    assert any(c.charge for c in commands) and any(c.sound for c in commands)
    assert np.ptp([c.yaw_rate for c in commands]) > 0.1 and 0 < sum(asked) < len(asked)

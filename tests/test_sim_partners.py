"""Partner models (`sim.partners`) and the background behaviour run (`sim.behaviour_run`)."""

from __future__ import annotations

import json
import math
from dataclasses import fields, replace
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from console.store.telemetry import TelemetryWriter
from sim import World, WorldConfig, genome_of
from sim.behaviour_run import run_behaviour
from sim.participants.driving import DrivingPolicy, DrivingStyle
from sim.partners import (
    FIT_BOUNDS,
    PARTNER_KINDS,
    TRACE_COLUMNS,
    PartnerTrace,
    ReactivePartner,
    ReplayPartner,
    fit_partner,
)
from sim.types import HumanCommand, ParticipantView, RobotState, Snapshot

DT = 0.05
# Two contrasting participants: one who keeps close, circles briskly, backs off and presses
# the sound button often; one who keeps far, never backs away and hardly circles.
LIVELY = DrivingStyle(
    preferred_distance=1.2, approach_gain=0.8, retreat_gain=0.4, orbit_speed=0.25,
    orbit_switch_s=8.0, max_speed=0.7, max_yaw_rate=1.0, yaw_gain=2.5, sound_rate=0.2,
    sound_hold_s=0.4,
)  # fmt: skip
STEADY = DrivingStyle(
    preferred_distance=2.0, approach_gain=0.3, retreat_gain=0.0, orbit_speed=0.05,
    max_speed=0.5, yaw_gain=1.5, sound_rate=0.05,
)  # fmt: skip
# A robot that approaches what its front sonar sees and turns to sounds.
GENOME = genome_of(
    {
        ("vehicle_x", "sonar_front"): 3.0,
        ("vehicle_rotate", "ear_left"): 4.0,
        ("eye_left", "ear_left"): 8.0,
        ("neck", "vehicle_rotate"): 1.0,
    }
)


def body(x: float, y: float, yaw: float, battery: float = 1.0) -> RobotState:
    return RobotState(x, y, yaw, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, battery)


def kinematic_trace(style: DrivingStyle, seed: int, seconds: float, battery: float = 1.0):
    """A trial of `DrivingPolicy(style)` on an ideal omnidirectional base, around a program
    robot that wanders on a Lissajous path through the arena (so the participant both closes in
    and backs off), recorded as telemetry is: one row per tick, the command applied in it."""
    policy, rng = DrivingPolicy(style), np.random.default_rng(seed)
    policy.reset(rng)
    me, rows = body(-2.5, -1.0, 0.0), []
    view = ParticipantView(0, 0.0, me, body(2.0, 0.0, 0.0, battery))
    for k in range(1, int(round(seconds / DT)) + 1):
        cmd = policy.command(view, rng)
        c, s = math.cos(me.yaw), math.sin(me.yaw)
        vx, vy = c * cmd.vx - s * cmd.vy, s * cmd.vx + c * cmd.vy
        me = RobotState(me.x + vx * DT, me.y + vy * DT, me.yaw + cmd.yaw_rate * DT, vx, vy,
                        cmd.yaw_rate, 0.0, 0.0, 0.0, 1.0)  # fmt: skip
        t = k * DT
        robot = body(2.0 * math.cos(0.21 * t + seed), 1.8 * math.sin(0.13 * t), 0.3 * t, battery)
        view = ParticipantView(k, t, me, robot, cmd)
        rows.append(view)
    return PartnerTrace.from_snapshots(rows)


def world_trial(world: World, partner, seconds: float, trial_seed: int) -> list[Snapshot]:
    snap = world.reset(GENOME, trial_seed=trial_seed)
    partner.reset(trial_seed)
    snaps = []
    while snap.t < seconds:
        snap = world.step(partner.command(snap.participant_view()))
        snaps.append(snap)
    return snaps


# -- reactive: the fit ---------------------------------------------------------------------------
@pytest.mark.parametrize("style", [LIVELY, STEADY], ids=["lively", "steady"])
def test_reactive_fit_recovers_the_style_that_drove(style: DrivingStyle) -> None:
    traces = [kinematic_trace(style, seed, 60.0) for seed in range(5)]
    got = fit_partner("reactive", traces)
    assert isinstance(got, ReactivePartner)
    fit = got.style
    # The policy's rule without noise: its parameters come back but for the breakpoint grid
    # (reading each command against the poses one tick late would miss the gains by 4-6 %).
    assert fit.preferred_distance == pytest.approx(style.preferred_distance, abs=0.01)
    assert fit.approach_gain == pytest.approx(style.approach_gain, rel=0.02)
    assert fit.retreat_gain == pytest.approx(style.retreat_gain, rel=0.02, abs=0.005)
    assert fit.orbit_speed == pytest.approx(style.orbit_speed, rel=0.01)
    assert fit.max_speed == pytest.approx(style.max_speed, rel=1e-6)
    assert fit.max_yaw_rate == pytest.approx(style.max_yaw_rate, rel=1e-6)
    assert fit.yaw_gain == pytest.approx(style.yaw_gain, rel=0.02)
    # Random presses and switches: a few dozen of them in five minutes.
    assert fit.sound_rate == pytest.approx(style.sound_rate, rel=0.35)
    assert fit.sound_hold_s == pytest.approx(style.sound_hold_s, abs=0.1)
    assert fit.orbit_switch_s == pytest.approx(style.orbit_switch_s, rel=0.35)
    # Never fired: the charge behaviour is the default one, and so listed as not fitted.
    assert (fit.charge_range, fit.charge_aim) == (
        DrivingStyle.charge_range,
        DrivingStyle.charge_aim,
    )
    described = json.loads(json.dumps(got.describe()))
    assert described["kind"] == "reactive" and described["traces"] == 5
    assert "preferred_distance" in described["fitted"] and "charge_range" not in described["fitted"]
    assert DrivingStyle.from_dict(described["style"]) == fit


def test_reactive_fit_of_a_lively_and_a_steady_participant_tell_them_apart() -> None:
    lively = fit_partner("reactive", [kinematic_trace(LIVELY, 0, 40.0)]).describe()["style"]
    steady = fit_partner("reactive", [kinematic_trace(STEADY, 0, 40.0)]).describe()["style"]
    assert lively["preferred_distance"] < steady["preferred_distance"] - 0.5
    assert lively["orbit_speed"] > 3 * steady["orbit_speed"]
    assert lively["retreat_gain"] > 0.3 > steady["retreat_gain"]


def test_reactive_fit_sees_the_charging_gun_when_it_was_fired() -> None:
    style = replace(LIVELY, charge_range=1.4, charge_aim=0.25)
    traces = [kinematic_trace(style, seed, 40.0, battery=0.1) for seed in range(2)]
    fit = fit_partner("reactive", traces).style
    # The farthest and widest shot: within the participant's own limits and near them.
    assert 0.7 * style.charge_range < fit.charge_range <= style.charge_range + 1e-9
    assert 0.3 * style.charge_aim < fit.charge_aim <= style.charge_aim + 1e-9


def test_reactive_fit_recovers_the_style_from_a_real_world_trial() -> None:
    """In the physics world the poses come from pybullet; what the fit reads (each command
    against the poses seen before it) is still the policy's own rule."""
    with World(WorldConfig(), seed=1) as world:
        driver = ReactivePartner(LIVELY)  # a partner of a known style drives the trials
        traces = [PartnerTrace.from_snapshots(world_trial(world, driver, 30.0, k)) for k in (0, 1)]
    fit = fit_partner("reactive", traces).style
    assert fit.preferred_distance == pytest.approx(LIVELY.preferred_distance, abs=0.01)
    assert fit.approach_gain == pytest.approx(LIVELY.approach_gain, rel=0.02)
    assert fit.retreat_gain == pytest.approx(LIVELY.retreat_gain, rel=0.02)
    assert fit.orbit_speed == pytest.approx(LIVELY.orbit_speed, rel=0.01)
    assert fit.yaw_gain == pytest.approx(LIVELY.yaw_gain, rel=0.02)


def test_reactive_fit_is_bounded_and_without_traces_is_the_default() -> None:
    wild = kinematic_trace(LIVELY, 0, 20.0)
    columns = {name: getattr(wild, name) for name in TRACE_COLUMNS}
    columns["cmd_vx"] = columns["cmd_vx"] * 50.0  # far beyond any arena speed
    fit = fit_partner("reactive", [PartnerTrace.from_columns(columns)]).style
    assert fit.max_speed == FIT_BOUNDS["max_speed"][1]
    for name, (low, high) in FIT_BOUNDS.items():
        assert low <= getattr(fit, name) <= high, name
    none = fit_partner("reactive", [])
    assert none.style == DrivingStyle() and none.describe()["fitted"] == []


# -- replay ------------------------------------------------------------------------------------
def test_replay_reproduces_the_recorded_commands_and_with_them_the_trial() -> None:
    with World(WorldConfig(), seed=2) as world:
        recorded = world_trial(world, ReactivePartner(LIVELY), 12.0, 5)
        replay = fit_partner("replay", [PartnerTrace.from_snapshots(recorded)])
        assert isinstance(replay, ReplayPartner)
        replayed = world_trial(world, replay, 12.0, 5)
    assert [s.command for s in replayed] == [s.command for s in recorded]
    assert replayed == recorded  # open-loop, same world, same gene: the same trial
    assert any(s.command.sound for s in recorded)


def test_replay_loops_a_short_trace_and_the_seed_picks_the_trace() -> None:
    traces = [kinematic_trace(LIVELY, seed, 5.0) for seed in range(3)]
    replay = ReplayPartner(traces)
    picks = set()
    for seed in range(12):
        replay.reset(seed)
        picks.add(replay.picked)
        trace = traces[replay.picked]
        me = body(0.0, 0.0, 0.0)
        for k in (0, 37, 99, 100, 101, 250):  # 100 ticks to a trace: ticks 100, 101 loop
            got = replay.command(ParticipantView(k, k * DT, me, me))
            row = k % len(trace)
            assert got == HumanCommand(float(trace.cmd_vx[row]), float(trace.cmd_vy[row]),
                                       float(trace.cmd_yaw_rate[row]), bool(trace.cmd_sound[row]),
                                       bool(trace.cmd_charge[row]))  # fmt: skip
        again = ReplayPartner(traces)
        again.reset(seed)
        assert again.picked == replay.picked
    assert picks == {0, 1, 2}
    described = json.loads(json.dumps(replay.describe()))
    assert described["traces"] == 3 and described["seconds"] == pytest.approx([5.0] * 3)


def test_replay_without_traces_drives_as_builtin_and_says_so() -> None:
    replay, builtin = fit_partner("replay", []), fit_partner("builtin", [])
    views = [
        ParticipantView(k, k * DT, body(-1.5, 0.3, 0.2), body(1.0, 0.0, 0.0)) for k in range(400)
    ]
    replay.reset(9)
    builtin.reset(9)
    assert [replay.command(v) for v in views] == [builtin.command(v) for v in views]
    described = replay.describe()
    assert described["kind"] == "replay" and described["fallback"] == "builtin"
    assert described["traces"] == 0


# -- every kind --------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", PARTNER_KINDS)
def test_same_traces_and_seed_give_the_same_commands(kind: str) -> None:
    traces = [kinematic_trace(LIVELY, seed, 20.0) for seed in range(3)]
    views = [ParticipantView(k, k * DT, body(-1.5 + 0.002 * k, 0.3, 0.01 * k), body(1.0, 0.2, 0.0))
             for k in range(600)]  # fmt: skip

    def drive(seed: int) -> list[HumanCommand]:
        partner = fit_partner(kind, traces)
        partner.reset(seed)
        return [partner.command(v) for v in views]

    first = drive(4)
    assert drive(4) == first
    others = [drive(seed) for seed in range(8)]
    assert any(o != first for o in others)  # the seed matters (timers, orbit, trace)
    partner = fit_partner(kind, traces)
    assert partner.kind == kind
    assert json.loads(json.dumps(partner.describe()))["kind"] == kind


def test_run_behaviour_is_deterministic_across_worlds() -> None:
    traces = [kinematic_trace(LIVELY, 0, 10.0)]
    config = WorldConfig(sonar_noise=0.01, start_jitter=0.05)  # the world's randomness too
    first = {}
    for kind in ("replay", "reactive"):
        runs = []
        for _ in range(2):
            with World(config, seed=11) as world:
                runs.append(run_behaviour(world, GENOME, fit_partner(kind, traces), 8.0, 3))
        assert runs[0] == runs[1]
        assert runs[0]["duration_s"] == pytest.approx(8.0)
        first[kind] = runs[0]
    assert first["replay"] != first["reactive"]  # open-loop and closed-loop drive apart
    with World(config, seed=11) as world:
        partner = fit_partner("reactive", traces)
        other = run_behaviour(world, GENOME, partner, 8.0, 4)
        again = run_behaviour(world, GENOME, partner, 8.0, 3)
        with pytest.raises(ValueError, match="seconds > 0"):
            run_behaviour(world, GENOME, partner, 0.0, 3)
    assert other != first["reactive"]  # another trial seed, another trial
    assert again == first["reactive"]  # a reused world carries nothing over


# -- traces ------------------------------------------------------------------------------------
def test_trace_reads_the_telemetry_files_columns(tmp_path: Path) -> None:
    with World(WorldConfig(), seed=0) as world:
        snaps = world_trial(world, fit_partner("builtin", []), 3.0, 0)
    writer = TelemetryWriter(tmp_path, "g000-t00", {"generation": 0, "trial": 0}, 25)
    for snap in snaps:
        writer.append(snap)
    writer.close()
    writer.publish()
    table = pq.read_table(writer.final)
    from_file = PartnerTrace.from_columns({n: table[n].to_numpy() for n in table.column_names})
    direct = PartnerTrace.from_snapshots(snaps)
    for f in fields(PartnerTrace):
        assert np.array_equal(getattr(from_file, f.name), getattr(direct, f.name)), f.name
    assert from_file.cmd_sound.dtype == bool and len(from_file) == 60
    assert from_file.start == pytest.approx(0.0) and from_file.duration == pytest.approx(3.0)
    with pytest.raises(ValueError):
        from_file.t[0] = 1.0  # read-only


def test_bad_traces_are_refused_with_one_line_errors() -> None:
    good = kinematic_trace(LIVELY, 0, 2.0)
    columns = {name: getattr(good, name) for name in TRACE_COLUMNS}

    def refused(change: dict, match: str) -> None:
        with pytest.raises(ValueError, match=match) as info:
            PartnerTrace.from_columns({**columns, **change})
        assert "\n" not in str(info.value)

    refused({"human_x": columns["human_x"][:-1]}, "human_x has 39 ticks, t has 40")
    refused({"robot_y": np.where(np.arange(40) == 7, np.nan, columns["robot_y"])}, "not finite")
    refused({"cmd_vx": np.full(40, np.inf)}, "cmd_vx holds a value that is not finite")
    refused({"t": columns["t"][::-1].copy()}, "rise strictly")
    refused({"t": np.zeros((40, 1))}, "1-D")
    refused({"cmd_sound": ["yes"] * 40}, "not numeric")
    refused({name: columns[name][:1] for name in TRACE_COLUMNS}, "at least 2 ticks")
    with pytest.raises(ValueError, match="lacks telemetry column.*cmd_charge"):
        PartnerTrace.from_columns({k: v for k, v in columns.items() if k != "cmd_charge"})
    with pytest.raises(ValueError, match="unknown partner kind 'mimic'; one of: builtin"):
        fit_partner("mimic", [good])
    with pytest.raises(ValueError, match="partner trace 1 is a dict"):
        fit_partner("reactive", [good, columns])  # type: ignore[list-item]
    with pytest.raises(ValueError, match="non-negative integer"):
        fit_partner("builtin", []).reset(-1)

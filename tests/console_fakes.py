"""Test doubles for the console's protocol tests: synthetic snapshots (no pybullet) and a
scripted front end that drives an ExperimentProtocol through whole sessions."""

from __future__ import annotations

import math
from typing import Any

from console.config import ExperimentConfig
from console.protocol import (
    ExperimentProtocol,
    QuestionnaireStep,
    RatingStep,
    SessionDone,
    TrialStep,
)
from console.run import clocks
from sim.types import Events, HumanCommand, RobotState, Sensors, Snapshot

DT = 0.05


class FakeClock(clocks.FakeClock):
    """The console's hand-moved clock, starting well away from zero like a monotonic clock."""

    def __init__(self, start: float = 1000.0) -> None:
        super().__init__(start)


def small_config(**overrides: Any) -> ExperimentConfig:
    """Few generations, short trials, a small pool: whole sessions in well under a second."""
    base = {
        "protocol.generations": 3,
        "protocol.trial_seconds": 1.0,
        "evolution.pool_size": 10,
        "evolution.som_epochs": 5,
        "questionnaire.every": 2,
        # These scripts answer the instant a prompt appears; the settle time has its own tests.
        "protocol.settle_seconds": 0.0,
    }
    base.update(overrides)
    return ExperimentConfig().with_overrides(base)


def snapshot(tick: int, genome_sum: float = 0.0, sound: bool = False) -> Snapshot:
    """A plausible snapshot at `tick`; the robot's motion depends on the genome."""
    t = tick * DT
    robot_x = 1.5 - 0.1 * t * math.tanh(genome_sum)
    state = dict(vx=0.0, vy=0.0, yaw_rate=0.0, neck=0.0, eye_left=0.0, eye_right=0.0)
    return Snapshot(
        tick=tick,
        t=t,
        human=RobotState(x=-1.5, y=0.0, yaw=0.0, battery=1.0, **state),
        robot=RobotState(x=robot_x, y=0.1 * t, yaw=math.pi, battery=1.0 - 0.01 * t, **state),
        sensors=Sensors(3.0, 3.0, 3.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        motor={"neck": 0.1 * tick},
        command=HumanCommand(vx=0.2, sound=sound),
        events=Events(sound=sound),
    )


def run_trial(proto: ExperimentProtocol, clock: FakeClock, end_after: int | None = None) -> int:
    """Start the next trial and feed ticks until the time limit (or `end_after` ticks)."""
    step = proto.start_trial()
    g = float(step.genome.sum())
    tick = 0
    while True:
        tick += 1
        clock.advance(DT)
        if not proto.record_tick(snapshot(tick, g, sound=tick == 3)):
            return tick
        if end_after is not None and tick >= end_after:
            proto.end_trial()
            return tick


def rating_for(step: RatingStep) -> float:
    """A deterministic rating from the trial's features."""
    return float(min(1.0, max(0.0, 0.5 + 0.3 * math.tanh(step.features["approach_trend"] * 10))))


def drive(proto: ExperimentProtocol, clock: FakeClock, max_steps: int | None = None) -> int:
    """Drive the session to its end (or for `max_steps` steps); returns steps taken."""
    steps = 0
    while max_steps is None or steps < max_steps:
        step = proto.next_step()
        if isinstance(step, SessionDone):
            break
        if isinstance(step, TrialStep):
            run_trial(proto, clock, end_after=10 if step.trial % 2 else None)
        elif isinstance(step, RatingStep):
            clock.advance(0.7)
            proto.submit_rating(rating_for(step))
        elif isinstance(step, QuestionnaireStep):
            clock.advance(0.3)
            proto.submit_answer(step.item.id, 10.0 * (step.position % 10))
        steps += 1
    return steps

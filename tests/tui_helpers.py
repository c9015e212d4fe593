"""Shared pieces of the TUI tests: a small kinematic stand-in for `sim.World` (fast, and
independent of the physics), a short session config, and a protocol on a fake clock."""

from __future__ import annotations

import asyncio
import functools
import math
from collections.abc import Callable, Coroutine
from pathlib import Path
from typing import Any

import numpy as np

from console.config import load_config
from console.protocol import ExperimentProtocol
from console.run.clocks import FakeClock
from console.run.opening import DemoSettings
from console.tui.app import ConsoleApp, create_app
from console.tui.screens.summary_screen import SummaryScreen
from sim.types import Events, HumanCommand, RobotState, Sensors, Snapshot

SHORT = {
    "protocol.generations": 2,
    "protocol.trial_seconds": 3.0,
    "evolution.pool_size": 6,
    "evolution.n_rated": 2,
    "questionnaire.every": 1,
    # Keys pressed with the fake clock standing still, trials ended at once: the settle time
    # and the minimum trial time have their own tests.
    "protocol.settle_seconds": 0.0,
    "protocol.min_trial_seconds": 0.0,
}


class KinematicWorld:
    """The `sim.World` interface on plain kinematics: the participant's robot integrates its
    command in its own frame; the program robot circles the centre; touching raises contact."""

    control_dt = 0.05

    def __init__(self, world_config: Any = None, seed: int = 0) -> None:
        self.config = world_config
        self.closed = False
        self.resets = 0

    def reset(self, genome: np.ndarray, trial_seed: int | None = None) -> Snapshot:
        self.resets += 1
        self.tick = 0
        self.human = [-2.0, 0.0, 0.0]
        self.phase = float(np.sum(genome)) % 1.0
        return self._snapshot(HumanCommand(), Events())

    def step(self, command: HumanCommand) -> Snapshot:
        self.tick += 1
        x, y, yaw = self.human
        dt = self.control_dt
        c, s = math.cos(yaw), math.sin(yaw)
        x += (command.vx * c - command.vy * s) * dt
        y += (command.vx * s + command.vy * c) * dt
        self.human = [max(-3.5, min(3.5, x)), max(-3.5, min(3.5, y)), yaw + command.yaw_rate * dt]
        robot = self._robot()
        contact = math.hypot(robot.x - self.human[0], robot.y - self.human[1]) < 0.8
        events = Events(sound=command.sound, charge=command.charge, contact=contact)
        return self._snapshot(command, events)

    def _robot(self) -> RobotState:
        a = self.phase * 2 * math.pi + 0.2 * self.tick * self.control_dt
        return RobotState(
            1.5 * math.cos(a),
            1.5 * math.sin(a),
            a + math.pi / 2,
            0,
            0,
            0,
            0.3,
            0.1,
            -0.1,
            max(0.0, 1.0 - 0.01 * self.tick * self.control_dt),
        )

    def _snapshot(self, command: HumanCommand, events: Events) -> Snapshot:
        x, y, yaw = self.human
        return Snapshot(
            tick=self.tick,
            t=self.tick * self.control_dt,
            human=RobotState(x, y, yaw, command.vx, command.vy, command.yaw_rate, 0, 0, 0, 1.0),
            robot=self._robot(),
            sensors=Sensors(*([0.0] * 10)),
            command=command,
            events=events,
        )

    def close(self) -> None:
        self.closed = True


def short_demo(subject: str) -> DemoSettings:
    """A one-generation demo of two short trials and a questionnaire, answered quickly."""
    return DemoSettings(
        subject=subject,
        overrides={
            "protocol.generations": 1,
            "protocol.trial_seconds": 2.0,
            "evolution.pool_size": 4,
            "evolution.n_rated": 2,
            "questionnaire.every": 1,
        },
        think_s=0.2,
    )


async def run_demo(data: Path, subject: str) -> Path:
    """Run a `short_demo` of `subject` through the console to its summary; its session folder."""
    clock = FakeClock()
    app = create_app(
        data_dir=data,
        demo=short_demo(subject),
        clock=clock,
        world_factory=KinematicWorld,
        transition_s=0.5,
    )
    async with app.run_test(size=(80, 24)) as pilot:
        for _ in range(100):
            if isinstance(app.screen, SummaryScreen):
                break
            advance_frames(app, clock, 0.2)
            await pilot.pause()
        assert isinstance(app.screen, SummaryScreen)
        assert app.protocol is not None
        return app.protocol.session_dir


def short_protocol(
    data: Path, clock: FakeClock, condition: str = "hmhe", participant: str = "P01", **over: Any
) -> ExperimentProtocol:
    config = load_config(None, {**SHORT, **over})
    return ExperimentProtocol.create(
        data, participant, condition, config, 7, clock=clock, wall_clock=lambda: 1.7e9
    )


def short_session(data: Path, **over: Any) -> tuple[ConsoleApp, ExperimentProtocol, FakeClock]:
    """A console running a fresh `short_protocol` session (config overrides `over`) on a
    `KinematicWorld`: the app, its protocol and the clock the test moves."""
    clock = FakeClock()
    proto = short_protocol(data, clock, **over)
    app = create_app(data_dir=data, protocol=proto, clock=clock, world_factory=KinematicWorld)
    return app, proto, clock


def advance_frames(app: ConsoleApp, clock: FakeClock, seconds: float, fps: float = 20.0) -> None:
    """Move the clock through `seconds` at `fps`, running one app frame at each step."""
    for _ in range(round(seconds * fps)):
        clock.advance(1.0 / fps)
        app.frame()


def sync(test: Callable[..., Coroutine[Any, Any, None]]) -> Callable[..., None]:
    """Run an async Pilot test under plain pytest (no asyncio plugin is installed)."""

    @functools.wraps(test)
    def run(*args: Any, **kwargs: Any) -> None:
        asyncio.run(test(*args, **kwargs))

    return run

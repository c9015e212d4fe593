"""A participant cannot tell HMHE in behaviour space from plain IEC by waiting times: the screen
between generations lasts `protocol.transition_seconds` in both, however long HMHE's background
runs take within it, and no key shortens it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from tui_helpers import KinematicWorld, advance_frames, short_protocol, sync

from console.behaviour.runs import BEHAVIOUR_FEATURES, BehaviourResult
from console.protocol import BehaviourRequest
from console.run.clocks import FakeClock
from console.tui.app import create_app
from console.tui.screens.rating_screen import RatingScreen
from console.tui.screens.ready_screen import ReadyScreen
from console.tui.screens.transition_screen import TransitionScreen
from console.tui.screens.trial_screen import TrialScreen

FLOOR = 3.0
BEHAVIOUR = {
    "evolution.estimation_space": "behaviour",
    "evolution.selection_space": "behaviour",
    "evolution.som_radius": 1,
    "protocol.transition_seconds": FLOOR,
    "protocol.trial_seconds": 3.0,
    "questionnaire.every": 0,
}


class DelayedRunner:
    """Features (a smooth function of the genes) that take `delay` seconds of the app's clock."""

    def __init__(self, clock: FakeClock, delay: float) -> None:
        self.clock, self.delay = clock, delay
        self.request: BehaviourRequest | None = None
        self.ready_at = 0.0
        self.started: list[float] = []

    def start(self, request: BehaviourRequest) -> None:
        self.request, self.ready_at = request, self.clock() + self.delay
        self.started.append(self.clock())

    def result(self, wait: bool = False) -> BehaviourResult | None:
        if self.request is None or self.clock() < self.ready_at:
            return None
        genes = np.asarray(self.request.genes)
        columns = [np.tanh(genes[:, j::12].sum(1)) for j in range(len(BEHAVIOUR_FEATURES))]
        request, self.request = self.request, None
        return BehaviourResult(
            request.step_id,
            request.generation,
            BEHAVIOUR_FEATURES,
            np.stack(columns, 1).tolist(),
            {"kind": "test"},
            0.0,
        )

    def close(self) -> None:
        self.request = None


async def transition_seconds(data: Path, condition: str, delay: float) -> list[float]:
    """Play a 3-generation session; how long each between-generations screen lasted."""
    clock = FakeClock()
    proto = short_protocol(data, clock, condition, **{"protocol.generations": 3, **BEHAVIOUR})
    runner = DelayedRunner(clock, delay)
    app = create_app(
        data_dir=data,
        protocol=proto,
        clock=clock,
        world_factory=KinematicWorld,
        behaviour_runner=lambda: runner,
    )
    lasted: list[float] = []
    async with app.run_test(size=(80, 24)) as pilot:
        for _ in range(400):
            screen = app.screen
            if isinstance(screen, ReadyScreen):
                await pilot.press("space")
            elif isinstance(screen, TrialScreen):
                # As in a study, a generation's trials outlast its own runs (bench_behaviour).
                advance_frames(app, clock, 2.9)
                await pilot.press("enter")
            elif isinstance(screen, RatingScreen):
                await pilot.press("6", "enter")
            elif isinstance(screen, TransitionScreen):
                began = clock()
                while isinstance(app.screen, TransitionScreen):
                    await pilot.press("enter", "space")  # a participant's keys change nothing
                    advance_frames(app, clock, 0.05)
                    await pilot.pause()
                lasted.append(clock() - began)
                continue
            else:
                break
            await pilot.pause()
    assert proto.status == "complete"
    assert (len(runner.started) > 0) == (condition == "hmhe")
    return lasted


@sync
async def test_the_transition_lasts_the_same_in_both_conditions(tmp_path: Path) -> None:
    hmhe = await transition_seconds(tmp_path / "h", "hmhe", delay=FLOOR - 1.0)
    iec = await transition_seconds(tmp_path / "i", "iec", delay=FLOOR - 1.0)
    assert len(hmhe) == len(iec) == 3
    assert hmhe == pytest.approx(iec, abs=0.11)
    assert all(FLOOR <= t <= FLOOR + 0.11 for t in hmhe)


@sync
async def test_runs_longer_than_the_floor_show_as_a_longer_transition(tmp_path: Path) -> None:
    """Why the floor must be set above the runs' time (bench/bench_behaviour.py measures it)."""
    hmhe = await transition_seconds(tmp_path / "h", "hmhe", delay=FLOOR + 2.0)
    assert max(hmhe) >= FLOOR + 1.0

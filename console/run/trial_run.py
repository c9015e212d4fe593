"""The one trial loop: a `TrialStep` of the protocol run in a world, tick by tick.

`TrialRun.start` begins the trial with the protocol and resets the world; each `tick()` steps the
world with the driver's command (the driver is given the last snapshot's `participant_view()`:
what a person at the console perceives, never the program robot's sensors), hands the snapshot
to the protocol (`record_tick`, which ends the trial at the time limit) and ends it when the
driver wants to rate and the protocol allows (`can_end_trial`). The headless runner calls
`run_to_end`; the Textual console calls `tick()` for each world step its pacer says is due and
draws `snapshot` in between.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import numpy as np

from console.protocol import (
    ENDED_BY_PARTICIPANT,
    ENDED_BY_TIME_LIMIT,
    ExperimentProtocol,
    TrialStep,
)
from console.run.player import Driver
from sim.types import HumanCommand, Snapshot

# How many ticks pass between two looks at a stop request (a look may read a shared event).
STOP_CHECK_TICKS = 20


class World(Protocol):
    """What a trial uses of `sim.World`."""

    @property
    def control_dt(self) -> float: ...
    def reset(self, genome: np.ndarray, trial_seed: int | None = None) -> Snapshot: ...
    def step(self, command: HumanCommand) -> Snapshot: ...
    def close(self) -> None: ...


class TrialRun:
    """One trial in progress (build it with `start`)."""

    def __init__(
        self,
        protocol: ExperimentProtocol,
        world: World,
        step: TrialStep,
        driver: Driver,
        on_step: Callable[[], None] | None = None,
    ) -> None:
        self.protocol = protocol
        self.world = world
        self.step = step
        self.driver = driver
        self.on_step = on_step
        self.ticks = 0
        self.ended_by: str | None = None
        # The reset snapshot is drawn but not recorded: the protocol logs world steps.
        self.snapshot = world.reset(step.genome, trial_seed=step.world_seed)

    @classmethod
    def start(
        cls,
        protocol: ExperimentProtocol,
        world: World,
        step: TrialStep,
        driver: Driver,
        *,
        ready_s: float | None = None,
        on_step: Callable[[], None] | None = None,
    ) -> TrialRun | None:
        """Begin `step` (its ready screen waited `ready_s`); None when the protocol refused it
        as stale (started already): the front end shows what is due instead.

        on_step: called after each world step, before the tick is recorded (the headless
        runner moves its simulated clock there)."""
        if protocol.start_trial(step.step_id, ready_s=ready_s) is None:
            return None
        return cls(protocol, world, step, driver, on_step)

    @property
    def ended(self) -> bool:
        return self.ended_by is not None

    def tick(self) -> bool:
        """One world step; False once the trial has ended (time limit or the driver)."""
        if self.ended:
            return False
        self.snapshot = self.world.step(self.driver.command(self.snapshot.participant_view()))
        self.ticks += 1
        if self.on_step is not None:
            self.on_step()
        if not self.protocol.record_tick(self.snapshot):
            self.ended_by = ENDED_BY_TIME_LIMIT
        elif (
            self.driver.wants_to_rate(self.snapshot.participant_view())
            and self.protocol.can_end_trial
        ):
            self.end()
        return not self.ended

    def end(self) -> bool:
        """The participant asks to rate: True when the protocol ended the trial (it refuses
        before `protocol.min_trial_seconds`, journalling the refusal)."""
        if self.ended:
            return True
        self.protocol.end_trial(step_id=self.step.step_id)
        if not self.protocol.trial_in_progress:
            self.ended_by = ENDED_BY_PARTICIPANT
        return self.ended

    def run_to_end(self, stop: object = None) -> bool:
        """Tick until the trial ends (True) or `stop` is true at a check (False: the trial is
        left unrated, to be run again)."""
        while self.tick():
            if self.ticks % STOP_CHECK_TICKS == 0 and stop:
                return False
        return True

"""Opening a session for the console: a new one (by hand or by the study plan), a resumed one,
or a demo with a simulated participant.

Each opener is a function of what the start screen asked; the console runs it and shows why it
failed (`OPEN_ERRORS`) in one line.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from console.config import load_config
from console.errors import ConsoleError
from console.plan.study_plan import check_new_session, next_condition
from console.protocol import ExperimentProtocol
from console.run.player import SimulatedPlayer

Clock = Callable[[], float]
# What opening a session from the console can fail with: shown as one line, never a traceback.
OPEN_ERRORS = (ConsoleError, OSError, ValueError)


@dataclass
class DemoSettings:
    """A demo session: a simulated participant drives and rates while you watch.

    Demo sessions are stored under DATA/demo (not DATA/sessions), so they never mix with a
    study's data. The short defaults show every screen in a few minutes.
    """

    subject: str = "socialite"
    condition: str = "hmhe"
    seed: int = 1
    overrides: dict[str, Any] = field(
        default_factory=lambda: {
            "protocol.generations": 3,
            "protocol.trial_seconds": 20.0,
            "evolution.pool_size": 14,
            "questionnaire.every": 2,
        }
    )
    think_s: float = 1.2  # how long the simulated participant "considers" each answer


def new_session(
    data_dir: Path,
    participant_id: str,
    condition: str,
    config_path: str | None,
    clock: Clock,
    wall_clock: Clock,
) -> ExperimentProtocol:
    """A participant's new session (refused as the study plan refuses it)."""
    check_new_session(data_dir, participant_id, condition)
    return ExperimentProtocol.create(
        data_dir,
        participant_id,
        condition,
        load_config(config_path),
        clock=clock,
        wall_clock=wall_clock,
    )


def planned_condition(data_dir: Path, participant_id: str) -> str:
    """The participant's next condition by the study plan (ConsoleError when none is left)."""
    condition = next_condition(data_dir, participant_id)
    if condition is None:
        raise ConsoleError(f"{participant_id} has done every condition of the plan")
    return condition


def reopen_session(session_dir: Path, clock: Clock, wall_clock: Clock) -> ExperimentProtocol:
    return ExperimentProtocol.reopen(session_dir, clock=clock, wall_clock=wall_clock)


def demo_session(
    data_dir: Path, demo: DemoSettings, clock: Clock, wall_clock: Clock
) -> ExperimentProtocol:
    """A demo's session, under DATA/demo."""
    return ExperimentProtocol.create(
        data_dir / "demo",
        "demo",
        demo.condition,
        load_config(None, demo.overrides),
        demo.seed,
        subject=demo.subject,
        clock=clock,
        wall_clock=wall_clock,
    )


def demo_player(demo: DemoSettings) -> SimulatedPlayer:
    """The demo's simulated participant (the demo's seed makes it the same one each time)."""
    return SimulatedPlayer.load(demo.subject, demo.seed)

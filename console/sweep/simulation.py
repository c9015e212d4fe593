"""`simulate`'s sessions as engine tasks: one task per (participant, condition), run on any
engine (in this process, a local pool, a cluster), and what came of them.

A session is `<participant>_<condition>`, seeded by the rule in `console.seeds` from the study
seed, so its tables are the same whatever engine or worker ran it. A store error (a full or
failing disk) stops the whole run, since every further session would fail too; any other error
fails its session alone.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from console.run.headless import SessionResult, simulated_session_id
from console.run.signals import StopRequest
from console.seeds import session_seed
from console.sweep.engines import Engine, OnNote, OnProgress
from console.sweep.grid import SessionPlan
from console.sweep.task import SessionTask, TaskResult

RUNNER = "console.sweep.session_store:run_simulated_session"


@dataclass
class SimulationOutcome:
    results: list[SessionResult] = field(default_factory=list)  # in the order they ended
    failures: list[tuple[str, str]] = field(default_factory=list)  # (session id, one line)
    fatal: str | None = None  # the store error that stopped the run


def simulation_tasks(
    jobs: Sequence[tuple[str, str]],
    data_dir: str,
    config: dict[str, Any],
    subject: str,
    seed: int,
    *,
    resume: bool,
) -> list[SessionTask]:
    """One task per (participant, condition) pair; `config` is `ExperimentConfig.to_dict()`."""
    return [
        SessionTask(
            data_dir=data_dir,
            plan=SessionPlan(
                session_id=simulated_session_id(p, c),
                participant_id=p,
                cell_id="",
                condition=c,
                subject=subject,
                replicate=0,
                seed=session_seed(seed, p, c),
                study_seed=seed,
            ),
            config=config,
            runner=RUNNER,
            meta={"resume": resume},
        )
        for p, c in jobs
    ]


def run_simulation(
    tasks: Sequence[SessionTask],
    engine: Engine,
    stop: StopRequest,
    *,
    on_progress: OnProgress | None = None,
    on_session: Callable[[SessionResult], None] | None = None,
    on_note: OnNote = lambda message: None,
) -> SimulationOutcome:
    """Run the tasks until done or `stop`; `on_session` hears of each session as it ends."""
    outcome = SimulationOutcome()

    def on_result(result: TaskResult) -> None:
        if result.fatal:
            outcome.fatal = outcome.fatal or result.reason
            stop.set("a store error")
        elif not result.ok:
            outcome.failures.append((result.session_id, result.reason or result.error))
        else:
            outcome.results.append(result.detail)
            if on_session is not None:
                on_session(result.detail)

    engine.run(tasks, on_result, on_note, on_progress=on_progress, stop=stop)
    return outcome

"""Whole sessions with simulated participants, headless and as fast as the CPU allows.

`run_session` is one more front end of `console.protocol.ExperimentProtocol`: it steps the world
itself, lets a `sim` simulated participant drive, end the trial and rate, answers the
questionnaire through it, and hands every tick to the protocol. Time is simulated: the protocol's
clock advances by one control interval per tick, so durations are simulated seconds; a simulated
participant's response times were never measured and are stored as null. Its actions name their
steps (`step_id`) like a person's, so they pass the same stale-input rule.

Seeds (see `console.seeds`): for study seed K the session's seed is
derive_seed(K, participant_id, condition); the simulated participant's is
derive_seed(K, "participant", participant_id), the same person in both conditions. The tables
are therefore identical for the same arguments whatever the number of workers, and a session
killed at any point and resumed ends with the tables of an uninterrupted one (timestamps aside,
and the events table's lifecycle kinds listed in `console.protocol.LIFECYCLE_KINDS`).

A simulated session's id is `<participant>_<condition>` unless given.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import sim
from console.behaviour.keeper import BehaviourKeeper
from console.behaviour.runner import InlineRunner
from console.config import ExperimentConfig, check_condition
from console.errors import ConsoleError
from console.ids import check_participant_id
from console.protocol import (
    STATUS_COMPLETE,
    BehaviourWait,
    ComparisonStep,
    ExperimentProtocol,
    QuestionnaireStep,
    RatingStep,
    SessionDone,
    Step,
    TrialStep,
)
from console.run.clocks import FakeClock, SimulatedWallClock, wall_origin
from console.run.player import SimulatedPlayer
from console.run.signals import StopRequest
from console.run.trial_run import TrialRun
from console.seeds import participant_seed, session_seed
from console.store import session_meta, session_status, sessions_dir
from console.store.from_journal import derived_tables
from sim.participants import load_participant

ProgressCallback = Callable[[int, int], None]


@dataclass(frozen=True)
class SessionResult:
    """What one simulated session did."""

    session_id: str
    path: Path
    participant_id: str
    condition: str
    status: str  # complete | interrupted | ...
    ratings: int  # ratings given in this session (all runs together)
    generations: int  # generations completed
    mean_rating_last: float | None  # mean rating of the last completed generation
    max_fitness_last: float | None
    wall_s: float  # wall time of this run
    ticks: int  # control ticks stepped in this run
    skipped: bool = False  # already complete, nothing run
    resumed: bool = False


def simulated_session_id(participant_id: str, condition: str) -> str:
    return f"{participant_id}_{condition}"


def check_subject(subject: str, where: str = "--subject") -> None:
    """A one-line ConsoleError, `where: why`, if `subject` cannot be loaded as a simulated
    participant (a bad "module:Class" fails to import or names no class)."""
    try:
        load_participant(subject, 0)
    except (ValueError, ImportError, AttributeError, TypeError) as exc:
        raise ConsoleError(f"{where}: {exc}") from None


def run_session(
    data_dir: str | Path,
    participant_id: str,
    condition: str,
    subject: str = "approacher",
    config: ExperimentConfig | Mapping[str, Any] | None = None,
    seed: int = 0,
    *,
    session_id: str | None = None,
    resume: bool = False,
    on_rating: ProgressCallback | None = None,
    stop: StopRequest | None = None,
    meta: Mapping[str, Any] | None = None,
    session_dir: str | Path | None = None,
) -> SessionResult:
    """Run (or with `resume`, continue or skip) one simulated session; returns its result.

    Without `resume` an existing session folder is a ConsoleError. With it, a complete session
    is skipped, an interrupted one continued from its journal, a missing one started.
    `on_rating(done, total)` is called after every rating. When `stop` becomes true (a signal),
    the session is interrupted at the next tick, its tables flushed, and the result says so.
    config may be an ExperimentConfig or its `to_dict()`; `meta` adds keys to session.json.
    `session_dir` resumes that folder itself, wherever it is (a folder is its own identity).
    """
    check_participant_id(participant_id)
    check_condition(condition)
    sid = session_id or simulated_session_id(participant_id, condition)
    path = Path(session_dir) if session_dir is not None else sessions_dir(data_dir) / sid
    clock = FakeClock()
    status = session_status(path)
    if status is not None:
        if not resume:
            raise ConsoleError(f"session {path} exists (use --resume to continue it)")
        if config is not None:
            check_same_run(path, config, subject, seed)
        if status == STATUS_COMPLETE:
            return _result(path, participant_id, condition, 0.0, 0, skipped=True)
        wall = SimulatedWallClock(clock, wall_origin(session_meta(path)))
        proto = ExperimentProtocol.reopen(path, clock=clock, wall_clock=wall)
    else:
        proto = ExperimentProtocol.create(
            data_dir,
            participant_id,
            condition,
            _config(config),
            seed=session_seed(seed, participant_id, condition),
            session_id=sid,
            subject=subject,
            extra_meta={"study_seed": seed, **dict(meta or {})},
            clock=clock,
            wall_clock=SimulatedWallClock(clock, time.time()),
        )
    started = time.perf_counter()
    player = _player_loader(proto, participant_id, subject, seed)
    ticks = _run_saving(proto, clock, player, stop, on_rating)
    wall_s = time.perf_counter() - started
    return _result(path, participant_id, condition, wall_s, ticks, resumed=status is not None)


def _config(config: ExperimentConfig | Mapping[str, Any] | None) -> ExperimentConfig:
    if config is None:
        return ExperimentConfig()
    if isinstance(config, ExperimentConfig):
        return config
    return ExperimentConfig.from_dict(config)


def _player_loader(
    proto: ExperimentProtocol, participant_id: str, subject: str, seed: int
) -> Callable[[], SimulatedPlayer]:
    """The session's simulated participant, as it stood at its last rating or answer: the
    subject and study seed the session was started with win over the arguments."""
    subject = proto.meta.get("subject") or subject
    study_seed = int(proto.meta.get("study_seed", seed))
    return lambda: SimulatedPlayer.load(
        subject, participant_seed(study_seed, participant_id), proto.frontend_state
    )


def _run_saving(
    proto: ExperimentProtocol,
    clock: FakeClock,
    load_player: Callable[[], SimulatedPlayer],
    stop: StopRequest | None,
    on_rating: ProgressCallback | None,
) -> int:
    """Run the session's steps and close it; on any error save what can be saved (the first
    error is the one to report). Returns the ticks stepped."""
    try:
        # Inside the try: a participant that cannot be restored still ends the run it began.
        ticks = _run_steps(proto, clock, load_player(), stop, on_rating)
    except BaseException as exc:
        with contextlib.suppress(Exception):
            if proto.status == "running":
                proto.interrupt(f"{type(exc).__name__}: {exc}")
        with contextlib.suppress(Exception):
            proto.close()
        raise
    proto.close()
    return ticks


def _run_steps(
    proto: ExperimentProtocol,
    clock: FakeClock,
    player: SimulatedPlayer,
    stop: StopRequest | None,
    on_rating: ProgressCallback | None,
) -> int:
    """Every step due until the session is done or `stop` (then interrupted); the ticks
    stepped. Simulated time: the clock moves one control interval per world tick."""
    ticks = 0
    # Background runs of the pool, when the config wants them: here when the protocol waits for
    # them (nothing else runs meanwhile; the features are those a background process gives).
    behaviour = BehaviourKeeper(InlineRunner())
    with sim.World(proto.config.world, seed=proto.seed) as world:
        dt = world.control_dt
        while not stop:
            step = proto.next_step()
            if isinstance(step, SessionDone):
                return ticks
            if isinstance(step, BehaviourWait):
                behaviour.poll(proto, wait=True)
            elif isinstance(step, TrialStep):
                run = TrialRun.start(
                    proto, world, step, player.driver_for(step), on_step=lambda: clock.advance(dt)
                )
                assert run is not None  # nothing but this loop starts the session's trials
                run.run_to_end(stop)  # cut short by `stop`: the trial will be run again
                ticks += run.ticks
            else:
                _answer(proto, step, player)
                if isinstance(step, RatingStep) and on_rating is not None:
                    on_rating(*proto.progress)
    assert stop is not None
    proto.interrupt(stop.reason or "stopped")
    return ticks


def _answer(proto: ExperimentProtocol, step: Step, player: SimulatedPlayer) -> None:
    """Submit the simulated participant's answer to a rating, item or comparison step."""
    if isinstance(step, RatingStep):
        rating = player.rating(step)
        proto.submit_rating(
            rating.value,
            step_id=step.step_id,
            frontend_state=rating.frontend_state,
            participant_score=rating.participant_score,
        )
    elif isinstance(step, QuestionnaireStep):
        answer = player.answer(step)
        proto.submit_answer(
            step.item.id,
            answer.value,
            step_id=step.step_id,
            frontend_state=answer.frontend_state,
        )
    elif isinstance(step, ComparisonStep):
        proto.submit_comparison(player.choice(step), step_id=step.step_id)


def check_same_run(
    path: Path, config: ExperimentConfig | Mapping[str, Any], subject: str, seed: int
) -> None:
    """Resuming (or skipping) a session is only right for the run that started it."""
    meta = session_meta(path)
    if meta is None:
        raise ConsoleError(f"{path}: no session there")
    asked = config.to_dict() if isinstance(config, ExperimentConfig) else dict(config)
    stored = ExperimentConfig.from_dict(meta["config"]).to_dict()
    asked = ExperimentConfig.from_dict(asked).to_dict()
    diff = [
        f"{section}.{key}: {stored[section].get(key)!r} there, {value!r} asked"
        for section, values in asked.items()
        for key, value in values.items()
        if stored[section].get(key) != value
    ]
    if meta.get("subject") != subject:
        diff.append(f"subject: {meta.get('subject')!r} there, {subject!r} asked")
    if meta.get("study_seed", seed) != seed:
        diff.append(f"seed: {meta.get('study_seed')!r} there, {seed!r} asked")
    if diff:
        raise ConsoleError(
            f"session {path} was started by another run ({diff[0]}"
            + (f"; {len(diff) - 1} more" if len(diff) > 1 else "")
            + "); use another --data"
        )


def _result(
    path: Path,
    participant_id: str,
    condition: str,
    wall_s: float,
    ticks: int,
    *,
    skipped: bool = False,
    resumed: bool = False,
) -> SessionResult:
    meta = session_meta(path)
    assert meta is not None  # the session was just run or found
    tables = derived_tables(path)  # what the journal holds, whatever the files were last given
    gen_table, trial_table = tables.table("generations"), tables.table("trials")
    generations = gen_table.to_pylist() if gen_table is not None else []
    n_ratings = trial_table.num_rows if trial_table is not None else 0
    last = generations[-1] if generations else {}
    return SessionResult(
        session_id=str(meta["session_id"]),
        path=path,
        participant_id=participant_id,
        condition=condition,
        status=str(meta["status"]),
        ratings=n_ratings,
        generations=len(generations),
        mean_rating_last=last.get("mean_rating"),
        max_fitness_last=last.get("max_fitness"),
        wall_s=wall_s,
        ticks=ticks,
        skipped=skipped,
        resumed=resumed,
    )

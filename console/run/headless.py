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

from console.config import ExperimentConfig, check_condition
from console.errors import ConsoleError
from console.ids import check_participant_id
from console.protocol import (
    STATUS_COMPLETE,
    ComparisonStep,
    ExperimentProtocol,
    QuestionnaireStep,
    RatingStep,
    SessionDone,
    TrialStep,
)
from console.run.signals import StopRequest
from console.seeds import participant_seed, session_seed
from console.store import session_meta, session_status, sessions_dir

ProgressCallback = Callable[[int, int], None]


class ManualClock:
    """A clock the runner advances itself (simulated seconds)."""

    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now

    def advance(self, dt: float) -> None:
        self.now += dt


class SimulatedWallClock:
    """Epoch seconds that move with the simulated clock: ORIGIN + CLOCK(). A simulated
    session's timestamps then span what its durations say (wall_duration_s is the gap between
    a trial's started_at and ended_at), not the fraction of a second the CPU took."""

    def __init__(self, clock: ManualClock, origin: float) -> None:
        self.clock = clock
        self.origin = origin

    def __call__(self) -> float:
        return self.origin + self.clock()


def _wall_origin(meta: Mapping[str, Any] | None) -> float:
    """Now, or for a resumed session the last time it recorded, whichever is later (its
    simulated timestamps may run ahead of the real clock; the timeline must not go back)."""
    from datetime import datetime

    origin = time.time()
    for key in ("ended_at", "started_at", "created_at"):
        text = (meta or {}).get(key)
        if text:
            try:
                stamp = datetime.fromisoformat(str(text).replace("Z", "+00:00")).timestamp()
            except ValueError:
                continue
            return max(origin, stamp)
    return origin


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
    from sim.participants import load_participant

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
    from sim import World
    from sim.participants import load_participant
    from sim.types import HumanCommand

    sid = session_id or simulated_session_id(participant_id, condition)
    path = Path(session_dir) if session_dir is not None else sessions_dir(data_dir) / sid
    clock = ManualClock()
    resumed = False
    status = session_status(path)
    if status is not None:
        if not resume:
            raise ConsoleError(f"session {path} exists (use --resume to continue it)")
        if config is not None:
            check_same_run(path, config, subject, seed)
        if status == STATUS_COMPLETE:
            return _result(path, participant_id, condition, 0.0, 0, skipped=True)
        wall = SimulatedWallClock(clock, _wall_origin(session_meta(path)))
        proto = ExperimentProtocol.reopen(path, clock=clock, wall_clock=wall)
        resumed = True
    else:
        if config is None:
            config = ExperimentConfig()
        elif not isinstance(config, ExperimentConfig):
            config = ExperimentConfig.from_dict(config)
        proto = ExperimentProtocol.create(
            data_dir,
            participant_id,
            condition,
            config,
            seed=session_seed(seed, participant_id, condition),
            session_id=sid,
            subject=subject,
            extra_meta={"study_seed": seed, **dict(meta or {})},
            clock=clock,
            wall_clock=SimulatedWallClock(clock, time.time()),
        )
    subject = proto.meta.get("subject") or subject
    study_seed = int(proto.meta.get("study_seed", seed))
    started = time.perf_counter()
    ticks = 0
    answers: dict[int, list[float]] = {}
    try:
        # Inside the try: a participant that cannot be restored still ends the run it began.
        participant = load_participant(subject, participant_seed(study_seed, participant_id))
        if proto.frontend_state is not None:
            participant.load_state_dict(proto.frontend_state)
        with World(proto.config.world, seed=proto.seed) as world:
            dt = world.control_dt
            while True:
                if stop:
                    proto.interrupt(stop.reason or "stopped")
                    break
                step = proto.next_step()
                if isinstance(step, SessionDone):
                    break
                if isinstance(step, TrialStep) and step.practice:
                    # A simulated participant has nothing to learn: the practice robot runs
                    # its time with the participant's robot still (their state is untouched).
                    proto.start_trial()
                    snap = world.reset(step.genome, trial_seed=step.world_seed)
                    while proto.record_tick(world.step(HumanCommand())):
                        clock.advance(dt)
                        ticks += 1
                elif isinstance(step, TrialStep):
                    proto.start_trial()
                    participant.begin_trial(step.generation, step.trial)
                    snap = world.reset(step.genome, trial_seed=step.world_seed)
                    while True:
                        snap = world.step(participant.command(snap))
                        clock.advance(dt)
                        ticks += 1
                        if not proto.record_tick(snap):
                            break
                        if participant.wants_to_rate(snap) and proto.can_end_trial:
                            proto.end_trial(step.step_id)
                            break
                        if ticks % 20 == 0 and stop:
                            break  # the outer loop interrupts; the trial will be run again
                elif isinstance(step, RatingStep):
                    # The ground truth first: the taste in force when this trial is rated.
                    truth = participant.score(step.features)
                    rating = float(participant.rate(step.features))
                    proto.submit_rating(
                        rating,
                        step_id=step.step_id,
                        frontend_state=participant.state_dict(),
                        participant_score=None if truth is None else float(truth),
                    )
                    if on_rating is not None:
                        on_rating(*proto.progress)
                elif isinstance(step, ComparisonStep):
                    # A simulated participant weighs the subscales as it rated them: the one it
                    # rated higher contributed more (the first of the pair on a tie).
                    a, b = step.pair
                    chosen = a if step.answers[a] >= step.answers[b] else b
                    proto.submit_comparison(chosen, step_id=step.step_id)
                elif isinstance(step, QuestionnaireStep):
                    # One answer() call per administration (it draws from the participant's
                    # RNG); after a resume mid-questionnaire the restored state gives the same.
                    if step.generation not in answers:
                        # on each item's own step, as a participant's slider gives them
                        answers[step.generation] = [
                            float(item.snap(a))
                            for item, a in zip(
                                step.items, participant.answer(step.items), strict=True
                            )
                        ]
                    last = step.position == step.n_items - 1
                    proto.submit_answer(
                        step.item.id,
                        answers[step.generation][step.position],
                        step_id=step.step_id,
                        frontend_state=participant.state_dict() if last else None,
                    )
    except BaseException as exc:
        # Save what can be saved; the first error is the one to report.
        with contextlib.suppress(Exception):
            if proto.status == "running":
                proto.interrupt(f"{type(exc).__name__}: {exc}")
        with contextlib.suppress(Exception):
            proto.close()
        raise
    proto.close()
    return _result(
        path, participant_id, condition, time.perf_counter() - started, ticks, resumed=resumed
    )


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
    from console.store.from_journal import derived_tables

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

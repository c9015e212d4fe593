"""SessionState on its own: folding the journal a live protocol wrote gives the live protocol's
state, field by field, wherever the journal stops; unknown kinds change nothing."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from console_fakes import DT, FakeClock, run_trial, small_config, snapshot

import hmhe
from console.protocol import ExperimentProtocol, QuestionnaireStep, RatingStep
from console.protocol.state import FOLDED_KINDS, NO_CHANGE_KINDS, SessionState
from console.store.journal import read_journal


def new(tmp_path: Path) -> tuple[ExperimentProtocol, FakeClock]:
    clock = FakeClock()
    proto = ExperimentProtocol.create(
        tmp_path,
        "P01",
        "hmhe",
        small_config(**{"protocol.generations": 2, "questionnaire.every": 1}),
        seed=11,
        session_id="s",
        clock=clock,
        wall_clock=lambda: 1.7e9,
    )
    return proto, clock


def journal(proto: ExperimentProtocol) -> list[dict[str, Any]]:
    records, _, _ = read_journal(proto.session_dir / "journal.jsonl")
    return records


def folded(proto: ExperimentProtocol) -> SessionState:
    """A fresh state with every record of the protocol's journal folded in."""
    state = SessionState(proto.config, proto.condition, proto.state.instrument, hmhe)
    for record in journal(proto):
        state.apply(record)
    return state


def plain(value: Any) -> Any:
    """A field as comparable data (records as their JSON, arrays as lists, objects as fields)."""
    if isinstance(value, hmhe.EvolutionStrategy):
        return plain(value.state_dict())
    if isinstance(value, np.ndarray):
        return value.tolist()
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    if hasattr(value, "id"):  # an instrument's item
        return str(value.id)
    return json.loads(json.dumps(value))


FIELDS = [
    f.name
    for f in dataclasses.fields(SessionState)
    if f.name not in ("config", "instrument", "strategy_factory")
]


def assert_same_state(live: SessionState, replayed: SessionState) -> None:
    for name in FIELDS:
        assert plain(getattr(replayed, name)) == plain(getattr(live, name)), name


def rate(proto: ExperimentProtocol, clock: FakeClock, value: float = 0.5) -> None:
    clock.advance(0.4)
    assert proto.submit_rating(value)


def test_a_fresh_session_folds_to_the_live_state(tmp_path: Path) -> None:
    proto, _ = new(tmp_path)
    assert_same_state(proto.state, folded(proto))
    assert proto.state.ready == "session_start" and len(proto.state.asked) == 7
    proto.close()


def test_mid_trial_after_ratings_and_after_a_retraction(tmp_path: Path) -> None:
    proto, clock = new(tmp_path)
    run_trial(proto, clock)
    assert_same_state(proto.state, folded(proto))  # the trial ended, its rating due
    rate(proto, clock)
    assert_same_state(proto.state, folded(proto))
    proto.start_trial()
    for tick in range(1, 6):
        clock.advance(DT)
        proto.record_tick(snapshot(tick))
    assert proto.state.begun is not None and not proto.state.begun.ended
    assert_same_state(proto.state, folded(proto))  # mid-trial
    step = proto.retract_rating("wrong key")  # drops the trial in progress
    assert isinstance(step, RatingStep) and step.step_id.endswith("/again1")
    assert proto.state.restarts == {(0, 1): 1} and proto.state.begun is None
    assert_same_state(proto.state, folded(proto))
    rate(proto, clock, 0.9)
    assert proto.state.ratings == [0.9]
    assert_same_state(proto.state, folded(proto))
    proto.close()


def test_paused_and_mid_questionnaire(tmp_path: Path) -> None:
    proto, clock = new(tmp_path)
    for _ in range(7):
        run_trial(proto, clock)
        rate(proto, clock)
    assert proto.generation == 1  # told: the strategy is the one the record holds
    assert_same_state(proto.state, folded(proto))
    proto.pause("break")
    assert proto.state.paused and proto.state.pause_reason == "break"
    assert_same_state(proto.state, folded(proto))
    clock.advance(3.0)
    proto.resume()
    for _ in range(2):
        step = proto.next_step()
        assert isinstance(step, QuestionnaireStep)
        clock.advance(0.5)
        assert proto.submit_answer(step.item.id, 5.0)
    assert proto.questionnaire_back()
    q = proto.state.questionnaire
    assert q is not None and len(q.answers) == 1 and q.visits == 3
    assert_same_state(proto.state, folded(proto))
    proto.close()
    assert_same_state(proto.state, folded(proto))  # the interruption changes nothing


def test_a_whole_session_folds_to_the_live_state(tmp_path: Path) -> None:
    proto, clock = new(tmp_path)
    while proto.status == "running":
        step = proto.next_step()
        if isinstance(step, QuestionnaireStep):
            clock.advance(0.3)
            proto.submit_answer(step.item.id, 1.0)
        elif isinstance(step, RatingStep):
            rate(proto, clock)
        else:
            run_trial(proto, clock)
    assert proto.status == "complete" and proto.state.questionnaire is None
    assert_same_state(proto.state, folded(proto))
    kinds = {r["kind"] for r in journal(proto)}
    assert kinds <= FOLDED_KINDS | NO_CHANGE_KINDS  # every kind journalled has a stated rule
    proto.close()


@pytest.mark.parametrize("kind", ["a_kind_from_a_newer_version", "ignored_input", "note"])
def test_a_kind_that_says_nothing_of_where_the_session_stands_changes_nothing(
    tmp_path: Path, kind: str
) -> None:
    proto, clock = new(tmp_path)
    run_trial(proto, clock)
    rate(proto, clock)
    state = folded(proto)
    before = {name: plain(getattr(state, name)) for name in FIELDS}
    state.apply({"seq": 99, "kind": kind, "at": "2026-01-01T00:00:00Z", "generation": 0})
    assert {name: plain(getattr(state, name)) for name in FIELDS} == before
    proto.close()


def test_a_trial_cut_short_twice_is_counted_once(tmp_path: Path) -> None:
    """Killed mid-trial, reopened, killed again before the trial started again: the trial was
    begun once and cut short once."""
    proto, clock = new(tmp_path)
    run_trial(proto, clock)
    rate(proto, clock)
    proto.start_trial()
    proto.interrupt("signal")
    proto.close()
    for _ in range(2):
        proto = ExperimentProtocol.reopen(proto.session_dir, clock=clock, wall_clock=lambda: 1.7e9)
        step = proto.next_step()
        assert step.restarts == 1  # type: ignore[union-attr]
        proto.close()
    kinds = [r["kind"] for r in journal(proto)]
    assert kinds.count("trial_restarted") == 1

"""The stale-input rule, the slider's history and going back in the questionnaire, at the
protocol's boundary (no terminal): what a front end hands over is kept, or dropped and said so."""

from __future__ import annotations

import json

import pandas as pd
import pytest
from console_fakes import FakeClock, run_trial, small_config, snapshot

from console.protocol import ExperimentProtocol, QuestionnaireStep, RatingStep, TrialStep
from console.run.headless import run_session


def journal(proto, kind: str) -> list[dict]:
    lines = (proto.session_dir / "journal.jsonl").read_text().splitlines()
    return [r for r in map(json.loads, lines) if r["kind"] == kind]


def new(tmp_path, **over):
    clock = FakeClock()
    config = small_config(**{"protocol.settle_seconds": 0.3, **over})
    proto = ExperimentProtocol.create(tmp_path, "P01", "hmhe", config, 3, clock=clock)
    return proto, clock


def test_actions_name_their_step_and_stale_or_early_ones_are_ignored(tmp_path) -> None:
    proto, clock = new(tmp_path)
    first = proto.next_step()
    assert isinstance(first, TrialStep) and first.ready == "session_start"
    assert proto.start_trial(first.step_id, ready_s=2.0).step_id == first.step_id
    assert proto.start_trial(first.step_id) is None  # a second space: already started
    tick = 0
    while True:  # to the time limit
        tick += 1
        clock.advance(0.05)
        if not proto.record_tick(snapshot(tick)):
            break
    rating = proto.next_step()
    assert isinstance(rating, RatingStep) and rating.step_id == "g0/t0/rating"
    assert proto.end_trial(first.step_id) is None  # the trial is over: stale
    clock.advance(0.1)
    assert not proto.submit_rating(0.5, step_id=rating.step_id)  # 0.1 s: within the settle
    clock.advance(0.4)
    slider = [(clock() - 0.3, 0.7, "start"), (clock() - 0.1, 0.5, "left")]
    assert proto.submit_rating(0.5, step_id=rating.step_id, slider=slider)
    assert not proto.submit_rating(0.5, step_id=rating.step_id)  # the burst's second Enter
    reasons = [(r["action"], r["reason"]) for r in journal(proto, "ignored_input")]
    assert reasons == [
        ("start_trial", "stale"),
        ("end_trial", "no trial in progress"),
        ("rating", "settle"),
        ("rating", "stale"),
    ]
    assert journal(proto, "trial_started")[0]["ready_s"] == 2.0
    nxt = proto.next_step()
    assert isinstance(nxt, TrialStep) and nxt.ready is None and nxt.step_id == "g0/t1/trial"
    proto.abort("test")
    trials = pd.read_parquet(proto.session_dir / "trials.parquet")
    assert trials.rating_rt_s.tolist() == [pytest.approx(0.5)]
    assert trials.rating_first_move_s.tolist() == [pytest.approx(0.2)]
    moves = pd.read_parquet(proto.session_dir / "slider.parquet")
    assert moves[["prompt", "trial", "change", "value", "key"]].values.tolist() == [
        ["rating", 0, 0, 0.7, "start"],
        ["rating", 0, 1, 0.5, "left"],
    ]
    assert moves.t_s.tolist() == pytest.approx([0.2, 0.4])
    proto.close()


def test_going_back_replaces_an_answer_and_a_resume_rebuilds_the_same_tables(tmp_path) -> None:
    over = {"protocol.generations": 1, "questionnaire.every": 1, "evolution.n_rated": 2}
    proto, clock = new(tmp_path, **over)
    for _ in range(2):
        run_trial(proto, clock)
        clock.advance(1.0)
        assert proto.submit_rating(0.5, step_id=proto.next_step().step_id)
    step = proto.next_step()
    assert isinstance(step, QuestionnaireStep)
    assert not proto.questionnaire_back(step.step_id)  # nothing before the first item
    clock.advance(1.0)
    assert proto.submit_answer(step.item.id, 30.0, step_id=step.step_id)
    second = proto.next_step()
    clock.advance(1.0)
    assert proto.questionnaire_back(second.step_id)
    again = proto.next_step()
    assert again.item.id == step.item.id and again.step_id not in (step.step_id, second.step_id)
    clock.advance(0.2)  # within the settle time of the item shown again
    assert not proto.submit_answer(step.item.id, 60.0, step_id=again.step_id)
    clock.advance(1.0)
    assert not proto.submit_answer(step.item.id, 60.0, step_id=second.step_id)  # stale
    assert proto.submit_answer(step.item.id, 60.0, step_id=again.step_id)
    proto.interrupt("test")
    before = {t: pd.read_parquet(proto.session_dir / f"{t}.parquet") for t in ("questionnaire",)}
    proto.close()

    reopened = ExperimentProtocol.reopen(proto.session_dir, clock=clock)
    step = reopened.next_step()
    assert isinstance(step, QuestionnaireStep) and step.position == 1
    assert step.step_id == reopened.next_step().step_id
    reopened.interrupt("test")
    after = pd.read_parquet(reopened.session_dir / "questionnaire.parquet")
    pd.testing.assert_frame_equal(before["questionnaire"], after)
    assert after.score.tolist() == [60.0]
    events = pd.read_parquet(reopened.session_dir / "events.parquet")
    assert events.query("kind == 'answer_replaced'").value.tolist() == [30.0]
    assert (events.kind == "ignored_input").sum() == 3
    reopened.close()


def test_simulated_participants_answer_through_the_same_rule_with_no_response_times(
    tmp_path,
) -> None:
    config = small_config(**{"protocol.generations": 1, "questionnaire.every": 1})
    result = run_session(tmp_path, "S01", "hmhe", "socialite", config, seed=1)
    assert result.status == "complete"
    session = result.path
    trials = pd.read_parquet(session / "trials.parquet")
    answers = pd.read_parquet(session / "questionnaire.parquet")
    assert trials.rating_rt_s.isna().all() and answers.rt_s.isna().all()  # never measured
    assert len(pd.read_parquet(session / "slider.parquet")) == 0
    records = [json.loads(line) for line in (session / "journal.jsonl").open()]
    assert not [r for r in records if r["kind"] == "ignored_input"]


def test_the_practice_trial_comes_first_is_never_rated_and_is_not_given_twice(tmp_path) -> None:
    over = {"protocol.practice_seconds": 0.5, "protocol.generations": 1}
    proto, clock = new(tmp_path, **over)
    step = proto.next_step()
    assert step.practice and step.step_id == "practice" and step.ready == "session_start"
    other, _ = new(tmp_path / "iec", **over)  # the same robot in every session
    assert (other.next_step().genome == step.genome).all()
    other.close()
    proto.start_trial(step.step_id)
    ticks = run_trial_ticks(proto, clock)
    assert ticks == 10 and not proto.trial_in_progress  # its own time limit
    first = proto.next_step()
    assert isinstance(first, TrialStep) and not first.practice and first.ready == "practice"
    assert (first.generation, first.trial) == (0, 0)
    proto.interrupt("test")
    proto.close()
    again = ExperimentProtocol.reopen(proto.session_dir, clock=clock)
    assert not again.next_step().practice  # done before the interruption: not given again
    again.interrupt("test")
    events = pd.read_parquet(again.session_dir / "events.parquet")
    (practice,) = events.query("kind == 'practice'").itertuples()
    assert practice.value == pytest.approx(0.5)
    assert len(pd.read_parquet(again.session_dir / "trials.parquet")) == 0
    assert again.strategy.history == [] and again.progress[0] == 0  # nothing rated or told
    again.close()


def run_trial_ticks(proto, clock) -> int:
    """Feed ticks to the trial in progress until it ends; the number of ticks."""
    tick = 0
    while proto.trial_in_progress:
        tick += 1
        clock.advance(0.05)
        proto.record_tick(snapshot(tick))
    return tick


def test_a_simulated_session_runs_its_practice_with_the_participant_still(tmp_path) -> None:
    config = small_config(**{"protocol.generations": 1, "protocol.practice_seconds": 0.5})
    result = run_session(tmp_path, "S02", "iec", "approacher", config, seed=2)
    records = [json.loads(line) for line in (result.path / "journal.jsonl").open()]
    kinds = [r["kind"] for r in records]
    assert kinds.index("practice_ended") < kinds.index("trial_started")
    (ended,) = [r for r in records if r["kind"] == "practice_ended"]
    assert ended["ended_by"] == "time_limit" and ended["ticks"] == 10
    assert result.status == "complete" and result.ratings == 7


def test_nasa_tlx_asks_its_15_comparisons_and_scores_the_weighted_tlx(tmp_path) -> None:
    from console.protocol import ComparisonStep

    over = {"protocol.generations": 1, "questionnaire.every": 1, "evolution.n_rated": 2}
    proto, clock = new(tmp_path, **{**over, "questionnaire.instrument": "nasa-tlx"})
    for _ in range(2):
        run_trial(proto, clock)
        clock.advance(1.0)
        proto.submit_rating(0.5, step_id=proto.next_step().step_id)
    while isinstance(step := proto.next_step(), QuestionnaireStep):
        clock.advance(1.0)
        assert proto.submit_answer(step.item.id, 10.0 * (step.position + 1), step_id=step.step_id)
    pairs = []
    while isinstance(step := proto.next_step(), ComparisonStep):
        if step.position == 7:  # half way: a resume goes on with the same pair
            proto.interrupt("test")
            proto.close()
            proto = ExperimentProtocol.reopen(proto.session_dir, clock=clock)
            assert proto.next_step() == step
        assert not proto.questionnaire_back(step.step_id)  # the items are closed
        clock.advance(0.1)
        assert not proto.submit_comparison(step.pair[1], step_id=step.step_id)  # settle
        clock.advance(1.0)
        with pytest.raises(ValueError, match="not in the pair"):
            proto.submit_comparison("nothing", step_id=step.step_id)
        assert proto.submit_comparison(step.pair[1], step_id=step.step_id)
        assert not proto.submit_comparison(step.pair[1], step_id=step.step_id)  # stale
        pairs.append((*step.pair, step.pair[1]))
    assert len(pairs) == 15 and len({frozenset(p[:2]) for p in pairs}) == 15
    (done,) = journal(proto, "questionnaire_completed")
    expected = proto.config.load_instrument().score(
        {i: 10.0 * (n + 1) for n, i in enumerate(proto.config.load_instrument().item_ids)},
        comparisons=pairs,
    )
    assert done["scores"]["weighted_tlx"] == pytest.approx(expected["weighted_tlx"])
    events = pd.read_parquet(proto.session_dir / "events.parquet")
    assert (events.kind == "tlx_comparison").sum() == 15
    assert proto.status == "complete"
    proto.close()


def test_a_simulated_participant_makes_the_tlx_comparisons_too(tmp_path) -> None:
    config = small_config(
        **{
            "protocol.generations": 2,
            "questionnaire.every": 2,
            "questionnaire.instrument": "nasa-tlx",
        }
    )
    result = run_session(tmp_path, "S03", "hmhe", "socialite", config, seed=3)
    records = [json.loads(line) for line in (result.path / "journal.jsonl").open()]
    assert sum(r["kind"] == "comparison" for r in records) == 15
    (done,) = [r for r in records if r["kind"] == "questionnaire_completed"]
    assert "weighted_tlx" in done["scores"] and result.status == "complete"

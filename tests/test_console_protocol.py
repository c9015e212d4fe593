"""The experiment protocol's rules, driven by a scripted front end with an injected clock."""

from __future__ import annotations

import json
import stat

import numpy as np
import pandas as pd
import pytest
from console_fakes import DT, FakeClock, drive, run_trial, small_config, snapshot

from console.errors import ConsoleError
from console.protocol import (
    ExperimentProtocol,
    ProtocolError,
    QuestionnaireStep,
    RatingStep,
    SessionDone,
    TrialStep,
)


def new(tmp_path, condition="hmhe", clock=None, **overrides):
    clock = clock or FakeClock()
    proto = ExperimentProtocol.create(
        tmp_path,
        "P01",
        condition,
        small_config(**overrides),
        seed=7,
        session_id="s",
        clock=clock,
        wall_clock=lambda: 1.7e9,
    )
    return proto, clock


def test_trials_follow_ask_order_with_the_pool_genomes(tmp_path) -> None:
    proto, clock = new(tmp_path)
    asked = list(proto.strategy.ask())
    population = proto.strategy.population.copy()
    seen = []
    for k in range(len(asked)):
        step = proto.next_step()
        assert isinstance(step, TrialStep) and step.trial == k and step.generation == 0
        assert step.n_trials == 7
        np.testing.assert_array_equal(step.genome, population[step.individual])
        seen.append(step.individual)
        run_trial(proto, clock)
        proto.submit_rating(0.5)
    assert seen == asked
    assert proto.generation == 1
    proto.close()


def test_time_limit_ends_the_trial_and_participant_can_end_it_after_minimum(tmp_path) -> None:
    proto, clock = new(tmp_path, **{"protocol.min_trial_seconds": 0.5})
    ticks = run_trial(proto, clock)
    assert ticks == 20  # 1.0 s at 20 Hz
    step = proto.next_step()
    assert isinstance(step, RatingStep) and step.ended_by == "time_limit"
    assert step.duration_s == pytest.approx(1.0)
    proto.submit_rating(0.4)
    proto.start_trial()
    for tick in range(1, 5):
        proto.record_tick(snapshot(tick))
    assert not proto.can_end_trial
    assert proto.end_trial() is None  # too early: ignored and journalled, never raised
    (ignored,) = journal_kind(proto, "ignored_input")
    assert ignored["action"] == "end_trial" and "min_trial" in ignored["reason"]
    for tick in range(5, 11):
        proto.record_tick(snapshot(tick))
    assert proto.can_end_trial
    assert proto.end_trial().ended_by == "participant"
    proto.close()


def test_bad_ratings_are_refused_and_nothing_recorded(tmp_path) -> None:
    proto, clock = new(tmp_path)
    run_trial(proto, clock)
    journal = (proto.session_dir / "journal.jsonl").read_bytes()
    for bad in (float("nan"), 1.5, -0.1, "x", None):
        with pytest.raises(ValueError, match="rating"):
            proto.submit_rating(bad)
    assert (proto.session_dir / "journal.jsonl").read_bytes() == journal
    assert isinstance(proto.next_step(), RatingStep)
    proto.close()


def test_rating_is_durable_in_the_journal_before_submit_returns(tmp_path) -> None:
    proto, clock = new(tmp_path)
    run_trial(proto, clock)
    clock.advance(2.5)
    proto.submit_rating(0.625)
    last = (proto.session_dir / "journal.jsonl").read_text().splitlines()[-1]
    rec = json.loads(last)
    assert rec["kind"] == "rating" and rec["rating"] == 0.625
    assert rec["rt_s"] == pytest.approx(2.5)
    proto.close()


def test_pause_is_logged_and_excluded_from_trial_and_response_times(tmp_path) -> None:
    proto, clock = new(tmp_path)
    proto.start_trial()
    for tick in range(1, 6):
        clock.advance(DT)
        proto.record_tick(snapshot(tick))
    proto.pause("break")
    with pytest.raises(ProtocolError, match="paused"):
        proto.record_tick(snapshot(6))
    clock.advance(30.0)
    assert proto.resume() == pytest.approx(30.0)
    for tick in range(6, 11):
        clock.advance(DT)
        proto.record_tick(snapshot(tick))
    proto.end_trial()
    clock.advance(1.0)
    proto.pause()
    assert proto.submit_rating(0.5) is False  # ignored while paused
    assert journal_kind(proto, "ignored_input")[-1]["reason"] == "paused"
    clock.advance(100.0)
    proto.resume()
    clock.advance(1.0)
    proto.submit_rating(0.5)
    proto.abort("test")
    trials = pd.read_parquet(proto.session_dir / "trials.parquet")
    row = trials.iloc[0]
    assert row.paused_s == pytest.approx(30.0)
    assert row.wall_duration_s == pytest.approx(10 * DT)
    assert row.duration_s == pytest.approx(0.5)
    assert row.rating_rt_s == pytest.approx(2.0)
    events = pd.read_parquet(proto.session_dir / "events.parquet")
    pauses = events[events.kind == "resume"]
    assert sorted(pauses.value.round(6)) == [30.0, 100.0]
    proto.close()


def test_questionnaire_after_every_kth_generation_item_by_item(tmp_path) -> None:
    proto, clock = new(tmp_path, **{"questionnaire.every": 2, "protocol.generations": 3})
    kinds = []
    while not isinstance(step := proto.next_step(), SessionDone):
        kinds.append((type(step).__name__, step.generation))
        if isinstance(step, TrialStep):
            run_trial(proto, clock)
        elif isinstance(step, RatingStep):
            proto.submit_rating(0.5)
        else:
            assert step.position == len(step.answers)
            assert proto.submit_answer("not-this-one", 1.0) is False  # stale: ignored
            with pytest.raises(ValueError):
                proto.submit_answer(step.item.id, 101.0)
            proto.submit_answer(step.item.id, float(step.position))
            last = json.loads((proto.session_dir / "journal.jsonl").read_text().splitlines()[-1])
            assert last["kind"] in ("answer", "questionnaire_completed", "ignored_input")
    questionnaires = [g for kind, g in kinds if kind == "QuestionnaireStep"]
    assert set(questionnaires) == {1} and len(questionnaires) == 14  # after generation 2 of 3
    assert proto.status == "complete"
    q = pd.read_parquet(proto.session_dir / "questionnaire.parquet")
    assert list(q.position) == list(range(14)) and list(q.score) == list(range(14))
    assert set(q.category.dropna()) and q.instrument.iloc[0] == "haga-workload"
    proto.close()


def test_whole_session_tables_and_files(tmp_path) -> None:
    proto, clock = new(tmp_path, **{"questionnaire.every": 1})
    drive(proto, clock)
    assert proto.status == "complete"
    d = proto.session_dir
    trials = pd.read_parquet(d / "trials.parquet")
    ind = pd.read_parquet(d / "individuals.parquet")
    gens = pd.read_parquet(d / "generations.parquet")
    tel = pd.read_parquet(d / "telemetry")  # one file per rated trial, read as one dataset
    assert len(trials) == 3 * 7 and len(ind) == 3 * 10 and len(gens) == 3
    assert set(trials.ended_by) == {"participant", "time_limit"}
    assert (ind.groupby("generation").representative.sum() == 7).all()
    assert set(ind.fitness_source) == {"manual", "estimated"}
    manual = ind[ind.representative]
    merged = manual.merge(trials, on=["generation", "individual"])
    np.testing.assert_allclose(merged.fitness, merged.rating_x)
    assert len(tel) == trials.ticks.sum()
    for col in ("trial", "t", "human_x", "robot_yaw", "robot_neck", "robot_battery", "cmd_vx"):
        assert col in tel.columns
    for name in ("session_id", "participant_id", "condition", "generation"):
        for table in ("trials", "individuals", "generations", "questionnaire", "events"):
            assert name in pd.read_parquet(d / f"{table}.parquet").columns
    meta = json.loads((d / "session.json").read_text())
    assert meta["status"] == "complete" and meta["ended_at"] and meta["versions"]["numpy"]
    assert stat.S_IMODE(d.stat().st_mode) == 0o700
    assert stat.S_IMODE((tmp_path / "sessions").stat().st_mode) == 0o700
    for f in d.iterdir():
        if f.is_file():
            assert stat.S_IMODE(f.stat().st_mode) == 0o600, f
    proto.close()
    with pytest.raises(ConsoleError, match="complete"):
        ExperimentProtocol.reopen(d)


def test_iec_rates_its_whole_pool_of_seven(tmp_path) -> None:
    proto, clock = new(tmp_path, condition="iec")
    assert proto.strategy.population.shape == (7, 28)
    drive(proto, clock)
    ind = pd.read_parquet(proto.session_dir / "individuals.parquet")
    assert ind.representative.all() and (ind.fitness_source == "manual").all()
    proto.close()


@pytest.fixture(scope="module")
def reference_session(tmp_path_factory):
    ref, ref_clock = new(tmp_path_factory.mktemp("ref"))
    drive(ref, ref_clock)
    ref.close()
    return ref.session_dir


# Cut with a rating due (3), mid-trial (8), at a generation boundary (14), mid-questionnaire (40).
@pytest.mark.parametrize("stop_after", [3, 8, 14, 40])
def test_reopen_continues_exactly_where_it_stopped(tmp_path, reference_session, stop_after):

    proto, clock = new(tmp_path / "cut")
    drive(proto, clock, max_steps=stop_after)
    if isinstance(proto.next_step(), TrialStep):
        proto.start_trial()  # cut mid-trial: this trial is run again on resume
        proto.record_tick(snapshot(1))
    before = proto.next_step()
    proto.interrupt("test")
    proto.close()
    assert json.loads((proto.session_dir / "session.json").read_text())["status"] == "interrupted"

    again = ExperimentProtocol.reopen(proto.session_dir, clock=clock, wall_clock=lambda: 1.7e9)
    after = again.next_step()
    # A trial that ended but was not rated is run again; anything else continues as it was.
    assert type(after) is (TrialStep if isinstance(before, RatingStep) else type(before))
    if isinstance(after, TrialStep):
        assert (after.generation, after.trial, after.individual) == (
            before.generation,
            before.trial,
            before.individual,
        )
        if isinstance(before, TrialStep):
            np.testing.assert_array_equal(after.genome, before.genome)
    drive(again, clock)
    again.close()
    tables = ("trials", "individuals", "generations", "questionnaire")
    for table in (*(f"{t}.parquet" for t in tables), "telemetry"):
        a = pd.read_parquet(reference_session / table)
        b = pd.read_parquet(again.session_dir / table)
        timing = [c for c in a.columns if c.endswith("_at") or c in ("restarts",)]
        pd.testing.assert_frame_equal(a.drop(columns=timing), b.drop(columns=timing))


def test_reopen_mid_questionnaire_continues_at_the_next_item(tmp_path) -> None:
    proto, clock = new(tmp_path, **{"questionnaire.every": 1})
    while not isinstance(proto.next_step(), QuestionnaireStep):
        drive(proto, clock, max_steps=1)
    for _ in range(5):
        drive(proto, clock, max_steps=1)
    proto.close()  # closing a running session marks it interrupted
    again = ExperimentProtocol.reopen(proto.session_dir, clock=clock)
    step = again.next_step()
    assert isinstance(step, QuestionnaireStep) and step.position == 5 and len(step.answers) == 5
    again.close()


def test_abort_saves_and_can_be_resumed(tmp_path) -> None:
    proto, clock = new(tmp_path)
    drive(proto, clock, max_steps=4)
    proto.abort("participant withdrew")
    meta = json.loads((proto.session_dir / "session.json").read_text())
    assert meta["status"] == "aborted" and meta["reason"] == "participant withdrew"
    assert len(pd.read_parquet(proto.session_dir / "trials.parquet")) == 2
    with pytest.raises(ProtocolError):
        proto.start_trial()
    proto.close()
    again = ExperimentProtocol.reopen(proto.session_dir, clock=clock)
    assert again.progress == (2, 21)
    again.close()


def test_a_session_is_in_use_by_one_process_only(tmp_path) -> None:
    proto, clock = new(tmp_path)
    with pytest.raises(ConsoleError, match="in use"):
        ExperimentProtocol.reopen(proto.session_dir)
    proto.close()


@pytest.mark.parametrize("bad", ["../evil", "a/b", "", "x y", "-rf", "P01;rm", "é", "a" * 65])
def test_path_trick_participant_ids_are_refused_before_any_file(tmp_path, bad) -> None:
    with pytest.raises(ConsoleError, match="invalid participant id"):
        ExperimentProtocol.create(tmp_path / "data", bad, "hmhe", small_config(), seed=1)
    assert not (tmp_path / "data").exists()


def _cut_journal_after(path, kind, nth=1):
    """Keep the journal up to and including the nth record of `kind` (a crash right after it)."""
    lines = path.read_text().splitlines(keepends=True)
    seen = 0
    for i, line in enumerate(lines):
        if json.loads(line)["kind"] == kind:
            seen += 1
            if seen == nth:
                path.write_text("".join(lines[: i + 1]))
                meta_path = path.parent / "session.json"
                meta = json.loads(meta_path.read_text())
                meta_path.write_text(json.dumps({**meta, "status": "running"}))
                return
    raise AssertionError(f"no {kind} #{nth}")


def _finished(tmp_path, **overrides):
    proto, clock = new(tmp_path, **overrides)
    drive(proto, clock)
    proto.close()
    return proto.session_dir, clock


def test_crash_between_the_last_rating_and_the_tell(tmp_path) -> None:
    folder, clock = _finished(tmp_path)
    reference = pd.read_parquet(folder / "individuals.parquet")
    _cut_journal_after(folder / "journal.jsonl", "rating", nth=7)
    again = ExperimentProtocol.reopen(folder, clock=clock)
    assert again.generation == 1 and isinstance(again.next_step(), TrialStep)
    ind = pd.read_parquet(folder / "individuals.parquet")
    pd.testing.assert_frame_equal(ind, reference[reference.generation == 0])
    again.close()


def test_crash_between_the_tell_and_the_questionnaire(tmp_path) -> None:
    folder, clock = _finished(tmp_path, **{"questionnaire.every": 1})
    _cut_journal_after(folder / "journal.jsonl", "generation_completed", nth=1)
    again = ExperimentProtocol.reopen(folder, clock=clock)
    step = again.next_step()
    assert isinstance(step, QuestionnaireStep) and step.generation == 0 and step.position == 0
    again.close()


def test_a_trial_cut_twice_counts_two_restarts(tmp_path) -> None:
    proto, clock = new(tmp_path)
    for _ in range(2):
        proto.start_trial()
        proto.record_tick(snapshot(1))
        proto.interrupt("cut")
        proto.close()
        proto = ExperimentProtocol.reopen(proto.session_dir, clock=clock)
    assert proto.next_step().restarts == 2
    run_trial(proto, clock)
    proto.submit_rating(0.5)
    proto.abort("done")
    assert list(pd.read_parquet(proto.session_dir / "trials.parquet").restarts) == [2]
    folder = proto.session_dir / "telemetry"
    assert [p.name for p in folder.iterdir()] == ["g000-t00.parquet"]  # no partial file left
    tel = pd.read_parquet(folder)
    assert len(tel) == 20 and list(tel.tick) == list(range(1, 21))
    proto.close()


def test_cut_during_the_questionnaire_after_the_last_generation(tmp_path) -> None:
    proto, clock = new(tmp_path, **{"protocol.generations": 2, "questionnaire.every": 1})
    while not (proto.generation == 2 and isinstance(proto.next_step(), QuestionnaireStep)):
        drive(proto, clock, max_steps=1)
    drive(proto, clock, max_steps=3)
    proto.interrupt("cut")
    proto.close()
    again = ExperimentProtocol.reopen(proto.session_dir, clock=clock)
    step = again.next_step()
    assert isinstance(step, QuestionnaireStep) and step.generation == 1 and step.position == 3
    drive(again, clock)
    assert again.status == "complete" and again.generation == 2
    again.close()
    kinds = [json.loads(x)["kind"] for x in (again.session_dir / "journal.jsonl").open()]
    assert kinds.count("generation_completed") == 2
    ind = pd.read_parquet(again.session_dir / "individuals.parquet")
    assert sorted(set(ind.generation)) == [0, 1] and len(ind) == 20


@pytest.mark.slow
def test_a_crash_after_any_journal_record_resumes_to_the_same_tables(tmp_path) -> None:
    """Kill the session right after each record in turn: every cut resumes, and the finished
    tables equal those of a session that was never interrupted (nothing lost, nothing twice)."""
    overrides = {"protocol.generations": 2, "questionnaire.every": 1, "evolution.pool_size": 8}
    folder, clock = _finished(tmp_path / "ref", **overrides)
    lines = (folder / "journal.jsonl").read_text().splitlines(keepends=True)
    reference = {t: pd.read_parquet(folder / f"{t}.parquet") for t in ("trials", "questionnaire")}
    kinds = set()
    for cut in range(1, len(lines)):
        kind = json.loads(lines[cut - 1])["kind"]
        if kind == "session_completed":
            continue
        kinds.add(kind)
        proto, clock = new(tmp_path / f"cut{cut}", **overrides)
        proto.close()
        journal = proto.session_dir / "journal.jsonl"
        journal.write_text("".join(lines[:cut]))
        meta_path = proto.session_dir / "session.json"
        meta_path.write_text(json.dumps({**json.loads(meta_path.read_text()), "status": "running"}))
        again = ExperimentProtocol.reopen(proto.session_dir, clock=clock)
        drive(again, clock)
        assert again.status == "complete", f"cut after record {cut} ({kind})"
        again.close()
        for table, ref in reference.items():
            got = pd.read_parquet(again.session_dir / f"{table}.parquet")
            timing = [c for c in ref.columns if c.endswith("_at") or c in ("restarts", "rt_s")]
            timing += [c for c in ref.columns if c.startswith("wall_") or c == "paused_s"]
            pd.testing.assert_frame_equal(
                ref.drop(columns=timing), got.drop(columns=timing), obj=f"{table} after cut {cut}"
            )
    assert {"rating", "answer", "generation_completed", "questionnaire_started"} <= kinds


def test_time_stopped_uses_the_worlds_own_flat_battery_threshold(tmp_path) -> None:
    # The fake robot's battery falls from 1.0 by 0.01 per second: over a 1 s trial it is below
    # 0.995 for the second half, and never below the default threshold of 0.05.
    stopped = {}
    for low in (0.05, 0.995):
        proto, clock = new(tmp_path / str(low), **{"world.battery_low": low})
        run_trial(proto, clock)
        stopped[low] = proto.next_step().features["time_stopped"]
        proto.close()
    assert stopped[0.05] == 0.0
    assert 0.4 < stopped[0.995] < 0.6


def journal_kind(proto, kind: str) -> list[dict]:
    lines = (proto.session_dir / "journal.jsonl").read_text().splitlines()
    return [r for r in map(json.loads, lines) if r["kind"] == kind]


def test_a_resume_keeps_its_own_reason_beside_the_pause_s(tmp_path) -> None:
    proto, clock = new(tmp_path)
    proto.pause("monitor: participant needs a break")
    clock.advance(5.0)
    proto.resume(note="monitor: resume now")
    proto.abort("test")
    events = pd.read_parquet(proto.session_dir / "events.parquet")
    resume = json.loads(events[events["kind"] == "resume"].iloc[0]["detail"])
    assert resume == {
        "reason": "monitor: participant needs a break",
        "resume_reason": "monitor: resume now",
    }
    pause = json.loads(events[events["kind"] == "pause"].iloc[0]["detail"])
    assert pause == {"reason": "monitor: participant needs a break"}

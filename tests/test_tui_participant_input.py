"""Participant input the console can trust: key bursts on every screen, random key sequences,
and screens that read the same in both conditions.

Bursts are sent as one packet (`burst`: every key queued before the first is handled, as SSH
delivers them), at the default settle time and minimum trial time, with the fake clock standing
still inside the burst and moved between screens as a person reading them would.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from textual import events
from textual.widgets import Static
from tui_helpers import KinematicWorld, advance_frames, short_protocol, sync

from console.run.clocks import FakeClock
from console.tui.app import create_app
from console.tui.screens.questionnaire_screen import QuestionnaireScreen
from console.tui.screens.rating_screen import RatingScreen
from console.tui.screens.ready_screen import ReadyScreen
from console.tui.screens.summary_screen import SummaryScreen
from console.tui.screens.transition_screen import TransitionScreen
from console.tui.screens.trial_screen import TrialScreen
from console.tui.widgets.slider import FloatSlider

# The defaults a study runs with, over tui_helpers.SHORT (which turns them off for other tests).
DEFAULTS = {"protocol.settle_seconds": 0.3, "protocol.min_trial_seconds": "auto"}
CHARS = {"enter": "\r", "space": " ", "backspace": "\x08"}


def journal(session_dir: Path, kind: str) -> list[dict]:
    lines = (session_dir / "journal.jsonl").read_text().splitlines()
    return [r for r in map(json.loads, lines) if r["kind"] == kind]


def session(tmp_path: Path, condition: str = "hmhe", **over):
    clock = FakeClock()
    proto = short_protocol(tmp_path / "data", clock, condition, **{**DEFAULTS, **over})
    app = create_app(
        data_dir=tmp_path / "data",
        protocol=proto,
        clock=clock,
        world_factory=KinematicWorld,
        transition_s=2.0,
    )
    return app, proto, clock


async def burst(app, pilot, *keys: str) -> None:
    """Queue every key before the app handles the first (one packet), then let it settle."""
    for key in keys:
        event = events.Key(key, CHARS.get(key, key if len(key) == 1 else None))
        event.set_sender(app)
        app.post_message(event)
    await pilot.pause()
    await pilot.pause()


async def read(app, pilot, clock, seconds: float = 0.6) -> None:
    """The participant reads the screen for a moment (the world runs meanwhile)."""
    advance_frames(app, clock, seconds)
    await pilot.pause()


async def to_rating(app, pilot, clock) -> None:
    """From a ready or trial screen to the rating of the trial, ended by the participant."""
    if isinstance(app.screen, ReadyScreen):
        await read(app, pilot, clock)
        await burst(app, pilot, "space")
    assert isinstance(app.screen, TrialScreen)
    await read(app, pilot, clock, 1.6)  # past the minimum trial time (1.5 s of a 3 s trial)
    await burst(app, pilot, "enter")
    assert isinstance(app.screen, RatingScreen)


@sync
async def test_enter_twice_on_a_rating_confirms_once_and_never_ends_the_next_trial(
    tmp_path: Path,
) -> None:
    app, proto, clock = session(tmp_path)
    async with app.run_test(size=(80, 24)) as pilot:
        await to_rating(app, pilot, clock)
        await read(app, pilot, clock)
        await burst(app, pilot, "6", "enter", "enter")
        assert isinstance(app.screen, TrialScreen) and app.screen.step.trial == 1
        assert not app.screen.ended and proto.trial_in_progress
        # An Enter right after the rating (120 ms) ends nothing either: the trial has just begun.
        await read(app, pilot, clock, 0.12)
        await burst(app, pilot, "enter")
        assert isinstance(app.screen, TrialScreen) and proto.trial_in_progress
        await read(app, pilot, clock, 0.4)
        await burst(app, pilot, "enter")
        assert isinstance(app.screen, TrialScreen)  # 0.5 s in: before the minimum
        notes = [n.message for n in app._notifications]
        assert any("after 1.5 s of play" in m for m in notes), notes
        # A burst of early Enters shows one note, not a stack of copies over the arena.
        await read(app, pilot, clock, 0.4)
        await burst(app, pilot, "enter", "enter", "enter")
        notes = [n.message for n in app._notifications]
        assert len(notes) == 1 and "after 1.5 s of play" in notes[0], notes
    assert [r["rating"] for r in journal(proto.session_dir, "rating")] == [0.6]
    ignored = journal(proto.session_dir, "ignored_input")
    assert {r["action"] for r in ignored} >= {"rating", "end_trial"}
    assert all(r["reason"] for r in ignored)
    events_table = pd.read_parquet(proto.session_dir / "events.parquet")
    assert (events_table.kind == "ignored_input").sum() == len(ignored)


@sync
async def test_enter_twice_on_a_questionnaire_item_answers_only_that_item(tmp_path: Path) -> None:
    app, proto, clock = session(tmp_path)
    async with app.run_test(size=(80, 24)) as pilot:
        for key in ("4", "7"):
            await to_rating(app, pilot, clock)
            await read(app, pilot, clock)
            await burst(app, pilot, key, "enter", "enter")
        assert isinstance(app.screen, TransitionScreen)  # the burst's 2nd Enter did not skip it
        await read(app, pilot, clock, 2.1)
        assert isinstance(app.screen, QuestionnaireScreen)
        await read(app, pilot, clock)
        await burst(app, pilot, "5", "enter", "enter")
        assert app.screen.step.position == 1  # item 2 is asked, and not answered
        answers = journal(proto.session_dir, "answer")
        assert [(a["position"], a["score"]) for a in answers] == [(0, 50.0)]
        assert answers[0]["rt_s"] >= 0.3
        # Back to item 1, answer it again: the new answer counts, the old one is kept.
        await read(app, pilot, clock)
        await burst(app, pilot, "backspace")
        assert app.screen.step.position == 0
        # Shown at the answer it had (not "not set"), so it can be nudged.
        assert app.screen.query_one(FloatSlider).value == 50.0
        await read(app, pilot, clock)
        await burst(app, pilot, "8", "enter")
        # The rest, each read for a moment; the last with a burst too.
        while isinstance(app.screen, QuestionnaireScreen):
            await read(app, pilot, clock)
            await burst(app, pilot, "2", "enter", "enter")
        assert isinstance(app.screen, ReadyScreen) and app.screen.reason == "questionnaire"
        await burst(app, pilot, "space")
        assert isinstance(app.screen, ReadyScreen)  # within the settle time: dropped
    rows = pd.read_parquet(proto.session_dir / "questionnaire.parquet")
    assert len(rows) == 14 and rows.item.is_unique
    assert rows.set_index("position").score[0] == 80.0
    replaced = pd.read_parquet(proto.session_dir / "events.parquet").query(
        "kind == 'answer_replaced'"
    )
    assert replaced.value.tolist() == [50.0]
    assert len(journal(proto.session_dir, "answer")) == 15  # every answer journalled


@sync
async def test_bursts_on_the_ready_and_summary_screens_and_before_the_first_tick(
    tmp_path: Path,
) -> None:
    app, proto, clock = session(tmp_path, **{"protocol.generations": 1, "questionnaire.every": 0})
    async with app.run_test(size=(80, 24)) as pilot:
        assert isinstance(app.screen, ReadyScreen) and app.screen.reason == "session_start"
        await read(app, pilot, clock)
        await burst(app, pilot, "space", "space", "enter", "enter")
        assert isinstance(app.screen, TrialScreen) and proto.trial_in_progress
        assert len(journal(proto.session_dir, "trial_started")) == 1
        await to_rating(app, pilot, clock)
        await read(app, pilot, clock)
        await burst(app, pilot, "3", "enter", "enter")
        await to_rating(app, pilot, clock)
        await read(app, pilot, clock)
        await burst(app, pilot, "3", "enter", "enter")
        assert isinstance(app.screen, TransitionScreen)
        await read(app, pilot, clock, 2.1)
        assert isinstance(app.screen, SummaryScreen)
        await burst(app, pilot, "enter", "enter")  # within its settle time: it stays
        assert isinstance(app.screen, SummaryScreen) and app.is_running
    started = journal(proto.session_dir, "trial_started")
    assert started[0]["ready"] == "session_start" and started[0]["ready_s"] >= 0.6
    assert proto.status == "complete"

    # With no minimum trial time, an Enter before the first tick is refused, not a crash.
    app, proto, clock = session(tmp_path / "b", **{"protocol.min_trial_seconds": 0.0})
    async with app.run_test(size=(80, 24)) as pilot:
        await read(app, pilot, clock)
        await burst(app, pilot, "space")
        await read(app, pilot, clock, 0.31)  # settled, but the world has not stepped
        screen = app.screen
        assert isinstance(screen, TrialScreen)
        clock.advance(0.0)
        await burst(app, pilot, "enter")
        assert isinstance(app.screen, TrialScreen | RatingScreen)
    assert all(r["reason"] for r in journal(proto.session_dir, "ignored_input"))


def participant_text(app) -> str:
    """What the participant can read on the current screen (the arena and HUD aside: those
    show the robots, which are what the conditions differ in)."""
    screen = app.screen
    parts = [type(screen).__name__]
    for widget in screen.query(Static):
        if widget.id in ("arena", "hud") or any(a.id == "hud" for a in widget.ancestors):
            continue
        parts.append(str(widget.render()))
    return "\n".join(parts)


async def play_and_read(tmp_path: Path, condition: str) -> list[str]:
    # Three generations, the questionnaire after the second: every kind of transition.
    over = {"protocol.generations": 3, "questionnaire.every": 2}
    app, proto, clock = session(tmp_path, condition, **over)
    seen: list[str] = []
    async with app.run_test(size=(80, 24)) as pilot:
        while not isinstance(app.screen, SummaryScreen):
            seen.append(participant_text(app))
            await read(app, pilot, clock, 1.6 if isinstance(app.screen, TrialScreen) else 2.1)
            if isinstance(app.screen, ReadyScreen):
                await burst(app, pilot, "space")
            elif isinstance(app.screen, TrialScreen):
                await burst(app, pilot, "enter")
            elif isinstance(app.screen, RatingScreen | QuestionnaireScreen):
                await burst(app, pilot, "home", "enter")
        seen.append(participant_text(app))
    assert proto.status == "complete"
    return seen


@pytest.mark.slow
@sync
async def test_every_participant_screen_reads_the_same_in_both_conditions(tmp_path: Path) -> None:
    hmhe = await play_and_read(tmp_path / "hmhe", "hmhe")
    iec = await play_and_read(tmp_path / "iec", "iec")
    assert len(hmhe) == len(iec)
    for a, b in zip(hmhe, iec, strict=True):
        assert a == b
    text = "\n".join(hmhe).lower()
    for word in ("estimat", " pool", "hmhe", "iec", "ratings: mean", "go on unchanged"):
        assert word not in text, word
    screens = {s.splitlines()[0] for s in hmhe}
    assert screens >= {
        "ReadyScreen",
        "TrialScreen",
        "RatingScreen",
        "TransitionScreen",
        "QuestionnaireScreen",
        "SummaryScreen",
    }
    # Each transition says what really comes next.
    says = {
        "TrialScreen": "The next robot comes in a moment",
        "ReadyScreen": "The next robot comes in a moment",
        "QuestionnaireScreen": "A short questionnaire comes in a moment",
        "SummaryScreen": "That was the last robot of this session",
    }
    nexts = [
        b.splitlines()[0]
        for a, b in zip(hmhe, hmhe[1:], strict=False)
        if a.startswith("Transition")
    ]
    assert set(nexts) == {"TrialScreen", "QuestionnaireScreen", "SummaryScreen"}
    for a, b in zip(hmhe, hmhe[1:], strict=False):
        if a.startswith("TransitionScreen"):
            assert says[b.splitlines()[0]] in a
            assert sum(line in a for line in set(says.values())) == 1


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(4))
@sync
async def test_random_keys_never_crash_nor_answer_before_the_settle_time(
    tmp_path: Path, seed: int
) -> None:
    rng = np.random.default_rng(seed)
    keys = ["enter", "space", "backspace", "left", "right", "home", "end", "5", "w", "q"]
    app, proto, clock = session(tmp_path, **{"protocol.generations": 1, "questionnaire.every": 1})
    sent: list[str] = []
    async with app.run_test(size=(80, 24)) as pilot:
        for _ in range(400):
            if proto.status != "running":
                break
            # Mostly bursts with the clock still, sometimes a pause of a person or a frame.
            await read(app, pilot, clock, float(rng.choice([0.0, 0.05, 0.12, 0.35, 1.0])))
            chosen = [str(k) for k in rng.choice(keys, size=int(rng.integers(1, 4)))]
            sent += chosen
            await burst(app, pilot, *chosen)
            assert app.is_running, f"the console stopped after {sent}"
    settle = proto.config.protocol.settle_seconds
    assert journal(proto.session_dir, "rating"), f"no rating was ever stored from {sent}"
    for kind in ("rating", "answer"):
        for rec in journal(proto.session_dir, kind):
            assert rec["rt_s"] >= settle - 1e-9, (rec, sent)
    assert journal(proto.session_dir, "ignored_input"), "random bursts were all accepted"


@sync
async def test_a_practice_trial_before_the_first_generation(tmp_path: Path) -> None:
    app, proto, clock = session(tmp_path, **{"protocol.practice_seconds": 2.0})
    async with app.run_test(size=(80, 24)) as pilot:
        screen = app.screen
        assert isinstance(screen, ReadyScreen) and "practice round of 2 s" in participant_text(app)
        await read(app, pilot, clock)
        await burst(app, pilot, "space")
        assert isinstance(app.screen, TrialScreen) and app.screen.step.practice
        assert "Practice" in app.screen.query_one("#hud").render().plain
        await read(app, pilot, clock, 2.1)  # the practice's own time limit: no rating follows
        assert isinstance(app.screen, ReadyScreen) and app.screen.reason == "practice"
        await read(app, pilot, clock)
        await burst(app, pilot, "space")
        assert isinstance(app.screen, TrialScreen) and not app.screen.step.practice
    assert journal(proto.session_dir, "rating") == []
    assert len(journal(proto.session_dir, "practice_ended")) == 1


@sync
async def test_the_tlx_comparison_screen_takes_one_choice_per_pair(tmp_path: Path) -> None:
    from console.tui.screens.comparison_screen import ComparisonScreen

    over = {"questionnaire.instrument": "nasa-tlx", "protocol.generations": 1}
    app, proto, clock = session(tmp_path, **over)
    async with app.run_test(size=(80, 24)) as pilot:
        for key in ("4", "7"):
            await to_rating(app, pilot, clock)
            await read(app, pilot, clock)
            await burst(app, pilot, key, "enter")
        await read(app, pilot, clock, 2.1)
        while isinstance(app.screen, QuestionnaireScreen):
            await read(app, pilot, clock)
            await burst(app, pilot, "5", "enter")
        assert isinstance(app.screen, ComparisonScreen)
        assert "Comparison 1 of 15" in participant_text(app)
        await read(app, pilot, clock)
        await burst(app, pilot, "enter")  # nothing chosen: refused, said so
        assert "choose one first" in participant_text(app)
        await burst(app, pilot, "right", "enter", "enter", "left", "enter")
        assert app.screen.step.position == 1  # the burst chose once
        for _ in range(14):
            await read(app, pilot, clock)
            await burst(app, pilot, "1", "enter")
        assert isinstance(app.screen, SummaryScreen)
    chosen = journal(proto.session_dir, "comparison")
    assert len(chosen) == 15 and chosen[0]["chosen"] == chosen[0]["pair"][1]
    (done,) = journal(proto.session_dir, "questionnaire_completed")
    assert "weighted_tlx" in done["scores"]

"""Whole sessions through the Textual console, with the world clock driven by the test.

The world here is `KinematicWorld` (tests/tui_helpers.py): the console's timing, screens and
protocol calls are under test, not the physics. The real-terminal test (test_tui_terminal.py)
runs the real pybullet world.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest
from tui_helpers import (
    KinematicWorld,
    advance_frames,
    run_demo,
    short_protocol,
    short_session,
    sync,
)

from console.run.clocks import FakeClock
from console.tui.app import create_app
from console.tui.screens.dialogs import PauseScreen, TooSmallScreen
from console.tui.screens.help_screen import HelpScreen
from console.tui.screens.questionnaire_screen import QuestionnaireScreen
from console.tui.screens.rating_screen import RatingScreen
from console.tui.screens.ready_screen import ReadyScreen
from console.tui.screens.start_screen import StartScreen
from console.tui.screens.summary_screen import SummaryScreen
from console.tui.screens.transition_screen import TransitionScreen
from console.tui.screens.trial_screen import TrialScreen
from console.tui.widgets.slider import FloatSlider

SHORT_TOML = """
[protocol]
generations = 2
trial_seconds = 3.0
settle_seconds = 0.0
min_trial_seconds = 0.0
[evolution]
pool_size = 6
n_rated = 2
[questionnaire]
every = 1
"""


def journal(session_dir: Path, kind: str) -> list[dict]:
    lines = (session_dir / "journal.jsonl").read_text().splitlines()
    return [r for r in map(json.loads, lines) if r["kind"] == kind]


async def run_frames(app, pilot, seconds: float, clock: FakeClock, fps: float = 20.0) -> None:
    """`advance_frames`, then let the app settle."""
    advance_frames(app, clock, seconds, fps)
    await pilot.pause()


async def answer_questionnaire(app, pilot, score_key: str = "5") -> int:
    n = 0
    while isinstance(app.screen, QuestionnaireScreen):
        await pilot.press(score_key, "enter")
        n += 1
    return n


@pytest.mark.slow
@sync
async def test_a_whole_session_from_the_start_screen(tmp_path: Path) -> None:
    clock = FakeClock(1000.0)
    (tmp_path / "short.toml").write_text(SHORT_TOML)
    app = create_app(
        data_dir=tmp_path / "data",
        clock=clock,
        wall_clock=lambda: 1.7e9,
        world_factory=KinematicWorld,
        transition_s=2.0,
    )
    async with app.run_test(size=(80, 24)) as pilot:
        assert isinstance(app.screen, StartScreen)
        await pilot.click("#participant")
        await pilot.press(*"P07")
        app.screen.query_one("#condition").value = "hmhe"
        app.screen.query_one("#config").value = str(tmp_path / "short.toml")
        await pilot.click("#start-session")
        await pilot.pause()
        assert isinstance(app.screen, ReadyScreen)  # the session's first trial waits for space
        await pilot.press("space")
        assert isinstance(app.screen, TrialScreen)
        proto = app.protocol
        session = proto.session_dir

        # Trial 1: drive, and the world keeps real time whatever the frame rate.
        await pilot.press("w", "w", "q")
        await run_frames(app, pilot, 1.0, clock, fps=20)
        snap = app.screen.snapshot
        assert snap.t == pytest.approx(1.0)
        assert snap.command.vx > 0 and snap.command.yaw_rate > 0
        assert snap.human.x > -2.0
        await run_frames(app, pilot, 0.5, clock, fps=30)
        assert app.screen.snapshot.t == pytest.approx(1.5)

        # Pause: the world stands still, then goes on.
        await pilot.press("ctrl+p")
        assert isinstance(app.screen, PauseScreen) and proto.paused
        await run_frames(app, pilot, 5.0, clock)
        await pilot.press("ctrl+p")
        assert proto.paused and isinstance(app.screen, ReadyScreen)  # until the participant is
        await pilot.press("space")
        assert not proto.paused and isinstance(app.screen, TrialScreen)
        await run_frames(app, pilot, 0.2, clock)
        assert app.screen.snapshot.t == pytest.approx(1.7)

        # The participant ends it and rates; an unset slider refuses.
        await pilot.press("enter")
        assert isinstance(app.screen, RatingScreen)
        slider = app.screen.query_one(FloatSlider)
        assert slider.value is None
        await pilot.press("enter")
        assert isinstance(app.screen, RatingScreen) and "marker" in slider.hint
        assert journal(session, "rating") == []
        await pilot.press("7", "right", "shift+left", "enter")
        ratings = journal(session, "rating")
        assert [r["rating"] for r in ratings] == [pytest.approx(0.74)]  # durable at once

        # Trial 2 ends at the time limit; the rating opens by itself.
        assert isinstance(app.screen, TrialScreen)
        await run_frames(app, pilot, 3.2, clock)
        assert isinstance(app.screen, RatingScreen)
        assert app.screen.step.ended_by == "time_limit"
        await pilot.press("3", "enter")

        # Generation 1 done: the transition, then the questionnaire.
        assert isinstance(app.screen, TransitionScreen)
        await run_frames(app, pilot, 2.1, clock)
        assert isinstance(app.screen, QuestionnaireScreen)
        assert await answer_questionnaire(app, pilot) == 14
        assert len(journal(session, "answer")) == 14

        # Generation 2: after the questionnaire a ready screen, two trials, a questionnaire, the
        # summary.
        assert isinstance(app.screen, ReadyScreen)
        await pilot.press("space")
        for key in ("9", "1"):
            assert isinstance(app.screen, TrialScreen)
            assert app.screen.step.generation == 1
            await run_frames(app, pilot, 0.4, clock)
            await pilot.press("enter", key, "enter")
        assert isinstance(app.screen, TransitionScreen)
        await pilot.press("enter")  # no key shortens it: it lasts the same in every condition
        assert isinstance(app.screen, TransitionScreen)
        await run_frames(app, pilot, 2.1, clock)
        await answer_questionnaire(app, pilot, "2")
        assert isinstance(app.screen, SummaryScreen)
        assert proto.status == "complete"

    trials = pd.read_parquet(session / "trials.parquet")
    assert trials["rating"].tolist() == pytest.approx([0.74, 0.3, 0.9, 0.1])
    assert trials["ended_by"].tolist() == [
        "participant",
        "time_limit",
        "participant",
        "participant",
    ]
    answers = pd.read_parquet(session / "questionnaire.parquet")
    assert len(answers) == 28 and set(answers["score"]) == {50.0, 20.0}
    paused = journal(session, "resume")
    assert paused[0]["paused_s"] == pytest.approx(5.0, abs=0.05)


@sync
async def test_resume_an_aborted_session_from_the_start_screen(tmp_path: Path) -> None:
    data = tmp_path / "data"
    app, proto, clock = short_session(data)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("space")
        await run_frames(app, pilot, 0.5, clock)
        await pilot.press("enter", "6", "enter")
        assert isinstance(app.screen, TrialScreen) and app.screen.step.trial == 1
        await pilot.press("ctrl+x")
        await pilot.press("n")  # changed their mind: the trial goes on, once they are ready
        await pilot.press("space")
        assert isinstance(app.screen, TrialScreen) and not proto.paused
        await pilot.press("ctrl+x", "y")
    assert proto.status == "aborted"
    assert "start screen" in app.exit_note

    app = create_app(data_dir=data, clock=clock, world_factory=KinematicWorld)
    async with app.run_test(size=(80, 24)) as pilot:
        listing = app.screen.query_one("#sessions")
        assert listing.option_count == 1
        listing.focus()
        await pilot.press("down", "enter")
        await pilot.pause()
        assert isinstance(app.screen, ReadyScreen) and app.screen.reason == "resume"
        await pilot.press("space")
        assert isinstance(app.screen, TrialScreen)
        assert (app.screen.step.generation, app.screen.step.trial) == (0, 1)


@sync
async def test_help_and_a_too_small_terminal_pause_the_trial(tmp_path: Path) -> None:
    app, proto, clock = short_session(tmp_path)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("space")
        await run_frames(app, pilot, 0.5, clock)
        await pilot.press("f1")
        assert isinstance(app.screen, HelpScreen) and proto.paused
        await run_frames(app, pilot, 2.0, clock)
        await pilot.press("escape", "space")
        assert not proto.paused
        await pilot.resize_terminal(60, 18)
        app.frame()
        await pilot.pause()
        assert isinstance(app.screen, TooSmallScreen) and proto.paused
        await run_frames(app, pilot, 2.0, clock)
        await pilot.resize_terminal(100, 30)
        app.frame()
        await pilot.pause()
        await pilot.press("space")
        assert isinstance(app.screen, TrialScreen) and not proto.paused
        await run_frames(app, pilot, 0.5, clock)
        assert app.screen.snapshot.t == pytest.approx(1.0)  # paused time never counted
        # The arena redrew at the new size.
        arena = app.screen.query_one("#arena")
        assert arena._frame.cols == arena.size.width


@sync
async def test_a_slow_frame_is_caught_up_and_a_stall_is_capped(tmp_path: Path) -> None:
    app, proto, clock = short_session(tmp_path, **{"protocol.trial_seconds": 30.0})
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("space")
        clock.advance(0.2)
        app.frame()
        assert app.screen.snapshot.t == pytest.approx(0.2)
        clock.advance(10.0)
        app.frame()
        assert app.screen.snapshot.t == pytest.approx(0.45)
        assert app.pacer.dropped_s == pytest.approx(9.75)
        await pilot.pause()


@sync
async def test_only_changed_arena_rows_are_refreshed(tmp_path: Path) -> None:
    app, proto, clock = short_session(tmp_path, **{"protocol.trial_seconds": 30.0})
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("space")
        arena = app.screen.query_one("#arena")
        await run_frames(app, pilot, 0.2, clock)
        before = arena.rows_refreshed
        await run_frames(app, pilot, 1.0, clock)
        per_frame = (arena.rows_refreshed - before) / 20
        assert 0 < per_frame < arena.size.height / 2


@sync
async def test_demo_plays_a_session_by_itself(tmp_path: Path) -> None:
    session = await run_demo(tmp_path, "approacher")
    assert session.parent == tmp_path / "demo" / "sessions"
    assert len(journal(session, "rating")) == 2
    assert len(journal(session, "answer")) == 14
    assert journal(session, "rating")[0]["frontend_state"] is not None


async def _wait_until(predicate, pilot, timeout: float = 3.0) -> bool:
    """Let the app run (frames included) until `predicate()` or the timeout, in real time:
    the gamepad reader is a real thread reading a real FIFO."""
    import time

    end = time.monotonic() + timeout
    while time.monotonic() < end:
        pilot.app.frame()
        await pilot.pause(0.01)
        if predicate():
            return True
    return False


def _fifo_gamepad_session(tmp_path: Path):
    """A 30 s-trial session driven by a `GamepadReader` on a FIFO at tmp_path/js0 (the test
    writes real joystick-API events into it): (fifo, reader, app, clock, protocol)."""
    import os

    from console.input.gamepad import GamepadReader

    fifo = tmp_path / "js0"
    os.mkfifo(fifo)
    clock = FakeClock()
    proto = short_protocol(tmp_path / "data", clock, **{"protocol.trial_seconds": 30.0})
    pad = GamepadReader(fifo, reopen_s=0.02)
    app = create_app(
        data_dir=tmp_path, protocol=proto, clock=clock, world_factory=KinematicWorld, gamepad=pad
    )
    return fifo, pad, app, clock, proto


@sync
async def test_a_fifo_gamepad_drives_ends_the_trial_and_rates(tmp_path: Path) -> None:
    import os

    from console.input.gamepad_events import (
        JS_EVENT_AXIS,
        JS_EVENT_BUTTON,
        encode_js,
    )

    fifo, pad, app, clock, proto = _fifo_gamepad_session(tmp_path)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("space")
        writer = os.open(fifo, os.O_WRONLY)  # the "device" appears
        os.write(writer, encode_js(1, -32767, JS_EVENT_AXIS))  # left stick fully up
        assert await _wait_until(lambda: pad.axes().get(1, 0) < -0.99, pilot)
        await run_frames(app, pilot, 1.0, clock)
        snap = app.screen.snapshot
        assert snap.command.vx == pytest.approx(app.drive.limits.max_vx)
        assert "gamepad connected" in app.input_note()
        os.write(writer, encode_js(7, 1, JS_EVENT_BUTTON))  # Start: end the trial
        assert await _wait_until(lambda: isinstance(app.screen, RatingScreen), pilot)
        await pilot.pause()
        os.write(writer, encode_js(0, 20000, JS_EVENT_AXIS))  # stick right moves the marker
        assert await _wait_until(lambda: pad.axes().get(0, 0) > 0.5, pilot)
        await run_frames(app, pilot, 0.3, clock)
        os.write(writer, encode_js(0, 0, JS_EVENT_AXIS))
        assert await _wait_until(lambda: pad.axes().get(0, 1) == 0, pilot)
        slider = app.screen.query_one(FloatSlider)
        assert slider.value is not None and slider.value > 0.5
        value = slider.value
        os.write(writer, encode_js(0, 1, JS_EVENT_BUTTON))  # A: confirm
        assert await _wait_until(lambda: isinstance(app.screen, TrialScreen), pilot)
        os.close(writer)  # unplugged mid-session: the stick lets go, the console goes on
        assert await _wait_until(lambda: not pad.connected, pilot)
        await run_frames(app, pilot, 0.5, clock)
        assert app.screen.snapshot.command.vx == 0.0
        assert "NOT connected" in app.input_note()
        await pilot.pause()
    assert [r["rating"] for r in journal(proto.session_dir, "rating")] == [pytest.approx(value)]


@sync
async def test_the_hud_shows_the_gamepads_command_while_the_stick_drives(tmp_path: Path) -> None:
    """The HUD shows the command in force, whichever device gives it: the stick's while it is
    deflected (the keyboard's setpoints are still zero), the keyboard's once it is centred."""
    import os

    from console.input.gamepad_events import JS_EVENT_AXIS, encode_js
    from console.tui.widgets.hud import Hud

    fifo, pad, app, clock, proto = _fifo_gamepad_session(tmp_path)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("space")
        writer = os.open(fifo, os.O_WRONLY)
        try:
            # Left stick half up (forward) and right stick fully left (turn left).
            os.write(writer, encode_js(1, -16384, JS_EVENT_AXIS) + encode_js(3, -32767, 2))
            assert await _wait_until(lambda: pad.axes().get(3, 0) < -0.99, pilot)
            await run_frames(app, pilot, 0.5, clock)
            hud = app.screen.query_one(Hud)
            assert app.drive.peek().vx == 0.0  # the keyboard gave nothing
            shown, applied = hud.state.command, app.screen.snapshot.command
            assert shown.vx == pytest.approx(applied.vx) and shown.vx > 0.1
            assert shown.yaw_rate == pytest.approx(applied.yaw_rate) and shown.yaw_rate > 0
            rendered = hud.render().plain
            assert f"forward {shown.vx:4.2f}" in rendered and "turn ↺" in rendered
            os.write(writer, encode_js(1, 0, JS_EVENT_AXIS) + encode_js(3, 0, JS_EVENT_AXIS))
            assert await _wait_until(lambda: pad.axes().get(3, 1) == 0, pilot)
            await pilot.press("w")  # a centred stick leaves the keyboard's setpoint in force
            await run_frames(app, pilot, 0.2, clock)
            assert hud.state.command.vx == pytest.approx(app.drive.limits.max_vx / 4)
            assert hud.state.command.yaw_rate == 0.0
        finally:
            os.close(writer)


@sync
async def test_next_session_from_the_study_plan(tmp_path: Path) -> None:
    from console.plan.study_plan import StudyPlan, write_plan

    data = tmp_path / "data"
    plan = StudyPlan.counterbalanced(["P01", "P02"], ["hmhe", "iec"])
    write_plan(data, plan)
    (tmp_path / "short.toml").write_text(SHORT_TOML)
    clock = FakeClock()
    app = create_app(data_dir=data, clock=clock, world_factory=KinematicWorld)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.click("#participant")
        await pilot.press(*"P02")
        app.screen.query_one("#config").value = str(tmp_path / "short.toml")
        await pilot.click("#next-from-plan")
        await pilot.pause()
        assert isinstance(app.screen, ReadyScreen)
        assert app.protocol.condition == plan.orders["P02"][0]
        await pilot.press("ctrl+x", "y")

    app = create_app(data_dir=data, clock=clock, world_factory=KinematicWorld)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.click("#participant")
        await pilot.press(*"P02")
        await pilot.click("#next-from-plan")  # the first one is unfinished: resume it instead
        await pilot.pause()
        assert isinstance(app.screen, StartScreen)
        assert "resume it" in str(app.screen.query_one("#start-error").render())

    # No participant typed: the plan's next session, as the screen shows it, starts.
    app = create_app(data_dir=data, clock=clock, world_factory=KinematicWorld)
    async with app.run_test(size=(80, 24)) as pilot:
        assert "next: P01" in str(app.screen.query_one("#plan-next").render())
        app.screen.query_one("#config").value = str(tmp_path / "short.toml")
        await pilot.click("#next-from-plan")
        await pilot.pause()
        assert isinstance(app.screen, ReadyScreen)
        assert app.protocol.participant_id == "P01"
        assert app.protocol.condition == plan.orders["P01"][0]
        await pilot.press("ctrl+x", "y")


def test_the_session_list_shows_sessions_of_people_only(tmp_path: Path) -> None:
    import json as _json

    from console.plan.session_list import list_sessions

    root = tmp_path / "sessions"
    for name, status, subject in [
        ("P01_hmhe_a", "interrupted", None),
        ("P02_iec_b", "complete", None),
        ("S01_hmhe_c", "interrupted", "approacher"),
        ("P03_iec_d", "aborted", None),
    ]:
        (root / name).mkdir(parents=True)
        meta = {"session_id": name, "status": status, "subject": subject, "created_at": name[-1]}
        (root / name / "session.json").write_text(_json.dumps(meta))
    (root / "broken").mkdir()
    (root / "broken" / "session.json").write_text("{not json")
    # Unfinished ones to resume and complete ones to see their summary again; newest first.
    listed = [(s.session_id, s.status) for s in list_sessions(tmp_path)]
    assert listed == [
        ("P03_iec_d", "aborted"),
        ("P02_iec_b", "complete"),
        ("P01_hmhe_a", "interrupted"),
    ]


@sync
async def test_help_over_the_pause_keeps_the_session_paused(tmp_path: Path) -> None:
    app, proto, clock = short_session(tmp_path)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("space")
        await run_frames(app, pilot, 0.5, clock)
        await pilot.press("ctrl+p", "f1", "ctrl+p")  # the second ctrl+p is under the help
        assert isinstance(app.screen, HelpScreen) and proto.paused
        await pilot.press("escape")
        assert isinstance(app.screen, PauseScreen) and proto.paused
        await run_frames(app, pilot, 1.0, clock)
        await pilot.press("ctrl+p", "space")
        assert isinstance(app.screen, TrialScreen) and not proto.paused
        await run_frames(app, pilot, 0.5, clock)
        assert app.screen.snapshot.t == pytest.approx(1.0)
    pauses = journal(proto.session_dir, "pause")
    assert [p["reason"] for p in pauses] == ["experimenter"]


@sync
async def test_questionnaire_sliders_follow_the_instrument_grain(tmp_path: Path) -> None:
    # NASA-TLX answers in steps of 5: the slider lands on its grid whatever the keys.
    clock = FakeClock()
    proto = short_protocol(tmp_path, clock, **{"questionnaire.instrument": "nasa-tlx"})
    app = create_app(
        data_dir=tmp_path,
        protocol=proto,
        clock=clock,
        world_factory=KinematicWorld,
        transition_s=0.0,
    )
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("space")
        for key in ("4", "6"):
            await run_frames(app, pilot, 0.3, clock)
            await pilot.press("enter", key, "enter")
        await run_frames(app, pilot, 0.1, clock)
        assert isinstance(app.screen, QuestionnaireScreen)
        slider = app.screen.query_one(FloatSlider)
        await pilot.press("3", "shift+right", "shift+right", "right")
        assert slider.value == 45.0  # 30, then 35, 40 (shift: one grain), then 45
        await pilot.press("enter")
    answers = journal(proto.session_dir, "answer")
    assert answers[0]["score"] == 45.0

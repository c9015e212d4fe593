"""Each screen at 80x24 (the design size) as an SVG snapshot; the clock, the world and the data
folder are fixed so every run draws the same picture. Update with `--snapshot-update` after an
intended change, and look at the SVGs before committing them."""

from __future__ import annotations

from pathlib import Path

import pytest
from tui_helpers import KinematicWorld, advance_frames, short_protocol

from console.render.terminal_caps import TerminalCaps, detect_caps
from console.run.clocks import FakeClock
from console.tui.app import create_app
from console.tui.screens.questionnaire_screen import QuestionnaireScreen
from console.tui.screens.rating_screen import RatingScreen
from console.tui.screens.ready_screen import ReadyScreen
from console.tui.screens.summary_screen import SummaryScreen
from console.tui.screens.transition_screen import TransitionScreen
from console.tui.screens.trial_screen import TrialScreen

SIZE = (80, 24)


def _session_app(caps: TerminalCaps | None = None, **over):
    """The console on a short session in ./data (config overrides `over`), fixed clock."""
    clock = FakeClock(50.0)
    proto = short_protocol(Path("data"), clock, **over)
    app = create_app(
        data_dir="data",
        protocol=proto,
        clock=clock,
        world_factory=KinematicWorld,
        transition_s=60,
        caps=caps,
    )
    app.test_clock = clock  # type: ignore[attr-defined]
    return app


@pytest.fixture
def session_app(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("NO_COLOR", raising=False)
    return _session_app()


def frames(app, seconds: float) -> None:
    advance_frames(app, app.test_clock, seconds)


async def play_until(pilot, done) -> None:
    """Play on (ending trials, rating 0.6, answering 40) until `done(app)`."""
    app = pilot.app
    for _ in range(200):
        if done(app):
            return
        screen = app.screen
        if isinstance(screen, ReadyScreen):
            await pilot.press("space")
        elif isinstance(screen, TrialScreen):
            frames(app, 0.5)
            await pilot.press("enter")
        elif isinstance(screen, RatingScreen):
            await pilot.press("6", "enter")
        elif isinstance(screen, QuestionnaireScreen):
            await pilot.press("4", "enter")
        elif isinstance(screen, TransitionScreen):
            frames(app, 60.1)  # its floor (transition_s): no key shortens it
        await pilot.pause()
    raise AssertionError("the session did not reach the wanted screen")


def test_start_screen(snap_compare, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    app = create_app(data_dir="data", clock=FakeClock(), world_factory=KinematicWorld)

    async def focused(pilot) -> None:
        # The screen focuses the participant id once it is mounted; on a loaded machine the
        # picture could be taken before that (the input's border then grey, not blue).
        for _ in range(200):
            if getattr(pilot.app.focused, "id", None) == "participant":
                break
            await pilot.pause(0.01)
        await pilot.pause()

    assert snap_compare(app, terminal_size=SIZE, run_before=focused)


def test_trial_screen(snap_compare, session_app) -> None:
    async def drive(pilot) -> None:
        await pilot.press("space", "w", "w", "a", "e", "f", "c")
        frames(pilot.app, 1.2)
        await pilot.pause()

    assert snap_compare(session_app, terminal_size=SIZE, run_before=drive)


async def _drive_into_contact(pilot) -> None:
    """Sound, charge and a turn, then on until the two robots touch (every cue on screen)."""
    await pilot.press("space", "w", "w", "a", "e", "f", "c")
    frames(pilot.app, 1.2)
    await pilot.pause()


def test_trial_screen_monochrome(snap_compare, tmp_path: Path, monkeypatch) -> None:
    """NO_COLOR: the robots differ in fill, the contact is in reverse video, every cue is
    named in the legend; Textual draws the rest in greys."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("NO_COLOR", "1")
    caps = detect_caps({"LANG": "C.UTF-8", "TERM": "xterm-256color", "NO_COLOR": "1"})
    assert caps == TerminalCaps(charset="unicode", colour="none")
    app = _session_app(caps)
    assert snap_compare(app, terminal_size=SIZE, run_before=_drive_into_contact)


def test_trial_screen_ascii(snap_compare, tmp_path: Path, monkeypatch) -> None:
    """LC_ALL=C: the arena, the HUD and the footer in ASCII."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("NO_COLOR", raising=False)
    caps = detect_caps({"LANG": "en_GB.UTF-8", "LC_ALL": "C", "TERM": "xterm-256color"})
    assert caps == TerminalCaps(charset="ascii", colour="256")
    app = _session_app(caps)
    assert snap_compare(app, terminal_size=SIZE, run_before=_drive_into_contact)


def test_trial_screen_large(snap_compare, session_app) -> None:
    async def drive(pilot) -> None:
        await pilot.press("space", "w", "q")
        frames(pilot.app, 1.0)
        await pilot.pause()

    assert snap_compare(session_app, terminal_size=(160, 50), run_before=drive)


def test_rating_screen_unset(snap_compare, session_app) -> None:
    async def to_rating(pilot) -> None:
        await pilot.press("space")
        frames(pilot.app, 0.5)
        await pilot.press("enter")

    assert snap_compare(session_app, terminal_size=SIZE, run_before=to_rating)


def test_rating_screen_refuses_unset_then_shows_value(snap_compare, session_app) -> None:
    async def to_rating(pilot) -> None:
        await pilot.press("space")
        frames(pilot.app, 0.5)
        await pilot.press("enter", "enter", "7", "right")

    assert snap_compare(session_app, terminal_size=SIZE, run_before=to_rating)


def test_transition_screen(snap_compare, session_app) -> None:
    async def run(pilot) -> None:
        await play_until(pilot, lambda app: isinstance(app.screen, TransitionScreen))

    assert snap_compare(session_app, terminal_size=SIZE, run_before=run)


def test_questionnaire_screen(snap_compare, session_app) -> None:
    async def run(pilot) -> None:
        await play_until(pilot, lambda app: isinstance(app.screen, QuestionnaireScreen))
        await pilot.press("4", "enter", "right", "right")

    assert snap_compare(session_app, terminal_size=SIZE, run_before=run)


@pytest.mark.slow
def test_summary_screen(snap_compare, session_app) -> None:
    async def run(pilot) -> None:
        await play_until(pilot, lambda app: isinstance(app.screen, SummaryScreen))

    assert snap_compare(session_app, terminal_size=SIZE, run_before=run)


def test_ready_screen(snap_compare, session_app) -> None:
    """The session's first trial waits for space (the same words in both conditions)."""
    assert snap_compare(session_app, terminal_size=SIZE)


def test_help_screen(snap_compare, session_app) -> None:
    assert snap_compare(session_app, terminal_size=SIZE, press=["space", "f1"])


def test_pause_screen(snap_compare, session_app) -> None:
    assert snap_compare(session_app, terminal_size=SIZE, press=["space", "ctrl+p"])


def test_too_small_terminal(snap_compare, session_app) -> None:
    assert snap_compare(session_app, terminal_size=(60, 16))

"""The first-person and split trial screens as SVG snapshots (fixed seed, clock and pose: the
kinematic world starts the participant at (-2, 0) facing the program robot's circle), and the
view's own behaviour in the app: the camera's rate, its size, and the split falling back to
the camera alone in a narrow terminal."""

from __future__ import annotations

from pathlib import Path

import pytest
from test_tui_snapshots import _session_app
from tui_helpers import advance_frames, sync

from console.render.terminal_caps import TerminalCaps


@pytest.fixture(autouse=True)
def _in_tmp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)  # the session goes to ./data


def camera_app(view: str, caps: TerminalCaps, **over):
    return _session_app(caps, **{"display.view": view, **over})


TRUECOLOR = TerminalCaps("unicode", "truecolor")


async def drive(pilot) -> None:
    await pilot.press("space", "w", "e", "f", "c")
    advance_frames(pilot.app, pilot.app.test_clock, 1.0)
    await pilot.pause()


def test_first_person_screen(snap_compare, tmp_path: Path) -> None:
    app = camera_app("first-person", TRUECOLOR)
    assert snap_compare(app, terminal_size=(80, 24), run_before=drive)


def test_first_person_screen_ascii_no_colour(snap_compare, tmp_path: Path) -> None:
    app = camera_app("first-person", TerminalCaps("ascii", "none"))
    assert snap_compare(app, terminal_size=(80, 24), run_before=drive)


def test_split_screen(snap_compare, tmp_path: Path) -> None:
    app = camera_app("split", TRUECOLOR)
    assert snap_compare(app, terminal_size=(160, 50), run_before=drive)


@sync
async def test_camera_rate_is_its_own_and_split_needs_120_columns(tmp_path: Path) -> None:
    app = camera_app("split", TRUECOLOR, **{"display.camera_fps": 10.0})
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("space")
        await pilot.pause()
        camera, arena = app.screen.query_one("#camera"), app.screen.query_one("#arena")
        hud = app.screen.query_one("#hud").outer_size.width
        assert not arena.display  # under 120 columns: the camera alone
        assert camera.size.width == 100 - hud
        before = camera.frames_rendered
        advance_frames(app, app.test_clock, 2.0, fps=25)  # the console at 25 fps
        assert camera.frames_rendered - before == pytest.approx(20, abs=1)  # the camera at 10
        await pilot.resize_terminal(140, 40)
        await pilot.pause()
        assert arena.display and arena.size.width > 20
        assert camera.size.width + arena.size.width == 140 - hud

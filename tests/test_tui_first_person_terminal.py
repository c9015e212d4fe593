"""The first-person view in a real terminal with the real pybullet world: under tmux at 80x24,
with LC_ALL=C and NO_COLOR=1 (a participant on a bare SSH link), start a session with
`hmhe-console run --view first-person`, see the camera's picture, turn, and see it change."""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest
from test_tui_terminal import CONFIG, console_in_tmux, start_first_trial

from console.render.camera_cells import RAMP

CAMERA_COLS = 80 - 28  # the HUD's 28 columns on the right


def camera_text(screen: str) -> list[str]:
    return [line[:CAMERA_COLS] for line in screen.splitlines()[:23]]


@pytest.mark.slow
def test_drive_in_first_person_and_the_picture_changes(tmp_path: Path) -> None:
    tmux, data = console_in_tmux(
        tmp_path,
        CONFIG,
        "P09",
        (80, 24),
        "sleep 5",
        options="--view first-person --seed 11",  # a fixed robot: the picture is the same each run
        env=("LC_ALL=C", "NO_COLOR=1"),
    )
    try:
        start_first_trial(tmux)
        time.sleep(1.0)
        before = camera_text(tmux.screen())
        # The camera is drawn in the luminance ramp, ASCII only; the robot ahead is in it.
        assert set("".join(before)) <= set(RAMP), before
        assert sum(line.count("+") for line in before) > 20, "\n".join(before)
        tmux("send-keys", "-t", "console", "q", "q", "q")
        time.sleep(2.0)  # turning at the yaw rate the three presses set
        after = camera_text(tmux.screen())
        changed = sum(a != b for a, b in zip(before, after, strict=True))
        assert changed >= 5, "\n".join(after)
        (session,) = (data / "sessions").iterdir()
        meta = json.loads((session / "session.json").read_text())
        assert meta["config"]["display"]["view"] == "first-person"
        tmux("send-keys", "-t", "console", "C-x")
        tmux.wait_for("Abort the session?")
        tmux("send-keys", "-t", "console", "y")
        tmux.wait_for("saved (aborted)")
    finally:
        tmux("kill-server")

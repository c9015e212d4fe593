"""The help screen follows the terminal's charset rule: ASCII only where UTF-8 is not shown."""

from __future__ import annotations

from pathlib import Path

import pytest
from textual.widgets import Static
from tui_helpers import KinematicWorld, short_protocol, sync

from console.render.terminal_caps import TerminalCaps
from console.run.clocks import FakeClock
from console.tui.app import create_app
from console.tui.screens.help_screen import HelpScreen


@pytest.mark.parametrize("charset", ["ascii", "unicode"])
@sync
async def test_help_text_is_ascii_under_an_ascii_charset(tmp_path: Path, charset: str) -> None:
    clock = FakeClock()
    proto = short_protocol(tmp_path, clock)
    caps = TerminalCaps(charset=charset, colour="none")
    app = create_app(
        data_dir=tmp_path, protocol=proto, clock=clock, world_factory=KinematicWorld, caps=caps
    )
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("f1")
        assert isinstance(app.screen, HelpScreen)
        text = "\n".join(str(w.render()) for w in app.screen.query(Static))
        await pilot.press("escape")
    assert "0.05 (shift 0.01)" in text
    if charset == "ascii":
        assert text.isascii() and "left/right 0.05" in text
    else:
        assert "←/→ 0.05" in text


@sync
async def test_the_start_screens_select_arrow_is_ascii_under_an_ascii_charset(
    tmp_path: Path,
) -> None:
    caps = TerminalCaps(charset="ascii", colour="none")
    app = create_app(data_dir=tmp_path, caps=caps)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        arrows = [str(w.render()) for w in app.screen.query("#condition .arrow").results(Static)]
    assert sorted(arrows) == ["^", "v"]

"""What the participant's terminal shows when the console closes reads the same in every
condition: after an abort and after a complete session, HMHE and plain IEC print the same line,
with nothing that names the condition (the session id and folder do)."""

from __future__ import annotations

from pathlib import Path

import pytest
from tui_helpers import KinematicWorld, advance_frames, short_protocol, sync

from console.run.clocks import FakeClock
from console.tui.app import create_app
from console.tui.screens.questionnaire_screen import QuestionnaireScreen
from console.tui.screens.ready_screen import ReadyScreen
from console.tui.screens.summary_screen import SummaryScreen
from console.tui.screens.transition_screen import TransitionScreen
from console.tui.screens.trial_screen import TrialScreen


async def _session_exit_text(data: Path, condition: str, complete: bool) -> tuple[str, str]:
    """Run a one-generation session to completion or to an abort in its first trial; the exit
    note and the session id."""
    clock = FakeClock()
    proto = short_protocol(data, clock, condition, **{"protocol.generations": 1})
    app = create_app(data_dir=data, protocol=proto, clock=clock, world_factory=KinematicWorld)
    async with app.run_test(size=(80, 24)) as pilot:
        assert isinstance(app.screen, ReadyScreen)
        await pilot.press("space")
        assert isinstance(app.screen, TrialScreen)
        if not complete:
            await pilot.press("ctrl+x", "y")
        else:
            for key in ("6", "3"):
                assert isinstance(app.screen, TrialScreen)
                advance_frames(app, clock, 0.4)
                await pilot.pause()
                await pilot.press("enter", key, "enter")
            assert isinstance(app.screen, TransitionScreen)
            advance_frames(app, clock, 4.1)  # the config's floor: no key shortens it
            await pilot.pause()
            while isinstance(app.screen, QuestionnaireScreen):
                await pilot.press("5", "enter")
            assert isinstance(app.screen, SummaryScreen)
            app.finish()
        await pilot.pause()
    assert proto.status == ("complete" if complete else "aborted")
    return app.exit_note, proto.session_id


@pytest.mark.parametrize("complete", [False, True])
@sync
async def test_exit_note_is_the_same_in_both_conditions(tmp_path: Path, complete: bool) -> None:
    hmhe, hmhe_id = await _session_exit_text(tmp_path / "a", "hmhe", complete)
    iec, iec_id = await _session_exit_text(tmp_path / "b", "iec", complete)
    assert "hmhe" in hmhe_id.lower() and "iec" in iec_id.lower()  # the id would tell
    assert hmhe == iec and hmhe
    for word in ("hmhe", "iec", hmhe_id.lower(), iec_id.lower(), str(tmp_path).lower()):
        assert word not in hmhe.lower()
    assert ("complete" if complete else "start screen") in hmhe

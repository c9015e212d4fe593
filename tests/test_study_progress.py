"""The study plan's progress on the start screen, and complete sessions opened again."""

from __future__ import annotations

from pathlib import Path

from console_fakes import FakeClock, drive, small_config
from textual.widgets import OptionList, Static
from tui_helpers import sync

from console.plan.progress import DONE, INTERRUPTED, NEXT, TO_COME, plan_progress
from console.plan.study_plan import StudyPlan, write_plan
from console.protocol import ExperimentProtocol
from console.tui.app import create_app
from console.tui.screens.start_screen import StartScreen
from console.tui.screens.summary_screen import SummaryScreen
from console.tui.widgets.plan_progress import next_line, progress_text


def study(tmp_path: Path) -> Path:
    """P01 did hmhe and has an interrupted iec session; P02 (iec first) has done nothing."""
    data = tmp_path / "data"
    data.mkdir()
    write_plan(data, StudyPlan.counterbalanced(["P01", "P02", "P03"], ["hmhe", "iec"]))
    clock = FakeClock()
    for condition, steps in (("hmhe", None), ("iec", 3)):
        proto = ExperimentProtocol.create(
            data, "P01", condition, small_config(), seed=1, clock=clock, wall_clock=clock
        )
        drive(proto, clock, max_steps=steps)
        proto.close()
    return data


def test_plan_progress_marks_each_condition(tmp_path: Path) -> None:
    data = study(tmp_path)
    progress = plan_progress(data)
    assert progress is not None
    rows = {p.participant_id: p.conditions for p in progress.participants}
    assert rows == {
        "P01": (("hmhe", DONE), ("iec", INTERRUPTED)),
        "P02": (("iec", NEXT), ("hmhe", TO_COME)),
        "P03": (("hmhe", NEXT), ("iec", TO_COME)),
    }
    assert progress.next_session == ("P01", "iec", INTERRUPTED)
    assert progress.done == (1, 6)
    assert next_line(data) == "next: P01 iec (resume)"
    text = progress_text(data, width=60)
    assert text.splitlines()[0].startswith("1/6 done")
    assert "P01 x hmhe ! iec" in text and "P02 > iec . hmhe" in text
    assert plan_progress(tmp_path / "nowhere") is None and next_line(tmp_path) == ""


@sync
async def test_start_screen_shows_the_plan_and_a_complete_sessions_summary(
    tmp_path: Path,
) -> None:
    data = study(tmp_path)
    app = create_app(data_dir=data)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        screen = app.screen
        assert isinstance(screen, StartScreen)
        assert str(screen.query_one("#plan-next", Static).render()) == "next: P01 iec (resume)"
        shown = str(screen.query_one("#plan-progress", Static).render())
        assert "P01 x hmhe ! iec" in shown and "P03 > hmhe . iec" in shown
        listing = screen.query_one("#sessions", OptionList)
        labels = [str(listing.get_option_at_index(i).prompt) for i in range(listing.option_count)]
        assert [label.split()[1] for label in labels] == ["interrupted", "complete"]
        listing.focus()
        listing.highlighted = 1
        await pilot.press("enter")
        await pilot.pause()
        assert isinstance(app.screen, SummaryScreen) and app.screen.reopened
        assert app.screen.summary is not None and app.screen.summary.generations == 3
        ancestry = str(app.screen.query_one("#ancestry", Static).render())
        assert ancestry.startswith("best: gen 3 #") and (" rated " in ancestry)
        await pilot.press("q")  # back to the start screen, not out of the console
        await pilot.pause()
        assert isinstance(app.screen, StartScreen) and app.is_running

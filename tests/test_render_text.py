"""What the HUD, the transition and the slider say and draw, checked without a terminal: the
modules that hold it import no Textual."""

from __future__ import annotations

import subprocess
import sys
from types import SimpleNamespace

import pytest

from console.render.arena_palette import MONO_PALETTE, PALETTE, palette
from console.render.hud_text import HudState, bar, clock_text, hud_text
from console.render.slider_track import bar_span, random_start, slider_text, snap_value
from console.render.terminal_caps import TerminalCaps
from console.render.transition_text import describe_generation
from sim.types import HumanCommand

PURE = (
    "console.render.arena_palette",
    "console.render.hud_text",
    "console.render.slider_track",
    "console.render.transition_text",
)
ASCII_MONO = TerminalCaps(charset="ascii", colour="none")


@pytest.mark.parametrize("module", PURE)
def test_the_module_imports_without_textual(module: str) -> None:
    code = f"import sys, {module}; sys.exit('textual' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


def state(**changes: object) -> HudState:
    values: dict[str, object] = {
        "generation": 2,
        "n_generations": 10,
        "trial": 3,
        "n_trials": 7,
        "elapsed_s": 65.0,
        "limit_s": 120.0,
        "battery": 0.15,
        "command": HumanCommand(vx=0.4, sound=True),
    }
    return HudState(**{**values, **changes})  # type: ignore[arg-type]


def test_the_hud_says_where_the_session_is_and_what_the_command_is() -> None:
    text = hud_text(state(), (0.8, 0.8, 1.2), TerminalCaps(), 26).plain
    for words in ("Generation 2/10", "Trial      3/7", "Time  1:05 / 2:00", "Robot battery  15%"):
        assert words in text
    assert "fwd  ▲▲   forward 0.40" in text and "SOUND" in text and "CHARGE" not in text
    assert text.rstrip().endswith("enter: end and rate")


def test_the_hud_of_a_practice_trial_paused_on_a_plain_terminal() -> None:
    caps = ASCII_MONO
    text = hud_text(state(n_trials=0, paused=True, contact=True), (0.8, 0.8, 1.2), caps, 20)
    assert "Practice" in text.plain and "Generation" not in text.plain
    assert "CONTACT" in text.plain and "\nPAUSED\n" in text.plain
    assert text.plain.isascii()
    assert "fwd  ^^   forward 0.40" in hud_text(state(), (0.8, 0.8, 1.2), caps, 20, False).plain


def test_clock_and_bars() -> None:
    assert clock_text(125.9) == "2:05" and clock_text(-3) == "0:00"
    assert bar(0.5, 4) == "██  " and bar(0.5, 4, ASCII_MONO) == "##  "
    assert palette(TerminalCaps()) is PALETTE and palette(ASCII_MONO) is MONO_PALETTE


def test_the_transition_says_the_same_in_every_condition() -> None:
    record = SimpleNamespace(generation=0, ratings=[0.2, 0.8])
    assert describe_generation(record, 3) == (
        "Generation 1 of 3 is complete.\n"
        "The robots of generation 2 are being made from your ratings."
    )
    last = describe_generation(SimpleNamespace(generation=2, ratings=[0.2, 0.8]), 3, True)
    assert last == "Generation 3 of 3 is complete.\nYour 2 ratings: mean 0.50, best 0.80."


def test_the_slider_scale_and_track() -> None:
    assert snap_value(0.337, 0, 100, 1, 0) == 34 and snap_value(1.7, 0.0, 1.0, 0.01, 2) == 1.0
    start = random_start(0, 100, 1, seed=7)
    assert start == random_start(0, 100, 1, seed=7) and 0 <= start <= 1
    assert bar_span(20, "0", "100") == (2, 15)
    unset = slider_text(20, ("0", "100"), None, ("", None, 0)).plain
    assert unset == "0 ├────────────┤ 100\nnot set"
    placed = slider_text(20, ("0", "100"), 1.0, ("", 100.0, 0), unicode=False).plain
    assert placed == "0 |------------O 100\n100"


def test_counted_nouns_agree_with_their_number() -> None:
    from console.wording import count

    assert [count(n, "session") for n in (0, 1, 2)] == ["0 sessions", "1 session", "2 sessions"]
    assert count(1, "incomplete session") == "1 incomplete session"
    assert count(3, "analysis", "analyses") == "3 analyses"

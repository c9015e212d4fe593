from __future__ import annotations

import os
import subprocess
import sys

import pytest

from console.render.terminal_caps import TerminalCaps, detect_caps, locale_coerced


@pytest.mark.parametrize(
    ("env", "charset"),
    [
        ({}, "ascii"),
        ({"LANG": "C"}, "ascii"),
        ({"LANG": "en_GB.UTF-8"}, "unicode"),
        ({"LANG": "en_GB.UTF-8", "LC_ALL": "C"}, "ascii"),
        ({"LANG": "C", "LC_CTYPE": "C.utf8"}, "unicode"),
        ({"LC_ALL": "de_DE.ISO-8859-1", "LANG": "en_US.UTF-8"}, "ascii"),
    ],
)
def test_charset_follows_the_posix_locale_order(env: dict[str, str], charset: str) -> None:
    assert detect_caps(env).charset == charset


@pytest.mark.parametrize(
    ("env", "colour"),
    [
        ({"TERM": "xterm-256color"}, "256"),
        ({"TERM": "xterm-256color", "NO_COLOR": "1"}, "none"),
        ({"TERM": "xterm-256color", "NO_COLOR": ""}, "256"),
        ({"TERM": "dumb", "COLORTERM": "truecolor"}, "none"),
        ({"TERM": "xterm", "COLORTERM": "24bit"}, "truecolor"),
        ({"TERM": "screen"}, "16"),
    ],
)
def test_colour_follows_no_color_term_and_colorterm(env: dict[str, str], colour: str) -> None:
    assert detect_caps(env).colour == colour


def test_explicit_choices_win_and_bad_ones_are_refused() -> None:
    caps = detect_caps({"LANG": "en_US.UTF-8"}, charset="ascii", colour="none")
    assert caps == TerminalCaps(charset="ascii", colour="none")
    assert not caps.unicode and not caps.has_colour
    with pytest.raises(ValueError, match="charset must be one of"):
        detect_caps({}, charset="latin1")


@pytest.mark.parametrize(
    ("env", "utf8_mode", "coerced"),
    [
        ({"LANG": "C", "LC_CTYPE": "C.UTF-8"}, True, True),
        ({"LC_CTYPE": "C.UTF-8"}, True, True),
        ({"LANG": "C", "LC_CTYPE": "C.UTF-8"}, False, False),  # the user's own LC_CTYPE
        ({"LANG": "C", "LC_CTYPE": "C.UTF-8", "PYTHONUTF8": "1"}, True, False),
        ({"LC_ALL": "C", "LC_CTYPE": "C.UTF-8"}, True, False),
    ],
)
def test_pythons_own_locale_coercion_is_recognised(
    env: dict[str, str], utf8_mode: bool, coerced: bool
) -> None:
    assert locale_coerced(env, utf8_mode) is coerced


def test_a_coerced_c_locale_is_still_ascii_for_this_process() -> None:
    # What `LANG=C hmhe-console` sees from inside: Python set LC_CTYPE=C.UTF-8 itself.
    code = "from console.render.terminal_caps import detect_caps; print(detect_caps().charset)"
    env = {k: v for k, v in os.environ.items() if not k.startswith(("LC_", "LANG", "PYTHONUTF8"))}
    for lang, charset in (("C", "ascii"), ("C.UTF-8", "unicode")):
        out = subprocess.run(
            [sys.executable, "-c", code], env={**env, "LANG": lang}, capture_output=True, text=True
        )
        assert out.stdout.strip() == charset, (lang, out.stderr)

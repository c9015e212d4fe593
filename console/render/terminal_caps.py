"""What the participant's terminal can show: its character set and its colours.

One rule for the whole console (arena, plots, the first-person camera), decided once at start-up
from the environment, so that a participant on a `LANG=C` SSH link or a monochrome terminal gets
a rendering they can read instead of mojibake or invisible colour cues. No Textual here: the
headless tools and the tests use the same rule.

- charset "auto": UTF-8 when the locale that governs character types says so (LC_ALL, then
  LC_CTYPE, then LANG, the POSIX order); otherwise ASCII. An unset locale is POSIX "C", so ASCII.
  Python itself rewrites the environment it runs in: started under a locale it cannot use (C,
  POSIX, or one not installed) it "coerces" it (PEP 538) by setting LC_CTYPE=C.UTF-8 in its own
  os.environ and turning on its UTF-8 mode. That LC_CTYPE says nothing of the terminal, so for
  the running interpreter's environment it is skipped and LANG decides (`LANG=C` stays ASCII).
- colour "auto": none when NO_COLOR is set and not empty (no-color.org) or TERM is "dumb";
  truecolor when COLORTERM says truecolor/24bit; 256 when TERM names a 256-colour terminal;
  16 otherwise.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

Charset = Literal["unicode", "ascii"]
ColourMode = Literal["none", "16", "256", "truecolor"]
CHARSETS: tuple[str, ...] = ("auto", "unicode", "ascii")
COLOUR_MODES: tuple[str, ...] = ("auto", "none", "16", "256", "truecolor")


@dataclass(frozen=True)
class TerminalCaps:
    charset: Charset = "unicode"
    colour: ColourMode = "truecolor"

    @property
    def unicode(self) -> bool:
        return self.charset == "unicode"

    @property
    def has_colour(self) -> bool:
        return self.colour != "none"

    def glyph(self, unicode: str, ascii: str) -> str:
        """`unicode` where the terminal shows it, else its ASCII stand-in."""
        return unicode if self.unicode else ascii


_COERCED_CTYPES = ("C.UTF-8", "C.utf8", "UTF-8")  # what PEP 538 coercion writes to LC_CTYPE


def locale_coerced(environ: Mapping[str, str], utf8_mode: bool) -> bool:
    """Whether LC_CTYPE in `environ` is Python's own coercion (PEP 538) rather than the user's:
    the interpreter is in UTF-8 mode without being asked (PYTHONUTF8), LC_ALL is unset (it
    would have prevented coercion) and LC_CTYPE holds the coercion's value."""
    return (
        utf8_mode
        and "PYTHONUTF8" not in environ
        and not environ.get("LC_ALL")
        and environ.get("LC_CTYPE", "") in _COERCED_CTYPES
    )


def locale_is_utf8(environ: Mapping[str, str], coerced: bool = False) -> bool:
    names = ("LC_ALL", "LANG") if coerced else ("LC_ALL", "LC_CTYPE", "LANG")
    for name in names:
        value = environ.get(name, "")
        if value:
            norm = value.lower().replace("-", "").replace("_", "")
            return "utf8" in norm
    return False


def detect_charset(environ: Mapping[str, str], coerced: bool = False) -> Charset:
    return "unicode" if locale_is_utf8(environ, coerced) else "ascii"


def detect_colour(environ: Mapping[str, str]) -> ColourMode:
    if environ.get("NO_COLOR", "") != "" or environ.get("TERM", "") == "dumb":
        return "none"
    if environ.get("COLORTERM", "").lower() in ("truecolor", "24bit"):
        return "truecolor"
    if "256color" in environ.get("TERM", ""):
        return "256"
    return "16"


def detect_caps(
    environ: Mapping[str, str] | None = None, charset: str = "auto", colour: str = "auto"
) -> TerminalCaps:
    """The terminal's capabilities; an explicit `charset`/`colour` (not "auto") wins.

    `environ` None is this process's own environment, read with Python's locale coercion
    undone (see the module's doc); a mapping given is taken as the user's, as it is."""
    if charset not in CHARSETS:
        raise ValueError(f"charset must be one of {', '.join(CHARSETS)}, not {charset!r}")
    if colour not in COLOUR_MODES:
        raise ValueError(f"colour must be one of {', '.join(COLOUR_MODES)}, not {colour!r}")
    env = os.environ if environ is None else environ
    coerced = environ is None and locale_coerced(env, bool(sys.flags.utf8_mode))
    cs: Charset = detect_charset(env, coerced) if charset == "auto" else charset  # type: ignore[assignment]
    col: ColourMode = detect_colour(env) if colour == "auto" else colour  # type: ignore[assignment]
    return TerminalCaps(charset=cs, colour=col)

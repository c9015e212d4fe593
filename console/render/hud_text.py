"""What the trial HUD says: which mark is which (a legend in words for every cue of the arena),
where the session is, the trial timer, the program robot's battery, the participant's command in
force, and the pause state.

The command shows each axis by its direction, never by the sign of its value: an arrow that
points the way the robot goes (up for forward, left for sideways left, anticlockwise for a turn
to the left), as many arrows as key steps, the direction in words and the size of the command.
All of it in ASCII where the terminal has no UTF-8, and without colour (NO_COLOR) in weights and
reverse video only, so the words and shapes carry every cue."""

from __future__ import annotations

import math
from dataclasses import dataclass

from rich.style import Style
from rich.text import Text

from console.render.arena_palette import palette
from console.render.cues import CUES
from console.render.terminal_caps import TerminalCaps
from sim.types import HumanCommand


@dataclass(frozen=True, slots=True)
class HudState:
    """Everything the HUD shows; generation and trial are 1-based here (as a person counts)."""

    generation: int
    n_generations: int
    trial: int
    n_trials: int
    elapsed_s: float
    limit_s: float
    battery: float  # the program robot's, 0..1
    command: HumanCommand
    paused: bool = False
    can_rate: bool = True
    contact: bool = False
    input_note: str = ""  # e.g. "gamepad: unplugged"


def clock_text(seconds: float) -> str:
    seconds = max(0, int(seconds))
    return f"{seconds // 60}:{seconds % 60:02d}"


UTF8_COLOUR = TerminalCaps()


def bar(fraction: float, width: int, caps: TerminalCaps = UTF8_COLOUR) -> str:
    """A bar of `width` cells, in eighths of a cell (`█████▍   `) or in ASCII whole cells."""
    fraction = max(0.0, min(1.0, fraction))
    if not caps.unicode:
        return ("#" * round(fraction * width)).ljust(width)
    eighths = round(fraction * width * 8)
    full, part = divmod(eighths, 8)
    return ("█" * full + (" ▏▎▍▌▋▊▉"[part] if part else "")).ljust(width)


# Per axis: its label, and for a positive and a negative command the direction's word and its
# arrow (UTF-8, ASCII). vx is forward, vy to the robot's left, yaw rate anticlockwise: the
# robot's own frame, as the keys are (w forward, a left, q turn left).
AXES: dict[str, tuple[str, tuple[str, str, str], tuple[str, str, str]]] = {
    "vx": ("fwd", ("forward", "▲", "^"), ("back", "▼", "v")),
    "vy": ("side", ("left", "◀", "<"), ("right", "▶", ">")),
    "yaw_rate": ("turn", ("left", "↺", "<"), ("right", "↻", ">")),
}
ARROWS_MAX = 4  # arrows at the axis's limit (the drive's steps from stop to full)


def axis_text(
    axis: str, value: float, limit: float, caps: TerminalCaps = UTF8_COLOUR, eps: float = 1e-9
) -> str:
    """One axis of the command by direction: e.g. `fwd  ▲▲   forward 0.30`, `side ◀    left
    0.15`, `turn ↺↺↺  left    0.90`; at zero only the label and `0.00`."""
    label, positive, negative = AXES[axis]
    if abs(value) <= eps:
        return f"{label:<5}{'':<5}{'':<8}{0.0:4.2f}"
    word, arrow_u, arrow_a = positive if value > 0 else negative
    share = abs(value) / limit if limit > 0 else 1.0
    n = max(1, min(ARROWS_MAX, math.ceil(share * ARROWS_MAX - 1e-6)))
    arrows = caps.glyph(arrow_u, arrow_a) * n
    return f"{label:<5}{arrows:<5}{word:<8}{abs(value):4.2f}"


def legend(caps: TerminalCaps) -> Text:
    """Every cue of the arena, its mark (as the arena draws it, in its style) and its name,
    two to a line."""
    styles = palette(caps)
    out = Text()
    for i, cue in enumerate(CUES):
        out.append(caps.glyph(cue.braille, cue.ascii), style=styles[cue.layers[-1]])
        out.append(" " + (cue.words.ljust(12) if i % 2 == 0 else cue.words + "\n"))
    return out


def hud_text(
    s: HudState,
    limits: tuple[float, float, float],
    caps: TerminalCaps,
    width: int,
    show_legend: bool = True,
) -> Text:
    """The HUD's lines for `s` in a panel `width` cells wide: `limits` are the drive's largest
    command on each axis (vx, vy, yaw rate), the arrows' scale; `show_legend` puts the map's
    legend first."""

    def style(colour: str, mono: str = "") -> Style:
        return Style.parse(colour if caps.has_colour else mono or "none")

    t = legend(caps) if show_legend else Text()
    if s.n_trials == 0:  # the practice trial (console.protocol.practice): not counted
        t.append("Practice\n\n", style="bold")
    else:
        t.append(f"Generation {s.generation}/{s.n_generations}\n", style="bold")
        t.append(f"Trial      {s.trial}/{s.n_trials}\n", style="bold")
    t.append(f"Time  {clock_text(s.elapsed_s)} / {clock_text(s.limit_s)}\n")
    elapsed = s.elapsed_s / s.limit_s if s.limit_s else 0
    t.append(bar(elapsed, width, caps) + "\n", style=style("cyan"))
    t.append("\nRobot battery ")
    t.append(f"{s.battery:4.0%}\n", style="bold")
    low = s.battery < 0.2
    t.append(bar(s.battery, width, caps) + "\n", style=style("red" if low else "yellow"))
    t.append("\nYour command\n", style="bold")
    cmd = s.command
    for axis, value, limit in zip(AXES, (cmd.vx, cmd.vy, cmd.yaw_rate), limits, strict=True):
        t.append(axis_text(axis, value, limit, caps) + "\n")
    t.append("SOUND " if cmd.sound else "      ", style=style("bold magenta", "bold"))
    t.append("CHARGE" if cmd.charge else "      ", style=style("bold green", "bold"))
    t.append("\n")
    if s.contact:
        t.append("CONTACT\n", style=style("bold white on red", "bold reverse"))
    else:
        t.append("\n")
    if s.input_note:
        t.append(s.input_note + "\n", style=style("yellow"))
    if s.paused:
        pause = caps.glyph("⏸ PAUSED", "PAUSED")
        t.append(f"\n{pause}\n", style=style("bold reverse yellow", "bold reverse"))
    elif s.can_rate:
        t.append("\nenter: end and rate\n", style="dim")
    else:
        t.append("\n(rating opens shortly)\n", style="dim")
    return t

"""A slider's scale and what it draws: the value at a point of the track, the random first
place, and the track with its marker and status line (`console.tui.widgets.slider`)."""

from __future__ import annotations

import random

from rich.text import Text


def snap_value(fraction: float, low: float, high: float, fine_step: float, decimals: int) -> float:
    """The value at `fraction` (0..1, clipped) of [low, high], rounded to the fine step."""
    fraction = max(0.0, min(1.0, fraction))
    ticks = round(fraction * (high - low) / fine_step)
    value = round(low + ticks * fine_step, decimals)
    return max(low, min(high, value))


def random_start(low: float, high: float, fine_step: float, seed: int | None) -> float:
    """Where the first move from "not set" places the marker: a fraction on the fine grid,
    drawn from `seed`."""
    ticks = round((high - low) / fine_step)
    return random.Random(seed).randint(0, ticks) / ticks


def bar_span(width: int, low_label: str, high_label: str) -> tuple[int, int]:
    """First and last cell of the track in a slider `width` cells wide."""
    left = len(low_label) + 1
    right = width - len(high_label) - 2
    return left, max(left + 1, right)


def slider_text(
    width: int,
    labels: tuple[str, str],
    fraction: float | None,
    status: tuple[str, float | None, int],
    unicode: bool = True,
) -> Text:
    """The track between its end labels with the marker at `fraction` (None: unset), over the
    status line; `status` is (hint, value, decimals): the hint when there is one, else the
    value or "not set". ASCII where the terminal shows no UTF-8 (`unicode` False)."""
    low_label, high_label = labels
    hint, value, decimals = status
    left, right = bar_span(width, low_label, high_label)
    end_l, rule, end_r, mark = ("├", "─", "┤", "●") if unicode else "|-|O"
    track = [end_l, *[rule] * (right - left - 1), end_r]
    if fraction is not None:
        track[round(fraction * (right - left))] = mark
    line = Text()
    line.append(low_label + " ", style="dim")
    line.append("".join(track))
    line.append(" " + high_label, style="dim")
    if fraction is not None:
        at = left + round(fraction * (right - left))
        line.stylize("bold reverse", at, at + 1)
    shown = Text()
    if hint:
        shown.append(hint, style="bold red")
    elif value is None:
        shown.append("not set", style="dim italic")
    else:
        shown.append(f"{value:.{decimals}f}", style="bold")
    return line + Text("\n") + shown

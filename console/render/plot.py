"""Line plots drawn in braille, for the end-of-session summary (fitness, diversity by generation).

No Textual here: `plot_lines` gives Rich `Text` lines (y labels, the braille plot area, x labels
and a legend), so the summary screen and tests share it.

The series never differ by colour alone: each has its own marker, drawn at every generation's
point and named in the legend, so the plot reads on a monochrome terminal (NO_COLOR). Without
UTF-8 (`console.render.terminal_caps`) the plot is ASCII: each series' line in its marker character.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from rich.text import Text

from console.render.braille import BrailleCanvas, ascii_frame
from console.render.terminal_caps import TerminalCaps


@dataclass(frozen=True, slots=True)
class Series:
    label: str
    y: Sequence[float]  # one value per x = 1, 2, ... (generation, as a person counts)
    style: str  # a Rich style: its colour draws the line and the legend


# Each series' marker, in turn (UTF-8, ASCII); none is an axis character (`+|-`).
MARKERS: tuple[tuple[str, str], ...] = (("●", "o"), ("▲", "^"), ("■", "x"), ("◆", "*"))
_AXIS = {"tick": ("┤", "+"), "rule": ("│", "|"), "corner": ("└", "+"), "axis": ("─", "-")}


def _label(v: float) -> str:
    return f"{v:.3g}"


def marker(i: int, caps: TerminalCaps) -> str:
    """Series i's marker on this terminal."""
    return caps.glyph(*MARKERS[i % len(MARKERS)])


def _ascii_table(n_series: int, caps: TerminalCaps) -> np.ndarray:
    """Every cell of series i's line drawn in its marker character (layer i + 1)."""
    table = np.full((n_series + 1, 256), ord(" "), dtype=np.uint8)
    for i in range(n_series):
        table[i + 1, 1:] = ord(marker(i, caps))
    return table


def plot_lines(
    series: Sequence[Series],
    cols: int,
    rows: int,
    y_min: float | None = None,
    caps: TerminalCaps = TerminalCaps(),  # noqa: B008 (frozen, a constant)
) -> list[Text]:
    """`rows` Text lines of at most `cols` cells: a y axis, the lines, x labels and a legend
    (at least 4 rows keep all of them; fewer keep the bottom ones)."""
    # Long because it lays out one picture (axis, lines, labels, legend) row by row.
    axis = {name: caps.glyph(*pair) for name, pair in _AXIS.items()}
    values = [np.asarray(s.y, dtype=np.float64) for s in series]
    finite = np.concatenate([v[np.isfinite(v)] for v in values] or [np.zeros(0)])
    n = max((v.size for v in values), default=0)
    lo = float(finite.min()) if finite.size else 0.0
    hi = float(finite.max()) if finite.size else 1.0
    if y_min is not None:
        lo = min(lo, y_min)
    if hi - lo < 1e-12:
        hi, lo = hi + 0.5, lo - 0.5
    gutter = max(len(_label(lo)), len(_label(hi))) + 1
    plot_cols, plot_rows = max(2, cols - gutter), max(1, rows - 3)
    canvas = BrailleCanvas(plot_cols, plot_rows)
    w, h = canvas.dot_width - 1, canvas.dot_height - 1
    points: list[tuple[np.ndarray, np.ndarray]] = []
    for layer, v in enumerate(values, start=1):
        x = np.arange(v.size) * (w / max(1, n - 1)) if n > 1 else np.full(v.size, w / 2)
        y = h - (v - lo) / (hi - lo) * h
        ok = np.isfinite(y)
        points.append((x[ok], y[ok]))
        if ok.sum() == 1:
            canvas.points(x[ok], y[ok], layer)
        elif ok.any():
            canvas.polyline(x[ok], y[ok], layer)
            canvas.points(x[ok], y[ok], layer)
    frame = canvas.pack()
    if not caps.unicode:
        frame = ascii_frame(frame, _ascii_table(len(series), caps))
    chars = [list(row) for row in frame.text_rows()]
    layers = frame.layers.copy()
    # The markers over the lines, at each generation's point (a later series wins a cell).
    for i, (x, y) in enumerate(points):
        cell_c = np.clip(np.floor(x + 0.5).astype(int) // 2, 0, plot_cols - 1)
        cell_r = np.clip(np.floor(y + 0.5).astype(int) // 4, 0, plot_rows - 1)
        for r, c in zip(cell_r.tolist(), cell_c.tolist(), strict=True):
            chars[r][c] = marker(i, caps)
            layers[r, c] = i + 1
    lines: list[Text] = []
    for r, row in enumerate(chars):
        label = _label(hi) if r == 0 else _label(lo) if r == plot_rows - 1 else ""
        rule = label.rjust(gutter - 1) + axis["tick"] if label else " " * (gutter - 1)
        line = Text(rule if label else rule + axis["rule"])
        for c, ch in enumerate(row):
            layer = int(layers[r, c])
            line.append(ch, style=series[layer - 1].style if layer else "")
        lines.append(line)
    last = str(n) if n else ""
    rule = " " * (gutter - 1) + axis["corner"] + axis["axis"] * plot_cols
    lines.append(Text(rule[:cols]))
    ticks = " " * gutter + "1" + last.rjust(plot_cols - 1) if n > 1 else " " * gutter + last
    lines.append(Text(ticks[:cols]))
    legend = Text(" " * gutter)
    for i, s in enumerate(series):
        legend.append(marker(i, caps) + " ", style=s.style)
        legend.append(s.label + "  ")
    lines.append(legend)
    return lines[-rows:]

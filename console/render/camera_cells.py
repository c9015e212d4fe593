"""A camera image as terminal cells: two pixels per cell with `▀`, or a luminance ramp.

`CellPacker(mode)` turns an (2 * rows, cols, 3) RGB image into a `CellFrame`: per cell a glyph,
a foreground and a background colour key. The mode follows the console's one terminal rule
(`console.render.terminal_caps`):

- "truecolor": `▀` with the top pixel as foreground and the bottom one as background, each
  channel quantised to 32 levels (a step of 8), so that a pixel whose shade wobbles by a unit or
  two does not repaint its cell; a cell whose two pixels agree is a space on its background
  (half the escape). Keys are packed 0xRRGGBB.
- "256": the same cells, each pixel mapped to the nearest of the xterm 6x6x6 cube and its 24
  greys (the scene is mostly grey, which the cube alone renders in 6 steps); keys are palette
  indices. A 16-colour terminal gets these too: the terminal library maps them down.
- "ramp": no colour or an ASCII charset. One glyph per cell from a luminance ramp of ASCII
  characters (the two pixels averaged); with colour still available (ASCII charset only) the
  glyph is drawn in the cell's quantised colour, so the robot's body, head and eyes keep their
  colours.

Why packed by hand and not by a library (figures: `bench/bench_camera.py`, kept in
docs/performance.md). chafa.py (libchafa) picks symbols and dithers best, but at 51x23 cells it
costs several times our whole frame and its output is a fresh string of escapes per frame
that cannot be diffed cell by cell, so every frame goes out whole; rich-pixels builds a Rich
segment per pixel pair (slowest, and the same whole-frame output); textual-image's Kitty/Sixel
modes send real pixels, which most SSH terminals (and tmux) do not show, and its half-cell
fallback is a whole-image repaint too. A cell grid we own is what lets the widget send only the
cells that changed, which is where the bytes go.

No Textual here: the widget (`console.tui.widgets.first_person_view`) turns frames into strips.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Literal

import numpy as np

CellMode = Literal["truecolor", "256", "ramp"]
RAMP = " .:-=+*#%@"  # dark to light
GLYPHS = (" ", "\u2580", *RAMP)  # glyph codes: 0 space, 1 upper half block, 2.. the ramp
SPACE, UPPER = 0, 1
NO_COLOUR = -1
_STEP = 8  # truecolor quantisation step per channel


def mode_for(charset: str, colour: str) -> CellMode:
    """The cell mode for a terminal's charset ("unicode"/"ascii") and colour ("none"/"16"/
    "256"/"truecolor"), as `console.render.terminal_caps.TerminalCaps` names them."""
    if charset != "unicode" or colour == "none":
        return "ramp"
    return "truecolor" if colour == "truecolor" else "256"


@functools.cache
def xterm_palette() -> np.ndarray:
    """RGB of xterm colours 16..255 (the cube, then the greys), as (240, 3) ints."""
    levels = np.array([0, 95, 135, 175, 215, 255])
    cube = np.stack(np.meshgrid(levels, levels, levels, indexing="ij"), -1).reshape(-1, 3)
    greys = np.repeat((8 + 10 * np.arange(24))[:, None], 3, axis=1)
    return np.concatenate([cube, greys])


@functools.cache
def _lut_256() -> np.ndarray:
    """Palette index for each quantised colour (32 levels a channel), by RGB distance."""
    centres = np.arange(32) * _STEP + _STEP // 2
    grid = np.stack(np.meshgrid(centres, centres, centres, indexing="ij"), -1).reshape(-1, 3)
    pal = xterm_palette().astype(np.int32)
    best = np.empty(len(grid), dtype=np.int32)
    for start in range(0, len(grid), 4096):
        block = grid[start : start + 4096, None, :] - pal[None, :, :]
        best[start : start + 4096] = np.argmin((block * block).sum(-1), axis=1) + 16
    return best


@dataclass(frozen=True, slots=True)
class CellFrame:
    """One frame of cells: glyph codes (index into GLYPHS), foreground and background keys
    (NO_COLOUR for the terminal's default)."""

    glyph: np.ndarray  # (rows, cols) uint8
    fg: np.ndarray  # (rows, cols) int32
    bg: np.ndarray  # (rows, cols) int32
    mode: CellMode

    @property
    def shape(self) -> tuple[int, int]:
        return self.glyph.shape

    def changed(self, previous: CellFrame | None) -> np.ndarray:
        """(rows, cols) bool: the cells whose glyph or a colour differs from `previous`."""
        if previous is None or previous.shape != self.shape or previous.mode != self.mode:
            return np.ones(self.shape, dtype=bool)
        changed: np.ndarray = (
            (self.glyph != previous.glyph) | (self.fg != previous.fg) | (self.bg != previous.bg)
        )
        return changed

    def changed_spans(self, previous: CellFrame | None, gap: int = 4) -> list[tuple[int, int, int]]:
        """(row, first col, end col) of each run of changed cells; runs closer than `gap` cells
        are joined (a cursor move costs about as much as resending a few unchanged cells)."""
        diff = self.changed(previous)
        rows, cols = np.nonzero(diff)
        if rows.size == 0:
            return []
        # A new span starts at a new row or after more than `gap` unchanged cells.
        new = np.ones(rows.size, dtype=bool)
        new[1:] = (rows[1:] != rows[:-1]) | (cols[1:] - cols[:-1] > gap)
        starts = np.flatnonzero(new)
        ends = np.append(starts[1:], rows.size) - 1
        return list(
            zip(
                rows[starts].tolist(), cols[starts].tolist(), (cols[ends] + 1).tolist(), strict=True
            )
        )


class CellPacker:
    """Packs camera images into `CellFrame`s. `mode`: see the module doc; `ramp_colour`: how a
    ramp's glyphs are coloured ("none", or the terminal's "truecolor" / "256")."""

    def __init__(self, mode: CellMode, ramp_colour: str = "none") -> None:
        self.mode = mode
        self.ramp_colour = ramp_colour

    @classmethod
    def for_terminal(cls, charset: str, colour: str) -> CellPacker:
        mode = mode_for(charset, colour)
        ramp_colour = "none" if colour == "none" else mode_for("unicode", colour)
        return cls(mode, ramp_colour if mode == "ramp" else "none")

    @staticmethod
    def keys(rgb: np.ndarray, palette: str) -> np.ndarray:
        """Quantised colour keys of (..., 3) uint8 pixels: 0xRRGGBB ("truecolor") or an xterm
        palette index ("256")."""
        q = (rgb >> 3).astype(np.int32)  # 32 levels a channel (a step of _STEP)
        if palette == "256":
            indexed: np.ndarray = _lut_256()[(q[..., 0] << 10) | (q[..., 1] << 5) | q[..., 2]]
            return indexed
        q = q * _STEP + _STEP // 2
        packed: np.ndarray = (q[..., 0] << 16) | (q[..., 1] << 8) | q[..., 2]
        return packed

    def pack(self, image: np.ndarray) -> CellFrame:
        """Cells of an (2 * rows, cols, 3) uint8 RGB image (an odd last row is dropped)."""
        rows = image.shape[0] // 2
        top, bottom = image[0 : 2 * rows : 2], image[1 : 2 * rows : 2]
        if self.mode == "ramp":
            mean = ((top.astype(np.uint16) + bottom) >> 1).astype(np.uint8)
            luma = mean.astype(np.int32) @ np.array([54, 183, 19], dtype=np.int32)  # Rec. 709
            level = np.minimum((luma * len(RAMP)) >> 16, len(RAMP) - 1)
            glyph = (2 + level).astype(np.uint8)
            blank = np.full(glyph.shape, NO_COLOUR, dtype=np.int32)
            fg = blank if self.ramp_colour == "none" else self.keys(mean, self.ramp_colour)
            return CellFrame(glyph, fg.astype(np.int32), blank, self.mode)
        fg, bg = self.keys(top, self.mode), self.keys(bottom, self.mode)
        same = fg == bg
        glyph = np.where(same, SPACE, UPPER).astype(np.uint8)
        fg = np.where(same, NO_COLOUR, fg).astype(np.int32)
        return CellFrame(glyph, fg, bg.astype(np.int32), self.mode)

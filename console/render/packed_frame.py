"""A packed frame of terminal cells: each cell's braille bit pattern (or ASCII code) and the
layer that tops it, as two arrays, with what changed since the previous frame; and the ASCII
stand-ins for braille shapes. What every renderer hands the screens, apart from how it was drawn.
"""

from __future__ import annotations

import codecs
from dataclasses import dataclass

import numpy as np

# Braille dot bit for dot-row y (0..3) and dot-column x (0..1) inside one cell.
_DOT_BITS = np.array([[0x01, 0x08], [0x02, 0x10], [0x04, 0x20], [0x40, 0x80]], dtype=np.uint8)
_BLANK = 0x2800
_SPACE = 0x20
# Bit pattern -> character: the braille pattern, or a space for an empty cell. As a 256-char
# decoding table, one `charmap_decode` call turns a frame's bytes of bit patterns into its text.
_GLYPHS = chr(_SPACE) + "".join(chr(_BLANK + bits) for bits in range(1, 256))
# An ASCII frame's codes are its characters (see `ascii_frame`).
_BYTES = "".join(chr(code) for code in range(256))


@dataclass(frozen=True, slots=True)
class PackedFrame:
    """A canvas packed into cells: `codes` (rows, cols) braille bit patterns (0 = empty) and
    `layers` (rows, cols) the topmost layer id with a dot in each cell (0 = empty). `glyphs`
    decodes a code into its character: braille patterns, or for an `ascii_frame` the code is
    the ASCII character itself."""

    codes: np.ndarray
    layers: np.ndarray
    glyphs: str = _GLYPHS

    @property
    def rows(self) -> int:
        return int(self.codes.shape[0])

    @property
    def cols(self) -> int:
        return int(self.codes.shape[1])

    def text_rows(self) -> list[str]:
        """One string per cell row: braille characters, spaces for empty cells."""
        text = codecs.charmap_decode(self.codes.tobytes(), "strict", self.glyphs)[0]
        cols = self.cols
        return [text[i : i + cols] for i in range(0, len(text), cols)]

    def changed_rows(self, previous: PackedFrame | None) -> np.ndarray:
        """Indices of the rows whose characters or colours differ from `previous` (all rows when
        there is none or its size differs)."""
        differs = self._differs(previous)
        if differs is None:
            return np.arange(self.rows)
        return np.flatnonzero(differs.any(axis=1))

    def changed_spans(
        self, previous: PackedFrame | None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """`changed_rows(previous)`, and for each of those rows the columns [first, end) that
        differ (whole rows when there is no comparable `previous`); one comparison for both."""
        differs = self._differs(previous)
        if differs is None:
            rows = np.arange(self.rows)
            return rows, np.zeros_like(rows), np.full_like(rows, self.cols)
        rows = np.flatnonzero(differs.any(axis=1))
        differs = differs[rows]
        first = differs.argmax(axis=1)
        end = self.cols - differs[:, ::-1].argmax(axis=1)
        return rows, first, end

    def _differs(self, previous: PackedFrame | None) -> np.ndarray | None:
        """Which cells differ from `previous` in character or colour (None: nothing to compare)."""
        if previous is None or previous.codes.shape != self.codes.shape:
            return None
        changed: np.ndarray = (self.codes != previous.codes) | (self.layers != previous.layers)
        return changed


def line_glyphs() -> np.ndarray:
    """For each of the 256 braille bit patterns, the ASCII character that draws its shape
    best: `|` for a vertical stroke, `-` for a horizontal one, `+` where both meet, `.` for
    a few loose dots, a space for none (how the walls and the plots' axes look in ASCII)."""
    bits = np.arange(256, dtype=np.uint8)[:, None, None]
    dots: np.ndarray = (bits & _DOT_BITS) > 0  # (256, 4 rows, 2 columns)
    vertical = dots.sum(axis=1).max(axis=1) >= 3
    full_row = np.asarray(dots.all(axis=2))  # an array (the stubs also allow a scalar)
    horizontal = full_row.any(axis=1) | ((dots.any(axis=2).sum(axis=1) == 1) & ~vertical)
    out = np.full(256, ord("."), dtype=np.uint8)
    out[horizontal] = ord("-")
    out[vertical] = ord("|")
    out[horizontal & vertical] = ord("+")
    out[0] = ord(" ")
    return out


def ascii_frame(frame: PackedFrame, table: np.ndarray) -> PackedFrame:
    """`frame` in ASCII: each cell's character is `table[layer, bits]` (a (layers, 256) uint8
    table of ASCII codes), so a cell shows which layer tops it by its character alone, where a
    braille cell shows it by colour. The layers are kept (the colours, where there are any)."""
    return PackedFrame(codes=table[frame.layers, frame.codes], layers=frame.layers, glyphs=_BYTES)

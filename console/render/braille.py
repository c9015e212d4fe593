"""A layered braille canvas in numpy: dots in, one braille character per terminal cell out.

Every terminal cell holds a 2x4 grid of braille dots (Unicode U+2800..U+28FF), so a canvas of
`cols x rows` cells is a `(rows*4, cols*2)` dot image. Dots here are not booleans but *layer ids*
(uint8, 0 = empty): drawing a higher layer over a lower one wins the cell's colour, while the
character is the union of every layer's dots. Packing the whole image into characters and colours
is two vectorised reductions, with no Python loop over cells.

Empty cells are spaces, not U+2800 (the blank braille pattern): a space costs one byte on the wire,
copies cleanly out of a terminal, and every font draws it blank.

`BrailleCanvas` is the general canvas (plots, and the reference drawing of the arena);
`DotRaster` is the fixed-size raster the arena renderer redraws every frame with a few array calls.
This module needs no Textual, so the rasteriser is tested and benchmarked on its own.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from console.render.packed_frame import (  # re-exported: the canvas's output type
    _DOT_BITS,
    PackedFrame,
    ascii_frame,
    line_glyphs,
)

__all__ = [
    "BrailleCanvas",
    "DotRaster",
    "PackedFrame",
    "ascii_frame",
    "line_glyphs",
    "segment_dots",
]


class BrailleCanvas:
    """A `cols x rows` cell canvas of `(rows*4, cols*2)` dots, drawn in dot coordinates.

    Dot coordinates are floats, x to the right and y downwards, (0, 0) the centre of the top-left
    dot; they are rounded to the nearest dot and anything off the canvas is dropped.

    Drawing calls only queue their dots; `pack()` writes them all with one fancy assignment in
    layer order (so a dot drawn by two layers keeps the higher, whatever the call order) and
    packs the image with a handful of strided array operations. A frame is therefore a fixed,
    small number of numpy calls however many primitives it has, which is what makes it fast.
    """

    def __init__(self, cols: int, rows: int) -> None:
        if cols < 1 or rows < 1:
            raise ValueError(f"canvas must be at least 1x1 cells, not {cols}x{rows}")
        self.cols = cols
        self.rows = rows
        self.image = np.zeros((rows * 4, cols * 2), dtype=np.uint8)
        self._weights = np.tile(_DOT_BITS, (rows, cols))
        self._points: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        # Queued segments, flat: x0, y0, x1, y1, layer, step for each (a flat list of floats
        # converts to an array several times faster than a list of tuples).
        self._segments: list[float] = []
        # A frozen background (what never moves, such as the walls) and its packed cells.
        self.background_key: object = None
        self._base: np.ndarray | None = None
        self._base_frame: PackedFrame | None = None
        self._dirty: tuple[int, int] | None = None  # dot rows drawn since the last clear

    @property
    def dot_width(self) -> int:
        return self.cols * 2

    @property
    def dot_height(self) -> int:
        return self.rows * 4

    def clear(self) -> None:
        """Back to the frozen background (or to empty when there is none)."""
        if self._base is None:
            self.image.fill(0)
            self._dirty = (0, self.dot_height)
        elif self._dirty is not None:
            lo, hi = self._dirty
            self.image[lo:hi] = self._base[lo:hi]
            self._dirty = None
        self._points.clear()
        self._segments.clear()

    def reset_background(self) -> None:
        """Drop the frozen background: an empty canvas."""
        self._base = self._base_frame = None
        self.background_key = None
        self.clear()

    def freeze(self, key: object) -> None:
        """Keep what is drawn now as the background every `clear()` returns to, so a frame
        packs only the rows drawn on top of it. `key` names it (`background_key`)."""
        self._base = None
        self._base_frame = None
        self._dirty = (0, self.dot_height)
        self._base_frame = self.pack()
        self._base = self.image.copy()
        self._dirty = None
        self.background_key = key

    def points(self, x: np.ndarray, y: np.ndarray, layer: int | np.ndarray) -> None:
        """Set the dots nearest to each (x, y) to `layer` (one, or one per point)."""
        x = np.atleast_1d(np.asarray(x, dtype=np.float64)).ravel()
        y = np.atleast_1d(np.asarray(y, dtype=np.float64)).ravel()
        if x.size:
            self._points.append((x, y, np.broadcast_to(np.asarray(layer, np.float64), x.shape)))

    def segment(
        self, x0: float, y0: float, x1: float, y1: float, layer: int, step: int = 1
    ) -> None:
        """One straight segment; `step` > 1 dots it (every step-th dot)."""
        self._segments.extend((x0, y0, x1, y1, layer, step))

    def segments(
        self,
        x0: np.ndarray,
        y0: np.ndarray,
        x1: np.ndarray,
        y1: np.ndarray,
        layer: int,
        step: int = 1,
    ) -> None:
        """Several straight segments (x0, y0)-(x1, y1) of one layer."""
        ends = np.broadcast_arrays(*(np.atleast_1d(np.asarray(a, float)) for a in (x0, y0, x1, y1)))
        for a, b, c, d in zip(*(e.ravel().tolist() for e in ends), strict=True):
            self._segments.extend((a, b, c, d, layer, step))

    def polyline(
        self,
        x: np.ndarray | Sequence[float],
        y: np.ndarray | Sequence[float],
        layer: int,
        closed: bool = False,
    ) -> None:
        """Join consecutive points; `closed` joins the last back to the first."""
        xs, ys = list(np.asarray(x, float).ravel()), list(np.asarray(y, float).ravel())
        if closed:
            xs.append(xs[0])
            ys.append(ys[0])
        for i in range(len(xs) - 1):
            self._segments.extend((xs[i], ys[i], xs[i + 1], ys[i + 1], layer, 1))

    def _segment_dots(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every queued segment's dots at once (x, y, layer)."""
        table = np.array(self._segments, dtype=np.float64).reshape(-1, 6)
        dots, per_segment = segment_dots(table[:, :4].T, table[:, 5])
        return dots[0], dots[1], np.repeat(table[:, 4], per_segment)

    def _flush(self) -> None:
        xs, ys, ls = [], [], []
        for x, y, layer in self._points:
            xs.append(x)
            ys.append(y)
            ls.append(layer)
        if self._segments:
            x, y, layer = self._segment_dots()
            xs.append(x)
            ys.append(y)
            ls.append(layer)
        self._points.clear()
        self._segments.clear()
        if not xs:
            return
        x = np.concatenate(xs) if len(xs) > 1 else xs[0]
        y = np.concatenate(ys) if len(ys) > 1 else ys[0]
        layer = np.concatenate(ls) if len(ls) > 1 else ls[0]
        # Round half up to the nearest dot; bounds are checked first, on the floats, so the
        # truncating cast only ever sees non-negative values.
        w, h = self.dot_width - 0.5, self.dot_height - 0.5
        inside = (x > -0.5) & (x < w) & (y > -0.5) & (y < h)
        yi = (y[inside] + 0.5).astype(np.intp)
        flat = yi * self.dot_width + (x[inside] + 0.5).astype(np.intp)
        if flat.size == 0:
            return
        # In layer order, so where layers share a dot the last (highest) write stays.
        layer = layer[inside].astype(np.uint8)
        if (layer[1:] < layer[:-1]).any():  # the scene draws in layer order: no sort then
            order = np.argsort(layer, kind="stable")
            flat, layer = flat[order], layer[order]
        image = self.image.reshape(-1)
        image[flat] = np.maximum(image[flat], layer)
        lo, hi = int(yi.min()), int(yi.max()) + 1
        if self._dirty is not None:
            lo, hi = min(lo, self._dirty[0]), max(hi, self._dirty[1])
        self._dirty = (lo, hi)

    def pack(self) -> PackedFrame:
        """Pack the dot image into one braille pattern and one topmost layer per cell.

        Only the cell rows drawn since the last `clear()` are packed; the others are copied from
        the frozen background's packed cells."""
        self._flush()
        base = self._base_frame
        if base is None:
            r0, r1 = 0, self.rows
        elif self._dirty is None:
            return PackedFrame(codes=base.codes.copy(), layers=base.layers.copy())
        else:
            r0, r1 = self._dirty[0] // 4, -(-self._dirty[1] // 4)
        img = self.image[r0 * 4 : r1 * 4]
        # Bits: weight each set dot by its braille bit, then add the 2 columns and 4 rows of
        # every cell with strided slices (no bit can be set twice, so sums are ORs).
        m = (img > 0).view(np.uint8) * self._weights[r0 * 4 : r1 * 4]
        pair = m[:, 0::2] + m[:, 1::2]
        codes = pair[0::4] + pair[1::4] + pair[2::4] + pair[3::4]
        top = np.maximum(img[:, 0::2], img[:, 1::2])
        layers = np.maximum(np.maximum(top[0::4], top[1::4]), np.maximum(top[2::4], top[3::4]))
        if base is None:
            return PackedFrame(codes=codes, layers=layers)
        all_codes, all_layers = base.codes.copy(), base.layers.copy()
        all_codes[r0:r1], all_layers[r0:r1] = codes, layers
        return PackedFrame(codes=all_codes, layers=all_layers)


_STEPS = np.arange(4096, dtype=np.float64)  # sample numbers along a segment (longer is clamped)


def segment_dots(ends: np.ndarray, steps: np.ndarray) -> tuple[np.ndarray, int]:
    """Dots of straight segments, all at once: `ends` (4, n) rows x0, y0, x1, y1 (a column per
    segment) and a `step` each; returns (2, n * k) dot coordinates (x row, y row), segment by
    segment, and k (dots per segment).

    A segment of length L dots (L the larger of its x and y extents, rounded up) gets
    floor(L / step) + 1 evenly spaced dots, `step` apart, so a solid line has one dot per column
    or row and a dotted one costs no more. Every segment gets the same k samples, the shorter ones
    repeating their last dot: a rectangular (segments x k) grid with no mask or compaction, and
    the repeats set a dot that is already set. Coordinates are rows, not (x, y) pairs, so every
    operation runs along the long axis."""
    delta = ends[2:] - ends[:2]
    extent = np.abs(delta)
    span = np.ceil(np.maximum(extent[0], extent[1]))
    last = span // steps
    k = min(int(last.max()) + 1, _STEPS.size)
    t = np.minimum(_STEPS[:k], last[:, None]) * (steps / np.maximum(span, 1.0))[:, None]
    dots = ends[:2, :, None] + t * delta[:, :, None]
    return dots.reshape(2, -1), k


# Bit position (0..7) of the braille dot at dot-row y (0..3) and dot-column x (0..1) of a cell.
_DOT_BIT_POS = np.log2(_DOT_BITS).astype(np.intp)


class DotRaster:
    """A fixed-size braille raster for a scene redrawn every frame: everything that can be
    worked out from the size alone is worked out once, so a frame is a handful of numpy calls.

    The dots live in `slots`, a cell-major buffer of 8 bytes per cell in braille bit order, so
    one flat `np.packbits` gives every cell's bit pattern; each cell's topmost layer is kept
    beside it, written per dot in layer order. Dot coordinates go to slots through a lookup
    table with a one-dot border all round that points at a spare cell past the end: off-canvas
    dots need no mask, they land there and are never packed. `begin()` restores the frozen
    background by copying it into the reused buffers."""

    def __init__(
        self,
        cols: int,
        rows: int,
        background: np.ndarray | None = None,
        clip: np.ndarray | None = None,
    ) -> None:
        """`background`: a (rows*4, cols*2) layer image every frame starts from; `clip`: a bool
        image of the dots that `slot_of`'s clipped dots may reach (the others go to the spare)."""
        if cols < 1 or rows < 1:
            raise ValueError(f"canvas must be at least 1x1 cells, not {cols}x{rows}")
        self.cols, self.rows = cols, rows
        w, h = cols * 2, rows * 4
        n = cols * rows
        y, x = np.mgrid[0:h, 0:w]
        slot_of_dot = ((y // 4) * cols + x // 2) * 8 + _DOT_BIT_POS[y % 4, x % 2]
        lookup = np.full((h + 2, w + 2), n * 8, dtype=np.intp)  # border: the spare cell
        lookup[1:-1, 1:-1] = slot_of_dot
        # Two tables side by side: every dot, then the clip image's only (x offset `_clipped`).
        clipped = lookup.copy()
        if clip is not None:
            clipped[1:-1, 1:-1][~np.asarray(clip, dtype=bool)] = n * 8
        self._lookup = np.concatenate([lookup, clipped], axis=1)
        self._clipped = w + 2
        self._hi = np.array([[w + 1.0], [h + 1.0]])
        image = np.zeros((h, w), np.uint8) if background is None else background
        image = np.asarray(image, dtype=np.uint8).reshape(h, w)
        self._background = np.zeros(n * 8 + 8, dtype=np.uint8)
        self._background[slot_of_dot.ravel()] = image.ravel() > 0
        self._background_layers = np.zeros(n + 1, dtype=np.uint8)
        self._background_layers[:n] = image.reshape(rows, 4, cols, 2).max(axis=(1, 3)).ravel()
        self.slots = self._background.copy()
        self.cell_layers = self._background_layers.copy()
        self._n = n

    # Dot coordinates plus SHIFT are the padded table's: rounding half up is then truncation,
    # and anything left of or above the canvas is below 1 (the border).
    SHIFT = 1.5

    def slot_of(self, dots: np.ndarray, n_clipped: int = 0, shifted: bool = False) -> np.ndarray:
        """The slot of the dot nearest each column (x, y) of `dots` (2, n), rounding half up as
        `BrailleCanvas` does; the spare cell's first slot for a dot off the canvas, or (for the
        first `n_clipped` dots) outside the clip image. `shifted`: the dots already have SHIFT
        added, and are a scratch buffer this may overwrite (one array operation fewer)."""
        v = dots if shifted else dots + self.SHIFT
        np.maximum(v, 0.0, out=v)
        np.minimum(v, self._hi, out=v)
        x, y = v.astype(np.intp)
        if n_clipped:
            x[:n_clipped] += self._clipped
        slots: np.ndarray = self._lookup[y, x]
        return slots

    def begin(self) -> None:
        """Back to the background."""
        np.copyto(self.slots, self._background)
        # A fresh array, not a copy into the last one: the packed frame keeps it.
        self.cell_layers = self._background_layers.copy()

    def put(self, slots: np.ndarray, layers: np.ndarray | int) -> None:
        """Set the dots at `slots` (from `slot_of`) with their layers. Call in layer order: a
        cell's colour is the last layer written to it."""
        self.slots[slots] = 1
        self.cell_layers[slots >> 3] = layers

    def pack(self) -> PackedFrame:
        """Every cell's braille bits and topmost layer (arrays of their own: frames are kept)."""
        n, shape = self._n, (self.rows, self.cols)
        codes = np.packbits(self.slots[: n * 8], bitorder="little").reshape(shape)
        return PackedFrame(codes=codes, layers=self.cell_layers[:n].reshape(shape))

"""The arena widget: the braille top-down view, drawn with Textual's line API.

Each frame the scene is rasterised for the widget's current size (`console.render.scene`),
compared with the last frame row by row, and only the rows that changed are rebuilt as strips and
refreshed, so a still arena costs nothing on the wire and a moving one costs a few rows.

What the terminal can show (`console.render.terminal_caps`) decides the rest: braille or ASCII
characters (`console.render.cues`), and colours or, on a monochrome terminal (NO_COLOR),
plain, bold, dim and reverse only, where the cues' shapes and the legend's words carry them.
"""

from __future__ import annotations

import numpy as np
from rich.segment import Segment
from rich.style import Style
from textual.geometry import Region
from textual.strip import Strip
from textual.widget import Widget

from console.render.arena_palette import MONO_PALETTE, PALETTE, run_colours
from console.render.braille import PackedFrame
from console.render.cues import arena_ascii
from console.render.scene import ArenaRenderer
from console.render.scene_model import ArenaGeometry, SceneEffects, SceneStyle
from console.render.terminal_caps import TerminalCaps
from sim.types import Snapshot


def _style_list(styles: dict[int, Style]) -> list[Style]:
    return [styles.get(i, Style()) for i in range(256)]


_STYLES = _style_list(PALETTE)
_MONO_STYLES = _style_list(MONO_PALETTE)


def frame_strips(
    frame: PackedFrame,
    rows: np.ndarray,
    cache: dict[bytes, Strip] | None = None,
    text: list[str] | None = None,
    styles: list[Style] = _STYLES,
) -> dict[int, Strip]:
    """Strips for the given rows of a packed frame, one segment per run of one colour.

    `cache` maps a row's content to its strip: rows that repeat (within a frame, such as the
    rows that hold only the two side walls, or across frames) are built once. `text` is the
    frame's `text_rows()` when the caller already has it; `styles` each layer's style (256).
    """
    if text is None:
        text = frame.text_rows()
    cols = frame.cols
    rows = np.asarray(rows, dtype=np.intp)
    runs = run_colours(frame.layers[rows])
    # Where each run starts, for every requested row at once, with its colour.
    change_r, change_c = np.nonzero(runs[:, 1:] != runs[:, :-1])
    seg_row = np.concatenate([np.arange(rows.size), change_r])
    seg_col = np.concatenate([np.zeros(rows.size, dtype=np.intp), change_c + 1])
    order = np.lexsort((seg_col, seg_row))
    seg_row, seg_col = seg_row[order], seg_col[order]
    seg_style = runs[seg_row, seg_col].tolist()
    first = np.searchsorted(seg_row, np.arange(rows.size + 1)).tolist()
    seg_col_list = [*seg_col.tolist(), cols]
    out: dict[int, Strip] = {}
    codes, layers = frame.codes, frame.layers
    for k, r in enumerate(rows.tolist()):
        key = b""
        if cache is not None:
            key = codes[r].tobytes() + layers[r].tobytes()
            hit = cache.get(key)
            if hit is not None:
                out[r] = hit
                continue
        line = text[r]
        a, b = first[k], first[k + 1]
        ends = seg_col_list[a + 1 : b] + [cols]
        strip = Strip(
            [
                Segment(line[x0:x1], styles[st])
                for x0, x1, st in zip(seg_col_list[a:b], ends, seg_style[a:b], strict=True)
            ],
            cols,
        )
        if cache is not None:
            if len(cache) > 4 * frame.rows:
                cache.clear()
            cache[key] = strip
        out[r] = strip
    return out


class ArenaView(Widget):
    """Shows the latest snapshot; call `show(snapshot)` for every snapshot the world makes."""

    DEFAULT_CSS = """
    ArenaView { width: 1fr; height: 1fr; }
    """

    def __init__(
        self,
        geometry: ArenaGeometry | None = None,
        style: SceneStyle | None = None,
        caps: TerminalCaps | None = None,
        *,
        name: str | None = None,
        id: str | None = None,
        classes: str | None = None,
    ) -> None:
        super().__init__(name=name, id=id, classes=classes)
        self.geometry = geometry or ArenaGeometry()
        self.scene_style = style or SceneStyle()
        self.caps = caps or TerminalCaps()
        self._styles = _STYLES if self.caps.has_colour else _MONO_STYLES
        self.effects = SceneEffects()
        self.snapshot: Snapshot | None = None
        self._renderer: ArenaRenderer | None = None
        self._frame: PackedFrame | None = None
        self._strips: dict[int, Strip] = {}
        self._strip_cache: dict[bytes, Strip] = {}
        self.rows_refreshed = 0  # rows sent for repaint since mount (for tests and benchmarks)

    def observe(self, snapshot: Snapshot) -> None:
        """Note a snapshot's events without drawing (for world steps between two frames)."""
        self.effects.observe(snapshot)
        self.snapshot = snapshot

    def show(self, snapshot: Snapshot) -> None:
        """Take the snapshot and redraw the rows that changed."""
        self.observe(snapshot)
        self.redraw()

    def reset(self) -> None:
        """A new trial: forget lingering effects."""
        self.effects.reset()

    def redraw(self) -> None:
        width, height = self.size
        if self.snapshot is None or width < 1 or height < 1:
            return
        renderer = self._renderer
        if renderer is None or (renderer.cols, renderer.rows) != (width, height):
            renderer = self._renderer = ArenaRenderer(
                width, height, self.geometry, self.scene_style
            )
            self._frame = None
            self._strips = {}
            self._strip_cache = {}
        frame = renderer.render(self.snapshot, self.effects)
        if not self.caps.unicode:
            frame = arena_ascii(frame, renderer.wall_glyphs, renderer.nose_tips(self.snapshot))
        changed, first, end = frame.changed_spans(self._frame)
        self._frame = frame
        if changed.size == 0:
            return
        self._strips.update(frame_strips(frame, changed, self._strip_cache, styles=self._styles))
        self.rows_refreshed += int(changed.size)
        # Refresh only the span of each row that changed: a robot moving in a wide arena
        # repaints a few cells, not the row, which is what keeps the terminal traffic low.
        for r, c0, c1 in zip(changed.tolist(), first.tolist(), end.tolist(), strict=True):
            self.refresh(Region(c0, r, c1 - c0, 1))

    def on_resize(self) -> None:
        self._renderer = None
        self.redraw()
        self.refresh()

    def render_line(self, y: int) -> Strip:
        strip = self._strips.get(y)
        width = self.size.width
        if strip is None or strip.cell_length != width:
            # Styled, not None: Textual's monochrome filter (NO_COLOR) fails on a None style.
            return Strip.blank(width, self._styles[0])
        return strip

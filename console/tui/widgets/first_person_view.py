"""The first-person view: the participant robot's camera (`sim.camera.HeadCamera`) in cells.

Every snapshot goes to `observe` (so a sound or a contact between two camera frames is never
missed); `redraw(now)` renders a camera frame when one is due at `camera_fps` on the app's clock,
which is separate from the console's frame rate (the HUD, the world's pacing). Each frame is
packed into cells (`console.render.camera_cells`), compared with the last one, and only the
spans of cells whose glyph or colour changed are refreshed: the floor and the walls, flat shades
that stay put while the participant drives, cost nothing on the wire.

Cues, as in the top-down view (same lingering times, `SceneEffects`): the sound ripples as rings
on the floor, the charging gun's beam, and a red frame round the picture while a contact lasts
(the HUD says CONTACT as well).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from rich.color import Color
from rich.segment import Segment
from rich.style import Style
from textual.geometry import Region
from textual.strip import Strip
from textual.widget import Widget

from console.display import DisplayConfig
from console.render.camera_cells import GLYPHS, NO_COLOUR, CellFrame, CellPacker
from console.render.scene_model import SceneEffects, SceneStyle
from console.render.terminal_caps import TerminalCaps
from sim.types import Snapshot

CONTACT_RGB = np.array([230, 40, 40], dtype=np.uint8)
_PLAIN = Style()


def _colour(key: int, palette: str) -> Color | None:
    if key == NO_COLOUR:
        return None
    if palette == "256":
        return Color.from_ansi(key)
    return Color.from_rgb(key >> 16, (key >> 8) & 0xFF, key & 0xFF)


class CellStrips:
    """Textual strips for rows of `CellFrame`s: one segment per run of equal cells, one Style
    per colour pair (cached: building a Rich style costs more than the rest of a segment)."""

    def __init__(self, palette: str) -> None:
        self.palette = palette  # "truecolor" or "256": how a key < 256 reads in a ramp frame
        self._styles: dict[tuple[int, int], Style] = {}

    def _style(self, fg: int, bg: int) -> Style:
        key = (fg, bg)
        style = self._styles.get(key)
        if style is None:
            if len(self._styles) > 8192:
                self._styles.clear()
            # Never a None style: Textual's NO_COLOR filter reads every segment's style.
            style = Style(color=_colour(fg, self.palette), bgcolor=_colour(bg, self.palette))
            self._styles[key] = style
        return style

    def rows(self, frame: CellFrame, rows: list[int]) -> dict[int, Strip]:
        if not rows:
            return {}
        cols = frame.shape[1]
        idx = np.asarray(rows, dtype=np.intp)
        glyph, fg, bg = frame.glyph[idx], frame.fg[idx], frame.bg[idx]
        # A run ends where any of glyph, fg or bg changes along the row.
        edge = np.zeros((idx.size, cols), dtype=bool)
        edge[:, 0] = True
        edge[:, 1:] = (
            (glyph[:, 1:] != glyph[:, :-1]) | (fg[:, 1:] != fg[:, :-1]) | (bg[:, 1:] != bg[:, :-1])
        )
        out: dict[int, Strip] = {}
        style_of = self._style
        for k, r in enumerate(rows):
            starts = np.flatnonzero(edge[k]).tolist()
            ends = [*starts[1:], cols]
            g, f, b = glyph[k].tolist(), fg[k].tolist(), bg[k].tolist()
            out[r] = Strip(
                [
                    Segment(GLYPHS[g[x0]] * (x1 - x0), style_of(f[x0], b[x0]))
                    for x0, x1 in zip(starts, ends, strict=True)
                ],
                cols,
            )
        return out


class FirstPersonView(Widget):
    """The camera's picture; `observe(snapshot)` each world step, `redraw(now)` each frame."""

    DEFAULT_CSS = """
    FirstPersonView { width: 1fr; height: 1fr; }
    """

    def __init__(
        self,
        world_config: Any,
        display: DisplayConfig,
        caps: TerminalCaps,
        style: SceneStyle | None = None,
        camera_factory: Any = None,
        *,
        name: str | None = None,
        id: str | None = None,
        classes: str | None = None,
    ) -> None:
        super().__init__(name=name, id=id, classes=classes)
        self.world_config = world_config
        self.display_config = display
        self.packer = CellPacker.for_terminal(caps.charset, caps.colour)
        self.scene_style = style or SceneStyle()
        self.effects = SceneEffects()
        self.snapshot: Snapshot | None = None
        self._camera_factory = camera_factory
        self._camera: Any = None
        self._strips_builder = CellStrips(
            self.packer.mode if self.packer.mode != "ramp" else self.packer.ramp_colour
        )
        self._frame: CellFrame | None = None
        self._strips: dict[int, Strip] = {}
        self._next_due = float("-inf")
        self._now = 0.0
        self._drawn: Snapshot | None = None
        self.frames_rendered = 0  # camera frames since mount (for tests and benchmarks)
        self.cells_refreshed = 0

    @property
    def camera(self) -> Any:
        if self._camera is None:
            from sim.camera import CameraOptions, HeadCamera

            options = CameraOptions(
                fov_deg=self.display_config.fov_deg,
                pitch_deg=self.display_config.pitch_deg,
                grid=self.display_config.floor_grid,
            )
            factory = self._camera_factory or HeadCamera
            self._camera = factory(self.world_config, options)
        return self._camera

    def on_unmount(self) -> None:
        if self._camera is not None:
            self._camera.close()
            self._camera = None

    def observe(self, snapshot: Snapshot) -> None:
        """Note a snapshot's events without drawing (for world steps between two frames)."""
        self.effects.observe(snapshot)
        self.snapshot = snapshot

    def reset(self) -> None:
        """A new trial: forget lingering effects and draw the next frame at once."""
        self.effects.reset()
        self._next_due = float("-inf")
        self._drawn = None

    def image(self, cols: int, rows: int) -> np.ndarray:
        """The camera image for the latest snapshot at cell resolution, cues painted."""
        snap = self.snapshot
        assert snap is not None
        s, fx, t = self.scene_style, self.effects, snap.t
        radii = [s.ripple_start_m + s.ripple_speed_mps * a for a in fx.ripple_ages(t).tolist()]
        image = self.camera.render(snap, cols, 2 * rows, beam=fx.beam_on(t), ripple_radii=radii)
        if 0 <= t - fx.last_contact <= fx.flash_s:
            image[[0, 1, -2, -1], :] = CONTACT_RGB
            image[:, [0, -1]] = CONTACT_RGB
        shown: np.ndarray = image
        return shown

    def redraw(self, now: float, force: bool = False) -> bool:
        """Render a camera frame if one is due at `now` (app clock seconds) and the world has
        moved since the last one (or `force`); True if it rendered."""
        self._now = now
        width, height = self.size
        if self.snapshot is None or width < 1 or height < 1:
            return False
        if not force:
            if now < self._next_due or self.snapshot is self._drawn:
                return False
            period = 1.0 / self.display_config.camera_fps
            # Due times advance by whole periods, so 15 fps over 20 Hz world ticks averages 15;
            # a frame that came late (a busy machine delays the console's timer) may be made up
            # by half a period, never more, so a stall brings no burst of frames.
            if self._next_due == float("-inf"):
                self._next_due = now + period
            else:
                self._next_due = max(self._next_due + period, now - 0.5 * period)
        self._drawn = self.snapshot
        frame = self.packer.pack(self.image(width, height))
        spans = frame.changed_spans(self._frame)
        self._frame = frame
        self.frames_rendered += 1
        if not spans:
            return True
        rows = sorted({r for r, _, _ in spans})
        self._strips.update(self._strips_builder.rows(frame, rows))
        for r, c0, c1 in spans:
            self.cells_refreshed += c1 - c0
            self.refresh(Region(c0, r, c1 - c0, 1))
        return True

    def on_resize(self) -> None:
        self._frame = None
        self._strips = {}
        self.redraw(self._now, force=True)
        self.refresh()

    def render_line(self, y: int) -> Strip:
        strip = self._strips.get(y)
        width = self.size.width
        if strip is None or strip.cell_length != width:
            return Strip.blank(width, _PLAIN)
        return strip

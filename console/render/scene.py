"""The arena as a top-down braille drawing, from a `sim.types.Snapshot` and the arena's size.

What is drawn, lowest layer first (a higher layer wins a shared cell's colour):
walls, sound ripples, the program robot's neck gaze and eye gaze lines, the charge beam, both
robots' footprints (oriented rectangles of the WAMOEBA-3 body, 0.656 m long and 0.825 m wide) with
a heading nose, and for a moment after a contact both footprints in the flash layer. The two
robots differ in fill, not only in colour, so they stay apart on a monochrome terminal: the
participant's ("you") is solid, the program robot's an outline with its rear half lightly
hatched (which also tells its front from its back).

A snapshot is one instant, but ripples, the beam and the flash last a little while on screen so a
participant can see them at 25 fps: `SceneEffects` remembers when each event was last seen, in
simulated time, so the drawing is a pure function of (snapshots seen, size) and tests are exact.

Its layers, geometry, viewport, effects and style are those of `console.render.scene_model`.
No Textual here. `ArenaRenderer` draws frame after frame for one size (what the arena widget
keeps); `render_scene` is one frame. `draw_scene` puts the same dots on a general `BrailleCanvas`:
the reference the renderer is tested against. Both return a `PackedFrame` (bits and a colour per
cell; `text_rows()` for the text) that the widget turns into strips.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from console.render.braille import BrailleCanvas, DotRaster, PackedFrame, line_glyphs
from console.render.scene_model import (
    BODY_LENGTH_M,
    BODY_WIDTH_M,
    ArenaGeometry,
    Layer,
    SceneEffects,
    SceneStyle,
    Viewport,
)
from sim.types import Snapshot

_DEFAULT_STYLE = SceneStyle()  # frozen: one shared default
_OFF = -1.0e6  # where a cue that is not showing is drawn: off every canvas, so dropped
_CUE_STEPS = (3.0, 2.0, 2.0, 1.0)  # neck gaze dotted every 3rd dot, eye gazes every 2nd, beam solid
_CUE_LAYERS = (Layer.GAZE_NECK, Layer.GAZE_EYE, Layer.GAZE_EYE, Layer.BEAM)


_FILL_STEP = 0.5  # the solid footprint's strokes: half a dot apart, and dotted every half dot


def _body_segments(scale: float, style: SceneStyle, solid: bool) -> tuple[np.ndarray, np.ndarray]:
    """A footprint as segments in the body frame, in dots: (n, 2 ends, 2) with u forward and v
    to the left, and each segment's sampling step. The outline and a heading nose from the
    centre through the front edge; then either the whole body filled (`solid`: strokes across
    it, half a dot apart both ways, so no dot inside is missed at any heading) or the rear half
    filled lightly (parallel strokes under a dot apart) so the two ends read differently even
    when tiny."""
    half_l, half_w = BODY_LENGTH_M / 2 * scale, BODY_WIDTH_M / 2 * scale
    corners = [(half_l, half_w), (half_l, -half_w), (-half_l, -half_w), (-half_l, half_w)]
    ends = list(zip(corners, corners[1:] + corners[:1], strict=True))
    ends.append(((0.0, 0.0), (half_l + style.nose_length_m * scale, 0.0)))
    n_outline = len(ends)
    if solid:
        back, half_u, half_v, spacing = 0.0, half_l, half_w, _FILL_STEP
    else:
        back, spacing = half_l / 2, 0.7
        half_u, half_v = back * 0.5, half_w * 0.35
    n = max(1, math.ceil(2 * half_u / spacing)) + 1
    for u in np.linspace(-half_u, half_u, n) if n > 1 else [0.0]:
        ends.append(((u - back, half_v), (u - back, -half_v)))
    steps = np.ones(len(ends))
    if solid:
        steps[n_outline:] = _FILL_STEP
    return np.array(ends, dtype=np.float64), steps


class SceneStencil:
    """What a frame of the arena draws, for one viewport, as one matrix product.

    Every dot of the gaze lines, the beam and both footprints is an affine function of a few
    numbers of the snapshot (a segment's start and end, a body's centre and heading) with
    coefficients that depend on the size alone: dot j of a cue segment is start + t_j (end -
    start), dot j of a footprint is centre + u_j (cos, -sin) + v_j (-sin, -cos) for its sample
    (u_j, v_j) in the body frame. So the coefficients are worked out once, as a static basis
    `(terms, dots)`, and a frame's dots are `(2, terms) @ basis`: one BLAS call for all of them,
    in layer order. A cue that is not showing (the beam between shots) keeps its dots, drawn far
    off the canvas, so the dots' number and layers never change within a trial. The sound
    ripples (a few rings whose sampling follows their radius) are added in front."""

    def __init__(self, view: Viewport, style: SceneStyle) -> None:
        self.view, self.style = view, style
        # The participant's footprint solid, the program robot's an outline (module doc).
        (human, human_steps), (robot, robot_steps) = (
            _body_segments(view.scale, style, solid=True),
            _body_segments(view.scale, style, solid=False),
        )
        bodies = (human, robot)
        n_cues = len(_CUE_STEPS)
        steps = np.concatenate([_CUE_STEPS, human_steps, robot_steps])
        g = view.geometry
        left, top = view.point(g.x_min, g.y_max)
        right, bottom = view.point(g.x_max, g.y_min)
        self.walls = (left, top, right, bottom)
        # Every segment's length is fixed by the size (all but a beam that reaches the robot),
        # so its samples are too: a segment L dots long gets floor(ceil(L) / step) + 1 evenly
        # spaced dots, `step` apart along it. All segments share k samples, the shorter ones
        # repeating their last dot (which sets a dot already set).
        self._gaze = gaze = style.gaze_length_m * view.scale
        self._reach = beam = style.charge_range_m * view.scale
        self._eye = style.eye_offset_m * view.scale
        self._beam_start = BODY_LENGTH_M / 2 * view.scale
        body_len = np.concatenate([np.hypot(*(b[:, 1] - b[:, 0]).T) for b in bodies])
        span = np.ceil(np.concatenate([[gaze, gaze, gaze, beam], body_len]))
        last = span // steps
        self._k = k = int(last.max()) + 1
        self._samples = samples = np.arange(k, dtype=np.float64)
        t = np.minimum(samples, last[:, None]) * (steps / np.maximum(span, 1.0))[:, None]
        self._basis = basis = _stencil_basis(bodies, t, n_cues, k)
        self._beam_t = basis[7, 3 * k : 4 * k]  # the beam's samples: re-spaced when it reaches
        self._beam_miss = self._beam_t.copy()
        self._beam_respaced = False
        cues = np.array(_CUE_LAYERS, dtype=np.uint8)
        robots = np.repeat(np.array([Layer.HUMAN, Layer.ROBOT], np.uint8), [len(human), len(robot)])
        # Each dot's layer, in layer order (what `BrailleCanvas` and `DotRaster` rely on).
        self.layers = np.repeat(np.concatenate([cues, robots]), k)
        self.flash_layers = np.repeat(
            np.concatenate([cues, np.full(robots.size, Layer.FLASH, np.uint8)]), k
        )
        self._with_ripples: tuple[np.ndarray, np.ndarray] = (self.layers, self.flash_layers)
        self._out = np.empty((2, basis.shape[1]))  # the frame's dots, ripples first
        # Sound stays within the walls: the dots of the cells strictly between the walls'
        # cells (2 x 4 dots each). A ring dot in a wall's own cell would take that cell's
        # colour, or its character in ASCII, and so look drawn across the wall.
        left_cell, right_cell = _dot(left) // 2, _dot(right) // 2
        top_cell, bottom_cell = _dot(top) // 4, _dot(bottom) // 4
        self.inner = (2 * left_cell + 2, 4 * top_cell + 4, 2 * right_cell - 1, 4 * bottom_cell - 1)

    def dots(
        self, snapshot: Snapshot, effects: SceneEffects | None, shift: float = 0.0
    ) -> tuple[np.ndarray, int]:
        """Every dot of this snapshot's drawing, (2, n) x row and y row, plus `shift`, and how
        many of the first are ripple dots (to be clipped to `inner`, layer RIPPLE); the rest are
        the segments' dots in layer order, with their layers in `dot_layers`. The array is a
        reused buffer, good until the next call."""
        view = self.view
        human, robot = snapshot.human, snapshot.robot
        hx, hy = view.point(human.x, human.y)
        rx, ry = view.point(robot.x, robot.y)
        # Gaze: the neck line from the head, and one line from each eye.
        length, offset = self._gaze, self._eye
        head = robot.yaw + robot.neck
        hc, hs = math.cos(head), math.sin(head)
        el, er = head + robot.eye_left, head + robot.eye_right
        lx, ly, qx, qy = rx - offset * hs, ry - offset * hc, rx + offset * hs, ry + offset * hc
        # Each cue as start and extent: x0, dx, y0, dy.
        cues = [
            (rx, length * hc, ry, -length * hs),
            (lx, length * math.cos(el), ly, -length * math.sin(el)),
            (qx, length * math.cos(er), qy, -length * math.sin(er)),
            (_OFF, 0.0, _OFF, 0.0),
        ]
        c, s = math.cos(human.yaw), math.sin(human.yaw)
        respace = False
        if effects is not None and effects.beam_on(snapshot.t):
            start = self._beam_start
            x0, y0 = hx + start * c, hy - start * s
            if effects.last_charged == effects.last_charge:
                # It reached the robot: the beam ends on it, however far (one dot apart up to
                # the k samples, spread wider beyond).
                cues[3] = (x0, rx - x0, y0, ry - y0)
                span = min(math.ceil(max(abs(rx - x0), abs(ry - y0))), self._k - 1)
                np.multiply(np.minimum(self._samples, span), 1 / max(span, 1), out=self._beam_t)
                respace = True
            else:
                reach = self._reach
                cues[3] = (x0, reach * c, y0, -reach * s)
        if self._beam_respaced and not respace:
            self._beam_t[...] = self._beam_miss
        self._beam_respaced = respace
        (a, b, e, f), (g, h, i, j), (k, m, o, q), (w, x, y, z) = cues
        rc, rs = math.cos(robot.yaw), math.sin(robot.yaw)
        d = shift  # every dot has exactly one constant term: shifting those shifts it
        # Body frame to dots (y down): x = cx + u c - v s, y = cy - u s - v c.
        terms = [
            [a + d, b, g + d, h, k + d, m, w + d, x, hx + d, c, -s, rx + d, rc, -rs],
            [e + d, f, i + d, j, o + d, q, y + d, z, hy + d, -s, -c, ry + d, -rs, -rc],
        ]
        n_ripple = self._ripples(snapshot, effects, hx + d, hy + d)
        n = self._basis.shape[1]
        np.matmul(np.array(terms), self._basis, out=self._out[:, n_ripple : n_ripple + n])
        return self._out[:, : n_ripple + n], n_ripple

    def dot_layers(
        self, snapshot: Snapshot, effects: SceneEffects | None, n_ripple: int = 0
    ) -> np.ndarray:
        """The layer of each of the segments' dots, after `n_ripple` ripple dots (a view of a
        buffer with enough RIPPLE in front, grown when a frame has more ripple dots)."""
        flash = effects is not None and effects.flash_on(snapshot.t)
        layers = self._with_ripples[flash]
        ripple_room = len(layers) - len(self.layers)
        if n_ripple > ripple_room:
            room = np.full(2 * n_ripple, Layer.RIPPLE, np.uint8)
            self._with_ripples = (
                np.concatenate([room, self.layers]),
                np.concatenate([room, self.flash_layers]),
            )
            layers, ripple_room = self._with_ripples[flash], len(room)
        return layers[ripple_room - n_ripple :]

    def _ripples(
        self, snapshot: Snapshot, effects: SceneEffects | None, cx: float, cy: float
    ) -> int:
        """Write the sound ripples round (cx, cy) at the front of the dot buffer; how many.
        Each ring is dotted every other sample, with enough samples that neighbouring ones are
        under a dot apart on the largest ring: ring i's dots are (cx, cy) + r_i (cos, sin), one
        small matrix product for all."""
        if effects is None or not effects.sounds:
            return 0
        t, style, scale = snapshot.t, self.style, self.view.scale
        # At most a few sounds: plain floats beat array calls here.
        radii = [
            (style.ripple_start_m + style.ripple_speed_mps * (t - s)) * scale
            for s in effects.sounds
            if 0 <= t - s <= effects.ripple_s
        ]
        if not radii:
            return 0
        ring = _unit_ring(max(8, math.ceil(2 * math.pi * max(radii))))
        n_rings, m = len(radii), ring.shape[1]
        n_dots = n_rings * m
        if self._out.shape[1] < n_dots + self._basis.shape[1]:
            self._out = np.empty((2, 2 * n_dots + self._basis.shape[1]))
        terms = [[[cx, r, 0.0] for r in radii], [[cy, 0.0, r] for r in radii]]
        np.matmul(terms, ring, out=self._out[:, :n_dots].reshape(2, n_rings, m))
        count: int = n_dots
        return count


def _stencil_basis(
    bodies: tuple[np.ndarray, np.ndarray], t: np.ndarray, n_cues: int, k: int
) -> np.ndarray:
    """`SceneStencil`'s static basis, (terms, dots): `t` holds every segment's k sample
    fractions (the cues', then each body's segments), `bodies` the two footprints' segments."""
    human, robot = bodies
    n_cue_dots = n_cues * k
    # Terms: (1, t) per cue, then (1, u, v) per robot; dots: the cues', then each body's.
    basis = np.zeros((2 * n_cues + 6, n_cue_dots + (len(human) + len(robot)) * k))
    for i in range(n_cues):
        basis[2 * i, i * k : (i + 1) * k] = 1.0
        basis[2 * i + 1, i * k : (i + 1) * k] = t[i]
    col, seg = n_cue_dots, n_cues
    for r, body in enumerate(bodies):
        # The footprint's dots in the body frame (u forward, v left).
        n = len(body)
        start, delta = body[:, 0].T[:, :, None], (body[:, 1] - body[:, 0]).T[:, :, None]
        u, v = (start + t[seg : seg + n] * delta).reshape(2, -1)
        rows = slice(2 * n_cues + 3 * r, 2 * n_cues + 3 * r + 3)
        basis[rows, col : col + n * k] = [np.ones_like(u), u, v]
        col, seg = col + n * k, seg + n
    return basis


def _dot(v: float) -> int:
    """The dot a coordinate rounds to (half up, as the canvases round)."""
    return math.floor(v + 0.5)


@functools.lru_cache(maxsize=512)
def _unit_ring(n: int) -> np.ndarray:
    """(3, n // 2): 1, cos and sin of every other of `n` angles round the circle."""
    angle = np.arange(0, n, 2) * (2 * math.pi / n)
    return np.stack([np.ones_like(angle), np.cos(angle), np.sin(angle)])


@functools.lru_cache(maxsize=16)
def _stencil(view: Viewport, style: SceneStyle) -> SceneStencil:
    return SceneStencil(view, style)


def _draw_walls(canvas: BrailleCanvas, walls: tuple[float, float, float, float]) -> None:
    left, top, right, bottom = walls
    canvas.polyline([left, right, right, left], [top, top, bottom, bottom], Layer.WALL, True)


def draw_scene(
    canvas: BrailleCanvas,
    snapshot: Snapshot,
    geometry: ArenaGeometry,
    effects: SceneEffects | None = None,
    style: SceneStyle = _DEFAULT_STYLE,
) -> Viewport:
    """Draw one frame of the arena onto a general `BrailleCanvas` (cleared first); returns the
    viewport used. The same stencil as `ArenaRenderer`, through the canvas's primitives: the
    reference the fast renderer is tested against, and what a caller drawing more uses."""
    view = Viewport.fit(geometry, canvas.dot_width, canvas.dot_height)
    stencil = _stencil(view, style)
    if canvas.background_key != geometry:
        # The walls never move: drawn once per canvas and geometry, as its background.
        canvas.reset_background()
        _draw_walls(canvas, stencil.walls)
        canvas.freeze(geometry)
    canvas.clear()
    dots, n_ripple = stencil.dots(snapshot, effects)
    x0, y0, x1, y1 = stencil.inner
    x, y = np.floor(dots[:, :n_ripple] + 0.5)
    inside = (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)
    canvas.points(x[inside], y[inside], Layer.RIPPLE)
    canvas.points(dots[0, n_ripple:], dots[1, n_ripple:], stencil.dot_layers(snapshot, effects))
    return view


def _wall_glyphs(walls: PackedFrame) -> np.ndarray:
    """Each wall cell's ASCII character, by its place in the rectangle: `-` along the top and
    bottom, `|` down the sides, `+` at the corners (a corner cell's dots alone can look like a
    side's)."""
    out = line_glyphs()[walls.codes]
    rows, cols = np.nonzero(walls.layers == Layer.WALL)
    if rows.size:
        top, bottom, left, right = rows.min(), rows.max(), cols.min(), cols.max()
        on = walls.layers == Layer.WALL
        out[[top, bottom], :] = np.where(on[[top, bottom], :], ord("-"), out[[top, bottom], :])
        out[:, [left, right]] = np.where(on[:, [left, right]], ord("|"), out[:, [left, right]])
        for r in (top, bottom):
            for c in (left, right):
                out[r, c] = ord("+")
    table: np.ndarray = out
    return table


class ArenaRenderer:
    """The arena drawn for one size, frame after frame, as fast as numpy allows.

    Built once per canvas size (a resize builds a new one): the walls' dots become the frozen
    background of a `DotRaster`, and the `SceneStencil` holds the rest of what the size
    decides. A frame is then: one matrix product places every dot (a small second one the
    ripples), one pass maps them all to slots, two fancy assignments set them and their cells'
    layers in layer order, and one `packbits` packs every cell: about twenty numpy calls,
    whatever is on screen."""

    def __init__(
        self, cols: int, rows: int, geometry: ArenaGeometry, style: SceneStyle = _DEFAULT_STYLE
    ) -> None:
        self.cols, self.rows, self.geometry, self.style = cols, rows, geometry, style
        walls = BrailleCanvas(cols, rows)
        self.view = Viewport.fit(geometry, walls.dot_width, walls.dot_height)
        self.stencil = SceneStencil(self.view, style)
        _draw_walls(walls, self.stencil.walls)
        packed = walls.pack()
        self.wall_glyphs = _wall_glyphs(packed)
        x0, y0, x1, y1 = self.stencil.inner
        inner = np.zeros_like(walls.image, dtype=bool)
        inner[max(y0, 0) : y1 + 1, max(x0, 0) : x1 + 1] = True
        self.raster = DotRaster(cols, rows, background=walls.image, clip=inner)

    def render(self, snapshot: Snapshot, effects: SceneEffects | None = None) -> PackedFrame:
        stencil, raster = self.stencil, self.raster
        # Dots in the raster's shifted coordinates, the ripples first (clipped to the walls).
        dots, n_clipped = stencil.dots(snapshot, effects, raster.SHIFT)
        slots = raster.slot_of(dots, n_clipped, shifted=True)
        raster.begin()
        # In layer order, ripples first: where dots share a cell the later (higher) one stays.
        raster.put(slots, stencil.dot_layers(snapshot, effects, n_clipped))
        return raster.pack()

    def nose_tips(self, snapshot: Snapshot) -> list[tuple[int, int, float]]:
        """The cell (row, column) at the tip of each robot's heading nose, yours first, with
        the robot's heading (rad, anticlockwise from +x): where an ASCII rendering, whose
        cells cannot show the nose's slant, marks which way each robot faces."""
        reach = BODY_LENGTH_M / 2 + self.style.nose_length_m
        out = []
        for body in (snapshot.human, snapshot.robot):
            x, y = self.view.point(
                body.x + reach * math.cos(body.yaw), body.y + reach * math.sin(body.yaw)
            )
            row, col = _dot(y) // 4, _dot(x) // 2
            if 0 <= row < self.rows and 0 <= col < self.cols:
                out.append((row, col, body.yaw))
        return out


def render_scene(
    snapshot: Snapshot,
    geometry: ArenaGeometry,
    cols: int,
    rows: int,
    effects: SceneEffects | None = None,
    style: SceneStyle = _DEFAULT_STYLE,
) -> PackedFrame:
    """One packed frame of `cols x rows` cells (a fresh renderer; the widget keeps its own)."""
    return ArenaRenderer(cols, rows, geometry, style).render(snapshot, effects)

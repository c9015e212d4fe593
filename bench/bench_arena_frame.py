"""Benchmark of the arena frame: render time at the arena's size in an 80x24 and a 160x50
terminal (the HUD takes 29 columns and the key footer one row), ours against drawille drawing
the same scene in the same run.

"Arena frame render" is: from a snapshot (and the lingering effects) to a full frame of text,
one string per cell row, for the arena's cell grid: rasterise the scene (walls, sound ripples,
the neck and eye gaze lines, the charge beam, both oriented footprints with heading, the
participant's solid, the contact flash) and pack it into braille characters. That is what
drawille's `Canvas.frame` gives; ours gives a colour per cell as well. Both run the same 20
scenes, in interleaved blocks (so a burst of load on the machine hits both alike), and the
median and best block are reported. drawille is used the way it is meant to be: a new `Canvas`
per frame, the shapes through its own `line` and `set`. Ours keeps what the size alone decides
(the walls, the footprint's strokes, the lookup tables) between frames, as the arena widget
does. A check before timing: the cells each inks must agree. Reported separately: building
Textual strips for every row (a full redraw), and what the widget does per frame of a trial
(changed rows only, through its row cache).

    .venv/bin/python bench/bench_arena_frame.py     # about 30 s
"""

from __future__ import annotations

import argparse
import math
import os
import time

import drawille
import numpy as np
from render_pty import FOOTER_ROWS, HUD_COLS, print_machine

from console.render.scene import ArenaRenderer
from console.render.scene_model import (
    BODY_LENGTH_M,
    BODY_WIDTH_M,
    ArenaGeometry,
    SceneEffects,
    SceneStyle,
    Viewport,
)
from console.tui.widgets.arena_view import frame_strips
from sim.types import Events, RobotState, Sensors, Snapshot


def scene_at(t: float) -> tuple[Snapshot, SceneEffects]:
    """A busy moment: both robots moving, a ripple, the beam on, gaze lines crossing, and the
    contact flash (both footprints in the flash colour; drawille, without colour, draws the
    same dots)."""

    def body(x: float, y: float, yaw: float, neck: float = 0.0) -> RobotState:
        return RobotState(x, y, yaw, 0.3, 0.1, 0.2, neck, 0.25, -0.2, 0.7)

    a = 0.4 * t
    snap = Snapshot(
        tick=int(t * 20),
        t=t,
        human=body(-1.5 + 0.5 * math.cos(a), -1.0 + 0.5 * math.sin(a), a),
        robot=body(1.2 * math.cos(-a), 1.2 * math.sin(-a), -a + 2.0, 0.5 * math.sin(3 * a)),
        sensors=Sensors(*([0.0] * 10)),
        events=Events(sound=True, charge=True, contact=True),
    )
    effects = SceneEffects()
    effects.observe(
        Snapshot(
            snap.tick - 10, t - 0.5, snap.human, snap.robot, snap.sensors, events=Events(sound=True)
        )
    )
    effects.observe(snap)
    return snap, effects


def ours_text(snap: Snapshot, effects: SceneEffects, renderer: ArenaRenderer):
    """Scene to braille text, one string per row, and a colour per cell."""
    frame = renderer.render(snap, effects)
    return frame, frame.text_rows()


def ours_strips(snap: Snapshot, effects: SceneEffects, renderer: ArenaRenderer):
    """...and on to Textual strips for every row (no row cache: every row built)."""
    frame, text = ours_text(snap, effects, renderer)
    return frame_strips(frame, np.arange(frame.rows), text=text)


def drawille_render(
    snap: Snapshot, effects: SceneEffects, cols: int, rows: int, geometry, style: SceneStyle
) -> str:
    """The same scene with drawille (its `line` and `set`), same viewport and sizes."""
    # Long because it is the baseline: the whole picture drawn plainly, in drawing order.
    canvas = drawille.Canvas()
    view = Viewport.fit(geometry, cols * 2, rows * 4)

    def dots(x: float, y: float) -> tuple[float, float]:
        dx, dy = view.to_dots(x, y)
        return float(dx), float(dy)

    def line(x0: float, y0: float, x1: float, y1: float, step: int = 1) -> None:
        for i, (x, y) in enumerate(drawille.line(x0, y0, x1, y1)):
            if i % step == 0:
                canvas.set(x, y)

    g = geometry
    corners = [
        dots(g.x_min, g.y_max),
        dots(g.x_max, g.y_max),
        dots(g.x_max, g.y_min),
        dots(g.x_min, g.y_min),
    ]
    for (x0, y0), (x1, y1) in zip(corners, corners[1:] + corners[:1], strict=True):
        line(x0, y0, x1, y1)
    (left, top), (right, bottom) = corners[0], corners[2]
    hx, hy = dots(snap.human.x, snap.human.y)
    ages = effects.ripple_ages(snap.t)
    radii = [float((style.ripple_start_m + style.ripple_speed_mps * a) * view.scale) for a in ages]
    n = max(8, math.ceil(2 * math.pi * max(radii))) if radii else 0
    for r in radii:
        for k in range(0, n, 2):
            x, y = hx + r * math.cos(2 * math.pi * k / n), hy + r * math.sin(2 * math.pi * k / n)
            # Sound stays within the walls.
            if left + 1 <= x <= right - 1 and top + 1 <= y <= bottom - 1:
                canvas.set(x, y)
    robot = snap.robot
    rx, ry = dots(robot.x, robot.y)
    length = style.gaze_length_m * view.scale
    head = robot.yaw + robot.neck
    line(rx, ry, rx + length * math.cos(head), ry - length * math.sin(head), step=3)
    for side, eye in ((1.0, robot.eye_left), (-1.0, robot.eye_right)):
        ex = rx - side * style.eye_offset_m * view.scale * math.sin(head)
        ey = ry - side * style.eye_offset_m * view.scale * math.cos(head)
        line(ex, ey, ex + length * math.cos(head + eye), ey - length * math.sin(head + eye), 2)
    c, s = math.cos(snap.human.yaw), math.sin(snap.human.yaw)
    start, end = BODY_LENGTH_M / 2 * view.scale, (BODY_LENGTH_M / 2 + style.charge_range_m)
    end *= view.scale
    line(hx + start * c, hy - start * s, hx + end * c, hy - end * s)
    # The participant's footprint solid, the program robot's rear half lightly filled.
    for body, solid in ((snap.human, True), (robot, False)):
        cx, cy = dots(body.x, body.y)
        hl, hw = BODY_LENGTH_M / 2 * view.scale, BODY_WIDTH_M / 2 * view.scale
        c, s = math.cos(body.yaw), math.sin(body.yaw)
        pts = [
            (cx + u * c - v * s, cy - (u * s + v * c))
            for u, v in ((hl, hw), (hl, -hw), (-hl, -hw), (-hl, hw))
        ]
        for (x0, y0), (x1, y1) in zip(pts, pts[1:] + pts[:1], strict=True):
            line(x0, y0, x1, y1)
        reach = hl + style.nose_length_m * view.scale
        line(cx, cy, cx + reach * c, cy - reach * s)
        back, half_u, hv = (0.0, hl, hw) if solid else (hl / 2, hl / 4, hw * 0.35)
        bx, by = cx - back * c, cy + back * s
        r = math.hypot(half_u, hv)
        for yy in range(int(by - r), int(by + r) + 1):
            for xx in range(int(bx - r), int(bx + r) + 1):
                dx, dy = xx - bx, yy - by
                if abs(dx * c - dy * s) <= half_u and abs(dx * s + dy * c) <= hv:
                    canvas.set(xx, yy)
    return canvas.frame(0, 0, cols * 2, rows * 4)


def time_block(fn, per_block: int = 20) -> float:
    """Seconds per call over one block of `per_block` calls (call i draws scene i)."""
    t0 = time.perf_counter()
    for i in range(per_block):
        fn(i)
    return (time.perf_counter() - t0) / per_block


def inked_agreement(cols: int, rows: int) -> float:
    """Cells inked by both renders over cells inked by either, over the 20 scenes: the two draw
    the same scene (the dots of a slanted line may differ by rounding, the cells hardly)."""
    geometry, style = ArenaGeometry(), SceneStyle()
    renderer = ArenaRenderer(cols, rows, geometry, style)
    both = either = 0
    for i in range(20):
        snap, effects = scene_at(0.05 * i)
        ours = np.array([[c != " " for c in row] for row in ours_text(snap, effects, renderer)[1]])
        text = drawille_render(snap, effects, cols, rows, geometry, style).split(os.linesep)
        assert len(text) == rows, "drawille must give the whole grid"
        theirs = np.array([[c not in " \u2800" for c in row.ljust(cols)] for row in text])
        both += int((ours & theirs).sum())
        either += int((ours | theirs).sum())
    return both / either


def bench_size(cols: int, rows: int, repeats: int) -> dict[str, tuple[float, float]]:
    """(median, best) seconds per frame: ours to text+colour, ours to all strips, the widget's
    frame (changed rows only, row cache), drawille."""
    geometry, style = ArenaGeometry(), SceneStyle()
    scenes = [scene_at(0.05 * i) for i in range(20)]
    renderer = ArenaRenderer(cols, rows, geometry, style)
    widget_renderer = ArenaRenderer(cols, rows, geometry, style)
    state: dict = {"frame": None, "cache": {}}

    def text(i: int) -> None:
        ours_text(*scenes[i], renderer)

    def strips(i: int) -> None:
        ours_strips(*scenes[i], renderer)

    def widget(i: int) -> None:
        # What ArenaView.redraw does each frame of a trial: render, find the rows that
        # changed since the last frame, build strips only for those (through the row cache).
        frame, lines = ours_text(*scenes[i], widget_renderer)
        changed = frame.changed_rows(state["frame"])
        state["frame"] = frame
        frame_strips(frame, changed, state["cache"], lines)

    def base(i: int) -> None:
        drawille_render(*scenes[i], cols, rows, geometry, style)

    fns = {"text": text, "strips": strips, "widget": widget, "drawille": base}
    for fn in fns.values():  # warm up: first-call costs are not a frame's
        time_block(fn, 2)
    # Interleaved, so a burst of load on the shared machine hits all of them alike.
    times: dict[str, list[float]] = {name: [] for name in fns}
    for _ in range(repeats):
        for name, fn in fns.items():
            times[name].append(time_block(fn))
    return {name: (float(np.median(t)), float(np.min(t))) for name, t in times.items()}


def render_bench(repeats: int) -> list[tuple[str, float, dict[str, tuple[float, float]]]]:
    out = []
    for term_cols, term_rows in ((80, 24), (160, 50)):
        cols, rows = term_cols - HUD_COLS, term_rows - FOOTER_ROWS
        label = f"{term_cols}x{term_rows} (arena {cols}x{rows})"
        out.append((label, inked_agreement(cols, rows), bench_size(cols, rows, repeats)))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15, help="timed blocks of 20 frames")
    args = parser.parse_args()
    print_machine()
    print(
        "\narena frame, ms (median / best of blocks)   ours: text+colour   +all strips"
        "    widget frame       drawille    drawille/ours (median, best)  cells agree"
    )
    for label, agree, t in render_bench(args.repeats):
        (tm, tb), (sm, sb), (wm, wb), (dm, db) = (
            t[k] for k in ("text", "strips", "widget", "drawille")
        )
        print(
            f"  {label:40s} {tm * 1e3:6.3f} / {tb * 1e3:5.3f}  {sm * 1e3:6.3f} / {sb * 1e3:5.3f}"
            f"  {wm * 1e3:6.3f} / {wb * 1e3:5.3f}  {dm * 1e3:6.3f} / {db * 1e3:5.3f}"
            f"   {dm / tm:5.1f}x, {db / tb:5.1f}x  (strips {dm / sm:4.1f}x)   {agree:6.1%}"
        )


if __name__ == "__main__":
    main()

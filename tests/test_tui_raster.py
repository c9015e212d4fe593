"""The braille rasteriser and the arena scene, without a terminal."""

from __future__ import annotations

import math

import drawille
import numpy as np

from console.render.braille import BrailleCanvas
from console.render.scene import draw_scene, render_scene
from console.render.scene_model import ArenaGeometry, Layer, SceneEffects
from sim.types import Events, RobotState, Sensors, Snapshot


def body(x: float, y: float, yaw: float, neck: float = 0.0, el: float = 0.0, er: float = 0.0):
    return RobotState(x, y, yaw, 0.0, 0.0, 0.0, neck, el, er, 1.0)


def snapshot(t: float = 1.0, events: Events | None = None, **kw) -> Snapshot:
    return Snapshot(
        tick=int(t * 20),
        t=t,
        human=kw.get("human", body(-2.0, -1.0, 0.3)),
        robot=kw.get("robot", body(1.5, 1.0, math.pi * 0.8, 0.3, 0.2, -0.1)),
        sensors=Sensors(*([0.0] * 10)),
        events=events or Events(),
    )


def test_each_dot_sets_its_own_braille_bit_like_drawille() -> None:
    # drawille is the reference for which bit each of the 8 dots of a cell sets.
    for y in range(4):
        for x in range(2):
            ours = BrailleCanvas(1, 1)
            ours.points(np.array([x]), np.array([y]), 1)
            theirs = drawille.Canvas()
            theirs.set(x, y)
            assert ours.pack().text_rows()[0] == theirs.frame()


def test_empty_cells_are_spaces_and_lines_match_drawille() -> None:
    ours = BrailleCanvas(20, 5)
    ours.segments(np.array([0.0]), np.array([0.0]), np.array([39.0]), np.array([19.0]), 1)
    theirs = drawille.Canvas()
    for x, y in drawille.line(0, 0, 39, 19):
        theirs.set(x, y)
    rows = ours.pack().text_rows()
    assert "\u2800" not in "".join(rows)
    assert rows[0][-1] == " "  # the top-right cell is empty, and a space
    ref = theirs.frame().split("\n")
    # Same cells are inked (the exact dots of a diagonal may differ by rounding).
    inked = [[c != " " for c in row] for row in rows]
    ref_inked = [[c not in " \u2800" for c in row.ljust(20)] for row in ref]
    assert inked == ref_inked


def test_topmost_layer_wins_the_cell_colour_and_dots_are_merged() -> None:
    canvas = BrailleCanvas(1, 1)
    canvas.points(np.array([0]), np.array([0]), 2)
    canvas.points(np.array([1]), np.array([3]), 5)
    frame = canvas.pack()
    assert frame.codes[0, 0] == 0x01 | 0x80
    assert frame.layers[0, 0] == 5


def test_changed_rows_lists_only_rows_that_differ() -> None:
    canvas = BrailleCanvas(10, 6)
    canvas.points(np.array([3]), np.array([9]), 1)  # row 2
    first = canvas.pack()
    canvas.points(np.array([3]), np.array([21]), 1)  # row 5
    second = canvas.pack()
    assert second.changed_rows(first).tolist() == [5]
    assert second.changed_rows(None).tolist() == list(range(6))
    canvas.points(np.array([13, 17]), np.array([21, 22]), 2)  # row 5, cells 6 and 8
    third = canvas.pack()
    rows, first_col, end_col = third.changed_spans(second)
    assert (rows.tolist(), first_col.tolist(), end_col.tolist()) == ([5], [6], [9])
    rows, first_col, end_col = third.changed_spans(None)
    assert rows.tolist() == list(range(6))
    assert set(first_col.tolist()) == {0} and set(end_col.tolist()) == {10}


def test_scene_draws_walls_both_robots_and_gaze() -> None:
    frame = render_scene(snapshot(), ArenaGeometry(), 60, 20)
    layers = set(np.unique(frame.layers).tolist())
    assert {Layer.WALL, Layer.HUMAN, Layer.ROBOT, Layer.GAZE_NECK, Layer.GAZE_EYE} <= layers
    assert Layer.RIPPLE not in layers and Layer.FLASH not in layers
    # The arena is square and the view keeps it square: 20 rows = 80 dots tall, so 40 columns.
    inked = np.flatnonzero(frame.codes.any(axis=0))
    assert inked[-1] - inked[0] + 1 == 40


def test_robot_footprint_turns_with_its_heading() -> None:
    geometry = ArenaGeometry()
    a = render_scene(snapshot(robot=body(0, 0, 0.0)), geometry, 60, 20)
    b = render_scene(snapshot(robot=body(0, 0, math.pi / 2)), geometry, 60, 20)
    assert (a.layers == Layer.ROBOT).sum() > 0
    assert not np.array_equal(a.layers == Layer.ROBOT, b.layers == Layer.ROBOT)


def test_sound_ripple_beam_and_contact_flash_linger_then_fade() -> None:
    geometry = ArenaGeometry()
    effects = SceneEffects()
    effects.observe(snapshot(1.0, Events(sound=True, charge=True, contact=True)))
    soon = render_scene(snapshot(1.2), geometry, 60, 20, effects)
    layers = set(np.unique(soon.layers).tolist())
    assert {Layer.RIPPLE, Layer.BEAM, Layer.FLASH} <= layers
    later = render_scene(snapshot(3.0), geometry, 60, 20, effects)
    layers = set(np.unique(later.layers).tolist())
    assert not {Layer.RIPPLE, Layer.BEAM, Layer.FLASH} & layers


def test_scene_survives_any_size_and_robots_off_the_arena() -> None:
    far = snapshot(human=body(50.0, -50.0, 1.0))
    for cols, rows in [(1, 1), (3, 2), (200, 3), (2, 90)]:
        frame = render_scene(far, ArenaGeometry(), cols, rows, SceneEffects())
        assert frame.codes.shape == (rows, cols)


def test_frozen_background_frames_equal_full_repacks() -> None:
    # The widget's canvas keeps the walls as a frozen background and packs only drawn rows;
    # every frame must equal a fresh full render.
    geometry = ArenaGeometry()
    canvas = BrailleCanvas(50, 20)
    effects = SceneEffects()
    for k in range(12):
        snap = snapshot(
            0.1 * k,
            Events(sound=k == 3),
            human=body(-3.5 + 0.6 * k, -3.0 + 0.5 * k, 0.4 * k),
        )
        effects.observe(snap)
        draw_scene(canvas, snap, geometry, effects)
        ours = canvas.pack()
        fresh = render_scene(snap, geometry, 50, 20, effects)
        assert np.array_equal(ours.codes, fresh.codes) and np.array_equal(ours.layers, fresh.layers)


def test_a_shared_dot_keeps_the_higher_layer_whatever_the_call_order() -> None:
    canvas = BrailleCanvas(2, 1)
    canvas.segment(0, 0, 3, 0, 5)
    canvas.points(np.array([0.0, 3.0]), np.array([0.0, 0.0]), 2)
    frame = canvas.pack()
    assert frame.layers.tolist() == [[5, 5]]
    assert frame.codes.tolist() == [[0x09, 0x09]]


def test_the_logic_modules_need_no_textual() -> None:
    import subprocess
    import sys

    code = (
        "import sys\n"
        "import console.render.braille, console.render.scene, console.render.plot\n"
        "import console.run.pacing, console.input.drive, console.input.gamepad\n"
        "print('textual' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_arena_renderer_draws_what_the_general_canvas_draws() -> None:
    # The widget's renderer (lookup tables, packbits, reused buffers) against the same scene put
    # through BrailleCanvas, frame after frame: ripples, beam (missing and reaching), flash,
    # a robot leaving the arena, odd sizes; and one text row of `cols` characters per row.
    from console.render.scene import ArenaRenderer

    geometry = ArenaGeometry()
    for cols, rows in [(51, 23), (131, 49), (7, 3), (1, 1)]:
        renderer = ArenaRenderer(cols, rows, geometry)
        canvas = BrailleCanvas(cols, rows)
        effects = SceneEffects()
        seen: set[int] = set()
        for k in range(16):
            events = Events(
                sound=k % 5 == 0, charge=k % 4 == 1, charged=0.1 * (k % 8 == 1), contact=k == 9
            )
            snap = snapshot(
                0.1 * k,
                events,
                human=body(-3.5 + 0.7 * k, -1.0 + 0.3 * k, 0.5 * k),
                robot=body(1.0 - 0.2 * k, 0.5, -0.3 * k, 0.4, 0.3, -0.2),
            )
            effects.observe(snap)
            ours = renderer.render(snap, effects)
            draw_scene(canvas, snap, geometry, effects)
            ref = canvas.pack()
            assert np.array_equal(ours.codes, ref.codes), (cols, rows, k)
            assert np.array_equal(ours.layers, ref.layers), (cols, rows, k)
            text = ours.text_rows()
            assert text == ref.text_rows() and len(text) == rows
            assert all(len(row) == cols for row in text)
            seen |= set(np.unique(ours.layers).tolist())
        if cols > 50:  # every layer was drawn at some frame
            assert seen == {0, *Layer}

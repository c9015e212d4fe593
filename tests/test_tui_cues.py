"""The arena read without colour and in ASCII, and the HUD's command by direction."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_tui_raster import body, snapshot

from console.render.braille import BrailleCanvas, line_glyphs
from console.render.cues import CUES, arena_ascii, arena_ascii_table
from console.render.hud_text import axis_text, legend
from console.render.scene import ArenaRenderer, draw_scene
from console.render.scene_model import ArenaGeometry, Layer, SceneEffects
from console.render.terminal_caps import TerminalCaps
from sim.types import Events

ASCII = TerminalCaps(charset="ascii", colour="none")
MONO = TerminalCaps(charset="unicode", colour="none")


def _sounding(x: float, y: float, age: float) -> tuple:
    """A snapshot of the participant at (x, y), `age` s after they made a sound."""
    effects = SceneEffects()
    effects.observe(snapshot(t=1.0, events=Events(sound=True), human=body(x, y, 0.0)))
    return snapshot(t=1.0 + age, human=body(x, y, 0.0), robot=body(0, 0, 0.0)), effects


@pytest.mark.parametrize(("cols", "rows"), [(51, 23), (43, 21), (131, 49), (30, 30)])
@pytest.mark.parametrize(("x", "y"), [(3.6, 3.6), (-3.6, 0.0), (0.0, -3.7), (3.6, -3.6)])
def test_sound_rings_never_reach_past_the_walls_or_into_their_cells(cols, rows, x, y) -> None:
    geometry = ArenaGeometry()
    renderer = ArenaRenderer(cols, rows, geometry)
    walls = renderer.render(snapshot(human=body(-9, -9, 0), robot=body(-9, -9, 0)))
    wall_rows, wall_cols = np.nonzero(walls.layers == Layer.WALL)
    top, bottom, left, right = wall_rows.min(), wall_rows.max(), wall_cols.min(), wall_cols.max()
    for age in np.linspace(0.0, 1.2, 13):
        snap, effects = _sounding(x, y, float(age))
        frame = renderer.render(snap, effects)
        r, c = np.nonzero(frame.layers == Layer.RIPPLE)
        assert ((r > top) & (r < bottom) & (c > left) & (c < right)).all()
        # Every wall cell still shows the wall (or a robot standing on it), never a ring.
        assert (frame.layers[walls.layers == Layer.WALL] != Layer.RIPPLE).all()
        # The reference drawing agrees.
        canvas = BrailleCanvas(cols, rows)
        draw_scene(canvas, snap, geometry, effects)
        assert np.array_equal(canvas.pack().layers == Layer.RIPPLE, frame.layers == Layer.RIPPLE)
    assert r.size or age  # the rings were drawn at all (the last one near the wall)


def test_the_two_robots_differ_in_fill_not_only_in_colour() -> None:
    geometry = ArenaGeometry()
    renderer = ArenaRenderer(60, 30, geometry)
    # The same pose for each, drawn alone: the participant's is solid, the robot's an outline.
    hidden = body(-9, -9, 0)
    you = renderer.render(snapshot(human=body(0, 0, 0.4), robot=hidden))
    robot = renderer.render(snapshot(human=hidden, robot=body(0, 0, 0.4)))
    you_cells, robot_cells = you.layers == Layer.HUMAN, robot.layers == Layer.ROBOT
    full = 0xFF
    assert (you.codes[you_cells] == full).sum() >= 4
    assert (robot.codes[robot_cells] == full).sum() <= 1
    assert not np.array_equal(you.codes, robot.codes)


def test_the_ascii_arena_is_ascii_and_names_each_cue_by_its_character() -> None:
    geometry = ArenaGeometry()
    renderer = ArenaRenderer(51, 23, geometry)
    effects = SceneEffects()
    snap = snapshot(t=1.0, events=Events(sound=True, charge=True, contact=False))
    effects.observe(snap)
    later = snapshot(t=1.1)
    frame = arena_ascii(renderer.render(later, effects), renderer.wall_glyphs)
    text = "\n".join(frame.text_rows())
    assert text.isascii()
    for cue in CUES[:-1]:  # all but the contact flash are on screen
        assert cue.ascii in text, cue.words
    rows = frame.text_rows()
    wall = rows[0].strip()
    assert wall[0] == wall[-1] == "+" and set(wall[1:-1]) == {"-"}
    assert rows[10].strip()[0] == "|" and rows[10].strip()[-1] == "|"
    # The contact flash: both robots in its character.
    flash = SceneEffects()
    touch = snapshot(t=2.0, events=Events(contact=True))
    flash.observe(touch)
    frame = arena_ascii(renderer.render(touch, flash), renderer.wall_glyphs)
    text = "".join(frame.text_rows())
    assert "*" in text and "#" not in text and "@" not in text


def test_line_glyphs_follow_the_shape_of_the_dots() -> None:
    glyphs = line_glyphs()
    column = 0x01 | 0x02 | 0x04 | 0x40  # the left column, all four dots
    row = 0x01 | 0x08  # the top row, both dots
    assert chr(glyphs[column]) == "|" and chr(glyphs[row]) == "-"
    assert chr(glyphs[column | row]) == "+" and chr(glyphs[0]) == " "


def test_the_legend_names_every_cue_in_words_and_draws_it_as_the_arena_does() -> None:
    words = ("you", "robot", "gaze", "sound", "charge beam", "contact")
    for caps in (TerminalCaps(), MONO, ASCII):
        text = legend(caps).plain
        assert all(w in text for w in words)
        assert text.isascii() == (not caps.unicode)
        assert max(len(line) for line in text.splitlines()) <= 25  # the HUD's width
    table = arena_ascii_table()
    for cue in CUES:
        for layer in cue.layers:
            assert chr(table[layer, 0xFF]) == cue.ascii


@pytest.mark.parametrize(
    ("axis", "value", "arrows", "word"),
    [
        ("vx", 0.3, "▲▲", "forward"),
        ("vx", -0.15, "▼", "back"),
        ("vy", 0.15, "◀", "left"),  # `a`: sideways left, a positive vy
        ("vy", -0.6, "▶▶▶▶", "right"),
        ("yaw_rate", 0.3, "↺", "left"),  # `q`: turn left, a positive (anticlockwise) rate
        ("yaw_rate", -1.2, "↻↻↻↻", "right"),
    ],
)
def test_hud_arrows_point_the_way_the_robot_goes(axis, value, arrows, word) -> None:
    limit = 1.2 if axis == "yaw_rate" else 0.6
    text = axis_text(axis, value, limit)
    assert text.split()[1:] == [arrows, word, f"{abs(value):.2f}"]
    assert "-" not in text and "+" not in text  # the direction is not told by a sign
    ascii_text = axis_text(axis, value, limit, ASCII)
    assert ascii_text.isascii() and word in ascii_text
    assert ascii_text.split()[1] == {"▲": "^", "▼": "v", "◀": "<", "▶": ">", "↺": "<", "↻": ">"}[
        arrows[0]
    ] * len(arrows)


def test_a_still_axis_shows_no_arrow_and_no_direction() -> None:
    assert axis_text("vy", 0.0, 0.6).split() == ["side", "0.00"]
    assert math.isclose(float(axis_text("vx", 1e-12, 0.6).split()[-1]), 0.0)


@pytest.mark.parametrize(("yaw", "arrow"), [(0.0, ">"), (1.5, "^"), (3.1, "<"), (-1.6, "v")])
def test_the_ascii_arena_marks_each_robots_heading(yaw: float, arrow: str) -> None:
    renderer = ArenaRenderer(51, 23, ArenaGeometry())
    snap = snapshot(human=body(-2.0, -1.0, yaw), robot=body(2.0, 1.5, yaw))
    tips = renderer.nose_tips(snap)
    assert len(tips) == 2
    frame = arena_ascii(renderer.render(snap), renderer.wall_glyphs, tips)
    rows = frame.text_rows()
    for (row, col, _), mark in zip(tips, ("#", "@"), strict=True):
        assert rows[row][col] == arrow
        # The arrow sits at the robot's front: its own body's cells are behind it.
        body_cols = [c for c, ch in enumerate(rows[row]) if ch == mark]
        if arrow == ">":
            assert body_cols and max(body_cols) < col
        if arrow == "<":
            assert body_cols and min(body_cols) > col

"""The arena's cues as a participant reads them: what each is called, and how it looks in
braille and in ASCII.

One table for the arena's ASCII rendering and the HUD's legend, so the legend always names
what the arena draws and no cue is told by colour alone: in braille the two robots differ in
fill (yours solid, the program's an outline), the gaze lines are dotted and the beam solid; in
ASCII every cue has its own character, the walls are drawn as lines (`|`, `-`, `+`) and each
robot's front carries an arrow of its heading (`>^<v`).
No Textual here.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from console.render.braille import PackedFrame, ascii_frame, line_glyphs
from console.render.scene_model import Layer


@dataclass(frozen=True, slots=True)
class Cue:
    words: str  # what the legend calls it
    layers: tuple[Layer, ...]  # the scene layers that draw it
    braille: str  # a sample of how it looks in braille, for the legend
    ascii: str  # the character of a cell it tops, in the ASCII rendering


CUES: tuple[Cue, ...] = (
    Cue("you", (Layer.HUMAN,), "⣿", "#"),
    Cue("robot", (Layer.ROBOT,), "⡏", "@"),
    Cue("gaze", (Layer.GAZE_NECK, Layer.GAZE_EYE), "⠂", "."),
    Cue("sound", (Layer.RIPPLE,), "⠢", "~"),
    Cue("charge beam", (Layer.BEAM,), "⠒", "="),
    Cue("contact", (Layer.FLASH,), "⣿", "*"),
)


@functools.cache
def arena_ascii_table() -> np.ndarray:
    """The (layers, 256 bit patterns) table of ASCII codes `braille.ascii_frame` takes for the
    arena: a cell shows the character of the cue on top of it, a wall cell its line."""
    table = np.full((max(Layer) + 1, 256), ord(" "), dtype=np.uint8)
    table[Layer.WALL] = line_glyphs()
    for cue in CUES:
        for layer in cue.layers:
            table[layer, 1:] = ord(cue.ascii)
    table.setflags(write=False)
    return table


HEADING_ASCII = ">^<v"  # facing +x (right on screen), +y (up), -x, -y


def heading_glyph(yaw: float) -> str:
    """The arrow of the four nearest a heading (rad, anticlockwise from +x)."""
    return HEADING_ASCII[round(yaw / (math.pi / 2)) % 4]


def arena_ascii(
    frame: PackedFrame,
    wall_glyphs: np.ndarray,
    nose_tips: Sequence[tuple[int, int, float]] = (),
) -> PackedFrame:
    """An arena frame in ASCII; `wall_glyphs` (the renderer's) draws the walls' cells, and
    each of `nose_tips` (`ArenaRenderer.nose_tips`) that lies on its robot gets the arrow of
    that robot's heading, so the participant sees which way they face (their keys drive in
    their robot's own frame)."""
    out = ascii_frame(frame, arena_ascii_table())
    np.copyto(out.codes, wall_glyphs, where=frame.layers == Layer.WALL)
    robots = (Layer.HUMAN, Layer.ROBOT, Layer.FLASH)
    for row, col, yaw in nose_tips:
        if frame.layers[row, col] in robots:
            out.codes[row, col] = ord(heading_glyph(yaw))
    return out

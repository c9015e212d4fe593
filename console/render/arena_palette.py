"""Each layer of the arena's scene in its terminal style: colours, or on a monochrome terminal
(NO_COLOR) weights and reverse video only, where the cues' shapes and the legend's words carry
them."""

from __future__ import annotations

import numpy as np
from rich.style import Style

from console.render.scene_model import Layer
from console.render.terminal_caps import TerminalCaps

# Colours chosen to stay apart on 8-colour terminals and for the commonest colour blindness
# (the two robots are blue and orange, never red against green).
PALETTE: dict[int, Style] = {
    0: Style(),
    Layer.WALL: Style(color="bright_black"),
    Layer.RIPPLE: Style(color="bright_magenta"),
    Layer.GAZE_NECK: Style(color="yellow", dim=True),
    Layer.GAZE_EYE: Style(color="yellow"),
    Layer.BEAM: Style(color="bright_green", bold=True),
    Layer.HUMAN: Style(color="bright_cyan", bold=True),
    Layer.ROBOT: Style(color="bright_yellow", bold=True),
    Layer.FLASH: Style(color="bright_white", bgcolor="red", bold=True),
}


# Without colour: the robots and cues differ by shape (the scene) and by weight here; a
# contact shows in reverse video.
MONO_PALETTE: dict[int, Style] = {
    0: Style(),
    Layer.WALL: Style(dim=True),
    Layer.RIPPLE: Style(),
    Layer.GAZE_NECK: Style(dim=True),
    Layer.GAZE_EYE: Style(),
    Layer.BEAM: Style(bold=True),
    Layer.HUMAN: Style(bold=True),
    Layer.ROBOT: Style(),
    Layer.FLASH: Style(reverse=True, bold=True),
}


def palette(caps: TerminalCaps) -> dict[int, Style]:
    """Each layer's style on this terminal."""
    return PALETTE if caps.has_colour else MONO_PALETTE


def run_colours(layers: np.ndarray) -> np.ndarray:
    """Each cell's colour for drawing: a blank cell takes the colour of the ink before it (its
    colour is invisible), so a row breaks into runs only where the ink changes colour. After a
    flash, whose style paints the background, blanks stay plain."""
    cols = np.arange(layers.shape[1])
    last_ink = np.maximum.accumulate(np.where(layers > 0, cols, 0), axis=1)
    filled = np.take_along_axis(layers, last_ink, axis=1)
    return np.where((layers == 0) & (filled == Layer.FLASH), 0, filled)

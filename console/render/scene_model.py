"""What a drawing of the arena is made of, before any dot is placed: the drawing layers, the
arena's geometry and the viewport that fits it into a canvas, the transient events that linger
on screen (`SceneEffects`), and the sizes of the drawn cues (`SceneStyle`).

`console.render.scene` draws with these; they live apart so what needs only a layer or the
geometry (palettes, cue tables, world geometry) does not need the drawing code.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

from sim.types import Snapshot

# WAMOEBA-3 footprint (paper §3.2): 656 mm long (x, forward), 825 mm wide (y).
BODY_LENGTH_M = 0.656
BODY_WIDTH_M = 0.825


class Layer(IntEnum):
    """Drawing layers in priority order (0 is empty)."""

    WALL = 1
    RIPPLE = 2
    GAZE_NECK = 3
    GAZE_EYE = 4
    BEAM = 5
    HUMAN = 6
    ROBOT = 7
    FLASH = 8


@dataclass(frozen=True, slots=True)
class ArenaGeometry:
    """The walled floor in world metres (x right, y up when seen from above)."""

    x_min: float = -4.0
    x_max: float = 4.0
    y_min: float = -4.0
    y_max: float = 4.0

    @classmethod
    def centred(cls, width: float, height: float) -> ArenaGeometry:
        return cls(-width / 2, width / 2, -height / 2, height / 2)

    @property
    def width(self) -> float:
        return self.x_max - self.x_min

    @property
    def height(self) -> float:
        return self.y_max - self.y_min


@dataclass(frozen=True, slots=True)
class Viewport:
    """World metres to dot coordinates: the arena fitted into the canvas with square dots
    (a braille dot is about as wide as it is tall in a usual terminal font), centred."""

    scale: float  # dots per metre
    x_offset: float
    y_offset: float
    geometry: ArenaGeometry

    @classmethod
    def fit(cls, geometry: ArenaGeometry, dot_width: int, dot_height: int) -> Viewport:
        scale = min((dot_width - 1) / geometry.width, (dot_height - 1) / geometry.height)
        x_offset = (dot_width - 1 - geometry.width * scale) / 2
        y_offset = (dot_height - 1 - geometry.height * scale) / 2
        return cls(scale, x_offset, y_offset, geometry)

    def point(self, x: float, y: float) -> tuple[float, float]:
        """One world point in dots (plain floats, for drawing single primitives)."""
        g = self.geometry
        return (
            self.x_offset + (x - g.x_min) * self.scale,
            self.y_offset + (g.y_max - y) * self.scale,
        )

    def to_dots(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        g = self.geometry
        dx = self.x_offset + (np.asarray(x) - g.x_min) * self.scale
        dy = self.y_offset + (g.y_max - np.asarray(y)) * self.scale
        return dx, dy


@dataclass(slots=True)
class SceneEffects:
    """When transient events were last seen, in simulated seconds, so they linger on screen.

    Call `observe` with every snapshot the world produces (not only the ones that get drawn), so
    a sound or contact between two frames is never missed.
    """

    ripple_s: float = 1.2  # how long a sound ripple travels
    beam_s: float = 0.3  # how long a charge shot stays visible
    flash_s: float = 0.4  # how long a contact flash lasts
    sounds: deque[float] = field(default_factory=lambda: deque(maxlen=4))
    last_charge: float = float("-inf")
    last_charged: float = float("-inf")  # the last shot that actually reached the robot
    last_contact: float = float("-inf")

    def observe(self, snapshot: Snapshot) -> None:
        ev = snapshot.events
        if ev.sound and (not self.sounds or snapshot.t - self.sounds[-1] > 0.15):
            self.sounds.append(snapshot.t)
        if ev.charge:
            self.last_charge = snapshot.t
            if ev.charged > 0:
                self.last_charged = snapshot.t
        if ev.contact:
            self.last_contact = snapshot.t

    def reset(self) -> None:
        self.sounds.clear()
        self.last_charge = self.last_charged = self.last_contact = float("-inf")

    def ripple_ages(self, t: float) -> np.ndarray:
        ages = t - np.fromiter(self.sounds, dtype=np.float64, count=len(self.sounds))
        return ages[(ages >= 0) & (ages <= self.ripple_s)]

    def beam_on(self, t: float) -> bool:
        return 0 <= t - self.last_charge <= self.beam_s

    def flash_on(self, t: float) -> bool:
        return 0 <= t - self.last_contact <= self.flash_s


@dataclass(frozen=True, slots=True)
class SceneStyle:
    """Sizes of the drawn cues, in metres."""

    gaze_length_m: float = 2.0
    eye_offset_m: float = 0.15  # each eye sits this far to the side of the head centre
    nose_length_m: float = 0.35  # how far the heading mark sticks out of the front
    charge_range_m: float = 1.5  # beam length when it reaches nothing
    ripple_speed_mps: float = 2.5
    ripple_start_m: float = 0.5

"""`wrap_angle`: the one rule by which the world, the behaviour features and the simulated
participants bring an angle into [-pi, pi)."""

from __future__ import annotations

import math
from typing import TypeVar

import numpy as np

Angle = TypeVar("Angle", float, np.ndarray)


def wrap_angle(a: Angle) -> Angle:
    """The angle (a float, or an array elementwise) in [-pi, pi)."""
    wrapped: Angle = (a + math.pi) % (2.0 * math.pi) - math.pi
    return wrapped

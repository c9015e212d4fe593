"""`PeakedRatingModel`: a taste with a favourite value on some cues, liked less on either side.

`RatingModel`'s taste is linear in the cues, so along any one cue more is always better or always
worse. A peaked taste adds, for each cue c named in `peaks`, a Gaussian bump

    peaks[c] * exp(-(cue_c - centres[c])^2 / (2 widths[c]^2))

to the logit: the liking is greatest at `centres[c]` and falls off on both sides (for example a
robot that keeps a middle distance, neither on top of the participant nor across the arena).
Linear weights, drift, boredom and noise are those of `RatingModel`; the drift offset moves the
linear weights only, so the favourite values themselves stay put.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from sim.participants.rating import CUE_NAMES, RatingModel


@dataclass(frozen=True)
class PeakedRatingModel(RatingModel):
    """A rating model whose taste peaks at a favourite value of some cues (logit units)."""

    KIND: ClassVar[str] = "rating model"

    peaks: dict[str, float] = field(default_factory=dict)  # height of each bump
    centres: dict[str, float] = field(default_factory=dict)  # the favourite cue value
    widths: dict[str, float] = field(default_factory=dict)  # sd of the bump, cue units

    def __post_init__(self) -> None:
        super().__post_init__()
        for name, part in (("centres", self.centres), ("widths", self.widths)):
            if set(part) != set(self.peaks):
                raise ValueError(f"peaked rating model {name} must name the cues of peaks")
        unknown = sorted(set(self.peaks) - set(CUE_NAMES))
        if unknown:
            raise ValueError(f"unknown cue(s) in peaks: {', '.join(unknown)}")
        values = [*self.peaks.values(), *self.centres.values(), *self.widths.values()]
        if not all(math.isfinite(v) for v in values):
            raise ValueError("peaked rating model peaks, centres and widths must be finite")
        if not all(w > 0 for w in self.widths.values()):
            raise ValueError("peaked rating model widths must be > 0")

    def _bump_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(height, centre, width) in `CUE_NAMES` order; cues without a bump have height 0."""
        height = np.array([self.peaks.get(n, 0.0) for n in CUE_NAMES])
        centre = np.array([self.centres.get(n, 0.0) for n in CUE_NAMES])
        width = np.array([self.widths.get(n, 1.0) for n in CUE_NAMES])
        return height, centre, width

    def taste(self, cue: np.ndarray, offset: np.ndarray | None = None) -> float:
        height, centre, width = self._bump_arrays()
        bumps = float(height @ np.exp(-((cue - centre) ** 2) / (2.0 * width**2)))
        return super().taste(cue, offset) + bumps

"""One item of an instrument: its wording, its scale, and the checking of one answer."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Item:
    """One item: what the participant reads and the scale they answer on.

    `min`/`max` are the scale's end points (what a simulated participant answers within);
    `min_label`/`max_label` the words at those ends; `step` the granularity a form offers
    (None: continuous). `reverse` marks a reverse-keyed item (scored as min + max - answer).
    """

    id: str
    text: str
    min: float
    max: float
    min_label: str = ""
    max_label: str = ""
    step: float | None = None
    reverse: bool = False

    @property
    def labels(self) -> tuple[str, str]:
        return (self.min_label, self.max_label)

    def check(self, value: Any) -> float:
        """The answer as a float, or ValueError naming this item."""
        if value is None:
            raise ValueError(f"item {self.id!r} has no answer")
        if isinstance(value, np.generic):
            value = value.item()  # so messages show 101, not np.int64(101)
        if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
            raise ValueError(f"item {self.id!r}: answer {value!r} is not a number")
        v = float(value)
        if math.isnan(v):
            raise ValueError(f"item {self.id!r}: answer is NaN")
        if not self.min <= v <= self.max:
            raise ValueError(
                f"item {self.id!r}: answer {value!r} is outside its scale {self.min}..{self.max}"
            )
        return v

    def snap(self, value: float) -> float:
        """`value` rounded to the nearest step and clipped to the scale (as a form shows it)."""
        v = min(max(float(value), self.min), self.max)
        if self.step is None:
            return v
        return min(self.min + round((v - self.min) / self.step) * self.step, self.max)

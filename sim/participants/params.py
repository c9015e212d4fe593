"""Parameter dataclasses of the participant models: a plain-dict form and range checks."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import asdict, fields
from typing import Any, ClassVar, Self


class PlainParams:
    """Mixin for frozen dataclasses of parameters: `to_dict()` and `from_dict(d)`, with unknown
    keys refused by name (`KIND` names the parameter set in messages)."""

    KIND: ClassVar[str] = "parameter"

    def to_dict(self) -> dict[str, Any]:
        fields: dict[str, Any] = asdict(self)  # type: ignore[call-overload]
        return fields

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Self:
        unknown = sorted(set(d) - {f.name for f in fields(cls)})  # type: ignore[arg-type]
        if unknown:
            raise ValueError(f"unknown {cls.KIND} key(s): {', '.join(unknown)}")
        return cls(**{k: dict(v) if isinstance(v, Mapping) else v for k, v in d.items()})

    def require(self, names: Iterable[str], ok: Callable[[float], bool], rule: str) -> None:
        """ValueError naming the first field in `names` whose value fails `ok`."""
        for name in names:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or not ok(value):
                raise ValueError(f"{self.KIND} {name} must be {rule}, got {value!r}")


def positive(x: float) -> bool:
    return math.isfinite(x) and x > 0


def non_negative(x: float) -> bool:
    return math.isfinite(x) and x >= 0


def unit_interval(x: float) -> bool:
    return 0 <= x <= 1

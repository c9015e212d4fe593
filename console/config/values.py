"""The config's error and the checks of one value, each naming the dotted key it checks."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, cast

from console.errors import ConsoleError

# No key of any section is sensibly beyond this in magnitude (the largest defaults are about
# 1e3: a force in N, a row group in ticks); above it a value is a typo or a probe.
MAX_MAGNITUDE = 1e6


class ConfigError(ConsoleError):
    """A configuration key or value is wrong; the message names the dotted key. Several
    problems are several lines, one each (`problems`)."""

    @property
    def problems(self) -> list[str]:
        return str(self).splitlines()


def require(ok: bool, key: str, message: str) -> None:
    if not ok:
        raise ConfigError(f"{key}: {message}")


def number(value: Any, key: str) -> float:
    require(isinstance(value, int | float) and not isinstance(value, bool), key, "must be a number")
    require(math.isfinite(value), key, "must be finite")
    return float(value)


def integer(value: Any, key: str) -> int:
    require(isinstance(value, int) and not isinstance(value, bool), key, "must be an integer")
    return int(value)


def boolean(value: Any, key: str) -> bool:
    require(isinstance(value, bool), key, "must be true or false")
    return cast(bool, value)


def string(value: Any, key: str) -> str:
    require(isinstance(value, str) and value != "", key, "must be a non-empty string")
    return cast(str, value)


def too_large(value: Any) -> bool:
    """Whether `value`, or any number inside it, is beyond `MAX_MAGNITUDE`."""
    if isinstance(value, Mapping):
        return any(too_large(v) for v in value.values())
    if isinstance(value, list | tuple):
        return any(too_large(v) for v in value)
    return (
        isinstance(value, int | float)
        and not isinstance(value, bool)
        and math.isfinite(value)
        and abs(value) > MAX_MAGNITUDE
    )

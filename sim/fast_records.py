"""The records a world tick makes (robot states, sensors, events, snapshot), built fast.

The tick builds four frozen records; `_constructor` gives each a constructor that skips the
frozen dataclass's per-field `object.__setattr__` (see its docstring for the figures).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

from sim.angles import wrap_angle
from sim.types import Events, RobotState, Sensors, Snapshot

T = TypeVar("T")


def _constructor(cls: type[T]) -> Callable[..., T]:
    """`cls(*values)` for a frozen, slotted dataclass without `__post_init__`, built the way
    dataclasses builds `__init__` but storing each field through its slot descriptor. A frozen
    dataclass's `__init__` stores every field through `object.__setattr__`, which looks the
    name up on the type first; on the records a tick makes (two robots, sensors, snapshot:
    38 fields) this saves about 6 us of the tick. Checked at import against `cls(*values)`;
    any other class is returned as it is."""
    record: Any = cls  # a dataclass: read through the attributes dataclasses gives it
    names = [f.name for f in dataclasses.fields(record)]
    if not (record.__dataclass_params__.frozen and hasattr(cls, "__slots__")) or hasattr(
        cls, "__post_init__"
    ):
        return cls
    setters = {f"_set_{n}": getattr(cls, n).__set__ for n in names}
    body = "".join(f"    _set_{n}(obj, {n})\n" for n in names)
    source = f"def make({', '.join(names)}):\n    obj = _new(_cls)\n{body}    return obj\n"
    scope = {"_new": object.__new__, "_cls": cls, **setters}
    exec(source, scope)  # noqa: S102 (the source is built from the field names above)
    make: Callable[..., T] = scope["make"]
    sample = list(range(len(names)))
    if make(*sample) != cls(*sample):
        raise AssertionError(f"the fast constructor of {cls.__name__} differs from its __init__")
    return make


new_robot_state = _constructor(RobotState)
new_sensors = _constructor(Sensors)
new_events = _constructor(Events)
new_snapshot = _constructor(Snapshot)
_REST = (0.0, 0.0, 0.0)  # head angles of a robot whose head is fixed


def robot_state(joints: Sequence[tuple[Any, ...]], battery: float) -> RobotState:
    """A robot's state from pybullet's states of its joints (`ALL_JOINTS` order; a robot with
    only its base joints given has its head at 0)."""
    jx, jy, jyaw = joints[0], joints[1], joints[2]
    neck, eye_l, eye_r = (joints[3][0], joints[4][0], joints[5][0]) if len(joints) > 3 else _REST
    return new_robot_state(
        jx[0], jy[0], wrap_angle(jyaw[0]), jx[1], jy[1], jyaw[1], neck, eye_l, eye_r, battery
    )

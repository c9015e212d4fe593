"""`PartnerTrace`: one played trial's telemetry, as much of it as a partner model may learn from.

A partner model stands in for a real participant, so it may only learn what that participant's
session shows of them: the commands they gave and the poses of both robots, tick by tick. The
columns are named as in `Snapshot.flat()` and in the session's telemetry files
(`console.store.telemetry`): row k is the tick that ends at `t[k]`, with the command applied
during it and the poses it led to. The command of row k was given on seeing the poses of row
k - 1 (the first row's, on seeing the trial's start, which telemetry does not record).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from functools import cached_property
from typing import Any

import numpy as np

POSE_COLUMNS = ("human_x", "human_y", "human_yaw", "robot_x", "robot_y", "robot_yaw")
COMMAND_COLUMNS = ("cmd_vx", "cmd_vy", "cmd_yaw_rate", "cmd_sound", "cmd_charge")
TRACE_COLUMNS: tuple[str, ...] = ("t", *POSE_COLUMNS, *COMMAND_COLUMNS)
_FLAGS = ("cmd_sound", "cmd_charge")
MIN_TICKS = 2


@dataclass(frozen=True, eq=False)
class PartnerTrace:
    """One trial's commands and poses, as read-only 1-D numpy arrays of one length (>= 2 ticks).

    Metres, radians, seconds and the participant robot's own frame for the velocity commands;
    `cmd_sound` and `cmd_charge` are bool. `t` rises strictly. Build it from telemetry columns
    with `from_columns`, or from a trial's snapshots with `from_snapshots`.
    """

    t: np.ndarray
    human_x: np.ndarray
    human_y: np.ndarray
    human_yaw: np.ndarray
    robot_x: np.ndarray
    robot_y: np.ndarray
    robot_yaw: np.ndarray
    cmd_vx: np.ndarray
    cmd_vy: np.ndarray
    cmd_yaw_rate: np.ndarray
    cmd_sound: np.ndarray
    cmd_charge: np.ndarray

    def __post_init__(self) -> None:
        n = None
        for f in fields(self):
            column = _checked_column(f.name, getattr(self, f.name))
            if n is None:
                n = column.size
            elif column.size != n:
                raise ValueError(f"partner trace {f.name} has {column.size} ticks, t has {n}")
            object.__setattr__(self, f.name, column)
        if n is None or n < MIN_TICKS:
            raise ValueError(f"a partner trace needs at least {MIN_TICKS} ticks, got {n}")
        if not np.all(np.diff(self.t) > 0):
            raise ValueError("partner trace t must rise strictly from tick to tick")

    @classmethod
    def from_columns(cls, mapping: Mapping[str, Any]) -> PartnerTrace:
        """From telemetry columns (`TRACE_COLUMNS`; any others, e.g. sensors, are ignored)."""
        missing = [name for name in TRACE_COLUMNS if name not in mapping]
        if missing:
            raise ValueError(f"partner trace lacks telemetry column(s): {', '.join(missing)}")
        return cls(**{name: mapping[name] for name in TRACE_COLUMNS})

    @classmethod
    def from_snapshots(cls, snapshots: Sequence[Any]) -> PartnerTrace:
        """From a trial's recorded ticks (`Snapshot`s or `ParticipantView`s, reset excluded)."""
        rows = [
            (s.t, s.human.x, s.human.y, s.human.yaw, s.robot.x, s.robot.y, s.robot.yaw,
             s.command.vx, s.command.vy, s.command.yaw_rate, s.command.sound, s.command.charge)
            for s in snapshots
        ]  # fmt: skip
        table = np.array(rows, dtype=float).reshape(-1, len(TRACE_COLUMNS))
        return cls.from_columns(dict(zip(TRACE_COLUMNS, table.T, strict=True)))

    def __len__(self) -> int:
        return int(self.t.size)

    @cached_property
    def dt(self) -> float:
        """The control tick: the median spacing of t."""
        return float(np.median(np.diff(self.t)))

    @property
    def start(self) -> float:
        """When the trial began: one tick before the first row."""
        return float(self.t[0]) - self.dt

    @property
    def duration(self) -> float:
        """Seconds the trace covers, from `start` to its last tick."""
        return float(self.t[-1]) - self.start


def _checked_column(name: str, values: Any) -> np.ndarray:
    """A read-only 1-D copy of one column: finite floats, or bools for the button flags."""
    try:
        column = np.array(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"partner trace {name} is not numeric: {exc}") from None
    if column.ndim != 1:
        raise ValueError(f"partner trace {name} must be 1-D, got shape {column.shape}")
    if not np.all(np.isfinite(column)):
        raise ValueError(f"partner trace {name} holds a value that is not finite")
    if name in _FLAGS:
        column = column != 0
    column.setflags(write=False)
    return column

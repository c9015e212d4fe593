"""Behaviour features of one trial, computed from its snapshots.

The paper found two families of evolved behaviour, robots that *evade* the subject and robots that
*approach* them. Distance alone cannot tell "it approaches me" from "I approach it" (a participant
chasing an evader also closes the gap), so the features keep the two robots' contributions apart:
`robot_approach_speed` is the program robot's own velocity towards the participant,
`human_approach_speed` the participant's towards the robot. A robot that approaches has a positive
`robot_approach_speed`; one that evades, a negative one, whatever the participant does.

Every feature is a finite float for any trial of at least one snapshot; where a quantity needs two
ticks or a sound event and the trial has none, its documented neutral value is given instead.
All features are in SI units (metres, seconds, radians) unless they are counts or fractions.

Features, in `FEATURE_NAMES` order (p_h, p_r: the participant's and the program robot's positions;
v_h, v_r: their world-frame velocities; d = ||p_h - p_r||; u = (p_h - p_r) / d, the unit vector from
the program robot to the participant; means are over the trial's ticks):

- ``mean_distance`` (m): mean of d.
- ``min_distance`` (m): minimum of d.
- ``approach_trend`` (m/s): least-squares slope of d over time t. Negative when the gap closes,
  whoever closes it. 0 when the trial spans a single instant.
- ``robot_approach_speed`` (m/s): mean of v_r . u, the program robot's velocity component towards
  the participant. Positive = it approaches, negative = it evades.
- ``human_approach_speed`` (m/s): mean of v_h . (-u), the participant's velocity component towards
  the program robot.
- ``activity`` (m/s): mean of ||v_r||, the program robot's translational speed.
- ``gaze_on_partner`` (fraction 0..1): fraction of ticks in which the program robot's gaze
  direction, g = yaw + neck + (eye_left + eye_right) / 2, lies within `gaze_cone` (half-angle, rad)
  of the bearing from its position to the participant's robot.
- ``gaze_activity`` (rad/s): mean of |dg/dt| in the world frame (body rotation, neck and eyes
  together), from consecutive ticks. 0 for a single-tick trial.
- ``sound_response`` (rad/s): the mean |dg/dt| over the ticks that follow a sound onset (a tick
  with the sound event whose previous tick had none) by at most `sound_window` seconds, minus the
  mean over all other ticks of the trial (the baseline). A tick at time t follows an onset at t0
  when t0 < t <= t0 + `sound_window`: the world's ears hear a sound in the tick it is made and
  the network reacts from the next tick. Pooling the windows (rather than comparing each onset
  with the seconds just before it) keeps regular presses from hiding each other's response.
  Positive = the robot's gaze livens up after a sound (the ears drive the eye and rotation
  agents). **0.0 when there is no sound onset**, or when no tick follows one or every tick does;
  read it together with `sound_events` to tell "no sound" from "no response".
- ``sound_events`` (count): number of sound onsets.
- ``contacts`` (count): number of contact onsets between the two robots (ticks with a contact
  event whose previous tick had none; a contact already present at the first tick counts once).
- ``contacts_per_minute`` (1/min): `contacts` divided by the trial duration in minutes.
- ``time_stopped`` (fraction 0..1): fraction of ticks in which the program robot's battery is at
  or below `battery_flat`, the level at which the robot stops moving.
- ``duration_s`` (s): the simulated time the snapshots cover. A snapshot at time t stands for
  the control interval that ends at t, except one at t = 0 (the state `World.reset` returns),
  which covers none: duration = t_last - t_first + dt, or t_last - t_first when t_first is 0 —
  so a whole trial, with or without its reset snapshot, lasts its last t. dt is the median
  spacing of t (for a one-snapshot trial, its t if positive, otherwise `DEFAULT_CONTROL_DT`).
  `contacts_per_minute` divides by at least dt, so a reset-only trial gives 0, not a division
  by zero.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from sim.angles import wrap_angle
from sim.config import WorldConfig
from sim.types import Snapshot

FEATURE_NAMES: tuple[str, ...] = (
    "mean_distance",
    "min_distance",
    "approach_trend",
    "robot_approach_speed",
    "human_approach_speed",
    "activity",
    "gaze_on_partner",
    "gaze_activity",
    "sound_response",
    "sound_events",
    "contacts",
    "contacts_per_minute",
    "time_stopped",
    "duration_s",
)

DEFAULT_GAZE_CONE = float(np.deg2rad(15.0))  # half-angle; about the width of a face at 2 m
DEFAULT_SOUND_WINDOW = 2.0  # s; long enough for the eye agents' first-order response (eq. 3)
# The world's defaults: the battery fraction at or below which the program robot is stopped,
# and the control tick (s), used only for one-tick trials.
DEFAULT_BATTERY_FLAT = WorldConfig.battery_low
DEFAULT_CONTROL_DT = 1.0 / WorldConfig.control_hz


def _onsets(flags: np.ndarray) -> np.ndarray:
    """Indices where a boolean series switches on (index 0 counts if it starts on)."""
    previous = np.concatenate(([False], flags[:-1]))
    return np.flatnonzero(flags & ~previous)


# The per-tick columns `_telemetry` extracts, in its row order (h: participant, r: program robot).
_COLUMNS = (
    "t",
    "hx",
    "hy",
    "hvx",
    "hvy",
    "rx",
    "ry",
    "rvx",
    "rvy",
    "gaze",
    "battery",
    "sound",
    "contact",
)


def _telemetry(snapshots: Sequence[Snapshot]) -> dict[str, np.ndarray]:
    """The columns the features need, as float arrays of one row per tick."""
    rows = np.array(
        [
            (
                s.t,
                s.human.x,
                s.human.y,
                s.human.vx,
                s.human.vy,
                s.robot.x,
                s.robot.y,
                s.robot.vx,
                s.robot.vy,
                s.robot.yaw + s.robot.neck + 0.5 * (s.robot.eye_left + s.robot.eye_right),
                s.robot.battery,
                s.events.sound,
                s.events.contact,
            )
            for s in snapshots
        ],
        dtype=float,
    )
    return dict(zip(_COLUMNS, rows.T, strict=True))


def _control_dt(t: np.ndarray) -> float:
    """The control interval: median spacing of t, or a fallback for a one-tick trial."""
    if t.size >= 2:
        steps = np.diff(t)
        steps = steps[steps > 0]
        if steps.size:
            return float(np.median(steps))
    return float(t[0]) if t[0] > 0 else DEFAULT_CONTROL_DT


def _slope(x: np.ndarray, y: np.ndarray) -> float:
    """Least-squares slope of y on x; 0 when x does not vary."""
    dx = x - x.mean()
    var = float(dx @ dx)
    return float(dx @ (y - y.mean()) / var) if var > 0 else 0.0


def _sound_response(
    t: np.ndarray, gaze_speed: np.ndarray, sound: np.ndarray, window: float
) -> float:
    """Mean gaze speed in the windows after sound onsets minus the mean over the other ticks.

    gaze_speed[k] is the speed over (t[k], t[k+1]], so it belongs to tick k+1; tick 0 has none.
    """
    onsets = _onsets(sound)
    if onsets.size == 0 or gaze_speed.size == 0:
        return 0.0
    times = t[1:]  # the tick each gaze_speed value belongs to
    # Mark (t0, t0 + window] for every onset with a +1/-1 difference array, then accumulate.
    marks = np.zeros(times.size + 1)
    np.add.at(marks, np.searchsorted(times, t[onsets], side="right"), 1.0)
    np.add.at(marks, np.searchsorted(times, t[onsets] + window, side="right"), -1.0)
    after = np.cumsum(marks[:-1]) > 0.5
    if after.all() or not after.any():
        return 0.0
    return float(gaze_speed[after].mean() - gaze_speed[~after].mean())


def _check_arguments(snapshots: Sequence[Snapshot], gaze_cone: float, sound_window: float) -> None:
    if len(snapshots) == 0:
        raise ValueError("behaviour_features needs at least one snapshot")
    if not gaze_cone > 0:
        raise ValueError(f"gaze_cone must be a positive angle in radians, got {gaze_cone!r}")
    if not sound_window > 0:
        raise ValueError(f"sound_window must be positive seconds, got {sound_window!r}")


def behaviour_features(
    snapshots: Sequence[Snapshot],
    *,
    gaze_cone: float = DEFAULT_GAZE_CONE,
    sound_window: float = DEFAULT_SOUND_WINDOW,
    battery_flat: float = DEFAULT_BATTERY_FLAT,
) -> dict[str, float]:
    """The behaviour features of one trial, keyed and ordered as `FEATURE_NAMES`.

    `snapshots` are the trial's snapshots in tick order (at least one). `gaze_cone` is the
    half-angle in radians within which the robot's gaze counts as on the partner, `sound_window`
    the seconds before and after a sound onset compared by `sound_response`, `battery_flat` the
    battery level at or below which the robot counts as stopped. The module docstring gives every
    feature's formula and unit.
    """
    _check_arguments(snapshots, gaze_cone, sound_window)
    col = _telemetry(snapshots)
    t = col["t"]
    dt = _control_dt(t)

    offset = np.stack([col["hx"] - col["rx"], col["hy"] - col["ry"]], axis=1)  # robot -> human
    distance = np.hypot(offset[:, 0], offset[:, 1])
    # Coincident centres (impossible for solid bodies, possible in hand-made data) have no
    # direction: their unit vector is zero, so they add nothing to the approach speeds.
    unit = np.divide(
        offset, distance[:, None], out=np.zeros_like(offset), where=distance[:, None] > 0
    )
    v_robot = np.stack([col["rvx"], col["rvy"]], axis=1)
    v_human = np.stack([col["hvx"], col["hvy"]], axis=1)

    bearing = np.arctan2(offset[:, 1], offset[:, 0])
    on_partner = np.abs(wrap_angle(col["gaze"] - bearing)) <= gaze_cone

    steps = np.diff(t)
    steps = np.where(steps > 0, steps, dt)  # a repeated or reversed timestamp is one tick
    gaze_speed = np.abs(wrap_angle(np.diff(col["gaze"]))) / steps

    duration = float(t[-1] - t[0] + (dt if t[0] > 0 else 0.0))
    contacts = int(_onsets(col["contact"] > 0).size)

    features = {
        "mean_distance": float(distance.mean()),
        "min_distance": float(distance.min()),
        "approach_trend": _slope(t, distance),
        "robot_approach_speed": float(np.einsum("ij,ij->i", v_robot, unit).mean()),
        "human_approach_speed": float(-np.einsum("ij,ij->i", v_human, unit).mean()),
        "activity": float(np.hypot(v_robot[:, 0], v_robot[:, 1]).mean()),
        "gaze_on_partner": float(on_partner.mean()),
        "gaze_activity": float(gaze_speed.mean()) if gaze_speed.size else 0.0,
        "sound_response": _sound_response(t, gaze_speed, col["sound"] > 0, sound_window),
        "sound_events": float(_onsets(col["sound"] > 0).size),
        "contacts": float(contacts),
        "contacts_per_minute": contacts / (max(duration, dt) / 60.0),
        "time_stopped": float((col["battery"] <= battery_flat).mean()),
        "duration_s": duration,
    }
    return {name: features[name] for name in FEATURE_NAMES}

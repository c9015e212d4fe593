"""Contacts of one world tick: the program robot's bumpers, and its force against the other."""

from __future__ import annotations

import operator
from collections.abc import Sequence
from typing import Any

from sim.sensors import BUMP_SIDES, bump_sides

_DISTANCE, _FORCE = operator.itemgetter(8), operator.itemgetter(9)  # of a contact point
NO_CONTACT: tuple[Sequence[float], float, float, bool] = (
    (0.0,) * len(BUMP_SIDES),
    0.0,
    0.0,
    False,
)  # bumpers, peak, impulse, touching


def tick_contacts(
    pair: list[Sequence[tuple[Any, ...]]],
    final: tuple[tuple[Any, ...], ...],
    yaw: float,
    sample_dt: float,
    threshold: float,
    partner_id: int,
) -> tuple[Sequence[float], float, float, bool]:
    """Bumpers pressed (1.0) by side, the peak total normal force between
    the robots in one physics step, their normal impulse over the tick, and whether they
    touched (a point at or inside zero distance, or carrying force), from the robot-robot
    contact points of each physics step (`pair`) and all of the program robot's body
    contacts at the tick's end (`final`); each sample of `pair` stands for `sample_dt`. A
    contact presses a bumper when its normal force exceeds `threshold`; `partner_id` is the
    other robot's body."""
    # Normals (on B: into this robot) of the contacts that press a bumper: per physics
    # step, the robots' contact presses the side of its strongest point when their total
    # force exceeds the threshold; at the tick's end, each wall point above it.
    normals: list[tuple[float, float, float]] = []
    press, force = normals.append, _FORCE
    total_force = peak = 0.0
    touching = False
    for points in pair:
        if not points:
            continue
        forces = list(map(force, points))
        total = sum(forces)
        total_force += total
        if total > peak:
            peak = total
        if not touching:
            touching = total > 0.0 or min(map(_DISTANCE, points)) <= 0.0
        if total > threshold:  # the first strongest point, as max() picks
            press(points[forces.index(max(forces))][7])
    normals += [pt[7] for pt in final if pt[9] > threshold and pt[2] != partner_id]
    pressed = [0.0] * len(BUMP_SIDES)
    for side in bump_sides(normals, yaw):
        pressed[side] = 1.0
    return pressed, peak, total_force * sample_dt, touching

"""The program robot's senses: ultrasonic range groups, bumpers by side, two head microphones.

Readings in `sim.types.Sensors` are physical: sonar in metres from the body surface (capped at
the range), bumpers 0/1, ears an intensity that is 1 for a sound at the reference distance
straight along the microphone's axis. `NetworkInputs` turns them into the Motor-Agent
network's normalised inputs (see `sim.motor_agent`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np

from sim.bullet import pybullet as p
from sim.config import WorldConfig
from sim.robot import RobotGeometry
from sim.types import RobotState

SONAR_GROUPS: tuple[str, ...] = ("front", "back", "left", "right")
_GROUP_ANGLE = {"front": 0.0, "back": math.pi, "left": 0.5 * math.pi, "right": -0.5 * math.pi}
BUMP_SIDES: tuple[str, ...] = SONAR_GROUPS


SONAR_ENGINES: tuple[str, ...] = ("analytic", "pybullet")
_INF = math.inf
_TAU = 2.0 * math.pi
# Collision filter group of the sensing robot's body: its own rays skip it (Bullet's ray test
# sometimes reports a hit at 0 on the shape a ray starts inside). It still collides with all.
SELF_GROUP = 1 << 6


class Sonar:
    """Four groups of rays, each spread evenly over the beam around its body axis, in the
    horizontal plane through the body's centre of mass; a group reads its nearest hit.

    Ranges are measured from the body surface: rays start at the centre of mass and the part
    inside the robot's own box is subtracted, so a robot pressed against another reads 0 m.
    Two engines, chosen by name, cast the same rays at the same geometry:

    - `"analytic"` (default): closed-form ray intersection with the walls' inner faces and the
      other robot's body box (slab method), the same boxes pybullet collides. The arena holds
      nothing else, and pybullet's ray test costs about 6 us a ray, a large share of a control
      tick; tests check that both engines agree. It runs on plain floats, ray by ray: on 20
      rays that is several times faster than numpy, whose cost here is per call, not per ray.
    - `"pybullet"`: `rayTestBatch` in the physics client, for worlds given other shapes.
    """

    def __init__(self, config: WorldConfig, geometry: RobotGeometry) -> None:
        if config.sonar_engine not in SONAR_ENGINES:
            raise ValueError(f"unknown sonar engine {config.sonar_engine!r}")
        half = 0.5 * math.radians(config.sonar_beam_deg)
        n = config.sonar_rays
        spread = np.linspace(-half, half, n) if n > 1 else np.zeros(1)
        self.angles = np.concatenate([_GROUP_ANGLE[g] + spread for g in SONAR_GROUPS])
        self.n_per_group = n
        self.max_range = config.sonar_range
        self.inside = geometry.surface_distance(self.angles)
        self.length = self.inside + self.max_range
        self.z = geometry.body_centre_z
        self.engine = config.sonar_engine
        self.box = (0.5 * geometry.length, 0.5 * geometry.width)  # the other robot's body
        self._longest = float(self.length.max())
        self._box_radius = math.hypot(*self.box)
        self.reach = self._longest + self._box_radius
        # The walls' inner faces; rays pass over walls lower than the sensors.
        room = (0.5 * config.arena_length, 0.5 * config.arena_width)
        self.room = room if config.wall_height > self.z else None
        # For the analytic engine: per group, its rays in the robot frame as (cos, sin, length
        # inside the own body, ray length), and its axis.
        rays = list(
            zip(
                np.cos(self.angles).tolist(),
                np.sin(self.angles).tolist(),
                self.inside.tolist(),
                self.length.tolist(),
                strict=True,
            )
        )
        self._groups = [rays[k * n : (k + 1) * n] for k in range(len(SONAR_GROUPS))]
        self._axes = [_GROUP_ANGLE[g] for g in SONAR_GROUPS]
        assert SONAR_GROUPS == ("front", "back", "left", "right")  # `read` names them so
        self._half_beam = half

    def read(self, client: int, robot: RobotState, partner: RobotState) -> list[float]:
        """Ranges (m) per group in `SONAR_GROUPS` order for `robot`, with `partner` the other
        robot in the arena."""
        if self.engine == "pybullet":
            world = self.angles + robot.yaw
            distance = self._ray_test(client, robot.x, robot.y, np.cos(world), np.sin(world))
            ranges = np.clip(distance * self.length - self.inside, 0.0, self.max_range)
            nearest: list[float] = (
                ranges.reshape(len(SONAR_GROUPS), self.n_per_group).min(axis=1).tolist()
            )
            return nearest
        # Only what a ray can reach is tested: a wall whose face is nearer than the longest
        # ray, with the rays heading towards it; the other robot, with the groups whose beam
        # meets its circumscribed circle. Each hit shortens its group's range.
        far = self.max_range
        nearest = [far, far, far, far]  # SONAR_GROUPS
        if self.room is not None:
            self._shorten_by_walls(robot, self.room, nearest)
        self._shorten_by_partner(robot, partner, nearest)
        return nearest

    def _shorten_by_walls(
        self, robot: RobotState, room: tuple[float, float], nearest: list[float]
    ) -> None:
        """Each group's range in `nearest` cut to the nearest wall of `room` its rays meet."""
        ox, oy, yaw = robot.x, robot.y, robot.yaw
        cy, sy = math.cos(yaw), math.sin(yaw)
        groups = self._groups
        hx, hy = room
        longest = self._longest
        for gap, across, sign in (
            (hx - ox, 0, 1.0),
            (hx + ox, 0, -1.0),
            (hy - oy, 1, 1.0),
            (hy + oy, 1, -1.0),
        ):
            if gap >= longest:
                continue
            # A ray reaches the wall only within acos(gap / longest) of its normal: a group
            # whose axis is further from it than that plus the half beam cannot. The
            # axes' components along the normal: front, back, left, right.
            reach = math.acos(max(gap / longest, -1.0)) + self._half_beam
            least = math.cos(reach) - 1e-9 if reach < math.pi else -2.0
            along = sign * (sy if across else cy)
            side = sign * (cy if across else -sy)
            for g, axis in enumerate((along, -along, side, -side)):
                if axis < least:
                    continue
                best = nearest[g]
                for ca, sa, inside, _ in groups[g]:
                    # The ray's world-frame component along the wall's outward normal.
                    towards = sign * (sa * cy + ca * sy if across else ca * cy - sa * sy)
                    if towards > 0.0:
                        r = gap / towards - inside
                        if r < best:
                            best = r if r > 0.0 else 0.0
                nearest[g] = best

    def _shorten_by_partner(
        self, robot: RobotState, partner: RobotState, nearest: list[float]
    ) -> None:
        """Each group's range in `nearest` cut to the other robot's box where its rays meet it."""
        ox, oy, yaw = robot.x, robot.y, robot.yaw
        groups = self._groups
        px, py = partner.x - ox, partner.y - oy
        centre = math.hypot(px, py)
        if centre < self.reach:
            hx, hy = self.box
            cb, sb = math.cos(partner.yaw), math.sin(partner.yaw)
            lx, ly = -px * cb - py * sb, px * sb - py * cb  # the origin in the box's frame
            cr, sr = math.cos(yaw - partner.yaw), math.sin(yaw - partner.yaw)  # robot to box
            bearing = math.atan2(py, px)
            radius = self._box_radius
            pi = math.pi
            cone = self._half_beam + (math.asin(radius / centre) if centre > radius else pi)
            for g, axis in enumerate(self._axes):
                if abs((axis + yaw - bearing + pi) % _TAU - pi) > cone:
                    continue
                best = nearest[g]
                for ca, sa, inside, _ in groups[g]:
                    ux, uy = ca * cr - sa * sr, sa * cr + ca * sr  # the ray in the box's frame
                    if abs(lx * uy - ly * ux) > radius:
                        continue  # it passes the box's circumscribed circle
                    r = ray_box(lx, ly, ux, uy, hx, hy) - inside
                    if r < best:
                        best = r if r > 0.0 else 0.0
                nearest[g] = best

    def _ray_test(
        self, client: int, x: float, y: float, dx: np.ndarray, dy: np.ndarray
    ) -> np.ndarray:
        starts = [[x, y, self.z]] * len(dx)
        ends = np.stack([x + dx * self.length, y + dy * self.length, np.full_like(dx, self.z)], 1)
        hits = p.rayTestBatch(
            starts,
            ends.tolist(),
            numThreads=1,
            collisionFilterMask=~SELF_GROUP,
            physicsClientId=client,
        )
        return np.array([h[2] if h[0] >= 0 else 1.0 for h in hits])


def ray_box(ox: float, oy: float, ux: float, uy: float, hx: float, hy: float) -> float:
    """Distance along the planar unit ray (ux, uy) from (ox, oy), both in a box's own frame,
    to the box |x| <= hx, |y| <= hy, or inf (slab method). A box that contains the origin is
    not hit, as in Bullet's ray test."""
    if ux != 0.0:
        t_in, t_out = (-hx - ox) / ux, (hx - ox) / ux
        if t_in > t_out:
            t_in, t_out = t_out, t_in
    elif abs(ox) > hx:
        return _INF  # parallel to the x slab and outside it
    else:
        t_in, t_out = -_INF, _INF
    if uy != 0.0:
        a, b = (-hy - oy) / uy, (hy - oy) / uy
        if a > b:
            a, b = b, a
        if a > t_in:  # max(t_in, a), min(t_out, b) without the builtin calls
            t_in = a
        if b < t_out:
            t_out = b
    elif abs(oy) > hy:
        return _INF
    return t_in if 0.0 <= t_in <= t_out else _INF


def bump_side(normal_x: float, normal_y: float, yaw: float) -> int:
    """The side (index into `BUMP_SIDES`) a contact presses, from its world-frame normal
    pointing into the robot (pybullet's contactNormalOnB with the robot as A) and the robot's
    heading: the touched face faces the opposite way; front/back within 45 degrees of the
    body's ±x, left/right within 45 degrees of ±y."""
    return bump_sides([(normal_x, normal_y, 0.0)], yaw).pop()


def bump_sides(normals: Iterable[Sequence[float]], yaw: float) -> set[int]:
    """`bump_side` of each world-frame normal (x, y, z) for one heading: the sides they
    press."""
    c, s = math.cos(yaw), math.sin(yaw)
    sides: set[int] = set()
    press = sides.add
    for nx, ny, _ in normals:
        u = -(nx * c + ny * s)  # outward face direction, body frame
        v = nx * s - ny * c
        if abs(u) >= abs(v):
            press(0 if u >= 0 else 1)
        else:
            press(2 if v >= 0 else 3)
    return sides


def ear_intensities(
    head_x: float,
    head_y: float,
    head_yaw: float,
    source_x: float,
    source_y: float,
    half_width: float,
    ref_distance: float,
    directivity: float,
) -> tuple[float, float]:
    """Intensity at the (left, right) microphones of a sound at (source_x, source_y).

    Each microphone points out of its side of the head; its gain falls from 1 towards the
    source to 1 - directivity away from it (a cardioid blend), and the level falls with the
    square of the distance beyond the reference distance.
    """
    ax, ay = -math.sin(head_yaw), math.cos(head_yaw)  # the head's left
    out = []
    for side in (1.0, -1.0):
        to_x = source_x - (head_x + side * half_width * ax)
        to_y = source_y - (head_y + side * half_width * ay)
        dist = max(math.hypot(to_x, to_y), 1e-9)
        cos_phi = side * (to_x * ax + to_y * ay) / dist
        gain = 1.0 - directivity * 0.5 * (1.0 - cos_phi)
        out.append(gain * min(1.0, (ref_distance / dist) ** 2))
    return out[0], out[1]


class NetworkInputs:
    """Normalises readings into the Motor-Agent network's inputs, in `INPUTS` order:

    - joint angles (eye_left, eye_right, neck) and vehicle commands (x, y, rotate) over their
      limits, -1..1;
    - ears as heard (0 = silence, 1 = a sound at the reference distance on the ear's axis);
    - bumpers (front, back, left, right) 0/1;
    - sonar (front, back, left, right) as proximity 1 - range / sonar_range: 0 = nothing
      within range, 1 = touching.
    """

    def __init__(self, config: WorldConfig) -> None:
        eye, neck = math.radians(config.eye_limit_deg), math.radians(config.neck_limit_deg)
        speed, turn = config.max_speed, config.max_yaw_rate
        # input = reading * scale + offset, per input (fixed: `__call__` writes the map out).
        self.scale: tuple[float, ...] = (
            (1 / eye, 1 / eye, 1 / neck, 1 / speed, 1 / speed, 1 / turn)
            + (1.0,) * 6
            + (-1.0 / config.sonar_range,) * 4
        )
        self.offset: tuple[float, ...] = (0.0,) * 12 + (1.0,) * 4

    def __call__(self, readings: Sequence[float]) -> list[float]:
        """`readings` in `INPUTS` order and physical units (rad, m/s, rad/s, intensity, 0/1,
        m): reading * scale + offset, written out (the ears and bumpers pass through, as
        * 1 + 0 would leave them)."""
        if len(readings) != len(self.scale):
            raise ValueError(f"expected {len(self.scale)} readings, got {len(readings)}")
        eye_l, eye_r, neck, vx, vy, w, ear_l, ear_r, b0, b1, b2, b3, s0, s1, s2, s3 = readings
        k_eye, _, k_neck, k_speed, _, k_turn, *_, k_sonar = self.scale
        return [
            eye_l * k_eye,
            eye_r * k_eye,
            neck * k_neck,
            vx * k_speed,
            vy * k_speed,
            w * k_turn,
            ear_l,
            ear_r,
            b0,
            b1,
            b2,
            b3,
            s0 * k_sonar + 1.0,
            s1 * k_sonar + 1.0,
            s2 * k_sonar + 1.0,
            s3 * k_sonar + 1.0,
        ]

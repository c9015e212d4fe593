"""A WAMOEBA-3-like robot as a pybullet multibody, built from the config (nothing is loaded from
disk but a URDF written here into a temporary file).

The omnidirectional base is a fixed-base planar chain: prismatic x and prismatic y along the
world axes, then a continuous yaw joint carrying the body. Under velocity control with force
limits this moves the body in any direction without turning, pushes and is pushed realistically,
and needs no wheels, floor or friction model. The body is a box the robot's length and width;
the head pans on the neck joint at the top of the body, and the two eyes pan on the head.

Link (and joint) indices: 0 slider x, 1 slider y, 2 body, 3 head, 4 eye_left, 5 eye_right.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from sim.bullet import pybullet as p
from sim.config import WorldConfig

SLIDER_X, SLIDER_Y, BODY, HEAD, EYE_LEFT, EYE_RIGHT = range(6)
BASE_JOINTS = [SLIDER_X, SLIDER_Y, BODY]
HEAD_JOINTS = [HEAD, EYE_LEFT, EYE_RIGHT]
ALL_JOINTS = BASE_JOINTS + HEAD_JOINTS

# Share of the robot's mass in each part; the rest is the body.
_SLIDER_MASS = 0.005
_HEAD_MASS = 0.08
_EYE_MASS = 0.005


@dataclass(frozen=True)
class RobotGeometry:
    """Where the parts of the robot are, in its own frame (x forward, y left, z up)."""

    length: float
    width: float
    body_bottom: float  # clearance under the body box
    body_height: float
    head_size: tuple[float, float, float]  # length, width, height
    eye_forward: float  # eye pivots from the neck axis
    eye_spacing: float

    @classmethod
    def from_config(cls, config: WorldConfig) -> RobotGeometry:
        head_h = 0.22 * config.robot_height / 1.316
        bottom = 0.05
        return cls(
            length=config.robot_length,
            width=config.robot_width,
            body_bottom=bottom,
            body_height=config.robot_height - head_h - bottom,
            head_size=(0.45 * config.robot_length, 0.4 * config.robot_width, head_h),
            eye_forward=0.2 * config.robot_length,
            eye_spacing=0.15 * config.robot_width,
        )

    @property
    def body_centre_z(self) -> float:
        return self.body_bottom + 0.5 * self.body_height

    def surface_distance(self, angle: np.ndarray) -> np.ndarray:
        """Distance from the body's centre to its box outline along `angle` (robot frame)."""
        c, s = np.abs(np.cos(angle)), np.abs(np.sin(angle))
        with np.errstate(divide="ignore"):
            return np.minimum(
                np.where(c > 1e-12, 0.5 * self.length / c, np.inf),
                np.where(s > 1e-12, 0.5 * self.width / s, np.inf),
            )


def _box_inertia(mass: float, sx: float, sy: float, sz: float) -> tuple[float, float, float]:
    return (
        mass * (sy * sy + sz * sz) / 12.0,
        mass * (sx * sx + sz * sz) / 12.0,
        mass * (sx * sx + sy * sy) / 12.0,
    )


def _link(
    name: str, mass: float, size: tuple[float, float, float] | None, z: float, visual: str = ""
) -> str:
    ixx, iyy, izz = _box_inertia(mass, *(size or (0.05, 0.05, 0.05)))
    collision = ""
    if size is not None:
        collision = (
            f'<collision><origin xyz="0 0 {z:.6f}"/><geometry>'
            f'<box size="{size[0]:.6f} {size[1]:.6f} {size[2]:.6f}"/></geometry></collision>'
        )
    return (
        f'<link name="{name}"><inertial><origin xyz="0 0 {z:.6f}"/><mass value="{mass:.6f}"/>'
        f'<inertia ixx="{ixx:.6g}" ixy="0" ixz="0" iyy="{iyy:.6g}" iyz="0" izz="{izz:.6g}"/>'
        f"</inertial>{collision}{visual}</link>"
    )


def _joint(
    name: str, kind: str, parent: str, child: str, axis: str, xyz: str = "0 0 0", limit: str = ""
) -> str:
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz}"/><axis xyz="{axis}"/>{limit}'
        f'<dynamics damping="0" friction="0"/></joint>'
    )


# lower > upper: pybullet adds no limit constraint (the walls bound the base).
_UNLIMITED = '<limit lower="1" upper="-1" effort="1e9" velocity="1e9"/>'


def robot_urdf(
    config: WorldConfig, head: bool = True, visuals: Mapping[str, str] | None = None
) -> str:
    """The robot as URDF text. The base link is the fixed world anchor and has no shape.

    With `head=False` the neck and eye joints are fixed at 0 (same links, same indices): the
    participant's robot never moves its head, and fixed joints cost the solver nothing, while
    three position motors and three limits cost it about a third of a contact step.
    `visuals` maps a link name ("body", "head", "eye_left", "eye_right") to `<visual>` elements
    for a renderer (`sim.camera`); the physics never reads them and the world passes none.
    """
    # Long because it is one URDF document, read top to bottom as the file it writes.
    seen = visuals or {}
    g = RobotGeometry.from_config(config)
    m = config.robot_mass
    body_mass = m * (1.0 - 2 * _SLIDER_MASS - _HEAD_MASS - 2 * _EYE_MASS)
    neck_z = g.body_bottom + g.body_height
    neck = math.radians(config.neck_limit_deg)
    eye = math.radians(config.eye_limit_deg)
    pan = "revolute" if head else "fixed"

    def limit(bound: float, effort: float, velocity: float) -> str:
        return (
            f'<limit lower="{-bound:.9f}" upper="{bound:.9f}" effort="{effort:.6g}" '
            f'velocity="{velocity:.6g}"/>'
        )

    parts = [
        '<?xml version="1.0"?><robot name="wamoeba3">',
        _link("anchor", 1.0, None, 0.0),
        _link("slider_x", m * _SLIDER_MASS, None, 0.0),
        _link("slider_y", m * _SLIDER_MASS, None, 0.0),
        _link(
            "body",
            body_mass,
            (g.length, g.width, g.body_height),
            g.body_centre_z,
            seen.get("body", ""),
        ),
        _link("head", m * _HEAD_MASS, g.head_size, 0.5 * g.head_size[2], seen.get("head", "")),
        _link("eye_left", m * _EYE_MASS, None, 0.0, seen.get("eye_left", "")),
        _link("eye_right", m * _EYE_MASS, None, 0.0, seen.get("eye_right", "")),
        _joint("x", "prismatic", "anchor", "slider_x", "1 0 0", limit=_UNLIMITED),
        _joint("y", "prismatic", "slider_x", "slider_y", "0 1 0", limit=_UNLIMITED),
        _joint("yaw", "continuous", "slider_y", "body", "0 0 1"),
        _joint(
            "neck",
            pan,
            "body",
            "head",
            "0 0 1",
            xyz=f"0 0 {neck_z:.6f}",
            limit=limit(neck, config.neck_torque, config.neck_max_velocity),
        ),
        *(
            _joint(
                name,
                pan,
                "head",
                name,
                "0 0 1",
                xyz=f"{g.eye_forward:.6f} {side * 0.5 * g.eye_spacing:.6f} "
                f"{0.6 * g.head_size[2]:.6f}",
                limit=limit(eye, config.eye_torque, config.eye_max_velocity),
            )
            for name, side in (("eye_left", 1.0), ("eye_right", -1.0))
        ),
        "</robot>",
    ]
    return "".join(parts)


def load_robot(
    config: WorldConfig, client: int, head: bool = True, visuals: Mapping[str, str] | None = None
) -> int:
    """Build one robot in `client` at the world origin (its pose is set through its joints)."""
    fd, path = tempfile.mkstemp(prefix="wamoeba3-", suffix=".urdf")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(robot_urdf(config, head, visuals))
        body: int = p.loadURDF(
            path,
            basePosition=(0.0, 0.0, 0.0),
            useFixedBase=True,
            flags=p.URDF_USE_INERTIA_FROM_FILE,
            physicsClientId=client,
        )
    finally:
        os.unlink(path)
    joints = ALL_JOINTS if head else BASE_JOINTS
    for link in ALL_JOINTS:
        # No air drag: the drive's velocity control is the only thing that slows the base.
        p.changeDynamics(body, link, linearDamping=0.0, angularDamping=0.0, physicsClientId=client)
    # Release the default velocity motors so only the commands set by the world act.
    p.setJointMotorControlArray(
        body,
        joints,
        p.VELOCITY_CONTROL,
        targetVelocities=[0.0] * len(joints),
        forces=[0.0] * len(joints),
        physicsClientId=client,
    )
    return body


def place_robot(body: int, pose: tuple[float, float, float], client: int) -> None:
    """Put the robot at (x, y, yaw), at rest, head and eyes centred."""
    for joint, value in zip(BASE_JOINTS, pose, strict=True):
        p.resetJointState(body, joint, value, 0.0, physicsClientId=client)
    for joint in HEAD_JOINTS:
        p.resetJointState(body, joint, 0.0, 0.0, physicsClientId=client)

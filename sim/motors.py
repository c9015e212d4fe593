"""`Motors`: one tick's motor commands for both robots of a `World`.

Velocity commands are in each robot's own frame and are re-expressed in the world frame once
per tick at the tick's expected mid-point heading, so moving while turning follows an arc.
"""

from __future__ import annotations

import math

from sim.bullet import pybullet as p
from sim.config import WorldConfig
from sim.robot import ALL_JOINTS, BASE_JOINTS
from sim.types import HumanCommand

_BASE_ZEROS = [0.0] * len(BASE_JOINTS)


class Motors:
    """The force limits and gains of both robots' motors, worked out once from the (frozen)
    config, and the tick's two motor calls."""

    def __init__(self, config: WorldConfig) -> None:
        self._dt = config.control_dt
        self._drive_forces = [config.drive_force, config.drive_force, config.drive_torque]
        # The program robot's motors in `ALL_JOINTS` order (base, then head): force limits, and
        # the gains of its one POSITION_CONTROL call: velocity motors on the base (position
        # gain 0, velocity gain 1, as VELOCITY_CONTROL), pybullet's default PD on the head.
        self._robot_forces = [
            *self._drive_forces,
            config.neck_torque,
            config.eye_torque,
            config.eye_torque,
        ]
        self._robot_kp = [0.0, 0.0, 0.0, 0.1, 0.1, 0.1]
        self._robot_kd = [1.0] * 6
        self._base_kd = [1.0] * 3

    def command(
        self,
        c: int,
        bodies: tuple[int, int],
        yaws: tuple[float, float],
        cmd: HumanCommand,
        head: list[float],
        vehicle: tuple[float, float, float],
    ) -> None:
        """One motor command per robot for the tick, in client `c`: `bodies` and `yaws` are
        the participant's robot's and the program robot's; the participant's `cmd`, and the
        program robot's `vehicle` (vx, vy, w) and head targets (`head`, in `ALL_JOINTS`
        order)."""
        # The program robot's base is velocity-controlled
        # and its head position-controlled in one POSITION_CONTROL call: with position gain 0
        # Bullet's joint motor is exactly the velocity motor VELOCITY_CONTROL sets (its target
        # velocity with gain 1), so the physics is the same, one call cheaper. The tick's
        # pybullet calls pass their arguments by position, in pybullet's order (bodyUniqueId,
        # jointIndices, controlMode, targetPositions, targetVelocities, forces, positionGains,
        # velocityGains, physicsClientId): keywords cost about 0.4 us a call to parse.
        set_motors = p.setJointMotorControlArray
        human_id, robot_id = bodies
        human_yaw, robot_yaw = yaws
        vx, vy, w = vehicle
        set_motors(
            human_id,
            BASE_JOINTS,
            p.VELOCITY_CONTROL,
            _BASE_ZEROS,  # target positions: not read in velocity control
            self._world_velocity(human_yaw, cmd.vx, cmd.vy, cmd.yaw_rate),
            self._drive_forces,
            _BASE_ZEROS,  # position gains: not read in velocity control
            self._base_kd,  # velocity gains: 1, VELOCITY_CONTROL's default
            c,
        )
        set_motors(
            robot_id,
            ALL_JOINTS,
            p.POSITION_CONTROL,
            head,
            [*self._world_velocity(robot_yaw, vx, vy, w), 0.0, 0.0, 0.0],
            self._robot_forces,
            self._robot_kp,
            self._robot_kd,
            c,
        )

    def _world_velocity(self, yaw: float, vx: float, vy: float, w: float) -> list[float]:
        """The planar chain's joint velocities for a command in the robot's own frame, held for
        one tick. The frame is taken at the tick's expected mid-point heading (start heading
        `yaw` plus half the commanded turn), so moving while turning follows the arc to second
        order without re-commanding the motors at every physics step."""
        yaw = yaw + 0.5 * w * self._dt
        cy, sy = math.cos(yaw), math.sin(yaw)
        return [cy * vx - sy * vy, sy * vx + cy * vy, w]

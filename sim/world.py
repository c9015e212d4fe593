"""`World`: the arena, the participant's robot and the program's robot, one control tick at a time.

One `World` owns one pybullet DIRECT client; every call names it, so Worlds in one process are
independent. `reset(genome)` rebuilds the whole simulation (so a trial does not depend on the
trials before it) and `step(command)` advances one control tick of `config.substeps` physics
steps and returns a `Snapshot`.

Order within a tick: the Motor-Agent network reads the inputs measured at the end of the last
tick and sets the program robot's motors; the participant's command sets theirs; physics runs;
then the world is measured (poses, bumpers collected over the tick's physics steps, sonar, ears),
the battery is drained and charged, and the snapshot reports the commands that were applied
during the tick together with the state they led to.

Decisions where the paper is silent:
- Only the program robot has a battery; the participant's robot reports 1.0.
- At or below `battery_low` the program robot's motors stop: the vehicle is braked (its θ is
  zero, as that is the commanded velocity), the head holds its angles, and the network is not
  integrated until the gun charges it above `battery_low` again.
- The charging gun points along the participant robot's body axis; it charges while the button
  is held, the program robot's centre is within `charge_range` and within `charge_cone_deg` of
  that axis.
- A sound lasts the tick the button is held; the ears read it in the same tick and the network
  reacts from the next tick.
- Bumpers are the program robot's body faces. The other robot presses one when, at any
  physics step of the tick, their total normal force exceeds `bump_threshold`; the side is that
  of the strongest contact point. A wall presses one when a contact point's normal force
  exceeds it at the tick's end (a base held against a wall by a velocity command stays there
  until the command changes, so this misses nothing but costs one query a tick, not one a
  step). The side is named by the contact normal, so a corner pressed into a face counts for
  the face's direction. Contacts are not read at all when the robots' circumscribed circles,
  grown by a bound on how far they can move in the tick, reach neither each other nor a wall
  (tests check that this changes no snapshot).
- `contact_force` is the largest total normal force between the two robots over the tick's
  physics steps; `contact_impulse` their normal impulse over the tick, which (unlike a
  one-step peak during an impact) does not change with the physics rate.
- Velocity commands are in the robot's own frame and are re-expressed in the world frame once
  per tick at the tick's expected mid-point heading, so moving while turning follows an arc
  (`sim.motors`, which sends both robots' motor commands).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from sim.angles import wrap_angle
from sim.arena import build_arena
from sim.bullet import OwnedClient
from sim.bullet import pybullet as p
from sim.config import WorldConfig
from sim.contacts import NO_CONTACT, tick_contacts
from sim.fast_records import new_events, new_sensors, new_snapshot, robot_state
from sim.motor_agent import AGENTS, MotorAgentNetwork
from sim.motors import Motors
from sim.robot import (
    ALL_JOINTS,
    BASE_JOINTS,
    BODY,
    RobotGeometry,
    load_robot,
    place_robot,
)
from sim.sensors import (
    SELF_GROUP,
    NetworkInputs,
    Sonar,
    ear_intensities,
)
from sim.types import Events, HumanCommand, Sensors, Snapshot

_VEHICLE_IDX = [AGENTS.index(a) for a in ("vehicle_x", "vehicle_y", "vehicle_rotate")]
_GAP_MARGIN = 0.02  # m, beyond Bullet's contact threshold


class World(OwnedClient):
    """The two-robot world. `World(config, seed)`; `reset(genome)`; `step(command)`; `close()`.

    `seed` drives everything random in a trial (start jitter, sonar noise; both off by
    default). Trial k after construction uses the stream (seed, k); pass `trial_seed` to
    `reset` to choose the stream explicitly, e.g. when a resumed session rebuilds its World.
    """

    _what = "the world"

    def __init__(self, config: WorldConfig | None = None, seed: int = 0) -> None:
        if config is not None and not isinstance(config, WorldConfig):
            raise TypeError(
                f"config must be a WorldConfig (WorldConfig.from_dict builds one from a dict), "
                f"got {type(config).__name__}"
            )
        self.config = config if config is not None else WorldConfig()
        self.seed = int(seed)
        self.geometry = RobotGeometry.from_config(self.config)
        self.sonar = Sonar(self.config, self.geometry)
        self._limits = self.config.agent_limits()
        self._normalise = NetworkInputs(self.config)
        cfg = self.config
        # Head effort = mean joint speed over the joint's top speed.
        self._head_effort = [
            1.0 / (3.0 * v)
            for v in (cfg.neck_max_velocity, cfg.eye_max_velocity, cfg.eye_max_velocity)
        ]
        # Circumscribed radius of the body (covers any turn), and twice the speed a drive can
        # add to a robot within one tick: a robot at speed v moves less than
        # (v + margin) * control_dt in the tick.
        self._radius = 0.5 * math.hypot(cfg.robot_length, cfg.robot_width)
        self._speed_margin = 2.0 * cfg.drive_force / cfg.robot_mass * cfg.control_dt
        # What a tick reads from the config, computed once (the config is frozen).
        self._dt, self._physics_dt, self._substeps = cfg.control_dt, cfg.physics_dt, cfg.substeps
        self._sample_steps = cfg.contact_sampling == "step"
        self._motors = Motors(cfg)
        self._charge_cone = math.radians(cfg.charge_cone_deg)
        self._charge_per_tick = cfg.charge_rate * cfg.control_dt
        self._sonar_noise = cfg.sonar_noise > 0
        self._drain_rates = (
            cfg.max_speed,
            cfg.max_yaw_rate,
            cfg.battery_drain_idle,
            cfg.battery_drain_drive,
            cfg.battery_drain_head,
        )
        self._battery_low = cfg.battery_low
        self._bump_threshold = cfg.bump_threshold
        self._ear_offset = 0.5 * self.geometry.head_size[1]
        self._room = (0.5 * cfg.arena_length, 0.5 * cfg.arena_width)  # walls' inner faces
        self._client: int | None = p.connect(p.DIRECT)
        self._trials = 0
        self.network: MotorAgentNetwork | None = None
        self.human_id = self.robot_id = -1
        self.wall_ids: list[int] = []

    @property
    def control_dt(self) -> float:
        return self.config.control_dt

    def reset(self, genome: np.ndarray, trial_seed: int | None = None) -> Snapshot:
        """Start a trial of the program robot with `genome` (28 weights, `CONNECTIONS` order)."""
        cfg, c = self.config, self.client
        network = MotorAgentNetwork(genome, cfg.agents, self._limits)
        stream = self._trials if trial_seed is None else int(trial_seed)
        self._trials += 1
        self.rng = np.random.default_rng([self.seed, stream])

        p.resetSimulation(physicsClientId=c)
        p.setPhysicsEngineParameter(
            fixedTimeStep=cfg.physics_dt,
            numSolverIterations=cfg.solver_iterations,
            numSubSteps=0,
            deterministicOverlappingPairs=1,
            enableFileCaching=0,
            physicsClientId=c,
        )
        p.setGravity(0.0, 0.0, -9.81, physicsClientId=c)
        self.wall_ids = build_arena(cfg, c)
        self.human_id = load_robot(cfg, c, head=False)
        self.robot_id = load_robot(cfg, c)
        p.setCollisionFilterGroupMask(self.robot_id, BODY, SELF_GROUP, -1, physicsClientId=c)
        for body, start in ((self.human_id, cfg.human_start), (self.robot_id, cfg.robot_start)):
            place_robot(body, self._jitter(start), c)

        self.network = network
        self.battery = float(cfg.battery_start)
        self.tick = 0
        self._applied = [0.0] * len(AGENTS)
        human, robot = self._joint_states(c)
        self._head = [robot[3][0], robot[4][0], robot[5][0]]  # HEAD_JOINTS
        self._human, self._robot = robot_state(human, 1.0), robot_state(robot, self.battery)
        sensors, self._inputs = self._sense(c, _IDLE, [0.0] * 4)
        return self._snapshot(_IDLE, sensors, Events())

    def step(self, command: HumanCommand | None = None) -> Snapshot:
        """Advance one control tick with the participant's `command` (clipped to the limits)."""
        network = self.network
        if network is None:
            raise RuntimeError("call reset(genome) before step()")
        c = self._client
        if c is None:
            raise RuntimeError("the world is closed")
        cmd = self.clip_command(command if command is not None else _IDLE)
        dt = self._dt

        if self.battery > self._battery_low:
            theta = network.advance(self._inputs, dt)
        else:  # flat: the vehicle is braked, the head holds, the network waits
            network.theta[_VEHICLE_IDX] = 0.0
            theta = network.theta.tolist()
        self._applied = theta
        eye_l, eye_r, neck, vx, vy, w = theta  # AGENTS order
        self._motors.command(
            c,
            (self.human_id, self.robot_id),
            (self._human.yaw, self._robot.yaw),
            cmd,
            [0.0, 0.0, 0.0, neck, eye_l, eye_r],
            (vx, vy, w),
        )
        pair, final, sample_dt = self._advance_physics(c)
        bump, peak, impulse, contact = NO_CONTACT
        if pair or final:
            bump, peak, impulse, contact = tick_contacts(
                pair, final, self._robot.yaw, sample_dt, self._bump_threshold, self.human_id
            )

        human, robot = self._joint_states(c)
        head = [robot[3][0], robot[4][0], robot[5][0]]  # HEAD_JOINTS
        self._drain(vx, vy, w, head, dt)
        self._head = head
        self._human = robot_state(human, 1.0)
        charged = 0.0
        if cmd.charge and self._gun_reaches(robot[0][0], robot[1][0]):
            charged = min(self._charge_per_tick, 1.0 - self.battery)
            self.battery += charged
        self._robot = robot_state(robot, self.battery)
        self.tick += 1
        sensors, self._inputs = self._sense(c, cmd, bump)
        if pair or final or cmd.sound or cmd.charge:
            events = new_events(cmd.sound, cmd.charge, charged, contact, peak, impulse)
        else:  # nothing happened: every field at its default (Events is frozen, so shared)
            events = _QUIET
        return self._snapshot(cmd, sensors, events)

    def _advance_physics(
        self, c: int
    ) -> tuple[list[Sequence[tuple[Any, ...]]], tuple[tuple[Any, ...], ...], float]:
        """Run the tick's physics steps: the robot-robot contact points of each step read
        (`pair`), the program robot's contacts at the end (`final`), and the time each sample
        of `pair` stands for."""
        # Contacts with the other robot are read at every physics step (force feedback needs
        # the impulse, and an impact's peak lasts a step or two), unless it is out of reach
        # this tick or `contact_sampling` is "tick"; contacts with the walls only at the end of
        # the tick: a base that touches a wall under a held velocity command stays there
        # until the command changes. The last step's pair is filtered from that end-of-tick
        # read (the same points), which is skipped when the robot can touch nothing.
        robot_id, human_id = self.robot_id, self.human_id
        pair: list[Sequence[tuple[Any, ...]]] = []
        sample_dt = self._physics_dt
        partner = self._partner_within_reach()
        step_physics = p.stepSimulation
        if self._sample_steps and partner:
            read, keep = p.getContactPoints, pair.append
            body = BODY
            for _ in range(self._substeps - 1):
                step_physics(c)
                keep(read(robot_id, human_id, body, body, c))
            step_physics(c)
        else:
            for _ in range(self._substeps):
                step_physics(c)
        final: tuple[tuple[Any, ...], ...] = ()
        if partner or self._walls_within_reach():
            final = p.getContactPoints(robot_id, -1, BODY, -2, c)  # bodyB -1, linkIndexB -2: any
        if partner:
            pair.append([pt for pt in final if pt[2] == human_id and pt[4] == BODY])
        if not self._sample_steps:
            sample_dt = self._dt
        return pair, final, sample_dt

    def clip_command(self, command: HumanCommand) -> HumanCommand:
        """The command as the world applies it: planar speed and yaw rate within the limits
        (a diagonal command is scaled down as a vector, not clipped per axis)."""
        cfg = self.config
        vx, vy, w = command.vx, command.vy, command.yaw_rate
        speed = math.hypot(vx, vy)
        if (
            speed <= cfg.max_speed
            and abs(w) <= cfg.max_yaw_rate
            and type(vx) is type(vy) is type(w) is float
            and type(command.sound) is type(command.charge) is bool
        ):
            return command  # already as applied (NaN fails the comparisons)
        vx, vy = float(vx), float(vy)
        if speed > cfg.max_speed:
            vx, vy = vx * cfg.max_speed / speed, vy * cfg.max_speed / speed
        if not all(math.isfinite(v) for v in (vx, vy, command.yaw_rate)):
            raise ValueError(f"command velocities must be finite, got {command}")
        return HumanCommand(
            vx=vx,
            vy=vy,
            yaw_rate=min(max(float(command.yaw_rate), -cfg.max_yaw_rate), cfg.max_yaw_rate),
            sound=bool(command.sound),
            charge=bool(command.charge),
        )

    def gun_on_target(self) -> bool:
        """Whether the participant's charging gun reaches the program robot in the current
        poses: centres within `charge_range`, robot within `charge_cone_deg` of the gun axis
        (the participant robot's heading)."""
        return self._gun_reaches(self._robot.x, self._robot.y)

    def _jitter(self, pose: tuple[float, float, float]) -> tuple[float, float, float]:
        cfg = self.config
        dx, dy = self.rng.uniform(-1.0, 1.0, 2) * cfg.start_jitter
        dyaw = self.rng.uniform(-1.0, 1.0) * math.radians(cfg.start_jitter_yaw_deg)
        return (pose[0] + float(dx), pose[1] + float(dy), pose[2] + float(dyaw))

    def _partner_within_reach(self) -> bool:
        """False when the two robots cannot touch within the next tick, judged by their
        circumscribed circles and a bound on their speeds."""
        r, h = self._robot, self._human
        reach = (
            math.hypot(r.vx, r.vy) + math.hypot(h.vx, h.vy) + 2.0 * self._speed_margin
        ) * self._dt
        gap = math.hypot(r.x - h.x, r.y - h.y) - 2.0 * self._radius
        return gap <= reach + _GAP_MARGIN

    def _walls_within_reach(self) -> bool:
        """False when the program robot cannot touch a wall within the next tick (its
        circumscribed circle and a bound on its speed, as `_partner_within_reach`)."""
        r = self._robot
        reach = (math.hypot(r.vx, r.vy) + self._speed_margin) * self._dt
        hx, hy = self._room
        gap = min(hx - abs(r.x), hy - abs(r.y)) - self._radius
        return gap <= reach + _GAP_MARGIN

    def _joint_states(self, c: int) -> tuple[list[tuple[Any, ...]], list[tuple[Any, ...]]]:
        """pybullet's joint states (position, velocity, ...) of the participant's robot's base
        joints (its head is fixed) and of all the program robot's joints."""
        human = p.getJointStates(self.human_id, BASE_JOINTS, c)
        return human, p.getJointStates(self.robot_id, ALL_JOINTS, c)

    def _gun_reaches(self, x: float, y: float) -> bool:
        h = self._human
        dx, dy = x - h.x, y - h.y
        if math.hypot(dx, dy) > self.config.charge_range:
            return False
        off = abs(wrap_angle(math.atan2(dy, dx) - h.yaw))
        return off <= self._charge_cone

    def _drain(self, vx: float, vy: float, w: float, head: list[float], dt: float) -> None:
        """Battery drain over the tick: a baseline, plus the vehicle's effort (the mean of its
        commanded planar speed and yaw rate over their limits), plus the head's (the mean of
        the joints' speeds, the angles moved since the last tick (`head` against the last
        angles) over dt, over their top speeds)."""
        max_speed, max_yaw_rate, idle, per_drive, per_head = self._drain_rates
        drive = 0.5 * (math.hypot(vx, vy) / max_speed + abs(w) / max_yaw_rate)
        neck, left, right = head
        neck0, left0, right0 = self._head
        k_neck, k_left, k_right = self._head_effort
        moved = (
            abs(neck - neck0) * k_neck + abs(left - left0) * k_left + abs(right - right0) * k_right
        )
        drain = dt * (idle + per_drive * min(drive, 1.0) + per_head * min(moved / dt, 1.0))
        self.battery = max(0.0, self.battery - drain)

    def _sense(
        self, c: int, cmd: HumanCommand, pressed: Sequence[float]
    ) -> tuple[Sensors, list[float]]:
        """The program robot's readings (client `c`), and the network inputs they give."""
        cfg, r, h = self.config, self._robot, self._human
        sonar = self.sonar.read(c, r, h)
        if self._sonar_noise:
            noise = self.rng.normal(0.0, cfg.sonar_noise, len(sonar))
            sonar = np.clip(np.array(sonar) + noise, 0.0, cfg.sonar_range).tolist()
        ears = _SILENT
        if cmd.sound:  # the speaker is at the centre of the participant robot's head
            ears = ear_intensities(
                r.x,
                r.y,
                r.yaw + r.neck,
                h.x,
                h.y,
                self._ear_offset,
                cfg.sound_ref_distance,
                cfg.ear_directivity,
            )
        sensors = new_sensors(*sonar, *pressed, *ears)  # field order: sonar, bumpers, ears
        vehicle = self._applied[3:]  # AGENTS order: the three vehicle agents last
        readings = [r.eye_left, r.eye_right, r.neck, *vehicle, *ears, *pressed, *sonar]
        return sensors, self._normalise(readings)

    def _snapshot(self, cmd: HumanCommand, sensors: Sensors, events: Events) -> Snapshot:
        return new_snapshot(
            self.tick,
            self.tick * self._dt,
            self._human,
            self._robot,
            sensors,
            dict(zip(AGENTS, self._applied, strict=True)),
            cmd,
            events,
        )


_IDLE = HumanCommand()
_QUIET = Events()
_SILENT = (0.0, 0.0)  # ears when no sound is made

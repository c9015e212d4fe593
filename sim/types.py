"""Plain data exchanged between the world and its front ends.

Snapshots are small frozen dataclasses of floats and bools: cheap to keep as telemetry, to draw,
and to compare for determinism. `Snapshot.flat()` gives one flat dict for a telemetry row.
`Snapshot.participant_view()` is the part of it a participant perceives (`ParticipantView`):
what simulated participants and partner models drive by.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field


@dataclass(frozen=True, slots=True)
class HumanCommand:
    """The participant's command for one control tick.

    vx, vy are m/s in the participant robot's own frame (x forward, y left); yaw_rate is rad/s
    (counter-clockwise positive). The world clips them to its configured limits.
    """

    vx: float = 0.0
    vy: float = 0.0
    yaw_rate: float = 0.0
    sound: bool = False
    charge: bool = False


@dataclass(frozen=True, slots=True)
class RobotState:
    """One robot's pose and body state. World frame: x, y in metres, yaw in radians."""

    x: float
    y: float
    yaw: float
    vx: float  # world-frame linear velocity, m/s
    vy: float
    yaw_rate: float  # rad/s
    neck: float  # neck pan joint angle, rad, relative to the body
    eye_left: float  # eye pan angles, rad, relative to the head
    eye_right: float
    battery: float  # 0..1


@dataclass(frozen=True, slots=True)
class Sensors:
    """The program robot's sensor readings (the Motor-Agent network's inputs s_j).

    Sonar is the nearest range in metres within each group's beam, measured from the body
    surface and capped at the sensor's range (so "nothing seen" reads the range). Bumpers are
    0/1. Ears are sound intensity, 0 when nothing is heard and 1 for a sound at the reference
    distance straight along the microphone's axis; louder when nearer, and on the side facing
    the source. (The network reads these normalised: see `sim.sensors.NetworkInputs`.)
    """

    sonar_front: float
    sonar_back: float
    sonar_left: float
    sonar_right: float
    bump_front: float
    bump_back: float
    bump_left: float
    bump_right: float
    ear_left: float
    ear_right: float


@dataclass(frozen=True, slots=True)
class Events:
    """What happened during this control tick."""

    sound: bool = False  # the participant pressed the sound button
    charge: bool = False  # the participant fired the charging gun
    charged: float = 0.0  # battery the program robot gained from the gun this tick
    contact: bool = False  # the two robots touched
    contact_force: float = 0.0  # peak normal force between them, N (drives force feedback)
    # Normal impulse between them over the tick, N s: unlike the peak force of one physics step,
    # it does not depend on the physics rate (impulse / control_dt is the tick's mean force).
    contact_impulse: float = 0.0


@dataclass(frozen=True, slots=True)
class Snapshot:
    """The world after one control tick."""

    tick: int  # control ticks since reset
    t: float  # simulated seconds since reset
    human: RobotState
    robot: RobotState
    sensors: Sensors  # the program robot's sensors
    motor: dict[str, float] = field(default_factory=dict)  # Motor-Agent outputs θ_i by agent
    command: HumanCommand = field(default_factory=HumanCommand)  # the command applied
    events: Events = field(default_factory=Events)

    def flat(self) -> dict[str, float | int | bool]:
        """One flat row: `human_x`, `robot_battery`, `sonar_front`, `motor_neck`, `cmd_vx`..."""
        row: dict[str, float | int | bool] = {"tick": self.tick, "t": self.t}
        for prefix, part in (("human", self.human), ("robot", self.robot)):
            row.update({f"{prefix}_{k}": v for k, v in asdict(part).items()})
        row.update(asdict(self.sensors))
        row.update({f"motor_{k}": v for k, v in self.motor.items()})
        row.update({f"cmd_{k}": v for k, v in asdict(self.command).items()})
        row.update({f"event_{k}": v for k, v in asdict(self.events).items()})
        return row

    def participant_view(self) -> ParticipantView:
        """What the participant perceives of this tick: the snapshot without the program robot's
        sensor readings and Motor-Agent outputs."""
        return ParticipantView(self.tick, self.t, self.human, self.robot, self.command, self.events)


@dataclass(frozen=True, slots=True)
class ParticipantView:
    """What a person in the arena, or at the console's screen, perceives after one control tick.

    - `human`: their own robot (they drive it and see through its camera).
    - `robot`: the program robot as seen: pose, velocity, neck and eye angles (the arena and
      first-person views draw its head and eyes; `console.render.scene`), and its battery,
      which the trial screen's HUD shows as "Robot battery" (`console.render.hud_text`).
    - `command`: the command they applied.
    - `events`: their own sound and charge buttons; contact, with its peak force and impulse,
      felt through the joystick's force feedback; and the battery the gun charged, seen as the
      beam reaching the robot and the HUD's battery rising.

    Never the program robot's sonar, bumper and ear readings or its Motor-Agent outputs: no
    person can see those.
    """

    tick: int  # control ticks since reset
    t: float  # simulated seconds since reset
    human: RobotState
    robot: RobotState
    command: HumanCommand = field(default_factory=HumanCommand)
    events: Events = field(default_factory=Events)

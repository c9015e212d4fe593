"""`WorldConfig`: every physical constant of the world, validated, with a plain-dict form.

Units are SI (m, s, kg, N, rad) unless a field's name says `_deg`. Battery levels are fractions
of a full charge (0..1) and its rates are fractions per second. Defaults follow the paper's
WAMOEBA-3 (656 mm long, 825 mm wide, 1316 mm tall, about 105 kg) in an empty 8 m x 8 m arena.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, fields
from typing import Any

from sim.motor_agent import AGENTS, AgentConstants


def default_agents() -> dict[str, AgentConstants]:
    """λ/δ sets each agent's steady output for σ = 1 (λ/δ) at about its limit, with a time
    constant 1/δ of 0.5 s; γ = c = 1 puts σ's peak at x ≈ 1, one unit input times one unit
    weight."""
    return {
        "eye_left": AgentConstants(lam=1.2, delta=2.0),
        "eye_right": AgentConstants(lam=1.2, delta=2.0),
        "neck": AgentConstants(lam=3.0, delta=2.0),
        "vehicle_x": AgentConstants(lam=1.6, delta=2.0),
        "vehicle_y": AgentConstants(lam=1.6, delta=2.0),
        "vehicle_rotate": AgentConstants(lam=3.0, delta=2.0),
    }


_POSITIVE = (
    "physics_hz", "control_hz", "solver_iterations", "arena_length", "arena_width",
    "wall_height", "wall_thickness", "robot_length", "robot_width", "robot_height",
    "robot_mass", "max_speed", "max_yaw_rate", "drive_force", "drive_torque", "neck_limit_deg",
    "eye_limit_deg", "neck_max_velocity", "eye_max_velocity", "neck_torque", "eye_torque",
    "sonar_range", "sonar_rays", "sound_ref_distance", "charge_rate",
)  # fmt: skip
_NON_NEGATIVE = (
    "start_jitter", "start_jitter_yaw_deg", "sonar_beam_deg", "sonar_noise", "bump_threshold",
    "charge_range", "battery_drain_idle", "battery_drain_drive", "battery_drain_head",
)  # fmt: skip

_NAMED_OPTIONS = {
    "sonar_engine": ("analytic", "pybullet"),
    "contact_sampling": ("step", "tick"),
}


@dataclass(frozen=True)
class WorldConfig:
    """The world's constants. Invalid values raise ValueError naming the field; `from_dict`
    refuses unknown keys by name and `to_dict` gives the plain-dict form (TOML/JSON-able)."""

    # Time: physics steps per control tick = physics_hz / control_hz, a whole number.
    physics_hz: int = 240
    control_hz: int = 20
    solver_iterations: int = 20  # 50 (pybullet's default) changes contacts by < 1 %
    # Arena: inner size of the walled floor, centred on the origin.
    arena_length: float = 8.0  # along world x
    arena_width: float = 8.0  # along world y
    wall_height: float = 1.5
    wall_thickness: float = 0.2
    # Robot body (both robots are the same machine).
    robot_length: float = 0.656
    robot_width: float = 0.825
    robot_height: float = 1.316
    robot_mass: float = 105.0
    # Start poses (x, y, yaw) in the world frame; the robots face each other by default.
    human_start: tuple[float, float, float] = (-1.5, 0.0, 0.0)
    robot_start: tuple[float, float, float] = (1.5, 0.0, math.pi)
    start_jitter: float = 0.0  # m, uniform ± on x and y of each robot per trial (seeded)
    start_jitter_yaw_deg: float = 0.0  # deg, uniform ± on yaw
    # Drive limits (participant commands are clipped to these; the network's vehicle agents too).
    max_speed: float = 0.8  # m/s, planar speed in any direction
    max_yaw_rate: float = 1.5  # rad/s
    drive_force: float = 400.0  # N, force limit of each planar axis
    drive_torque: float = 80.0  # N m, torque limit of the yaw axis
    # Head: pan joints relative to body (neck) and head (eyes), symmetric limits.
    neck_limit_deg: float = 90.0
    eye_limit_deg: float = 35.0
    neck_max_velocity: float = 3.0  # rad/s
    eye_max_velocity: float = 8.0  # rad/s
    neck_torque: float = 60.0  # N m
    eye_torque: float = 2.0  # N m
    # Ultrasonic range sensors: four groups (front/back/left/right) of rays spread over a beam.
    sonar_range: float = 3.0  # m, from the body surface
    sonar_beam_deg: float = 30.0  # full width of each group's beam
    sonar_rays: int = 5  # rays per group
    sonar_noise: float = 0.0  # m, Gaussian sd added to each reading (seeded), 0 = exact
    sonar_engine: str = "analytic"  # "analytic" (closed form) or "pybullet" (rayTestBatch)
    # Bumpers: a side is pressed when the normal force on it exceeds this.
    bump_threshold: float = 1.0  # N
    # When the robots' contact is read: "step" (every physics step: the exact impulse and the
    # peak of an impact) or "tick" (the tick's last step stands for the whole tick: cheaper,
    # impacts shorter than a tick are smoothed or missed).
    contact_sampling: str = "step"
    # Sound: intensity at a microphone is directivity(angle) * min(1, (ref / distance)²).
    sound_ref_distance: float = 1.0  # m
    ear_directivity: float = 0.7  # 0 = omnidirectional, 1 = silent straight behind the ear
    # Charging gun on the participant's robot (aimed with its body).
    charge_range: float = 1.5  # m, centre to centre
    charge_cone_deg: float = 20.0  # half-angle of the aim cone
    charge_rate: float = 0.25  # battery per s while firing on target
    # Program robot's battery.
    battery_start: float = 1.0
    battery_low: float = 0.05  # at or below this the robot's motors stop
    battery_drain_idle: float = 1.0 / 600.0  # per s, always
    battery_drain_drive: float = 1.0 / 90.0  # per s at full vehicle effort
    battery_drain_head: float = 1.0 / 600.0  # per s with the head joints at full speed
    # Motor-Agent constants per agent (λ `lam`, δ `delta`, γ `gamma`, c `c`).
    agents: Mapping[str, AgentConstants] = field(default_factory=default_agents)

    def __post_init__(self) -> None:
        object.__setattr__(self, "human_start", _pose(self.human_start, "human_start"))
        object.__setattr__(self, "robot_start", _pose(self.robot_start, "robot_start"))
        object.__setattr__(self, "agents", _merge_agents(self.agents))
        for f in fields(self):
            if f.name in ("human_start", "robot_start", "agents", *_NAMED_OPTIONS):
                continue
            value = getattr(self, f.name)
            kind = int if f.type in ("int", int) else float
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ValueError(f"{f.name} must be a number, got {value!r}")
            if kind is int and value != int(value):
                raise ValueError(f"{f.name} must be a whole number, got {value!r}")
            if not math.isfinite(value):
                raise ValueError(f"{f.name} must be finite, got {value!r}")
            object.__setattr__(self, f.name, kind(value))
        for name in _POSITIVE:
            if getattr(self, name) <= 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        for name in _NON_NEGATIVE:
            if getattr(self, name) < 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)}")
        for name, choices in _NAMED_OPTIONS.items():
            if getattr(self, name) not in choices:
                raise ValueError(
                    f"{name} must be one of {', '.join(map(repr, choices))}, "
                    f"got {getattr(self, name)!r}"
                )
        if self.physics_hz % self.control_hz:
            raise ValueError(
                f"physics_hz ({self.physics_hz}) must be a whole multiple of control_hz "
                f"({self.control_hz})"
            )
        for name in ("ear_directivity", "battery_start", "battery_low"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name} must be within 0..1, got {getattr(self, name)}")
        if self.sonar_beam_deg >= 90.0:
            raise ValueError(f"sonar_beam_deg must be < 90, got {self.sonar_beam_deg}")
        if self.neck_limit_deg > 180.0 or self.eye_limit_deg > 180.0:
            raise ValueError("neck_limit_deg and eye_limit_deg must be <= 180")
        if not 0.0 < self.charge_cone_deg <= 180.0:
            raise ValueError(f"charge_cone_deg must be within (0, 180], got {self.charge_cone_deg}")
        self._check_start_poses()

    def _check_start_poses(self) -> None:
        """Start poses: inside the arena and clear of each other, whatever the jitter draws."""
        radius = 0.5 * math.hypot(self.robot_length, self.robot_width)
        slack = math.sqrt(2.0) * self.start_jitter + radius * math.radians(
            self.start_jitter_yaw_deg
        )
        for name in ("human_start", "robot_start"):
            x, y, _ = getattr(self, name)
            reach = radius + math.sqrt(2.0) * self.start_jitter
            if abs(x) + reach > self.arena_length / 2 or abs(y) + reach > self.arena_width / 2:
                raise ValueError(
                    f"{name} {getattr(self, name)} puts the robot outside the arena "
                    f"(with start_jitter {self.start_jitter})"
                )
        half = (0.5 * self.robot_length + slack, 0.5 * self.robot_width + slack)
        if _rectangles_overlap(self.human_start, self.robot_start, half):
            raise ValueError(
                f"human_start {self.human_start} and robot_start {self.robot_start} overlap "
                "(with the start jitter)"
            )

    @property
    def substeps(self) -> int:
        """Physics steps per control tick."""
        return self.physics_hz // self.control_hz

    @property
    def control_dt(self) -> float:
        return 1.0 / self.control_hz

    @property
    def physics_dt(self) -> float:
        return 1.0 / self.physics_hz

    def agent_limits(self) -> dict[str, float]:
        eye, neck = math.radians(self.eye_limit_deg), math.radians(self.neck_limit_deg)
        return {
            "eye_left": eye,
            "eye_right": eye,
            "neck": neck,
            "vehicle_x": self.max_speed,
            "vehicle_y": self.max_speed,
            "vehicle_rotate": self.max_yaw_rate,
        }

    def to_dict(self) -> dict[str, Any]:
        """A plain, JSON/TOML-able dict; `from_dict(to_dict())` gives an equal config."""
        out = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "agents"}
        out["human_start"] = list(self.human_start)
        out["robot_start"] = list(self.robot_start)
        out["agents"] = {name: asdict(k) for name, k in self.agents.items()}
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> WorldConfig:
        """Build from a plain dict; missing keys keep their defaults, unknown keys are refused by
        name. `agents` may name only some agents and only some of their constants."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"unknown world config keys: {', '.join(unknown)}")
        return cls(**data)  # __post_init__ merges partial `agents` into the defaults


def _rectangles_overlap(
    a: tuple[float, float, float], b: tuple[float, float, float], half: tuple[float, float]
) -> bool:
    """Whether two rectangles of half extents `half` at poses (x, y, yaw) overlap (separating
    axis test: they are apart if their projections on one of the four edge normals are)."""
    centre = (b[0] - a[0], b[1] - a[1])
    axes = [(math.cos(t), math.sin(t)) for yaw in (a[2], b[2]) for t in (yaw, yaw + math.pi / 2)]
    for ux, uy in axes:
        extent = 0.0
        for yaw in (a[2], b[2]):
            c, s = math.cos(yaw), math.sin(yaw)
            extent += half[0] * abs(c * ux + s * uy) + half[1] * abs(-s * ux + c * uy)
        if abs(centre[0] * ux + centre[1] * uy) > extent:
            return False
    return True


def _pose(value: Any, name: str) -> tuple[float, float, float]:
    try:
        pose = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be (x, y, yaw), got {value!r}") from None
    if len(pose) != 3 or not all(math.isfinite(v) for v in pose):
        raise ValueError(f"{name} must be three finite numbers (x, y, yaw), got {value!r}")
    return pose


def _merge_agents(value: Any) -> dict[str, AgentConstants]:
    """`agents` as given: AgentConstants or mappings of constants, for some or all agents; the
    others keep their defaults."""
    if not isinstance(value, Mapping):
        raise ValueError(f"agents must be a mapping of agent name to constants, got {value!r}")
    unknown = sorted(set(value) - set(AGENTS))
    if unknown:
        raise ValueError(f"unknown agents: {', '.join(unknown)} (known: {', '.join(AGENTS)})")
    merged = default_agents()
    keys = {f.name for f in fields(AgentConstants)}
    for name, overrides in value.items():
        if isinstance(overrides, AgentConstants):
            merged[name] = overrides
            continue
        if not isinstance(overrides, Mapping):
            raise ValueError(f"agents.{name} must be a mapping of constants, got {overrides!r}")
        bad = sorted(set(overrides) - keys)
        if bad:
            raise ValueError(
                f"unknown keys in agents.{name}: {', '.join(bad)} "
                f"(known: {', '.join(sorted(keys))})"
            )
        try:
            merged[name] = AgentConstants(**{**asdict(merged[name]), **overrides})
        except ValueError as exc:
            raise ValueError(f"agents.{name}: {exc}") from None
    return merged

"""The Motor-Agent network of the program robot (paper §3.3, eq. 3-5).

Every actuator is an agent i with one state θ_i:

    θ̇_i = λ_i σ_i(x_i) − δ_i θ_i                                  (3)
    σ_i(x) = exp(−γ_i (x − c_i)²) − exp(−γ_i (x + c_i)²)            (4)
    x_i = Σ_j ω_ji s_j                                              (5)

Eq. 4 is called a "sigmoid" in the paper, but it is a difference of two Gaussians: odd in x,
peaking at about ±c, and returning to 0 as |x| grows (σ(0) = 0 and σ(±∞) = 0), not saturating
at ±1 as a sigmoid would. A large input therefore drives an agent as little as no input. It is
implemented as printed (that is the decision); γ and c set where the response peaks and fades.

The genome is the vector of the 28 connection weights ω, in the order of `CONNECTIONS` (the one
truth for that order; DESIGN.md prints the same table). The six agents and their states:

- `eye_left`, `eye_right`, `neck`: θ is the pan joint angle in rad, kept inside the joint limits.
- `vehicle_x`, `vehicle_y`: θ is the commanded velocity component in the robot's own frame
  (x forward, y left) in m/s; the pair is kept inside the planar speed limit.
- `vehicle_rotate`: θ is the commanded yaw rate in rad/s, kept inside the yaw-rate limit.

Integration: between control ticks the input x_i is held (the controller runs at the control
rate), and over one tick of length dt eq. 3 is then solved exactly rather than by an Euler step:
θ(t+dt) = θ e^{−δ dt} + (λσ/δ)(1 − e^{−δ dt}) (θ += λσ dt when δ = 0). This is the same
equation, stable for any δ dt, and independent of how the physics is sub-stepped.

Inputs s_j are normalised so that weights in the genome's range act on comparable scales:
joint angles and vehicle commands are divided by their limits (−1..1), sonar is proximity
1 − range/max_range (0 = nothing within range, 1 = touching), bumpers are 0/1 and ears are the
heard intensity (0 = silence, 1 = a sound at the reference distance, facing it).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

AGENTS: tuple[str, ...] = (
    "eye_left",
    "eye_right",
    "neck",
    "vehicle_x",
    "vehicle_y",
    "vehicle_rotate",
)

# (agent, input) in genome order: gene k is the weight ω of CONNECTIONS[k].
CONNECTIONS: tuple[tuple[str, str], ...] = (
    ("eye_left", "neck"),
    ("eye_left", "ear_left"),
    ("eye_left", "ear_right"),
    ("eye_left", "bump_front"),
    ("eye_left", "bump_back"),
    ("eye_right", "neck"),
    ("eye_right", "ear_left"),
    ("eye_right", "ear_right"),
    ("eye_right", "bump_front"),
    ("eye_right", "bump_back"),
    ("neck", "eye_left"),
    ("neck", "eye_right"),
    ("neck", "vehicle_x"),
    ("neck", "vehicle_y"),
    ("neck", "vehicle_rotate"),
    ("vehicle_x", "bump_front"),
    ("vehicle_x", "bump_back"),
    ("vehicle_x", "sonar_front"),
    ("vehicle_x", "sonar_back"),
    ("vehicle_y", "bump_left"),
    ("vehicle_y", "bump_right"),
    ("vehicle_y", "sonar_left"),
    ("vehicle_y", "sonar_right"),
    ("vehicle_rotate", "neck"),
    ("vehicle_rotate", "ear_left"),
    ("vehicle_rotate", "ear_right"),
    ("vehicle_rotate", "sonar_left"),
    ("vehicle_rotate", "sonar_right"),
)

# Every input s_j the network reads. An agent's name as an input is that agent's state: the
# measured joint angle of an eye or the neck, the commanded velocity of a vehicle agent.
INPUTS: tuple[str, ...] = (
    *AGENTS,
    "ear_left",
    "ear_right",
    "bump_front",
    "bump_back",
    "bump_left",
    "bump_right",
    "sonar_front",
    "sonar_back",
    "sonar_left",
    "sonar_right",
)

GENOME_LENGTH = len(CONNECTIONS)
assert GENOME_LENGTH == 28

_AGENT_INDEX = np.array([AGENTS.index(a) for a, _ in CONNECTIONS])
_INPUT_INDEX = np.array([INPUTS.index(s) for _, s in CONNECTIONS])
_VX, _VY = AGENTS.index("vehicle_x"), AGENTS.index("vehicle_y")
# The most connections any agent has: `advance` sums every agent's row as this many terms.
_ROW = 5
assert max(np.bincount(_AGENT_INDEX)) == _ROW


def genome_of(weights: Mapping[tuple[str, str], float]) -> np.ndarray:
    """A genome with the named `(agent, input)` connections' weights and the others 0."""
    genome = np.zeros(GENOME_LENGTH)
    for connection, weight in weights.items():
        if connection not in CONNECTIONS:
            raise ValueError(f"{connection!r} is not one of the network's CONNECTIONS")
        genome[CONNECTIONS.index(connection)] = weight
    return genome


@dataclass(frozen=True, slots=True)
class AgentConstants:
    """The constants of one agent: λ (`lam`, gain), δ (`delta`, decay per s), γ (`gamma`,
    sharpness of σ) and c (`c`, offset of σ's two bumps). `lam` because `lambda` is reserved."""

    lam: float
    delta: float
    gamma: float = 1.0
    c: float = 1.0

    def __post_init__(self) -> None:
        for name in ("lam", "delta", "gamma", "c"):
            value = getattr(self, name)
            if not isinstance(value, int | float) or isinstance(value, bool):
                raise ValueError(f"{name} must be a number, got {value!r}")
            if not np.isfinite(value):
                raise ValueError(f"{name} must be finite, got {value!r}")
        if self.delta < 0:
            raise ValueError(f"delta must be >= 0, got {self.delta}")
        if self.gamma <= 0:
            raise ValueError(f"gamma must be > 0, got {self.gamma}")
        if self.c <= 0:
            raise ValueError(f"c must be > 0 (sigma is identically 0 otherwise), got {self.c}")


def sigma(x: np.ndarray, gamma: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Paper eq. 4, elementwise: an odd, bounded 'sigmoid' peaking near x = ±c."""
    bump: np.ndarray = np.exp(-gamma * (x - c) ** 2) - np.exp(-gamma * (x + c) ** 2)
    return bump


class MotorAgentNetwork:
    """The six motor agents with their 28 weighted connections.

    `step(inputs, dt)` takes the normalised inputs (a mapping by name from `INPUTS`, or an array
    in `INPUTS` order), integrates eq. 3 over dt and returns θ in `AGENTS` order, after clipping
    each agent to its limit. Agents whose input is another agent's θ read the state from before
    this step, so all agents update simultaneously.
    """

    # θ as plain floats (what `advance` steps), and as an array once asked for (`theta`).
    _theta: list[float]
    _theta_array: np.ndarray | None

    def __init__(
        self,
        genome: np.ndarray,
        constants: Mapping[str, AgentConstants],
        limits: Mapping[str, float],
    ) -> None:
        genome = np.asarray(genome, dtype=float)
        if genome.shape != (GENOME_LENGTH,):
            raise ValueError(
                f"genome must have {GENOME_LENGTH} weights (one per connection), "
                f"got shape {genome.shape}"
            )
        if not np.all(np.isfinite(genome)):
            raise ValueError("genome must be finite")
        missing = [a for a in AGENTS if a not in constants or a not in limits]
        if missing:
            raise ValueError(f"constants and limits are needed for agents {missing}")
        self.genome = genome.copy()
        self.lam = np.array([constants[a].lam for a in AGENTS], dtype=float)
        self.delta = np.array([constants[a].delta for a in AGENTS], dtype=float)
        self.gamma = np.array([constants[a].gamma for a in AGENTS], dtype=float)
        self.c = np.array([constants[a].c for a in AGENTS], dtype=float)
        self.limits = np.array([limits[a] for a in AGENTS], dtype=float)
        self.theta = np.zeros(len(AGENTS))
        self._x = [0.0] * len(AGENTS)
        self._dt: float | None = None
        # The same network as plain floats for `advance`: on six agents and 28 connections
        # Python float arithmetic is several times faster than numpy's per-call overhead.
        # Each agent's row is padded to `_ROW` terms with weight 0 on input 0: a zero term
        # adds exactly nothing to a finite sum, so the sum is eq. 5's, in genome order, and
        # each agent's is one expression instead of a loop.
        rows: list[list[float]] = [[] for _ in AGENTS]
        for agent, source, weight in zip(
            _AGENT_INDEX.tolist(), _INPUT_INDEX.tolist(), genome.tolist(), strict=True
        ):
            rows[agent] += (source, weight)
        self._limits = self.limits.tolist()
        self._agents: list[tuple[Any, ...]] = [
            (*row, *(0, 0.0) * (_ROW - len(row) // 2), g, c, limit)
            for row, g, c, limit in zip(
                rows, self.gamma.tolist(), self.c.tolist(), self._limits, strict=True
            )
        ]

    @property
    def theta(self) -> np.ndarray:
        """θ in `AGENTS` order. Writing into the array sets the state the next step starts
        from. (`advance` keeps θ as floats; the array is made when asked for.)"""
        if self._theta_array is None:
            self._theta_array = np.array(self._theta)
        return self._theta_array

    @theta.setter
    def theta(self, value: np.ndarray) -> None:
        self._theta_array = np.asarray(value, dtype=float)

    def reset(self, theta: np.ndarray | None = None) -> None:
        self.theta = np.zeros(len(AGENTS)) if theta is None else np.asarray(theta, float).copy()
        self._x = [0.0] * len(AGENTS)

    @property
    def x(self) -> np.ndarray:
        """Each agent's input sum x_i (eq. 5) at the last step."""
        return np.array(self._x)

    def input_vector(self, inputs: Mapping[str, float] | np.ndarray) -> np.ndarray:
        if isinstance(inputs, np.ndarray):
            if inputs.shape != (len(INPUTS),):
                raise ValueError(f"inputs must have {len(INPUTS)} entries in INPUTS order")
            return inputs.astype(float, copy=False)
        unknown = set(inputs) - set(INPUTS)
        if unknown:
            raise ValueError(f"unknown network inputs {sorted(unknown)}")
        return np.array([float(inputs.get(name, 0.0)) for name in INPUTS])

    def step(self, inputs: Mapping[str, float] | np.ndarray, dt: float) -> np.ndarray:
        return np.array(self.advance(self.input_vector(inputs).tolist(), dt))

    def advance(self, inputs: Sequence[float], dt: float) -> list[float]:
        """`step` for inputs already in `INPUTS` order, as plain floats: the world's path.
        Returns θ as a list in `AGENTS` order; `theta` and `x` are updated as in `step`."""
        if dt != self._dt:
            self._propagator(dt)
        exp = math.exp
        x = []
        theta = []
        state = self._theta if self._theta_array is None else self._theta_array.tolist()
        agents = zip(self._agents, state, self._decay, self._gain, strict=True)
        s = inputs
        for (j0, w0, j1, w1, j2, w2, j3, w3, j4, w4, g, c, limit), old, k, b in agents:
            total = 0.0 + w0 * s[j0] + w1 * s[j1] + w2 * s[j2] + w3 * s[j3] + w4 * s[j4]  # eq. 5
            x.append(total)
            lo, hi = total - c, total + c
            drive = exp(-g * (lo * lo)) - exp(-g * (hi * hi))  # eq. 4
            value = old * k + b * drive  # eq. 3 over dt, the drive held
            theta.append(-limit if value < -limit else limit if value > limit else value)
        planar = math.hypot(theta[_VX], theta[_VY])
        if planar > self._limits[_VX]:  # the vehicle pair as a vector: no faster diagonally
            scale = self._limits[_VX] / planar
            theta[_VX] *= scale
            theta[_VY] *= scale
        self._x = x
        self._theta, self._theta_array = theta, None
        return theta[:]

    def _propagator(self, dt: float) -> tuple[list[float], list[float]]:
        """e^{-δ dt} and λ (1 - e^{-δ dt}) / δ (λ dt where δ = 0): the exact solution of eq. 3
        over dt with the drive held is θ e^{-δ dt} + σ λ (1 - e^{-δ dt}) / δ."""
        if dt != self._dt:
            decay = np.exp(-self.delta * dt)
            positive = self.delta > 0
            gain = np.full_like(decay, dt)
            gain[positive] = (1.0 - decay[positive]) / self.delta[positive]
            self._dt, self._decay, self._gain = dt, decay.tolist(), (self.lam * gain).tolist()
        return self._decay, self._gain

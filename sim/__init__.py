"""The robot world: a headless pybullet arena with two WAMOEBA-3-like robots, their sensors,
the Motor-Agent controller, behaviour features and simulated participants.

- `World(config, seed)`: `reset(genome) -> Snapshot`, `step(HumanCommand) -> Snapshot`.
- `WorldConfig`: every physical constant, validated; `from_dict` / `to_dict`.
- `MotorAgentNetwork`, `CONNECTIONS`: paper eq. 3-5 and the 28 connections in genome order;
  `genome_of({(agent, input): weight})` a genome with the named connections set.
- `World` (from `sim.world`), `behaviour_features`, `FEATURE_NAMES` (from `sim.features`) and
  `load_participant`, `SimulatedParticipant` (from `sim.participants`) are imported when first
  used, so reading features or tables never loads pybullet and the world never pays for the
  participants.
"""

from __future__ import annotations

import importlib
from typing import Any

from sim.config import WorldConfig
from sim.motor_agent import (
    AGENTS,
    CONNECTIONS,
    GENOME_LENGTH,
    INPUTS,
    AgentConstants,
    MotorAgentNetwork,
    genome_of,
)
from sim.types import Events, HumanCommand, ParticipantView, RobotState, Sensors, Snapshot

_LAZY = {
    "World": "sim.world",
    "behaviour_features": "sim.features",
    "FEATURE_NAMES": "sim.features",
    "load_participant": "sim.participants",
    "SimulatedParticipant": "sim.participants",
}

__all__ = [
    "AGENTS",
    "CONNECTIONS",
    "FEATURE_NAMES",
    "GENOME_LENGTH",
    "INPUTS",
    "AgentConstants",
    "Events",
    "HumanCommand",
    "MotorAgentNetwork",
    "ParticipantView",
    "RobotState",
    "Sensors",
    "SimulatedParticipant",
    "Snapshot",
    "World",
    "WorldConfig",
    "behaviour_features",
    "genome_of",
    "load_participant",
]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'sim' has no attribute {name!r}")

"""The session's World: one is built and reset for every trial (building one loads the physics
engine), a new one only when the world's configuration changes."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import sim
from console.run.trial_run import World

# (world_config, seed) -> World; `sim.World` unless a test gives a stand-in.
WorldFactory = Callable[[Any, int], World]


def build_sim_world(world_config: Any, seed: int) -> World:
    world: World = sim.World(world_config, seed)
    return world


class WorldKeeper:
    """Keeps the World built by `make_world` for the trials of a session."""

    def __init__(self, make_world: WorldFactory = build_sim_world) -> None:
        self.make_world = make_world
        self._world: World | None = None
        self._config: Any = None

    def world_for(self, world_config: Any, seed: int) -> World:
        if self._world is None or self._config is not world_config:
            self.close()
            self._world = self.make_world(world_config, seed)
            self._config = world_config
        return self._world

    def close(self) -> None:
        if self._world is not None:
            self._world.close()
            self._world = None

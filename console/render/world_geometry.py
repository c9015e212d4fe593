"""The arena's size and the cues' sizes as a `sim.WorldConfig` gives them."""

from __future__ import annotations

from typing import Any

from console.render.scene_model import ArenaGeometry, SceneStyle


def world_geometry(world_config: Any) -> tuple[ArenaGeometry, SceneStyle]:
    """Arena size and cue sizes from a `sim.WorldConfig` (defaults where it is silent)."""
    length = float(getattr(world_config, "arena_length", 8.0))
    width = float(getattr(world_config, "arena_width", 8.0))
    style = SceneStyle(charge_range_m=float(getattr(world_config, "charge_range", 1.5)))
    return ArenaGeometry.centred(length, width), style

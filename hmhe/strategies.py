"""The strategies by condition: make one, or rebuild one from its state."""

from __future__ import annotations

from typing import Any

from hmhe.config import EvolutionConfig
from hmhe.hybrid import HMHE
from hmhe.plain_iec import PlainIEC
from hmhe.strategy import EvolutionStrategy

STRATEGIES: dict[str, type[EvolutionStrategy]] = {"hmhe": HMHE, "iec": PlainIEC}


def make_strategy(
    condition: str, config: EvolutionConfig | None = None, seed: int | None = None
) -> EvolutionStrategy:
    """The strategy of a session's condition: "hmhe" or "iec".

    One config serves both conditions: for "iec" its pool is set to `n_rated` (equal rating
    workload, as in the paper). The strategy's `.config` is the one that actually runs.
    """
    if condition not in STRATEGIES:
        raise ValueError(f"condition: must be one of {', '.join(STRATEGIES)}, got {condition!r}")
    cls = STRATEGIES[condition]
    config = cls.default_config() if config is None else config.for_condition(condition)
    return cls(config, seed=seed)


def strategy_from_state_dict(state: dict[str, Any]) -> EvolutionStrategy:
    """Rebuild whichever strategy `state` holds."""
    condition = state.get("condition") if isinstance(state, dict) else None
    if condition not in STRATEGIES:
        raise ValueError(f"state: unknown condition {condition!r}")
    return STRATEGIES[condition].from_state_dict(state)

"""Plain interactive EC, the paper's control condition: every gene of a pool of 7 is rated."""

from __future__ import annotations

import numpy as np

from hmhe.config import EvolutionConfig
from hmhe.strategy import EvolutionStrategy


class PlainIEC(EvolutionStrategy):
    """Plain interactive EC: every gene of the pool is rated (paper §3, the control condition).

    The pool must equal `n_rated` (default 7, `EvolutionConfig.iec()`); a config with a larger
    pool is refused rather than silently shrunk, so the recorded config is the one that ran.
    `make_strategy("iec", config)` derives the plain-IEC config with `config.for_condition`.
    """

    condition = "iec"

    @classmethod
    def default_config(cls) -> EvolutionConfig:
        return EvolutionConfig.iec()

    def _check_config(self, config: EvolutionConfig) -> None:
        if config.pool_size != config.n_rated:
            raise ValueError(
                f"pool_size: plain IEC rates its whole pool, so it must equal n_rated "
                f"({config.n_rated}), got {config.pool_size}; use config.for_condition('iec')"
            )

    def _select(self) -> tuple[np.ndarray, np.ndarray]:
        n = self.config.pool_size
        return np.arange(n, dtype=np.int64), np.full(n, -1, dtype=np.int64)

    def _estimate(self, rated: np.ndarray, ratings: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        fitness = np.empty(self.config.pool_size)
        fitness[rated] = ratings
        return fitness, np.full(self.config.pool_size, np.nan)

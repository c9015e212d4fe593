"""Choosing the genes to rate by what the estimator expects of them (selection = "ucb").

The paper's SOM picks the 7 most *different* genes; with estimates in behaviour space the
strategy can instead ask about the genes most likely to be good, or least known: the upper
confidence bound mean + kappa * sd of each gene's estimate. Picks are greedy and spread: each
next pick is the best-scoring gene not closer than `spacing` (in standardised feature space) to
one already picked, so the 7 trials are not 7 near-copies of one robot (an evolved pool holds
families of them); when fewer than n genes are that far apart, the rest are the best-scoring
genes left.
"""

from __future__ import annotations

import numpy as np


def nearest_neighbour_spacing(z: np.ndarray) -> float:
    """The median distance from each row to its nearest other row (0 for fewer than 2)."""
    if len(z) < 2:
        return 0.0
    d = np.sqrt(np.maximum(np.einsum("ijk,ijk->ij", z[:, None] - z[None], z[:, None] - z[None]), 0))
    np.fill_diagonal(d, np.inf)
    return float(np.median(d.min(axis=1)))


def upper_confidence_picks(
    z: np.ndarray, mean: np.ndarray, sd: np.ndarray, n: int, kappa: float
) -> np.ndarray:
    """Indices of `n` distinct rows of `z` (standardised features), best mean + kappa*sd first,
    spread by the pool's nearest-neighbour spacing (module doc). Ties keep pool order."""
    z, mean, sd = np.asarray(z, float), np.asarray(mean, float), np.asarray(sd, float)
    if not 1 <= n <= len(z):
        raise ValueError(f"n: must be in 1..{len(z)}, got {n}")
    score = mean + kappa * np.nan_to_num(sd, nan=0.0)
    order = np.argsort(-score, kind="stable")
    spacing = nearest_neighbour_spacing(z)
    picks: list[int] = []
    for i in order:
        if len(picks) == n:
            break
        if not picks or np.min(np.linalg.norm(z[picks] - z[i], axis=1)) >= spacing:
            picks.append(int(i))
    for i in order:  # too few far enough apart: the best of the rest
        if len(picks) == n:
            break
        if int(i) not in picks:
            picks.append(int(i))
    return np.asarray(picks, dtype=np.int64)

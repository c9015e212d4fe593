"""Estimating unrated genes from behaviour features (placeholder: weighted kNN)."""

from __future__ import annotations

import numpy as np

from hmhe.config import BEHAVIOUR_ESTIMATORS

__all__ = ["BEHAVIOUR_ESTIMATORS", "drift_weights", "estimate_in_behaviour", "standardise"]


def drift_weights(ages: np.ndarray, half_life: float | None) -> np.ndarray:
    ages = np.asarray(ages, dtype=float)
    if half_life is None:
        return np.ones_like(ages)
    return np.asarray(0.5 ** (ages / half_life))


def standardise(reference: np.ndarray, *arrays: np.ndarray) -> list[np.ndarray]:
    reference = np.asarray(reference, dtype=float)
    mean, sd = reference.mean(axis=0), reference.std(axis=0)
    scale = np.where(sd > 0, sd, 1.0)
    return [
        np.where(sd > 0, (np.asarray(a, dtype=float) - mean) / scale, 0.0)
        for a in (reference, *arrays)
    ]


def estimate_in_behaviour(
    query: np.ndarray,
    features: np.ndarray,
    ratings: np.ndarray,
    weights: np.ndarray,
    method: str = "gp",
    *,
    k: int = 3,
) -> tuple[np.ndarray, np.ndarray]:
    both = np.concatenate([features, query])
    _, f, q = standardise(both, features, query)
    d = np.sqrt(((q[:, None, :] - f[None, :, :]) ** 2).sum(-1))
    k = min(k, len(f))
    near = np.argsort(d, axis=1, kind="stable")[:, :k]
    w = weights[near] / (d[np.arange(len(q))[:, None], near] + 1e-9)
    mean = (w * ratings[near]).sum(1) / w.sum(1)
    sd = np.sqrt((w * (ratings[near] - mean[:, None]) ** 2).sum(1) / w.sum(1))
    return np.clip(mean, 0.0, 1.0), sd

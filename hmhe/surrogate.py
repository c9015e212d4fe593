"""A Gaussian-process (kriging) surrogate of the ratings, with its uncertainty.

Not in the paper: an option beside its eq. 1-2 (`estimator = "gp"`). Why it is here: with 7
rated genes in 28-D the raw distances from an unrated gene to the rated ones are nearly equal
(the eq. 2 weights of a random pool lie within 0.81-0.90), so eq. 1 returns about the mean
rating for every unrated gene. A kernel whose length scale is learned from the ratings gives a
gene close to a rated one (an elite copy, a child sharing half its loci) that gene's rating and
a stranger the mean, and says how far to trust each estimate (the posterior SD).

Model (simple kriging on the rating scale):

    y = m + f(r) + e,   f ~ GP(0, s² k),   k(r, r') = exp(-|r - r'|² / 2ℓ²),   e ~ N(0, s² λ)

with m the mean rating. For rated genes R (n, D), ratings y, C = K(R, R) + λI and an unrated
gene r with correlations k_r = k(r, R):

    μ(r) = m + k_rᵀ C⁻¹ (y - m),      σ²(r) = s² (1 - k_rᵀ C⁻¹ k_r)

ℓ (`length_scale`) and λ (`noise`) are given, or when None fitted by maximising the
concentrated log marginal likelihood  -n/2 log(ŝ²) - 1/2 log|C|,  ŝ² = (y-m)ᵀ C⁻¹ (y-m) / n,
over a fixed grid (ℓ as multiples of the median distance between rated genes, λ from 0.01 to
3): deterministic, no optimiser state to resume. s² is ŝ² at the chosen (ℓ, λ), floored at
`MIN_VARIANCE` so that constant ratings still leave some uncertainty.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import cho_factor, cho_solve
from scipy.spatial.distance import cdist, pdist

#: Floor of the signal variance s² (an SD of 0.05 on the 0..1 rating scale).
MIN_VARIANCE = 0.05**2
#: Length scales tried, as multiples of the median distance between the rated genes.
LENGTH_GRID = (0.1, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5, 2.5)
#: Noise-to-signal variance ratios λ tried.
NOISE_GRID = (0.01, 0.1, 0.3, 1.0, 3.0)
#: λ used when too few ratings (n < 3) to fit it.
DEFAULT_NOISE = 0.3


@dataclass(frozen=True)
class Kriging:
    """A fitted surrogate: `predict(genes) -> (mean, sd)`."""

    rated_genes: np.ndarray
    ratings: np.ndarray
    length_scale: float
    noise: float
    mean: float
    variance: float
    weights: np.ndarray  # C⁻¹ (y - m)
    factor: tuple[np.ndarray, bool]  # Cholesky factor of C

    def predict(self, genes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Posterior mean (M,) and SD (M,) of the rating of `genes` (M, D)."""
        genes = np.atleast_2d(np.asarray(genes, dtype=float))
        k = _correlation(cdist(genes, self.rated_genes), self.length_scale)
        mu = self.mean + k @ self.weights
        explained = np.einsum("ij,ji->i", k, cho_solve(self.factor, k.T))
        sd = np.sqrt(self.variance * np.clip(1.0 - explained, 0.0, None))
        return mu, sd


def _correlation(d: np.ndarray, length_scale: float) -> np.ndarray:
    kernel: np.ndarray = np.exp(-(d * d) / (2.0 * length_scale * length_scale))
    return kernel


def _fit_at(
    dist: np.ndarray, y: np.ndarray, m: float, length_scale: float, noise: float
) -> tuple[float, tuple[np.ndarray, bool], np.ndarray, float]:
    """(concentrated log likelihood, Cholesky factor, C⁻¹(y-m), ŝ²) at one (ℓ, λ)."""
    n = y.size
    c = _correlation(dist, length_scale) + noise * np.eye(n)
    factor = cho_factor(c, lower=True)
    weights = cho_solve(factor, y - m)
    s2 = float((y - m) @ weights) / n
    logdet = 2.0 * float(np.log(np.diag(factor[0])).sum())
    loglik = -0.5 * n * np.log(max(s2, 1e-300)) - 0.5 * logdet
    return loglik, factor, weights, s2


def fit_kriging(
    rated_genes: np.ndarray,
    ratings: np.ndarray,
    *,
    length_scale: float | None = None,
    noise: float | None = None,
) -> Kriging:
    """Fit the surrogate to `rated_genes` (n, D) and `ratings` (n,); see the module doc."""
    rated_genes = np.atleast_2d(np.asarray(rated_genes, dtype=float))
    y = np.asarray(ratings, dtype=float).ravel()
    n = y.size
    m = float(y.mean())
    dist = cdist(rated_genes, rated_genes)
    between = pdist(rated_genes)
    positive = between[between > 0]
    median = float(np.median(positive)) if positive.size else 1.0
    lengths = [length_scale] if length_scale is not None else [f * median for f in LENGTH_GRID]
    if noise is not None:
        noises: list[float] = [noise]
    elif n < 3 or np.ptp(y) == 0:
        noises = [DEFAULT_NOISE]  # nothing to learn the noise from
    else:
        noises = list(NOISE_GRID)
    if length_scale is None and (n < 3 or np.ptp(y) == 0):
        lengths = [median]
    best = None
    for ell in lengths:
        for lam in noises:
            fit = _fit_at(dist, y, m, ell, lam)
            if best is None or fit[0] > best[0][0]:
                best = (fit, ell, lam)
    assert best is not None
    (_, factor, weights, s2), ell, lam = best
    return Kriging(
        rated_genes=rated_genes,
        ratings=y,
        length_scale=float(ell),
        noise=float(lam),
        mean=m,
        variance=max(s2, MIN_VARIANCE),
        weights=weights,
        factor=factor,
    )

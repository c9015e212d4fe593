"""Estimating the fitness of unrated genes from the rated ones (paper §2.2, eq. 1-2).

Notation: gene i (unrated) and rated genes k = 1..n with ratings E_k; d_ik = ‖r_i - r_k‖
(Euclidean, in gene space). Every method is a weighted mean of the ratings except
"paper-literal", so every other method keeps estimates on the 0..1 rating scale.

Rated genes are taken as given, one row per rating: a gene rated twice (duplicate rows, e.g. an
elite rated again in a later generation when the archive is used) counts twice, so its ratings
are averaged in with double weight rather than collapsed.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.distance import cdist, pdist

from hmhe.config import ESTIMATORS
from hmhe.surrogate import fit_kriging


def estimate_fitness(
    genes: np.ndarray,
    rated_genes: np.ndarray,
    ratings: np.ndarray,
    method: str = "paper",
    *,
    power: float = 2.0,
    k: int = 3,
    bandwidth: float | None = None,
    length_scale: float | None = None,
    noise: float | None = None,
) -> np.ndarray:
    """Estimated fitness (M,) of `genes` (M, D) from `rated_genes` (n, D) with `ratings` (n,).

    Methods:

    "paper" — eq. 1-2 with the weights normalised to sum to one (DESIGN.md):
        α_ik = 1 - d_ik / Σ_l d_il,   E_i = Σ_k α_ik E_k / Σ_k α_ik.
        Σ_k α_ik = n - 1, so this is Σ_k α_ik E_k / (n - 1). Zero distances are used as the
        formula has them: a gene identical to rated gene k gives k the largest weight, α = 1,
        not all of the weight (for n ≥ 3 its estimate is a blend, not E_k). Where the formula is
        0/0 it takes its limit: n = 1 gives E_1; a gene identical to every rated gene
        (Σ_l d_il = 0) gets the mean rating.
    "paper-literal" — eq. 1-2 as printed: E_i = Σ_k α_ik E_k. This sums to (n - 1)·mean for
        constant ratings and leaves the 0..1 scale; n = 1 gives 0. Σ_l d_il = 0 is read as equal
        distances, α_ik = 1 - 1/n.
    "idw" — Shepard's inverse-distance weighting: w_ik = d_ik^-p (p = `power`),
        E_i = Σ_k w_ik E_k / Σ_k w_ik; a gene at distance 0 from rated genes gets the mean of
        their ratings (the limit).
    "knn" — mean rating of the k nearest rated genes (k = `k`, capped at n; distance ties go
        to the earlier rated gene).
    "gaussian" — Nadaraya-Watson kernel regression: w_ik = exp(-d_ik² / 2h²),
        E_i = Σ_k w_ik E_k / Σ_k w_ik, with h = `bandwidth` or, when None, the median distance
        between the rated genes (1.0 if that is 0). Computed with the smallest d_ik² subtracted
        first, so far-away genes do not underflow to 0/0.
    "gp" — the posterior mean of a Gaussian-process (kriging) surrogate, `hmhe.surrogate`,
        with length scale `length_scale` and noise ratio `noise`, each fitted to the ratings by
        marginal likelihood when None. Its SD is `hmhe.surrogate.fit_kriging(...).predict`'s.

    Eq. 2 as printed: α_ik = 1 - ‖r_i^manual - r_k‖ / Σ_l ‖r_l^manual - r_k‖. Its subscripts
    are swapped relative to eq. 1, E_i^auto = Σ_k α_ik E_k^manual, where k runs over the rated
    ("manual") genes and i is the unrated one; printed, eq. 2 marks i and l as the rated genes
    and normalises over them with k fixed. Read consistently with eq. 1 (k rated, i unrated,
    the normaliser over the rated genes l), the weight is α_ik = 1 - d_ik / Σ_l d_il, which is
    what is computed here: the decision sits in this function and nowhere else.
    """
    # Long because its docstring states every method's formula; the code is a short dispatch.
    genes, rated_genes, ratings = _checked(genes, rated_genes, ratings)
    d = cdist(genes, rated_genes)
    if method == "paper" or method == "paper-literal":
        return _paper(d, ratings, literal=method == "paper-literal")
    if method == "idw":
        return _idw(d, ratings, power)
    if method == "knn":
        return _knn(d, ratings, k)
    if method == "gaussian":
        return _gaussian(d, rated_genes, ratings, bandwidth)
    if method == "gp":
        kriging = fit_kriging(rated_genes, ratings, length_scale=length_scale, noise=noise)
        estimates: np.ndarray = kriging.predict(genes)[0]
        return estimates
    raise ValueError(f"estimator: must be one of {', '.join(ESTIMATORS)}, got {method!r}")


def _checked(
    genes: np.ndarray, rated_genes: np.ndarray, ratings: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The three inputs as float arrays (M, D), (n, D), (n,); ValueError when they disagree."""
    genes = np.atleast_2d(np.asarray(genes, dtype=float))
    rated_genes = np.atleast_2d(np.asarray(rated_genes, dtype=float))
    ratings = np.asarray(ratings, dtype=float).ravel()
    if rated_genes.shape[0] != ratings.shape[0] or ratings.size == 0:
        raise ValueError(
            f"ratings: need one per rated gene and at least one, got {ratings.size} ratings for "
            f"{rated_genes.shape[0]} rated genes"
        )
    if genes.shape[1] != rated_genes.shape[1]:
        raise ValueError(
            f"genes: length {genes.shape[1]} differs from the rated genes' {rated_genes.shape[1]}"
        )
    if not np.all(np.isfinite(ratings)):
        raise ValueError("ratings: must be finite")
    return genes, rated_genes, ratings


def _paper(d: np.ndarray, ratings: np.ndarray, literal: bool) -> np.ndarray:
    """Eq. 1-2, normalised or (`literal`) as printed; see `estimate_fitness`."""
    n = ratings.size
    total = d.sum(axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        alpha = np.where(total > 0, 1.0 - d / total, 1.0 - 1.0 / n)
    if literal:
        summed: np.ndarray = alpha @ ratings
        return summed
    if n == 1:
        return np.full(d.shape[0], ratings[0])
    weighted: np.ndarray = (alpha @ ratings) / alpha.sum(axis=1)
    return weighted


def _idw(d: np.ndarray, ratings: np.ndarray, power: float) -> np.ndarray:
    exact = d == 0
    with np.errstate(divide="ignore"):
        w = np.where(exact.any(axis=1, keepdims=True), exact.astype(float), d**-power)
    estimates: np.ndarray = (w @ ratings) / w.sum(axis=1)
    return estimates


def _knn(d: np.ndarray, ratings: np.ndarray, k: int) -> np.ndarray:
    kk = min(int(k), ratings.size)
    nearest = np.argsort(d, axis=1, kind="stable")[:, :kk]
    estimates: np.ndarray = ratings[nearest].mean(axis=1)
    return estimates


def _gaussian(
    d: np.ndarray, rated_genes: np.ndarray, ratings: np.ndarray, bandwidth: float | None
) -> np.ndarray:
    if bandwidth is None:
        between = pdist(rated_genes)
        med = float(np.median(between)) if between.size else 0.0
        bandwidth = med if med > 0 else 1.0
    d2 = d * d
    w = np.exp(-(d2 - d2.min(axis=1, keepdims=True)) / (2.0 * bandwidth * bandwidth))
    estimates: np.ndarray = (w @ ratings) / w.sum(axis=1)
    return estimates


def rescale_to_ratings(estimates: np.ndarray, ratings: np.ndarray) -> np.ndarray:
    """Estimates moved and stretched to the ratings' mean and SD (ddof 0), clipped to [0, 1].

    Ranks are kept. Unchanged when fewer than two estimates or they are all equal (nothing to
    stretch) and when the ratings are all equal (every gene gets the mean rating then).
    """
    estimates = np.asarray(estimates, dtype=float)
    ratings = np.asarray(ratings, dtype=float)
    spread = estimates.std()
    if estimates.size < 2 or spread == 0:
        return estimates.copy()
    z = (estimates - estimates.mean()) / spread
    rescaled: np.ndarray = np.clip(ratings.mean() + z * ratings.std(), 0.0, 1.0)
    return rescaled

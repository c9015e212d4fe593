"""Estimating unrated genes from their behaviour features (HMHE in behaviour space).

Not in the paper: its eq. 1-2 estimate from distances in the 28-D genome space, where an unrated
gene is about as far from every rated gene, so every estimate is about the mean rating. Here
every gene of the pool has been run headless against a partner driver, and an unrated gene is
estimated from the rated genes' behaviour features (`sim.features.FEATURE_NAMES` without the
constant `duration_s`; the caller picks the columns) and ratings, over the whole archive of the
session's ratings, the older ones discounted (criteria drift: `drift_weights`).

Notation: query rows q (m, F), rated rows x_i (n, F) with ratings y_i in [0, 1] and weights
w_i in (0, 1]. Every method first z-scores the columns over the rated and query rows together
(`standardise`), so the archive and the pool share one scale, then scales column f by its
relevance s_f (below), then

- "ridge" (the default): Bayesian ridge regression, a Gaussian process with the linear kernel
  k(x, x') = 1 + x·x'/ℓ², in primal form: with φ(x) = (1, x/ℓ), m = Σ w_i y_i / Σ w_i and
  r = y - m, the model r_i = φ(x_i)·θ + e_i, θ ~ N(0, s² I), e_i ~ N(0, s² λ / w_i) gives
  A = I + Φᵀ W Φ / λ, θ̂ = A⁻¹ Φᵀ W r / λ, mean(q) = m + φ(q)·θ̂, sd(q) = s (φ(q)ᵀ A⁻¹ φ(q))^½.
- "kernel": Nadaraya-Watson, mean(q) = Σ_i a_i y_i / Σ_i a_i with a_i = w_i exp(-|q - x_i|² / 2h²),
  sd(q) the a-weighted SD of the y_i.
- "gp": a Gaussian process (kriging) with k(x, x') = exp(-|x - x'|² / 2ℓ²) and per-point noise
  s² λ / w_i: C = K + λ W⁻¹, mean(q) = m + k_qᵀ C⁻¹ r, sd(q) = s (1 - k_qᵀ C⁻¹ k_q)^½.
- "knn": the w-weighted mean of the ratings of the k nearest rated rows (distance ties go to the
  earlier row), sd the w-weighted SD of those k ratings.

A discounted rating counts less: through its noise variance λ / w_i (ridge, gp) or its weight in
the averages (kernel, knn). Means are clipped to [0, 1].

Hyperparameters, fitted from the data on fixed grids (deterministic, vectorised over the grid):
ℓ (ridge, gp) and λ by the concentrated log marginal likelihood -n/2 log ŝ² - 1/2 log|C|
(C = ΦΦᵀ + λW⁻¹ for ridge, by the determinant lemma and Woodbury in (F+1)²; s² = ŝ² = rᵀC⁻¹r / n,
floored at `MIN_VARIANCE`); h (kernel) by the weighted leave-one-out squared error. ℓ and h are
multiples (`LENGTH_GRID`, `BANDWIDTH_GRID`) of a unit of the data (ridge: the RMS norm of the
rows; gp, kernel: the median distance between rows), λ is in `NOISE_GRID` (0.03 to 3 times the
signal variance). gp and kernel fit on the `FIT_POINTS` heaviest rated rows (ties: earlier rows
first) so that a long archive stays fast; the estimate itself uses every row. With fewer than 3
ratings, or all equal, nothing is fitted: ℓ = h = the unit, λ = `DEFAULT_NOISE`, and s² is at
least `SMALL_SAMPLE_VARIANCE` (the variance of a uniform rating) when n < 3.

Relevance: s_f² = ρ_f² + `RELEVANCE_SHRINK` / (n_eff - 1), with ρ_f the w-weighted Spearman
correlation of column f with the ratings (ranks with ties shared) and n_eff = (Σw)² / Σw² (Kish).
The shrinkage is `RELEVANCE_SHRINK` times 1/(n_eff - 1), the variance of ρ under no association,
so with few ratings all columns keep nearly equal scale and with many the ones that track the
ratings dominate the distances. Off with `relevance=False`; with fewer than 3 ratings, or all
equal, every s_f = 1.

Chosen by `examples/findings/behaviour_estimators.py` on the tuning participants approacher,
chaser and keeper only (the others are held out). True liking: their `score` of their own 40 s
trials of the gene (mean of two); ratings of the rated genes: that + N(0, 0.1); features: one
20 s background trial with the default partner. 9 pools of 35 (5 random, 4 evolved-like), 7
rated and 28 estimated, 20 splits each; Spearman ρ of the 28 estimates against the true liking,
mean over splits and participants, random / evolved-like pools:

    setting                       ridge        kernel       gp           knn          paper (genome)
    7 ratings                     +0.32/+0.36  +0.31/+0.35  +0.26/+0.34  +0.28/+0.31  +0.08/+0.44
    21 ratings (3 generations)    +0.46/+0.48  +0.46/+0.45  +0.40/+0.41  +0.39/+0.37  +0.15/+0.45
    21, drifting criteria:
      unweighted (MAE 0.182)      +0.37/+0.34  +0.36/+0.33  +0.28/+0.31  +0.29/+0.30  +0.11/+0.41
      half-life 1 (MAE 0.167)     +0.38/+0.37  +0.38/+0.36  +0.27/+0.34  +0.29/+0.32  (no weights)

(MAE: ridge's mean absolute error; the paper's eq. 1-2 take no weights.) "ridge" is the best or
level-best in every setting and the cheapest to fit: the default.
Relevance is neutral on these participants (ridge with / without: +0.32/+0.36 and +0.32/+0.37
with 7 ratings; their liking reads many correlated columns) and helps where the liking is a
clean function of the columns (truth = the score of the background trial itself: ridge
+0.71/+0.63 vs +0.70/+0.63, kernel +0.69/+0.62 vs +0.68/+0.59, gp +0.68/+0.57 vs +0.65/+0.55),
so it is on by default. Found worse and dropped (same data, other splits): relevance without the
shrinkage (s_f = |ρ_f|; ridge +0.31/+0.32 with 7 ratings), and ARD length scales fitted by
marginal likelihood (two coordinate passes over a grid per column; gp +0.25/+0.26 with 7
ratings, +0.33/+0.34 with 21). What limits all of them: the score of a gene's background trial
ranks its true liking at only +0.48 to +0.64 (the partner does not drive like the
participant); and in evolved-like pools (families of near-copies) the genome distance alone
ranks it at +0.44, better than behaviour. None of this is evidence about people.
"""

from __future__ import annotations

import numpy as np

#: The methods, the default first (declared with the config, which validates the option).
from hmhe.config import BEHAVIOUR_ESTIMATORS

#: ℓ (ridge, gp) as multiples of the data's unit (see the module doc).
LENGTH_GRID = (0.25, 0.5, 1.0, 2.0, 4.0)
#: λ, the noise variance of a weight-1 rating over the signal variance.
NOISE_GRID = (0.03, 0.1, 0.3, 1.0, 3.0)
#: h (kernel) as multiples of the median distance between rows.
BANDWIDTH_GRID = (0.1, 0.2, 0.35, 0.5, 0.75, 1.0, 1.5)
#: λ when too few ratings to fit it.
DEFAULT_NOISE = 0.3
#: gp and kernel fit their hyperparameters on at most this many rated rows (the heaviest).
FIT_POINTS = 60
#: Floor of the signal variance s² (an SD of 0.05 on the rating scale).
MIN_VARIANCE = 0.05**2
#: s² at least this with fewer than 3 ratings: the variance of a uniform rating on [0, 1].
SMALL_SAMPLE_VARIANCE = 1.0 / 12.0
#: c in s_f² = ρ_f² + c / (n_eff - 1).
RELEVANCE_SHRINK = 2.0
# A column whose SD is below this (relative to 1 + |mean|) is constant.
_CONSTANT = 1e-9


def drift_weights(ages: np.ndarray, half_life: float | None) -> np.ndarray:
    """Weight of a rating `ages` generations old (0 = this generation): 0.5 ** (age / half_life);
    all 1 when None."""
    a = np.asarray(ages, dtype=float)
    if not np.all(np.isfinite(a)) or np.any(a < 0):
        raise ValueError("ages must be finite and >= 0")
    if half_life is None:
        return np.ones_like(a)
    if isinstance(half_life, bool) or not (np.isfinite(half_life) and half_life > 0):
        raise ValueError(
            f"half_life must be a positive number of generations or None, got {half_life!r}"
        )
    weights: np.ndarray = 0.5 ** (a / float(half_life))
    return weights


def standardise(reference: np.ndarray, *arrays: np.ndarray) -> list[np.ndarray]:
    """z-score every array by the reference rows' per-feature mean and SD; a constant feature
    maps to 0 everywhere.

    `reference` is (r, F) with r >= 1, each array (·, F); returns the arrays, z-scored, in order
    (pass the reference among them to have it too). SD with ddof = 0.
    """
    ref = np.asarray(reference, dtype=float)
    if ref.ndim != 2 or ref.shape[0] < 1:
        raise ValueError(f"reference must be a 2-D array of at least one row, got {ref.shape}")
    mean = ref.mean(axis=0)
    sd = ref.std(axis=0)
    constant = sd <= _CONSTANT * (1.0 + np.abs(mean))
    scale = np.where(constant, 0.0, 1.0 / np.where(constant, 1.0, sd))
    out = []
    for a in arrays:
        arr = np.asarray(a, dtype=float)
        if arr.ndim != 2 or arr.shape[1] != ref.shape[1]:
            raise ValueError(f"arrays must be 2-D with {ref.shape[1]} columns, got {arr.shape}")
        out.append((arr - mean) * scale)
    return out


def estimate_in_behaviour(
    query: np.ndarray,
    features: np.ndarray,
    ratings: np.ndarray,
    weights: np.ndarray,
    method: str = "ridge",
    *,
    k: int = 3,
    relevance: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """(mean (m,), sd (m,)): the estimate of each query gene and its uncertainty (the posterior
    SD for gp/ridge; a weighted spread of the neighbours' ratings for knn/kernel). Means are
    clipped to [0, 1]. Deterministic (no randomness).

    `query` (m, F): features of the genes to estimate; `features` (n, F), n >= 1: features of
    the rated genes (the archive, this generation included); `ratings` (n,) in [0, 1];
    `weights` (n,) in (0, 1] from `drift_weights`; `k`: neighbours for "knn"; `relevance`:
    scale the columns by their relevance (module doc). ValueError names the bad argument.
    """
    query, features, y, w = _checked(query, features, ratings, weights, method, k)
    zr, zq = standardise(np.vstack([features, query]), features, query)
    if relevance:
        s = _relevance(zr, y, w)
        zr, zq = zr * s, zq * s
    if method == "ridge":
        mean, sd = _ridge(zr, zq, y, w)
    elif method == "gp":
        mean, sd = _gp(zr, zq, y, w)
    elif method == "kernel":
        mean, sd = _kernel(zr, zq, y, w)
    else:
        mean, sd = _knn(zr, zq, y, w, k)
    return np.clip(mean, 0.0, 1.0), sd


def _checked(
    query: np.ndarray,
    features: np.ndarray,
    ratings: np.ndarray,
    weights: np.ndarray,
    method: str,
    k: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The inputs as float arrays; ValueError starting with the bad argument's name."""
    q = np.asarray(query, dtype=float)
    x = np.asarray(features, dtype=float)
    y = np.asarray(ratings, dtype=float)
    w = np.asarray(weights, dtype=float)
    if x.ndim != 2 or x.shape[0] < 1 or x.shape[1] < 1:
        raise ValueError(f"features must be a 2-D array (n, F) with n >= 1, got shape {x.shape}")
    if q.ndim != 2 or q.shape[1] != x.shape[1]:
        raise ValueError(f"query must be a 2-D array (m, {x.shape[1]}), got shape {q.shape}")
    for name, arr in (("features", x), ("query", q)):
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name} must be finite")
    n = x.shape[0]
    if y.shape != (n,) or not np.all((y >= 0) & (y <= 1)):
        raise ValueError(f"ratings must be {n} values in [0, 1], got shape {y.shape}")
    if w.shape != (n,) or not np.all((w > 0) & (w <= 1)):
        raise ValueError(f"weights must be {n} values in (0, 1], got shape {w.shape}")
    if method not in BEHAVIOUR_ESTIMATORS:
        raise ValueError(f"method must be one of {', '.join(BEHAVIOUR_ESTIMATORS)}, got {method!r}")
    if isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 1:
        raise ValueError(f"k must be an integer >= 1, got {k!r}")
    return q, x, y, w


def _learnable(y: np.ndarray) -> bool:
    """Enough ratings, and not all equal, to fit anything to."""
    return y.size >= 3 and float(np.ptp(y)) > 0


def _ranks(x: np.ndarray) -> np.ndarray:
    """Ranks (0-based, ties sharing their mean rank) of each column of x (n, F)."""
    below = (x[None, :, :] < x[:, None, :]).sum(axis=1)
    equal = (x[None, :, :] == x[:, None, :]).sum(axis=1)
    ranks: np.ndarray = below + 0.5 * (equal - 1)
    return ranks


def _relevance(z: np.ndarray, y: np.ndarray, w: np.ndarray) -> np.ndarray:
    """s_f = (ρ_f² + c / (n_eff - 1))^½, ρ_f the w-weighted Spearman ρ of column f with y."""
    if not _learnable(y):
        return np.ones(z.shape[1])
    p = w / w.sum()
    rx = _ranks(z)
    ry = _ranks(y[:, None])[:, 0]
    dx = rx - p @ rx
    dy = ry - p @ ry
    cov = p @ (dx * dy[:, None])
    var = (p @ (dx * dx)) * float(p @ (dy * dy))
    rho = np.divide(cov, np.sqrt(var), out=np.zeros_like(cov), where=var > 0)
    n_eff = float(w.sum() ** 2 / (w @ w))
    scale: np.ndarray = np.sqrt(rho * rho + RELEVANCE_SHRINK / max(n_eff - 1.0, 1.0))
    return scale


def _sq_dist(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Squared Euclidean distances (len(a), len(b))."""
    d2 = (a * a).sum(axis=1)[:, None] + (b * b).sum(axis=1)[None, :] - 2.0 * (a @ b.T)
    out: np.ndarray = np.maximum(d2, 0.0)
    return out


def _median_distance(z: np.ndarray) -> float:
    """Median distance between distinct rows of z; 1 when there is none or it is 0."""
    upper = np.triu_indices(len(z), 1)
    if upper[0].size == 0:
        return 1.0
    median = float(np.sqrt(np.median(_sq_dist(z, z)[upper])))
    return median if median > 0 else 1.0


def _fit_rows(w: np.ndarray) -> np.ndarray:
    """Indices of the `FIT_POINTS` heaviest rows (ties: earlier first), in row order."""
    return np.sort(np.argsort(-w, kind="stable")[:FIT_POINTS])


def _grid(unit: float) -> tuple[np.ndarray, np.ndarray]:
    """Every (ℓ, λ) of the grids, as two flat arrays."""
    ell, lam = np.meshgrid(np.array(LENGTH_GRID) * unit, np.array(NOISE_GRID), indexing="ij")
    return ell.ravel(), lam.ravel()


def _signal_variance(s2: float, n: int) -> float:
    return max(s2, MIN_VARIANCE, SMALL_SAMPLE_VARIANCE if n < 3 else 0.0)


def _ridge(
    zr: np.ndarray, zq: np.ndarray, y: np.ndarray, w: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Bayesian ridge in primal form, (ℓ, λ) by marginal likelihood over the grid."""
    n = y.size
    m = float(w @ y / w.sum())
    r = y - m
    unit = float(np.sqrt(np.mean((np.vstack([zr, zq]) ** 2).sum(axis=1)))) or 1.0
    if _learnable(y):
        ell, lam = _grid(unit)
    else:
        ell, lam = np.array([unit]), np.array([DEFAULT_NOISE])
    phi = np.hstack([np.ones((n, 1)), zr])
    # φ scaled by D = diag(1, 1/ℓ, ...): ΦᵀWΦ -> D ΦᵀWΦ D, ΦᵀWr -> D ΦᵀWr, for every ℓ at once.
    d = np.ones((ell.size, phi.shape[1]))
    d[:, 1:] /= ell[:, None]
    gram = np.einsum("gi,ij,gj->gij", d, phi.T @ (w[:, None] * phi), d)
    b = d * (phi.T @ (w * r))[None, :]
    a = np.eye(phi.shape[1])[None] + gram / lam[:, None, None]
    low = np.linalg.cholesky(a)
    u = np.linalg.solve(low, b[..., None])[..., 0]  # L⁻¹ b
    quad = (float(r @ (w * r)) - (u * u).sum(axis=1) / lam) / lam
    logdet = 2.0 * np.log(np.diagonal(low, axis1=1, axis2=2)).sum(axis=1)
    logdet += n * np.log(lam) - float(np.log(w).sum())
    s2 = np.maximum(quad / n, 1e-300)
    best = int(np.argmax(-0.5 * n * np.log(s2) - 0.5 * logdet))
    theta = np.linalg.solve(a[best], b[best]) / lam[best]
    phi_q = np.hstack([np.ones((zq.shape[0], 1)), zq]) * d[best]
    v = np.linalg.solve(low[best], phi_q.T)
    variance = _signal_variance(float(s2[best]), n)
    return m + phi_q @ theta, np.sqrt(variance * (v * v).sum(axis=0))


def _gp_loglik(
    sq: np.ndarray, r: np.ndarray, w: np.ndarray, ell: np.ndarray, lam: np.ndarray
) -> np.ndarray:
    """Concentrated log marginal likelihood of the RBF GP at every (ℓ, λ)."""
    n = r.size
    c = np.exp(-sq[None] / (2.0 * ell[:, None, None] ** 2))
    c += lam[:, None, None] * np.diag(1.0 / w)[None]
    low = np.linalg.cholesky(c)
    u = np.linalg.solve(low, np.broadcast_to(r[:, None], (ell.size, n, 1)))[..., 0]
    s2 = np.maximum((u * u).sum(axis=1) / n, 1e-300)
    logdet = 2.0 * np.log(np.diagonal(low, axis1=1, axis2=2)).sum(axis=1)
    loglik: np.ndarray = -0.5 * n * np.log(s2) - 0.5 * logdet
    return loglik


def _gp(
    zr: np.ndarray, zq: np.ndarray, y: np.ndarray, w: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """RBF kriging, (ℓ, λ) by marginal likelihood on the heaviest rows."""
    n = y.size
    m = float(w @ y / w.sum())
    r = y - m
    unit = _median_distance(np.vstack([zr, zq]))
    sq = _sq_dist(zr, zr)
    if _learnable(y):
        rows = _fit_rows(w)
        ell, lam = _grid(unit)
        best = int(np.argmax(_gp_loglik(sq[np.ix_(rows, rows)], r[rows], w[rows], ell, lam)))
        length, noise = float(ell[best]), float(lam[best])
    else:
        length, noise = unit, DEFAULT_NOISE
    c = np.exp(-sq / (2.0 * length**2)) + np.diag(noise / w)
    low = np.linalg.cholesky(c)
    u = np.linalg.solve(low, r)
    kq = np.exp(-_sq_dist(zq, zr) / (2.0 * length**2))
    v = np.linalg.solve(low, kq.T)
    variance = _signal_variance(float(u @ u) / n, n)
    mean = m + v.T @ u
    return mean, np.sqrt(variance * np.clip(1.0 - (v * v).sum(axis=0), 0.0, None))


def _nadaraya_watson(
    sq: np.ndarray, y: np.ndarray, w: np.ndarray, h: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Means and SDs (H, rows) for bandwidths h (H,); sq (rows, n), inf where excluded.

    The nearest distance of each row is subtracted first, so that far rows do not underflow
    to 0/0 (it cancels in the ratio).
    """
    near = sq.min(axis=1, keepdims=True)
    a = w * np.exp(-(sq - near)[None] / (2.0 * h[:, None, None] ** 2))
    total = a.sum(axis=2)
    mean = (a @ y) / total
    spread = (a * (y[None, None, :] - mean[..., None]) ** 2).sum(axis=2) / total
    return mean, np.sqrt(spread)


def _kernel(
    zr: np.ndarray, zq: np.ndarray, y: np.ndarray, w: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Nadaraya-Watson, h by weighted leave-one-out error on the heaviest rows."""
    unit = _median_distance(np.vstack([zr, zq]))
    h = unit
    if _learnable(y):
        rows = _fit_rows(w)
        sq = _sq_dist(zr[rows], zr[rows])
        np.fill_diagonal(sq, np.inf)
        grid = np.array(BANDWIDTH_GRID) * unit
        loo, _ = _nadaraya_watson(sq, y[rows], w[rows], grid)
        h = float(grid[int(np.argmin(((loo - y[rows]) ** 2) @ w[rows]))])
    mean, sd = _nadaraya_watson(_sq_dist(zq, zr), y, w, np.array([h]))
    return mean[0], sd[0]


def _knn(
    zr: np.ndarray, zq: np.ndarray, y: np.ndarray, w: np.ndarray, k: int
) -> tuple[np.ndarray, np.ndarray]:
    """The w-weighted mean and SD of the ratings of the k nearest rated rows."""
    nearest = np.argsort(_sq_dist(zq, zr), axis=1, kind="stable")[:, : min(k, y.size)]
    a, yn = w[nearest], y[nearest]
    mean = (a * yn).sum(axis=1) / a.sum(axis=1)
    spread = (a * (yn - mean[:, None]) ** 2).sum(axis=1) / a.sum(axis=1)
    return mean, np.sqrt(spread)

"""A self-organising map whose neurons form a hexagon-shaped patch of a hex lattice (paper Fig. 2).

Neurons sit at the axial hex coordinates (q, r) with max(|q|, |r|, |q + r|) <= R, which is
3R(R+1)+1 neurons. Their plane positions are x = q + r/2, y = r·√3/2, so lattice neighbours are
one unit apart and every inner neuron has six equidistant neighbours. Neurons are numbered in row
order (r ascending, then q ascending); `HexLattice.corners` lists the six corner neurons
counter-clockwise from (R, 0), `HexLattice.centre` the centre one.

Training is the batch SOM (Kohonen 1995, "batch map"): each epoch finds every gene's best-matching
unit, then moves every neuron to the neighbourhood-weighted mean of the genes,

    w_m = Σ_j h(m, b_j) x_j / Σ_j h(m, b_j),   h(m, b) = exp(-‖p_m - p_b‖² / 2σ_t²),

with σ decaying exponentially from `sigma_start` to `sigma_end`. It is fully vectorised and,
with the PCA initialisation, deterministic given the data.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np
import scipy.linalg

from hmhe.config import SOM_INITS, hex_patch_size

_TINY = 1e-300
_BLAS_SINGLE_THREAD = 2**18


@dataclass(frozen=True)
class HexLattice:
    """Geometry of a radius-R hexagonal patch."""

    radius: int
    axial: np.ndarray  # (M, 2) int: (q, r)
    positions: np.ndarray  # (M, 2) float: plane coordinates, neighbours 1 apart
    corners: np.ndarray  # (6,) int: corner neuron indices, counter-clockwise from (R, 0)
    centre: int
    lattice_d2: np.ndarray  # (M, M) squared plane distances between neurons

    @property
    def size(self) -> int:
        return len(self.axial)


@cache
def hex_lattice(radius: int) -> HexLattice:
    """The radius-`radius` hexagonal patch (cached; its arrays are read-only)."""
    if radius < 1:
        raise ValueError(f"som_radius: must be at least 1, got {radius}")
    span = np.arange(-radius, radius + 1)
    grid_q, grid_r = np.meshgrid(span, span, indexing="xy")
    q, r = grid_q.ravel(), grid_r.ravel()
    keep = np.abs(q + r) <= radius
    axial = np.stack([q[keep], r[keep]], axis=1)
    assert len(axial) == hex_patch_size(radius)
    positions = np.stack([axial[:, 0] + axial[:, 1] / 2.0, axial[:, 1] * np.sqrt(3) / 2.0], 1)
    lookup = {(int(a), int(b)): i for i, (a, b) in enumerate(axial)}
    R = radius
    corner_axial = [(R, 0), (0, R), (-R, R), (-R, 0), (0, -R), (R, -R)]
    corners = np.array([lookup[c] for c in corner_axial])
    diff = positions[:, None, :] - positions[None, :, :]
    lattice_d2 = np.einsum("abk,abk->ab", diff, diff)
    for a in (axial, positions, corners, lattice_d2):
        a.flags.writeable = False
    return HexLattice(R, axial, positions, corners, lookup[(0, 0)], lattice_d2)


def anchor_neurons(lattice: HexLattice, n: int) -> np.ndarray:
    """The neurons whose best-matching genes are rated, centre first.

    For n = 7 these are the paper's centre and six corners. Fewer take the centre and n-1
    corners spread evenly around the hexagon; more add neurons by farthest-point sampling on the
    lattice, so the extra picks fill the gaps between the corners.
    """
    if not 1 <= n <= lattice.size:
        raise ValueError(f"n_rated: a radius-{lattice.radius} SOM can anchor 1..{lattice.size}")
    if n <= 7:
        picks = np.round(np.arange(n - 1) * 6 / max(n - 1, 1)).astype(int)
        return np.concatenate([[lattice.centre], lattice.corners[picks]]).astype(np.int64)
    chosen = [lattice.centre, *lattice.corners.tolist()]
    nearest = lattice.lattice_d2[chosen].min(axis=0)
    while len(chosen) < n:
        nxt = int(np.argmax(nearest))  # first maximum: deterministic
        chosen.append(nxt)
        nearest = np.minimum(nearest, lattice.lattice_d2[nxt])
    return np.asarray(chosen, dtype=np.int64)


def best_matching_units(data: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Index of the nearest neuron (Euclidean) for every row of `data`; ties go to the lowest."""
    # ‖x - w‖² = ‖x‖² - 2 x·w + ‖w‖²; ‖x‖² is constant per row, so it is left out of the argmin.
    # Row blocks keep each product under OpenBLAS's threading threshold (m·n·k <= 2^18): these
    # products are too small to gain from threads, and on a 2-core machine shared with the
    # simulator or other sessions, waiting on BLAS worker threads made training 4-7x slower.
    rows = max(1, _BLAS_SINGLE_THREAD // max(1, weights.size))
    minus_2wt = -2.0 * weights.T
    ww = (weights * weights).sum(axis=1)
    out = np.empty(len(data), dtype=np.int64)
    for start in range(0, len(data), rows):
        scores = data[start : start + rows] @ minus_2wt
        scores += ww
        out[start : start + rows] = scores.argmin(axis=1)
    return out


def quantization_error(data: np.ndarray, weights: np.ndarray) -> float:
    """Mean Euclidean distance from each row of `data` to its best-matching neuron."""
    bmu = best_matching_units(data, weights)
    return float(np.linalg.norm(data - weights[bmu], axis=1).mean())


def pca_init(data: np.ndarray, lattice: HexLattice) -> np.ndarray:
    """Lay the lattice on the plane of the data's two leading principal components.

    The patch is scaled so its corners sit one standard deviation out along each component.
    Component signs are fixed (largest entry positive) so the result does not depend on the
    LAPACK build.
    """
    mean = data.mean(axis=0)
    centred = data - mean
    n, dim = data.shape
    # Eigen-decompose the D x D covariance rather than SVD the N x D data (same components, a
    # fraction of the cost for large pools); scipy's evr driver returns just the top k and, unlike
    # numpy's eigh, stays fast right after the BLAS calls of training.
    rows = max(1, _BLAS_SINGLE_THREAD // (dim * dim))  # see best_matching_units
    cov = sum(block.T @ block for block in np.array_split(centred, -(-n // rows))) / max(n - 1, 1)
    k = min(2, dim)
    evals, evecs = scipy.linalg.eigh(cov, driver="evr", subset_by_index=[dim - k, dim - 1])
    comps = np.zeros((2, dim))
    comps[:k] = evecs[:, ::-1].T
    scale = np.zeros(2)
    scale[:k] = np.sqrt(np.clip(evals[::-1], 0.0, None))
    flip = np.sign(comps[np.arange(2), np.argmax(np.abs(comps), axis=1)])
    comps *= np.where(flip == 0, 1.0, flip)[:, None]
    unit = lattice.positions / lattice.radius
    genes: np.ndarray = mean + (unit * scale) @ comps
    return genes


def train_som(
    data: np.ndarray,
    radius: int,
    *,
    epochs: int = 30,
    sigma_start: float | None = None,
    sigma_end: float = 0.5,
    init: str = "pca",
    rng: np.random.Generator | None = None,
) -> np.ndarray:
    """Train a batch SOM on `data` (N, D); returns the neuron weights (3R(R+1)+1, D)."""
    data = np.asarray(data, dtype=float)
    if data.ndim != 2 or len(data) == 0:
        raise ValueError(f"data: must be a non-empty (N, D) array, got shape {data.shape}")
    lattice = hex_lattice(radius)
    if init == "pca":
        weights = pca_init(data, lattice)
    elif init == "random":
        rng = np.random.default_rng() if rng is None else rng
        pick = rng.choice(len(data), lattice.size, replace=len(data) < lattice.size)
        weights = data[pick].copy()
    else:
        raise ValueError(f"som_init: must be {' or '.join(SOM_INITS)}, got {init!r}")
    s0 = float(radius if sigma_start is None else sigma_start)
    kernels = _neighbourhood_kernels(radius, epochs, s0, float(sigma_end))
    # Per epoch: the genes summed per winning neuron in one flat bincount (no BLAS, linear in
    # N), then spread over the neighbourhood by an (M, M) product,
    #     Σ_j h(m, b_j) [x_j, 1] = Σ_b h(m, b) Σ_{j: b_j = b} [x_j, 1];
    # the column of ones gives the neighbourhood weight sums in the same pass.
    data1 = np.hstack([data, np.ones((len(data), 1))])
    width = data1.shape[1]
    flat = data1.ravel()
    offsets = np.arange(width)
    m = lattice.size
    for h in kernels:
        bmu = best_matching_units(data, weights)
        slots = (bmu[:, None] * width + offsets).ravel()
        sums = np.bincount(slots, weights=flat, minlength=m * width).reshape(m, width)
        acc = h @ sums
        den = acc[:, -1]
        if den.min() > _TINY:
            weights = acc[:, :-1] / den[:, None]
        else:  # a neuron whose neighbourhood weight underflowed to 0 keeps its place
            ok = den > _TINY
            weights = weights.copy()
            weights[ok] = acc[ok, :-1] / den[ok, None]
    return weights


@cache
def _neighbourhood_kernels(radius: int, epochs: int, s0: float, s1: float) -> np.ndarray:
    """(epochs, M, M) Gaussian neighbourhoods, σ decaying exponentially from s0 to s1."""
    sigmas = s0 * (s1 / s0) ** (np.arange(epochs) / max(epochs - 1, 1))
    d2 = hex_lattice(radius).lattice_d2
    kernels: np.ndarray = np.exp(-d2[None] / (2.0 * sigmas[:, None, None] ** 2))
    kernels.flags.writeable = False
    return kernels

"""`GenerationRecord`: everything one generation did, as flat arrays a table can hold."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np


def gene_sd(genes: np.ndarray) -> float:
    """Diversity for the paper's Fig. 6: mean over loci of the SD across genes.

    The SD is the sample one (ddof = 1), so pools of different size compare without bias;
    NaN for a single gene.
    """
    genes = np.asarray(genes, dtype=float)
    if len(genes) < 2:
        return float("nan")
    return float(genes.std(axis=0, ddof=1).mean())


_ARRAYS = {
    "genes": np.float64,
    "fitness": np.float64,
    "rated": np.int64,
    "ratings": np.float64,
    "estimated": np.bool_,
    "som_node": np.int64,
    "elite": np.bool_,
    "parent_a": np.int64,
    "parent_b": np.int64,
    "features": np.float64,
    "estimate_sd": np.float64,
}
# Fields a record of the paper's method leaves empty, and leaves out of `to_dict` then, so the
# journals of genome-space sessions read as before.
_OPTIONAL = ("features", "estimate_sd")


@dataclass(frozen=True, eq=False)
class GenerationRecord:
    """One generation, logged by `tell()`. N = pool size, L = genome length, n = rated.

    Attributes:
        generation: 0-based generation number.
        genes: (N, L) float, the pool that was evaluated this generation.
        fitness: (N,) float, the fitness breeding used: the rating for rated genes, the
            estimate for the others.
        rated: (n,) int, pool indices that were rated, in presentation order (`ask()`).
        ratings: (n,) float in [0, 1], aligned with `rated`.
        estimated: (N,) bool, True where `fitness` is an estimate.
        som_node: (N,) int, each gene's best-matching SOM neuron (numbered as in
            `hmhe.som.hex_lattice`); -1 when no SOM was trained.
        elite: (N,) bool, kept unchanged into the next generation.
        parent_a, parent_b: (N,) int, where each of THIS generation's genes came from in the
            previous one: the elite itself and -1 for an elite copy, the two roulette parents for
            a child (parent_b -1 without crossover); both -1 in generation 0.
        rated_gene_sd: `gene_sd` of the rated genes (paper Fig. 6).
        pool_gene_sd: `gene_sd` of the whole pool.
        representative_spread: mean pairwise distance between the rated genes (NaN for n = 1).
        representative_coverage: mean distance from each pool gene to its nearest rated gene
            (0 when all are rated).
        features: (N, F) float, the behaviour features of the pool's background runs this
            generation (in the strategy's `behaviour_names` order); (N, 0) when none were run.
        estimate_sd: (N,) float, the estimator's uncertainty (SD) of each estimate; NaN for the
            rated genes and for estimators that give none.
    """

    generation: int
    genes: np.ndarray
    fitness: np.ndarray
    rated: np.ndarray
    ratings: np.ndarray
    estimated: np.ndarray
    som_node: np.ndarray
    elite: np.ndarray
    parent_a: np.ndarray
    parent_b: np.ndarray
    rated_gene_sd: float
    pool_gene_sd: float
    representative_spread: float
    representative_coverage: float
    # None: filled in by __post_init__ (an empty (N, 0) array, an all-NaN (N,) array).
    features: np.ndarray = None  # type: ignore[assignment]
    estimate_sd: np.ndarray = None  # type: ignore[assignment]

    def __post_init__(self) -> None:
        n = len(np.asarray(self.fitness))
        if self.features is None:
            object.__setattr__(self, "features", np.empty((n, 0)))
        if self.estimate_sd is None:
            object.__setattr__(self, "estimate_sd", np.full(n, np.nan))
        for name, dtype in _ARRAYS.items():
            arr: np.ndarray = np.array(getattr(self, name), dtype=dtype)
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)

    def to_dict(self) -> dict[str, Any]:
        """Plain lists and numbers (JSON-safe: NaN becomes None)."""
        out: dict[str, Any] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in _OPTIONAL and not np.isfinite(value).any():
                continue  # empty features, or no SD: as a genome-space record has them
            if f.name == "estimate_sd":
                out[f.name] = [None if math.isnan(v) else v for v in value.tolist()]
            elif isinstance(value, np.ndarray):
                out[f.name] = value.tolist()
            elif isinstance(value, float):
                out[f.name] = None if math.isnan(value) else value
            else:
                out[f.name] = value
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> GenerationRecord:
        kwargs = dict(data)
        unknown = sorted(set(kwargs) - {f.name for f in fields(cls)})
        if unknown:
            raise ValueError(f"{unknown[0]}: not a generation record field")
        for f in fields(cls):
            if f.name not in kwargs and f.name not in _OPTIONAL:
                raise ValueError(f"{f.name}: missing from the generation record")
            if f.name not in _ARRAYS and f.name != "generation":
                value = kwargs[f.name]
                kwargs[f.name] = float("nan") if value is None else float(value)
        n = len(kwargs["fitness"])
        kwargs["genes"] = np.asarray(kwargs["genes"], dtype=float).reshape(n, -1)
        if "features" in kwargs:
            kwargs["features"] = np.asarray(kwargs["features"], dtype=float).reshape(n, -1)
        if "estimate_sd" in kwargs:
            kwargs["estimate_sd"] = [np.nan if v is None else v for v in kwargs["estimate_sd"]]
        return cls(**kwargs)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, GenerationRecord):
            return NotImplemented
        return self.to_dict() == other.to_dict()

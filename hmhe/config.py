"""`EvolutionConfig`: every setting of the evolutionary core, validated when it is built.

A config is a frozen dataclass, so a strategy cannot drift from the settings recorded with a
session. It round-trips through a plain dict (`to_dict` / `from_dict`) for TOML files and session
stores; unknown keys and impossible values raise `ValueError` whose message starts with the
field's name.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

#: The 28 connection weights of the Motor-Agent network (paper §3.4).
GENOME_LENGTH = 28

SELECTION_METHODS = ("som-corners", "random", "maximin", "kmedoids")
#: Selections that need estimates of the pool, so behaviour space (`hmhe.behaviour_selection`).
ESTIMATE_SELECTIONS = ("ucb",)
ESTIMATORS = ("paper", "paper-literal", "idw", "knn", "gaussian", "gp")
ESTIMATE_SCALES = ("none", "ratings")
ESTIMATION_POOLS = ("generation", "archive")
BOUND_HANDLING = ("reflect", "clip")
SOM_INITS = ("pca", "random")
CONDITIONS = ("hmhe", "iec")
SPACES = ("genome", "behaviour")
#: Estimators of `hmhe.behaviour.estimate_in_behaviour`: the default first (chosen by
#: measurement, see hmhe.behaviour), then in the order they measured.
BEHAVIOUR_ESTIMATORS = ("ridge", "kernel", "gp", "knn")
#: The options only HMHE reads; plain IEC runs with their defaults (`for_condition`).
BEHAVIOUR_OPTIONS = (
    "estimation_space",
    "selection_space",
    "behaviour_estimator",
    "rating_half_life",
    "ucb_kappa",
)


def hex_patch_size(radius: int) -> int:
    """Neurons in a hexagon-shaped patch of a hex lattice of the given radius: 3R(R+1)+1."""
    return 3 * radius * (radius + 1) + 1


@dataclass(frozen=True)
class EvolutionConfig:
    """Settings of one evolutionary run (HMHE or plain IEC).

    Attributes:
        pool_size: genes in the pool, N. HMHE default 35 (the paper does not give N); plain IEC
            rates its whole pool, so its pool equals `n_rated` (see `for_condition`).
        n_rated: genes a person rates per generation (paper: 7).
        elite_fraction: share of the pool kept unchanged (paper: 40 %). The count is
            `round-half-up(fraction * N)`, at least 1 when the fraction is positive, at most N.
        crossover_points: cut points of the multipoint crossover (0 = children copy one parent).
        mutation_prob: per-locus probability of a mutation (paper: 1 %).
        mutation_sigma: standard deviation of the zero-centred Gaussian increment of a mutation.
        init_low, init_high: initial genes are uniform in [init_low, init_high).
        gene_low, gene_high: bounds every bred gene is kept in.
        bound_handling: "reflect" (mirror an overshoot back inside, so mutated loci keep a smooth
            distribution) or "clip" (pile overshoots on the bound).
        som_radius: radius R of the hexagonal SOM patch (3R(R+1)+1 neurons; R=3 gives 37).
        som_epochs: batch-SOM epochs (passes over the pool).
        som_sigma_start: neighbourhood width at the first epoch, in lattice spacings;
            None means `som_radius`.
        som_sigma_end: neighbourhood width at the last epoch (exponential decay in between).
        som_init: "pca" (neurons spread on the pool's first two principal components;
            deterministic) or "random" (neurons start on randomly drawn genes).
        selection: how the rated genes are picked: "som-corners" (the paper's), "random",
            "maximin" (farthest-point), "kmedoids", or "ucb" (behaviour space only: the best
            estimates, see `ucb_kappa`).
        estimator: how unrated genes get fitness: "paper", "paper-literal", "idw", "knn",
            "gaussian" (see `hmhe.estimate_fitness`).
        estimation_pool: "generation" (this generation's ratings) or "archive" (every gene ever
            rated, with its rating, across all generations so far).
        idw_power: power p of the inverse-distance estimator.
        knn_k: neighbours of the k-nearest estimator (capped at the number of rated genes).
        kernel_bandwidth: bandwidth h of the Gaussian-kernel estimator; None means the median
            distance between the rated genes.
        gp_length_scale: length scale ℓ of the "gp" estimator; None fits it to the ratings
            (marginal likelihood over a fixed grid, `hmhe.surrogate`).
        gp_noise: noise-to-signal variance ratio λ of the "gp" estimator; None fits it.
        estimate_scale: "none" (estimates as the estimator gives them: the paper's) or
            "ratings" (each generation's estimates stretched to the mean and SD of its ratings,
            ranks kept, clipped to [0, 1]; `hmhe.estimation.rescale_to_ratings`).
        trust_kappa: κ ≥ 0. With the "gp" estimator an unrated gene's breeding fitness is the
            lower confidence bound μ - κσ (clipped to [0, 1]), so elites and roulette parents
            go to genes whose estimate can be trusted; 0 (default) uses μ alone. Needs "gp".
        no_selection: the no-selection control. True: ratings are collected as usual (same
            genes asked, same number of ratings and trials) but do not steer breeding: every
            gene gets the same fitness (this generation's mean rating), elites are a seeded
            uniform draw from the pool and roulette parents are uniform. An improvement seen
            without it and not with it can be credited to the ratings.
        shuffle_presentation: present the rated genes in a seeded random order (True), so that
            pool position (elites come first) or selection order cannot become an order effect.
        estimation_space: "genome" (the paper's: estimates from distances between weight
            vectors) or "behaviour" (from the behaviour features of background runs of every
            gene, `hmhe.behaviour`, over the archive of all ratings; the console provides the
            features through `EvolutionStrategy.observe_behaviour`).
        selection_space: "genome" (the paper's) or "behaviour": `selection` runs over the
            standardised behaviour features of the pool, so the rated robots are the most
            different behaviours rather than the most different weight vectors.
        behaviour_estimator: the estimator in behaviour space (`hmhe.behaviour`).
        rating_half_life: in behaviour space, a rating `a` generations old weighs
            0.5 ** (a / half_life) (criteria drift, paper §4); None weighs all alike.
        ucb_kappa: with selection "ucb" (behaviour space only), the genes rated are those of
            highest estimate + ucb_kappa * its SD, spread apart (`hmhe.behaviour_selection`);
            the first generation, with no rating yet, is selected by the SOM.
    """

    pool_size: int = 35
    n_rated: int = 7
    elite_fraction: float = 0.4
    crossover_points: int = 2
    mutation_prob: float = 0.01
    mutation_sigma: float = 0.1
    init_low: float = -1.0
    init_high: float = 1.0
    gene_low: float = -1.0
    gene_high: float = 1.0
    bound_handling: str = "reflect"
    som_radius: int = 3
    som_epochs: int = 30
    som_sigma_start: float | None = None
    som_sigma_end: float = 0.5
    som_init: str = "pca"
    selection: str = "som-corners"
    estimator: str = "paper"
    estimation_pool: str = "generation"
    idw_power: float = 2.0
    knn_k: int = 3
    kernel_bandwidth: float | None = None
    gp_length_scale: float | None = None
    gp_noise: float | None = None
    estimate_scale: str = "none"
    trust_kappa: float = 0.0
    no_selection: bool = False
    shuffle_presentation: bool = True
    estimation_space: str = "genome"
    selection_space: str = "genome"
    behaviour_estimator: str = "ridge"
    rating_half_life: float | None = None
    ucb_kappa: float = 1.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = _coerce(f.name, getattr(self, f.name))
            object.__setattr__(self, f.name, value)
        self._check()

    def _check(self) -> None:
        for name, most in _AT_MOST.items():
            value = getattr(self, name)
            _require(1 <= value <= most, name, f"must be in 1..{most}, got {value}")
        for name in _POSITIVE:
            value = getattr(self, name)
            _require(value is None or value > 0, name, f"must be > 0, got {value}")
        _require(
            self.pool_size >= self.n_rated,
            "pool_size",
            f"must be at least n_rated ({self.n_rated}), got {self.pool_size}",
        )
        for name in ("elite_fraction", "mutation_prob"):
            value = getattr(self, name)
            _require(0.0 <= value <= 1.0, name, f"must be in [0, 1], got {value}")
        _require(
            0 <= self.crossover_points <= GENOME_LENGTH - 1,
            "crossover_points",
            f"must be in [0, {GENOME_LENGTH - 1}], got {self.crossover_points}",
        )
        _require(
            self.mutation_sigma >= 0, "mutation_sigma", f"must be >= 0, got {self.mutation_sigma}"
        )
        _require(
            self.init_low < self.init_high,
            "init_high",
            f"must exceed init_low ({self.init_low}), got {self.init_high}",
        )
        _require(
            self.gene_low < self.gene_high,
            "gene_high",
            f"must exceed gene_low ({self.gene_low}), got {self.gene_high}",
        )
        _require(
            self.gene_low <= self.init_low and self.init_high <= self.gene_high,
            "init_low",
            f"initial range [{self.init_low}, {self.init_high}] must lie within the gene bounds "
            f"[{self.gene_low}, {self.gene_high}]",
        )
        _require(self.trust_kappa >= 0, "trust_kappa", f"must be >= 0, got {self.trust_kappa}")
        _require(self.ucb_kappa >= 0, "ucb_kappa", f"must be >= 0, got {self.ucb_kappa}")
        _require(
            self.selection != "ucb" or self.estimation_space == self.selection_space == "behaviour",
            "selection",
            '"ucb" needs estimation_space and selection_space "behaviour" (it selects by the '
            "estimates of the pool's behaviour)",
        )
        _require(
            self.trust_kappa == 0 or self.estimator == "gp" or self.uses_behaviour,
            "trust_kappa",
            f'needs estimator = "gp" or estimation_space = "behaviour" (estimators with an '
            f"uncertainty), got estimator {self.estimator!r}",
        )
        if self.selection == "som-corners":
            _require(
                hex_patch_size(self.som_radius) >= self.n_rated,
                "som_radius",
                f"a radius-{self.som_radius} patch has {hex_patch_size(self.som_radius)} neurons, "
                f"fewer than n_rated ({self.n_rated})",
            )

    @property
    def uses_behaviour(self) -> bool:
        """Whether a strategy of this config needs the pool's behaviour features each generation."""
        return "behaviour" in (self.estimation_space, self.selection_space)

    @classmethod
    def iec(cls, **overrides: Any) -> EvolutionConfig:
        """Plain-IEC defaults: a pool of 7, all rated (the paper's control condition)."""
        return cls(**{"pool_size": 7, "n_rated": 7, **overrides})

    def for_condition(self, condition: str) -> EvolutionConfig:
        """This config as the given condition runs it.

        "hmhe" returns the config unchanged. "iec" sets `pool_size = n_rated`: plain IEC rates
        its whole pool, and the paper equalises the rating workload of the two conditions; the
        behaviour-space options take their defaults (plain IEC estimates and selects nothing, so
        its recorded config says so and it needs no background runs).
        """
        if condition == "hmhe":
            return self
        if condition == "iec":
            plain: dict[str, Any] = {
                f.name: f.default for f in fields(self) if f.name in BEHAVIOUR_OPTIONS
            }
            if self.estimator != "gp":  # trust needs an uncertainty, which IEC has none of
                plain["trust_kappa"] = 0.0
            if self.selection in ESTIMATE_SELECTIONS:  # IEC selects nothing: it rates all
                plain["selection"] = "som-corners"
            return dataclasses.replace(self, pool_size=self.n_rated, **plain)
        raise ValueError(f"condition: must be one of {', '.join(CONDITIONS)}, got {condition!r}")

    def to_dict(self) -> dict[str, Any]:
        """Plain dict of every field (JSON- and TOML-friendly apart from None values)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> EvolutionConfig:
        """Build from a mapping; missing keys take their defaults, unknown keys are refused."""
        if not isinstance(data, Mapping):
            raise ValueError(f"evolution config must be a mapping, got {type(data).__name__}")
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"{unknown[0]}: unknown evolution setting")
        return cls(**dict(data))


_CHOICES = {
    "bound_handling": BOUND_HANDLING,
    "som_init": SOM_INITS,
    "selection": SELECTION_METHODS + ESTIMATE_SELECTIONS,
    "estimator": ESTIMATORS,
    "estimation_pool": ESTIMATION_POOLS,
    "estimate_scale": ESTIMATE_SCALES,
    "estimation_space": SPACES,
    "selection_space": SPACES,
    "behaviour_estimator": BEHAVIOUR_ESTIMATORS,
}
_INTS = {"pool_size", "n_rated", "crossover_points", "som_radius", "som_epochs", "knn_k"}
_OPTIONAL_FLOATS = {
    "som_sigma_start",
    "kernel_bandwidth",
    "gp_length_scale",
    "gp_noise",
    "rating_half_life",
}
# What the method means and a machine can run: a radius-12 SOM has 469 neurons, 13 per gene of
# the default pool, and its kernels grow with the neurons squared (a radius of 200 asks for
# hundreds of GiB); a pool of 10000 still breeds in milliseconds (its SOM in seconds).
_AT_MOST = {
    "pool_size": 10_000,
    "n_rated": 10_000,
    "som_radius": 12,
    "som_epochs": 1000,
    "knn_k": 10_000,
}
_POSITIVE = (
    "som_sigma_start",
    "som_sigma_end",
    "idw_power",
    "kernel_bandwidth",
    "gp_length_scale",
    "gp_noise",
    "rating_half_life",
)
_BOOLS = {"shuffle_presentation", "no_selection"}


def _require(ok: bool, name: str, message: str) -> None:
    if not ok:
        raise ValueError(f"{name}: {message}")


def _coerce(name: str, value: Any) -> Any:
    """Check the type of one field's value and normalise it (ints to float where floats are due)."""
    if name in _CHOICES:
        _require(
            isinstance(value, str) and value in _CHOICES[name],
            name,
            f"must be one of {', '.join(_CHOICES[name])}, got {value!r}",
        )
        return value
    if name in _BOOLS:
        _require(isinstance(value, bool), name, f"must be true or false, got {value!r}")
        return value
    if name in _INTS:
        ok = isinstance(value, int) and not isinstance(value, bool)
        if not ok and isinstance(value, float) and value.is_integer():
            ok, value = True, int(value)
        _require(ok, name, f"must be an integer, got {value!r}")
        return int(value)
    if value is None and name in _OPTIONAL_FLOATS:
        return None
    ok = isinstance(value, int | float) and not isinstance(value, bool)
    _require(ok, name, f"must be a number, got {value!r}")
    _require(math.isfinite(value), name, f"must be finite, got {value!r}")
    return float(value)

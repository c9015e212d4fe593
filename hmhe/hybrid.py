"""HMHE, Human-Machine Hybrid Evaluation (paper §2.2): a person rates `n_rated` representatives
of a larger pool, chosen by a hexagon-shaped SOM (or an option), and the fitness of the rest is
estimated, from weight vectors (the paper's eq. 1-2) or, as an option, from behaviour features
of background runs (`hmhe.behaviour`)."""

from __future__ import annotations

import numpy as np

from hmhe.behaviour import drift_weights, estimate_in_behaviour, standardise
from hmhe.behaviour_selection import upper_confidence_picks
from hmhe.config import EvolutionConfig
from hmhe.estimation import estimate_fitness, rescale_to_ratings
from hmhe.selection import representatives
from hmhe.strategy import _SELECT, EvolutionStrategy
from hmhe.surrogate import fit_kriging


class HMHE(EvolutionStrategy):
    """Human-Machine Hybrid Evaluation: rate `n_rated` representatives of a larger pool and
    estimate the fitness of the rest (paper §2.2)."""

    condition = "hmhe"

    @classmethod
    def default_config(cls) -> EvolutionConfig:
        return EvolutionConfig()

    def _select(self) -> tuple[np.ndarray, np.ndarray]:
        c = self.config
        space = self._population
        if c.selection_space == "behaviour" and self._behaviour is not None:
            space = standardise(self._behaviour, self._behaviour)[0]  # each feature alike
            if c.selection == "ucb" and any(r.features.shape[1] for r in self._history):
                mean, sd = self._estimate_in_behaviour(np.zeros(0, int), np.zeros(0), None)
                picks = upper_confidence_picks(space, mean, sd, c.n_rated, c.ucb_kappa)
                return picks, np.full(c.pool_size, -1, dtype=np.int64)
        return representatives(
            space,
            c.n_rated,
            "som-corners" if c.selection == "ucb" else c.selection,  # ucb: nothing rated yet
            self._rng(self._generation, _SELECT),
            radius=c.som_radius,
            epochs=c.som_epochs,
            sigma_start=c.som_sigma_start,  # None: train_som uses the radius
            sigma_end=c.som_sigma_end,
            init=c.som_init,
        )

    def _estimate(self, rated: np.ndarray, ratings: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        c = self.config
        pool_genes, pool_ratings = self._population[rated], ratings
        if c.estimation_pool == "archive":
            old_genes, old_ratings = self.archive()
            pool_genes = np.concatenate([old_genes, pool_genes])
            pool_ratings = np.concatenate([old_ratings, pool_ratings])
        fitness = np.empty(c.pool_size)
        sd = np.full(c.pool_size, np.nan)
        unrated = np.setdiff1d(np.arange(c.pool_size), rated)
        fitness[rated] = ratings
        if unrated.size:
            if c.estimation_space == "behaviour":
                mean, spread = self._estimate_in_behaviour(rated, ratings, unrated)
            else:
                mean, spread = self._estimate_in_genome(
                    self._population[unrated], pool_genes, pool_ratings
                )
            fitness[unrated], sd[unrated] = self._breeding_fitness(mean, spread, ratings)
        return fitness, sd

    def _estimate_in_behaviour(
        self, rated: np.ndarray, ratings: np.ndarray, unrated: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Estimates of the pool genes `unrated` (None: all) from the features of every gene
        rated so far and this generation's `rated`, old ratings discounted by
        `rating_half_life` (the archive is always used: features are comparable across
        generations, weight vectors of different pools are not)."""
        c = self.config
        assert self._behaviour is not None  # tell() checked
        old_features, old_ratings, old_generations = self.behaviour_archive()
        features = np.concatenate([old_features, self._behaviour[rated]])
        all_ratings = np.concatenate([old_ratings, ratings])
        ages = self._generation - np.concatenate(
            [old_generations, np.full(len(rated), self._generation)]
        )
        query = self._behaviour if unrated is None else self._behaviour[unrated]
        return estimate_in_behaviour(
            query,
            features,
            all_ratings,
            drift_weights(ages, c.rating_half_life),
            c.behaviour_estimator,
            k=c.knn_k,
        )

    def _estimate_in_genome(
        self, genes: np.ndarray, pool_genes: np.ndarray, pool_ratings: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """The paper's estimators (and the genome-space options) over weight vectors."""
        c = self.config
        if c.estimator == "gp":
            model = fit_kriging(
                pool_genes, pool_ratings, length_scale=c.gp_length_scale, noise=c.gp_noise
            )
            return model.predict(genes)
        mean = estimate_fitness(
            genes,
            pool_genes,
            pool_ratings,
            c.estimator,
            power=c.idw_power,
            k=c.knn_k,
            bandwidth=c.kernel_bandwidth,
        )
        return mean, np.full(len(genes), np.nan)

    def _breeding_fitness(
        self, mean: np.ndarray, sd: np.ndarray, ratings: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Breeding fitness of unrated genes from their estimates: `estimate_scale`, then
        trust. Trust (`trust_kappa` > 0) subtracts κ times the SD, scaled by the same stretch as
        the estimates when they are rescaled; estimates with an SD are clipped to [0, 1]
        (kriging can overshoot the rating scale a little; roulette needs them non-negative)."""
        c = self.config
        if c.estimate_scale == "ratings":
            spread = mean.std()
            stretch = ratings.std() / spread if spread > 0 and len(mean) > 1 else 1.0
            mean, sd = rescale_to_ratings(mean, ratings), sd * stretch
        if np.isfinite(sd).all():
            trusted: np.ndarray = np.clip(mean - c.trust_kappa * sd, 0.0, 1.0)
            return trusted, sd
        return mean, sd

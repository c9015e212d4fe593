"""Plain IEC and HMHE as ask/tell strategies (the convention of CMA-ES, Optuna, nevergrad).

    s = HMHE(EvolutionConfig(), seed=1)
    idx = s.ask()                  # pool indices to rate, in presentation order
    record = s.tell(ratings)       # ratings aligned with idx, floats in [0, 1]

Randomness: every random draw comes from a generator derived from the run's seed, the
generation number and the purpose (initial pool, selection, presentation order, breeding)
through `numpy.random.SeedSequence` spawn keys. `ask()` is therefore a pure function of the
state (asking twice, or after a resume, gives the same answer), and `state_dict()` needs no
generator state: seed, generation, pool, lineage and history are enough to continue
bit-identically.
"""

from __future__ import annotations

from typing import Any, ClassVar, cast

import numpy as np

from hmhe.breeding import breed
from hmhe.config import GENOME_LENGTH, EvolutionConfig
from hmhe.record import GenerationRecord, gene_sd
from hmhe.selection import representative_coverage, representative_spread

STATE_FORMAT = "hmhe-strategy"
STATE_VERSION = 1

# Spawn-key purposes of the per-generation random streams.
_INIT, _SELECT, _PRESENT, _BREED = 0, 1, 2, 3


class BehaviourPending(ValueError):
    """The step needs the pool's behaviour features, and none were observed this generation."""


class EvolutionStrategy:
    """What HMHE and PlainIEC share: the pool, the generation loop, the state round-trip."""

    condition: ClassVar[str]

    def __init__(self, config: EvolutionConfig | None = None, seed: int | None = None) -> None:
        config = self.default_config() if config is None else config
        if not isinstance(config, EvolutionConfig):
            raise ValueError(f"config: must be an EvolutionConfig, got {type(config).__name__}")
        self._check_config(config)
        self.config = config
        self._entropy = _entropy(seed)
        rng = self._rng(0, _INIT)
        self._population = rng.uniform(
            config.init_low, config.init_high, size=(config.pool_size, GENOME_LENGTH)
        )
        self._generation = 0
        self._parent_a = np.full(config.pool_size, -1, dtype=np.int64)
        self._parent_b = np.full(config.pool_size, -1, dtype=np.int64)
        self._history: list[GenerationRecord] = []
        self._asked: tuple[np.ndarray, np.ndarray] | None = None
        self._behaviour: np.ndarray | None = None  # (N, F): this generation's pool, observed
        self._behaviour_names: tuple[str, ...] = ()

    @classmethod
    def default_config(cls) -> EvolutionConfig:
        raise NotImplementedError

    def _check_config(self, config: EvolutionConfig) -> None:
        """Refuse configs the condition cannot run."""

    def _select(self) -> tuple[np.ndarray, np.ndarray]:
        """(indices to rate in selection order, SOM node of every gene or -1)."""
        raise NotImplementedError

    def _estimate(self, rated: np.ndarray, ratings: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Fitness of the whole pool given this generation's ratings, and the SD of each
        estimate (NaN for rated genes and for estimators without one)."""
        raise NotImplementedError

    @property
    def behaviour_names(self) -> tuple[str, ...]:
        """The features `observe_behaviour` was given, in column order (empty before)."""
        return self._behaviour_names

    @property
    def behaviour(self) -> np.ndarray | None:
        """This generation's observed behaviour features (N, F), read-only, or None."""
        if self._behaviour is None:
            return None
        view = self._behaviour.view()
        view.flags.writeable = False
        return view

    @property
    def behaviour_due(self) -> bool:
        """Whether the pool's behaviour features are needed this generation and not yet given
        (always False for plain IEC and for the paper's genome-space HMHE)."""
        return (
            self.config.uses_behaviour
            and self.condition == "hmhe"
            and self._behaviour is None
            and not self.config.no_selection
        )

    @property
    def behaviour_before_ask(self) -> bool:
        """Whether `ask` needs the features (selection in behaviour space), not only `tell`.

        Not in the first generation: its pool is uniform noise, alike in every space, and no
        trial has been played yet to fit a partner to, so it is selected over weight vectors
        and its background runs go on while its trials are played (no wait before the
        session's first trial, which plain IEC would not have)."""
        return (
            self.behaviour_due
            and self.config.selection_space == "behaviour"
            and self._generation > 0
        )

    def observe_behaviour(self, features: Any, names: Any) -> None:
        """Give the behaviour features of this generation's pool: (N, F) finite floats, one
        row per pool gene, columns named by `names` (the same names every generation).

        The console runs every gene headless against a model of the participant and hands the
        features in here; the strategy keeps them in its state (so a resume estimates alike)
        and in the generation's record. Raises ValueError, changing nothing, on a bad shape,
        non-finite values, changed names or a second call in one generation.
        """
        names = tuple(str(n) for n in names)
        values = np.array(features, dtype=float)
        if values.ndim != 2 or values.shape != (self.config.pool_size, len(names)):
            raise ValueError(
                f"features: expected shape ({self.config.pool_size}, {len(names)}) (pool, "
                f"names), got {values.shape}"
            )
        if not len(names) or not np.isfinite(values).all():
            raise ValueError("features: need at least one feature, all finite")
        if self._behaviour_names and names != self._behaviour_names:
            raise ValueError("names: differ from the features observed in earlier generations")
        if self._behaviour is not None:
            raise ValueError(f"features: already observed for generation {self._generation}")
        self._behaviour, self._behaviour_names = values, names

    @property
    def seed(self) -> int:
        """The run's seed (the entropy of its SeedSequence, drawn fresh when none was given)."""
        return self._entropy

    @property
    def population(self) -> np.ndarray:
        """The current pool, (N, 28), read-only."""
        view = self._population.view()
        view.flags.writeable = False
        return view

    @property
    def generation(self) -> int:
        """The current generation, 0-based; advances on every tell()."""
        return self._generation

    @property
    def history(self) -> list[GenerationRecord]:
        """One record per completed generation, oldest first."""
        return list(self._history)

    def ask(self) -> np.ndarray:
        """Pool indices to rate this generation, in presentation order (same until tell())."""
        if self._asked is None:
            if self.behaviour_before_ask:
                raise BehaviourPending("ask: selection in behaviour space needs the features")
            picks, nodes = self._select()
            if self.config.shuffle_presentation:
                picks = self._rng(self._generation, _PRESENT).permutation(picks)
            self._asked = (picks.astype(np.int64), nodes.astype(np.int64))
        return self._asked[0].copy()

    def tell(self, ratings: Any) -> GenerationRecord:
        """Record ratings aligned with ask(), estimate the rest, log, breed the next pool.

        Raises ValueError, leaving the state as it was, unless `ratings` is a sequence of
        exactly one finite number in [0, 1] per asked gene.
        """
        rated = self.ask()
        values = _validate_ratings(ratings, len(rated))
        asked = self._asked
        assert asked is not None  # ask() above made it
        nodes = asked[1]
        if self.behaviour_due:
            raise BehaviourPending("tell: estimation in behaviour space needs the features")
        fitness, estimate_sd = self._estimate(rated, values)
        if self.config.no_selection:
            fitness = np.full(len(fitness), float(values.mean()))
        estimated = np.ones(len(fitness), dtype=bool)
        estimated[rated] = False
        offspring = breed(
            self._population, fitness, self.config, self._rng(self._generation, _BREED)
        )
        record = GenerationRecord(
            generation=self._generation,
            genes=self._population,  # GenerationRecord keeps its own read-only copies
            fitness=fitness,
            rated=rated,
            ratings=values,
            estimated=estimated,
            som_node=nodes,
            elite=offspring.elite,
            parent_a=self._parent_a,
            parent_b=self._parent_b,
            rated_gene_sd=gene_sd(self._population[rated]),
            pool_gene_sd=gene_sd(self._population),
            representative_spread=representative_spread(self._population, rated),
            representative_coverage=representative_coverage(self._population, rated),
            features=self._behaviour,  # type: ignore[arg-type]  # None: no features (N, 0)
            estimate_sd=estimate_sd,
        )
        # Everything that can fail has run; commit the new state in one go.
        self._history.append(record)
        self._population = offspring.genes
        self._parent_a, self._parent_b = offspring.parent_a, offspring.parent_b
        self._generation += 1
        self._asked = None
        self._behaviour = None
        return record

    def archive(self) -> tuple[np.ndarray, np.ndarray]:
        """Every gene rated so far, (m, 28), and its rating (m,), oldest first."""
        if not self._history:
            return np.empty((0, GENOME_LENGTH)), np.empty(0)
        genes = np.concatenate([r.genes[r.rated] for r in self._history])
        ratings = np.concatenate([r.ratings for r in self._history])
        return genes, ratings

    def behaviour_archive(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every gene rated in a generation with observed features: its features (m, F),
        rating (m,) and generation (m,), oldest first."""
        records = [r for r in self._history if r.features.shape[1]]
        if not records:
            width = len(self._behaviour_names)
            return np.empty((0, width)), np.empty(0), np.empty(0, dtype=np.int64)
        return (
            np.concatenate([r.features[r.rated] for r in records]),
            np.concatenate([r.ratings for r in records]),
            np.concatenate([np.full(len(r.rated), r.generation) for r in records]),
        )

    def state_dict(self, history_since: int = 0) -> dict[str, Any]:
        """Plain JSON-serialisable state; `from_state_dict` continues bit-identically.

        `history_since` leaves out the history's first records (a caller that keeps them
        already converts only the new ones, so the cost does not grow with the generations).

        Floats are written with Python's shortest round-trip repr by `json`, so they read back
        exactly. The seed is a decimal string, since it may exceed 64 bits.
        """
        return {
            "format": STATE_FORMAT,
            "version": STATE_VERSION,
            "condition": self.condition,
            "config": self.config.to_dict(),
            "seed": str(self._entropy),
            "generation": self._generation,
            "population": self._population.tolist(),
            "parent_a": self._parent_a.tolist(),
            "parent_b": self._parent_b.tolist(),
            "history": [r.to_dict() for r in self._history[history_since:]],
            # The pending ask, if any: a resumed session keeps presenting exactly what was being
            # rated, even if a later version of the code would select differently.
            "asked": None
            if self._asked is None
            else {"rated": self._asked[0].tolist(), "som_node": self._asked[1].tolist()},
            **self._behaviour_state(),
        }

    def _behaviour_state(self) -> dict[str, Any]:
        """The observed features, only where there are any (a genome-space state is as before)."""
        out: dict[str, Any] = {}
        if self._behaviour_names:
            out["behaviour_names"] = list(self._behaviour_names)
        if self._behaviour is not None:
            out["behaviour"] = self._behaviour.tolist()
        return out

    @classmethod
    def from_state_dict(cls, state: dict[str, Any]) -> EvolutionStrategy:
        """Rebuild a strategy from `state_dict()` output (of the same condition)."""
        if not isinstance(state, dict) or state.get("format") != STATE_FORMAT:
            raise ValueError("state: not an hmhe strategy state")
        if state.get("version") != STATE_VERSION:
            raise ValueError(f"state: unsupported version {state.get('version')!r}")
        if state.get("condition") != cls.condition:
            raise ValueError(
                f"state: holds condition {state.get('condition')!r}, not {cls.condition!r}"
            )
        config = EvolutionConfig.from_dict(state["config"])
        self = cls(config, seed=int(state["seed"]))
        population = np.asarray(state["population"], dtype=float)
        if population.shape != (config.pool_size, GENOME_LENGTH):
            raise ValueError(f"population: shape {population.shape} does not match the config")
        self._population = population
        self._generation = int(state["generation"])
        self._parent_a = np.asarray(state["parent_a"], dtype=np.int64)
        self._parent_b = np.asarray(state["parent_b"], dtype=np.int64)
        self._history = [GenerationRecord.from_dict(r) for r in state["history"]]
        if len(self._history) != self._generation:
            raise ValueError("history: one record per completed generation expected")
        asked = state.get("asked")
        if asked is not None:
            rated = np.asarray(asked["rated"], dtype=np.int64)
            nodes = np.asarray(asked["som_node"], dtype=np.int64)
            if (
                rated.shape != (config.n_rated,)
                or nodes.shape != (config.pool_size,)
                or len(np.unique(rated)) != len(rated)
                or not np.all((rated >= 0) & (rated < config.pool_size))
            ):
                raise ValueError("asked: not n_rated distinct pool indices for this config")
            self._asked = (rated, nodes)
        self._behaviour_names = tuple(str(n) for n in state.get("behaviour_names", ()))
        if state.get("behaviour") is not None:
            self.observe_behaviour(state["behaviour"], self._behaviour_names)
        return self

    def _rng(self, generation: int, purpose: int) -> np.random.Generator:
        seq = np.random.SeedSequence(self._entropy, spawn_key=(generation, purpose))
        return np.random.Generator(np.random.PCG64(seq))

    def __repr__(self) -> str:
        c = self.config
        return (
            f"{type(self).__name__}(pool_size={c.pool_size}, n_rated={c.n_rated}, "
            f"generation={self._generation}, seed={self._entropy})"
        )


def _entropy(seed: int | None) -> int:
    if seed is None:
        # A fresh SeedSequence draws its entropy as one int.
        return int(cast(int, np.random.SeedSequence().entropy))
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ValueError(f"seed: must be a non-negative integer, got {seed!r}")
    return int(seed)


def _validate_ratings(ratings: Any, expected: int) -> np.ndarray:
    not_numbers = f"ratings: must be a sequence of {expected} numbers in [0, 1]"
    if isinstance(ratings, str | bytes | dict) or np.asarray(ratings).dtype.kind == "b":
        raise ValueError(not_numbers)
    try:
        values = np.array(ratings, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(not_numbers) from None
    if values.ndim != 1 or values.size != expected:
        raise ValueError(
            f"ratings: expected {expected} values (one per asked gene), got shape {values.shape}"
        )
    if not np.all(np.isfinite(values)):
        raise ValueError("ratings: must be finite numbers (NaN or infinity given)")
    if np.any((values < 0) | (values > 1)):
        raise ValueError(f"ratings: must lie in [0, 1], got {values.tolist()}")
    return values

"""The evolutionary core: plain IEC and Human-Machine Hybrid Evaluation (HMHE).

Pure numpy/scipy, no I/O, no pybullet, no Textual. The contract with the other packages is in
docs/architecture.md (section hmhe).

    s = make_strategy("hmhe", EvolutionConfig(), seed=1)   # or HMHE(...), PlainIEC(...)
    idx = s.ask()              # pool indices to rate, in presentation order; same until tell()
    record = s.tell(ratings)   # one float in [0, 1] per index; ValueError leaves state as it was
    state = s.state_dict()     # plain JSON; type(s).from_state_dict(state) continues bit-exactly

Decisions where the paper is silent (each documented where it is made):

- Plain IEC rates its whole pool: `PlainIEC` refuses `pool_size != n_rated`; `make_strategy` /
  `EvolutionConfig.for_condition("iec")` set the pool to `n_rated` (equal workload).
- Randomness comes from `SeedSequence(seed, spawn_key=(generation, purpose))`, so `ask()` is a
  pure function of the state; a pending ask is still stored in `state_dict()` so a resumed
  session presents exactly what was being rated.
- Presentation order is a seeded shuffle of the picks (elites sit first in the pool).
- Elites: round-half-up(40 % of N), at least 1; ties keep pool order; never mutated.
- Roulette parents are drawn independently (a gene may mate with itself); all-zero fitness
  falls back to uniform.
- Bred genes are reflected into [gene_low, gene_high] by default ("clip" by option).
- "paper" estimation normalises eq. 1-2 and keeps zero distances in the formula (a gene
  identical to a rated one is not snapped to its rating; "idw" does that).
- Diversity uses the sample SD (ddof = 1).

Options beside the paper's method (off by default; the default stays the paper's, for
replication; `docs/findings.md` measures them): `estimator = "gp"` (`hmhe.surrogate`, a kriging
surrogate with a learned length scale and an SD), `estimate_scale = "ratings"`, `trust_kappa`
(breed unrated genes on mean - κ·SD), and the no-selection control `no_selection` (ratings
taken, not used by breeding). Where the paper's equations are ambiguous: `docs/paper-reading.md`.
"""

from hmhe.breeding import Offspring, breed, elite_count, roulette
from hmhe.config import (
    ESTIMATION_POOLS,
    ESTIMATORS,
    GENOME_LENGTH,
    SELECTION_METHODS,
    EvolutionConfig,
)
from hmhe.estimation import estimate_fitness
from hmhe.hybrid import HMHE
from hmhe.plain_iec import PlainIEC
from hmhe.record import GenerationRecord, gene_sd
from hmhe.selection import (
    representative_coverage,
    representative_spread,
    select_representatives,
)
from hmhe.strategies import STRATEGIES, make_strategy, strategy_from_state_dict
from hmhe.strategy import BehaviourPending, EvolutionStrategy

__all__ = [
    "STRATEGIES",
    "BehaviourPending",
    "ESTIMATION_POOLS",
    "ESTIMATORS",
    "GENOME_LENGTH",
    "HMHE",
    "SELECTION_METHODS",
    "EvolutionConfig",
    "EvolutionStrategy",
    "GenerationRecord",
    "Offspring",
    "PlainIEC",
    "breed",
    "elite_count",
    "estimate_fitness",
    "gene_sd",
    "make_strategy",
    "representative_coverage",
    "representative_spread",
    "roulette",
    "select_representatives",
    "strategy_from_state_dict",
]

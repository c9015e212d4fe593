"""Benchmark of the evolutionary core: one HMHE generation, ours vs MiniSom + DEAP.

One generation = SOM-corner selection + estimation of the unrated genes + breeding. Ours is
`HMHE.ask()` + `HMHE.tell()` (which also builds the generation record and its statistics). The
baseline does the same work with the usual libraries, in the same run:

- MiniSom, hexagonal topology on a 6 x 6 grid (36 neurons against our 37), PCA initialisation,
  the same number of passes over the pool (`som_epochs` x N online updates), neighbourhood 3 -> 1
  (timed on at most `--som-cap` updates and scaled linearly beyond);
  the 7 anchors are the grid's 4 corners, the middles of its two long sides and its centre,
  matched to 7 distinct genes by the same `linear_sum_assignment`;
- the same `estimate_fitness` (no library offers eq. 1-2);
- DEAP: `selBest` elites, `selRoulette` parents, `cxTwoPoint`, `mutGaussian(indpb=0.01)`, then
  clipping to the gene bounds (timed on at most `--breed-cap` children and scaled linearly:
  `selRoulette` scans the pool for every draw).

Then, for every selection method, the spread (mean pairwise distance of the picks; larger is more
spread) and coverage (mean distance from the pool to its nearest pick; smaller is better) of the
representatives, as ratios to random picks, on uniform pools in 28 dimensions.

    .venv/bin/python bench/bench_hmhe.py            # pools 35, 1,000, 10,000 (about a minute)
    .venv/bin/python bench/bench_hmhe.py --sizes 35 1000 --repeats 3
"""

from __future__ import annotations

import os
import sys

# `--blas-threads=N` pins the BLAS thread count of both pipelines; it has to be set before numpy
# loads. The default (0) leaves the library's own choice, which is what the console gets.
if __name__ == "__main__":
    _n = next((a.split("=")[1] for a in sys.argv if a.startswith("--blas-threads=")), "0")
    if _n != "0":
        for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
            os.environ[_var] = _n

import argparse
import platform
import random
import time
from collections.abc import Callable

import numpy as np
from deap import base, creator, tools
from minisom import MiniSom
from scipy.optimize import linear_sum_assignment
from scipy.spatial.distance import cdist

import hmhe
from hmhe import GENOME_LENGTH, EvolutionConfig, estimate_fitness

TARGETS_MS = {35: 5.0, 10_000: 1000.0}


def ratings_for(genes: np.ndarray) -> np.ndarray:
    return 0.5 + 0.5 * np.tanh(genes[:, :4].sum(axis=1))


def ours(config: EvolutionConfig, seed: int) -> Callable[[], None]:
    strategy = hmhe.HMHE(config, seed=seed)

    def generation() -> None:
        idx = strategy.ask()
        strategy.tell(ratings_for(strategy.population[idx]))

    return generation


def baseline(
    config: EvolutionConfig, seed: int, som_cap: int, breed_cap: int
) -> Callable[[], float]:
    """The MiniSom + DEAP generation; each call returns its (extrapolated) time in seconds.

    Two parts cost a fixed amount per unit of work, so beyond a cap they are timed on the cap
    and scaled linearly (said in the output): MiniSom's online updates (`som_epochs * N` of
    them, capped at `som_cap`) and DEAP's children (`selRoulette` scans the pool for every
    draw; capped at `breed_cap`).
    """
    if not hasattr(creator, "BenchFitness"):
        creator.create("BenchFitness", base.Fitness, weights=(1.0,))
        creator.create("BenchIndividual", list, fitness=creator.BenchFitness)
    rng = np.random.default_rng(seed)
    random.seed(seed)
    state = {
        "pop": rng.uniform(config.init_low, config.init_high, (config.pool_size, GENOME_LENGTH))
    }

    def generation() -> float:
        t0 = time.perf_counter()
        pop = state["pop"]
        rated, extra = _som_picks(pop, config, seed, som_cap)
        ratings = ratings_for(pop[rated])
        fitness = np.empty(len(pop))
        unrated = np.setdiff1d(np.arange(len(pop)), rated)
        fitness[rated] = ratings
        fitness[unrated] = estimate_fitness(pop[unrated], pop[rated], ratings, config.estimator)
        nxt, breed_extra = _deap_next_pool(pop, fitness, config, breed_cap)
        extra += breed_extra
        state["pop"] = np.clip(np.asarray(nxt), config.gene_low, config.gene_high)
        return time.perf_counter() - t0 + extra

    return generation


_SIDE = 6
# The 7 anchors: the grid's 4 corners, its centre, the middles of its two long sides.
_ROWS = [0, 0, _SIDE - 1, _SIDE - 1, _SIDE // 2, 0, _SIDE - 1]
_COLS = [0, _SIDE - 1, 0, _SIDE - 1, _SIDE // 2, _SIDE // 2, _SIDE // 2]
_ANCHORS = np.ravel_multi_index((_ROWS, _COLS), (_SIDE, _SIDE))


def _som_picks(
    pop: np.ndarray, config: EvolutionConfig, seed: int, som_cap: int
) -> tuple[np.ndarray, float]:
    """The genes MiniSom's anchor neurons pick, and the seconds its updates beyond the cap
    would have taken."""
    som = MiniSom(
        _SIDE,
        _SIDE,
        GENOME_LENGTH,
        sigma=3.0,
        learning_rate=0.5,
        topology="hexagonal",
        random_seed=seed,
    )
    som.pca_weights_init(pop)
    updates = config.som_epochs * len(pop)
    t_som = time.perf_counter()
    som.train(pop, min(updates, som_cap), random_order=True)
    extra = (time.perf_counter() - t_som) * (updates / min(updates, som_cap) - 1)
    weights = som.get_weights().reshape(-1, GENOME_LENGTH)
    _, rated = linear_sum_assignment(cdist(weights[_ANCHORS], pop))
    return rated, extra


def _deap_next_pool(
    pop: np.ndarray, fitness: np.ndarray, config: EvolutionConfig, breed_cap: int
) -> tuple[list[list[float]], float]:
    """DEAP's next pool (elites, then children; unclipped), and the seconds its children beyond
    the cap would have taken."""
    n = len(pop)
    n_elite = hmhe.elite_count(config.pool_size, config.elite_fraction)
    individuals = [creator.BenchIndividual(row) for row in pop.tolist()]
    for ind, f in zip(individuals, fitness, strict=True):
        ind.fitness.values = (float(f),)
    nxt = [creator.BenchIndividual(ind) for ind in tools.selBest(individuals, n_elite)]
    children = n - n_elite
    bred = min(children, breed_cap)
    t_breed = time.perf_counter()
    parents = tools.selRoulette(individuals, 2 * bred)
    for a, b in zip(parents[::2], parents[1::2], strict=True):
        child, other = creator.BenchIndividual(a), creator.BenchIndividual(b)
        tools.cxTwoPoint(child, other)
        tools.mutGaussian(child, mu=0.0, sigma=config.mutation_sigma, indpb=config.mutation_prob)
        nxt.append(child)
    extra = (time.perf_counter() - t_breed) * (children / bred - 1 if bred else 0.0)
    nxt += nxt[n_elite : n_elite + children - bred]  # keep the pool size
    return nxt, extra


def timed(fn: Callable[[], None]) -> Callable[[], float]:
    def run() -> float:
        t0 = time.perf_counter()
        fn()
        return time.perf_counter() - t0

    return run


def repeat(fn: Callable[[], float], repeats: int, warmup: bool = True) -> tuple[float, float]:
    """(best, median) of `repeats` timings, after one warm-up call."""
    if warmup:
        fn()
    times = [fn() for _ in range(repeats)]
    return min(times), float(np.median(times))


def speed(sizes: list[int], repeats: int, som_cap: int, breed_cap: int) -> None:
    print("One HMHE generation (SOM-corner selection + estimation + breeding), best of repeats")
    print(
        f"{'pool':>7} {'ours ms':>9} {'(median)':>9} {'MiniSom+DEAP ms':>16} {'ratio':>7}  target"
    )
    for n in sizes:
        config = EvolutionConfig(pool_size=n)
        ours_reps = max(3, repeats * (40 if n <= 100 else 4 if n <= 2000 else 1))
        o_best, o_med = repeat(timed(ours(config, seed=1)), ours_reps)
        n_child = n - hmhe.elite_count(n, config.elite_fraction)
        exact = config.som_epochs * n <= som_cap and n_child <= breed_cap
        small = n <= 100  # the baseline takes seconds per generation beyond that
        b_best, _ = repeat(baseline(config, 1, som_cap, breed_cap), repeats if small else 1, small)
        target = TARGETS_MS.get(n)
        note = "" if exact else "(baseline extrapolated) "
        if target is not None:
            note += f"< {target:g} ms {'ok' if o_best * 1e3 < target else 'MISSED'}"
        print(
            f"{n:>7} {o_best * 1e3:>9.2f} {o_med * 1e3:>9.2f} {b_best * 1e3:>16.1f} "
            f"{b_best / o_best:>6.1f}x  {note}"
        )


def spread_and_coverage(pool: int, pools: int) -> None:
    print(
        f"\nRepresentatives of {pools} uniform pools of {pool} genes "
        f"in [-1, 1]^{GENOME_LENGTH} (7 picks)"
    )
    print(f"{'method':>12} {'spread':>8} {'x random':>9} {'coverage':>9} {'x random':>9} {'ms':>7}")
    results: dict[str, tuple[float, float, float]] = {}
    for method in hmhe.SELECTION_METHODS:
        spread, cover, took = [], [], []
        for seed in range(pools):
            genes = np.random.default_rng(seed).uniform(-1, 1, (pool, GENOME_LENGTH))
            t0 = time.perf_counter()
            idx = hmhe.select_representatives(genes, 7, method, np.random.default_rng(seed + 1))
            took.append(time.perf_counter() - t0)
            spread.append(hmhe.representative_spread(genes, idx))
            cover.append(hmhe.representative_coverage(genes, idx))
        results[method] = (float(np.mean(spread)), float(np.mean(cover)), float(np.median(took)))
    rs, rc, _ = results["random"]
    for method, (s, c, t) in results.items():
        print(f"{method:>12} {s:>8.3f} {s / rs:>8.2f}x {c:>9.3f} {c / rc:>8.2f}x {t * 1e3:>7.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[35, 1000, 10_000])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument(
        "--som-cap",
        type=int,
        default=30_000,
        help="MiniSom updates timed per generation before scaling linearly",
    )
    parser.add_argument(
        "--breed-cap",
        type=int,
        default=1_000,
        help="DEAP children timed per generation before scaling linearly",
    )
    parser.add_argument(
        "--blas-threads",
        default="0",
        help="BLAS threads for both pipelines, as --blas-threads=N (0: the library default)",
    )
    args = parser.parse_args()
    threads = os.environ.get("OPENBLAS_NUM_THREADS", "library default")
    print(
        f"numpy {np.__version__}, Python {platform.python_version()}, {platform.machine()}, "
        f"{os.cpu_count()} CPUs, BLAS threads: {threads}"
    )
    speed(args.sizes, args.repeats, args.som_cap, args.breed_cap)
    spread_and_coverage(35, 50)
    spread_and_coverage(1000, 5)


if __name__ == "__main__":
    main()

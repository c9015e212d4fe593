"""Breeding the next pool (paper §3.4): elitism, roulette wheel, multipoint crossover, biased
mutation, gene bounds.

With `config.no_selection` (the no-selection control) the elites are a seeded uniform draw from
the pool instead of the fittest; the caller passes equal fitness, so the roulette is uniform too.

The next pool is laid out elites first (best first; equal fitness keeps pool order), then the
children. Each child has two roulette-drawn parents (drawn independently, so a fit gene may mate
with itself), takes its loci alternately from parent a and parent b between k random cut points
(k = `crossover_points`; with k = 0 it copies parent a), then every locus independently mutates
with probability `mutation_prob` by adding N(0, mutation_sigma²), and is finally brought back into
[gene_low, gene_high] by reflection or clipping. Elites are copied bit-exactly, never mutated.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hmhe.config import BOUND_HANDLING, EvolutionConfig


@dataclass(frozen=True)
class Offspring:
    """The next pool and where each of its genes came from in the current one."""

    genes: np.ndarray  # (N, L) the next pool
    parent_a: np.ndarray  # (N,) int: index in the current pool (the elite itself for a copy)
    parent_b: np.ndarray  # (N,) int: second parent, -1 for an elite copy or a 0-point crossover
    elite: np.ndarray  # (N,) bool over the CURRENT pool: kept unchanged into the next one
    mutated: np.ndarray  # (N, L) bool: loci of the next pool changed by mutation


def elite_count(pool_size: int, fraction: float) -> int:
    """round-half-up(fraction · N), at least 1 when fraction > 0, at most N.

    Round half up, not Python's round-half-even, so that 40 % of a pool of 5 keeps 2 and the
    rule reads the same to everyone: 40 % of 7 keeps 3, of 35 keeps 14.
    """
    if fraction <= 0:
        return 0
    return int(min(pool_size, max(1, np.floor(fraction * pool_size + 0.5))))


def roulette(fitness: np.ndarray, size: int, rng: np.random.Generator) -> np.ndarray:
    """`size` indices drawn with replacement, P(i) = f_i / Σ f; uniform when every f_i is 0."""
    fitness = np.asarray(fitness, dtype=float)
    if np.any(fitness < 0) or not np.all(np.isfinite(fitness)):
        raise ValueError("fitness: roulette selection needs finite, non-negative fitness")
    total = fitness.sum()
    p = fitness / total if total > 0 else np.full(fitness.size, 1.0 / fitness.size)
    cdf = np.cumsum(p)
    cdf[-1] = 1.0
    # side="right" so a draw can never land on a zero-width (zero-fitness) slot.
    return np.searchsorted(cdf, rng.random(size), side="right").astype(np.int64)


def crossover_masks(n: int, length: int, points: int, rng: np.random.Generator) -> np.ndarray:
    """(n, length) bool, True where a child takes parent b: `points` distinct cuts in 1..L-1.

    Locus j comes from parent b when an odd number of cuts lie at or before j.
    """
    if points == 0:
        return np.zeros((n, length), dtype=bool)
    cuts = np.argsort(rng.random((n, length - 1)), axis=1)[:, :points] + 1
    marks = np.zeros((n, length + 1), dtype=np.int64)
    np.put_along_axis(marks, cuts, 1, axis=1)
    return (np.cumsum(marks[:, :length], axis=1) % 2).astype(bool)


def apply_bounds(genes: np.ndarray, low: float, high: float, mode: str) -> np.ndarray:
    """Bring genes into [low, high]: "clip", or "reflect" (mirror at the bounds, repeatedly)."""
    if mode == "clip":
        clipped: np.ndarray = np.clip(genes, low, high)
        return clipped
    if mode == "reflect":
        width = high - low
        folded = np.mod(genes - low, 2.0 * width)
        reflected = low + width - np.abs(folded - width)
        # Only touch loci that are out of bounds: the fold is not bit-exact for inside values.
        return np.where((genes < low) | (genes > high), reflected, genes)
    raise ValueError(f"bound_handling: must be {' or '.join(BOUND_HANDLING)}, got {mode!r}")


def breed(
    population: np.ndarray,
    fitness: np.ndarray,
    config: EvolutionConfig,
    rng: np.random.Generator,
) -> Offspring:
    """The next pool from `population` (N, L) with `fitness` (N,)."""
    population = np.asarray(population, dtype=float)
    n, length = population.shape
    n_elite = elite_count(n, config.elite_fraction)
    if config.no_selection:
        # The control: which genes survive must not depend on the ratings, nor on pool order
        # (elites sit first, so a stable sort of equal fitness would keep the same ones forever).
        order = rng.permutation(n)
    else:
        order = np.argsort(-np.asarray(fitness, dtype=float), kind="stable")
    elites = order[:n_elite]
    n_child = n - n_elite
    pa = roulette(fitness, n_child, rng)
    pb = roulette(fitness, n_child, rng)
    take_b = crossover_masks(n_child, length, config.crossover_points, rng)
    children = np.where(take_b, population[pb], population[pa])
    mutated_child = rng.random((n_child, length)) < config.mutation_prob
    children[mutated_child] += rng.normal(0.0, config.mutation_sigma, int(mutated_child.sum()))
    children = apply_bounds(children, config.gene_low, config.gene_high, config.bound_handling)
    if config.crossover_points == 0:
        pb = np.full(n_child, -1, dtype=np.int64)
    elite_mask = np.zeros(n, dtype=bool)
    elite_mask[elites] = True
    mutated = np.zeros((n, length), dtype=bool)
    mutated[n_elite:] = mutated_child
    return Offspring(
        genes=np.concatenate([population[elites], children]),
        parent_a=np.concatenate([elites, pa]).astype(np.int64),
        parent_b=np.concatenate([np.full(n_elite, -1), pb]).astype(np.int64),
        elite=elite_mask,
        mutated=mutated,
    )

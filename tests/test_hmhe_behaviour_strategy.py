"""HMHE in behaviour space: the strategy takes the pool's features through `observe_behaviour`,
keeps them in its state and record, and estimates and selects with them."""

from __future__ import annotations

import numpy as np
import pytest

from hmhe import BehaviourPending, EvolutionConfig, make_strategy, strategy_from_state_dict
from hmhe.behaviour import standardise

NAMES = ("a", "b", "c")


def _features(genes: np.ndarray) -> np.ndarray:
    """A behaviour that depends on the genes smoothly (what a background run would see)."""
    return np.stack([genes[:, :4].sum(1), np.tanh(genes[:, 4:8].sum(1)), genes[:, 8] ** 2], 1)


def _liking(features: np.ndarray) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-features[:, 0]))


def _run(config: EvolutionConfig, generations: int = 3, seed: int = 4) -> list:
    s = make_strategy("hmhe", config, seed=seed)
    for _ in range(generations):
        f = _features(np.asarray(s.population))
        s.observe_behaviour(f, NAMES)
        s.tell(_liking(f[s.ask()]))
    return s.history


def test_estimation_in_behaviour_needs_features_and_uses_them() -> None:
    s = make_strategy("hmhe", EvolutionConfig(estimation_space="behaviour"), seed=1)
    picks = s.ask()  # selection stays in genome space: no features needed yet
    assert s.behaviour_due and not s.behaviour_before_ask
    with pytest.raises(BehaviourPending):
        s.tell(np.full(len(picks), 0.5))
    assert s.generation == 0  # refused, nothing changed
    f = _features(np.asarray(s.population))
    s.observe_behaviour(f, NAMES)
    record = s.tell(_liking(f[picks]))
    unrated = record.estimated
    # The estimates follow the liking the features carry, unlike the genome-space estimate.
    rho = np.corrcoef(
        np.argsort(np.argsort(record.fitness[unrated])), np.argsort(np.argsort(_liking(f)[unrated]))
    )[0, 1]
    assert rho > 0.5
    assert record.features.shape == (35, 3) and np.array_equal(record.features, f)
    assert np.isnan(record.estimate_sd[~unrated]).all()
    assert np.isfinite(record.estimate_sd[unrated]).all()
    assert not s.behaviour_due or s.behaviour is None


def test_selection_in_behaviour_waits_for_features_and_spreads_them() -> None:
    config = EvolutionConfig(selection_space="behaviour", selection="maximin")
    s = make_strategy("hmhe", config, seed=2)
    assert not s.behaviour_before_ask  # the first generation is selected over weight vectors
    first = s.ask()
    s.observe_behaviour(_features(np.asarray(s.population)), NAMES)
    assert np.array_equal(s.ask(), first)  # features seen after the ask do not change it
    s.tell(np.full(7, 0.5))
    assert s.behaviour_before_ask
    with pytest.raises(BehaviourPending):
        s.ask()
    f = _features(np.asarray(s.population))
    s.observe_behaviour(f, NAMES)
    picks = s.ask()
    z = standardise(f, f)[0]
    genome = make_strategy("hmhe", EvolutionConfig(selection="maximin"), seed=2)
    genome.tell(np.full(7, 0.5))  # the same second pool, selected over weight vectors
    assert np.array_equal(genome.population, s.population)
    genome_picks = genome.ask()

    def spread(idx: np.ndarray) -> float:
        d = np.linalg.norm(z[idx][:, None] - z[idx][None], axis=-1)
        return float(d[np.triu_indices(len(idx), 1)].min())

    assert spread(picks) > spread(genome_picks)


def test_state_round_trip_keeps_observed_features_and_continues_bit_identically() -> None:
    config = EvolutionConfig(estimation_space="behaviour", selection_space="behaviour")
    a = make_strategy("hmhe", config, seed=3)
    a.observe_behaviour(_features(np.asarray(a.population)), NAMES)
    a.tell(np.full(7, 0.5))
    a.observe_behaviour(_features(np.asarray(a.population)), NAMES)
    b = strategy_from_state_dict(a.state_dict())
    assert np.array_equal(a.ask(), b.ask())
    ratings = np.linspace(0.1, 0.9, 7)
    ra, rb = a.tell(ratings), b.tell(ratings)
    assert ra == rb and np.array_equal(a.population, b.population)
    c = strategy_from_state_dict(a.state_dict())
    assert c.behaviour_names == NAMES and c.behaviour is None and c.behaviour_due


def test_observe_refuses_bad_features_and_changes_nothing() -> None:
    s = make_strategy("hmhe", EvolutionConfig(estimation_space="behaviour"), seed=5)
    good = _features(np.asarray(s.population))
    for bad, names in (
        (good[:10], NAMES),
        (np.where(np.eye(35, 3) > 0, np.nan, good), NAMES),
        (good, ("a", "b")),
    ):
        with pytest.raises(ValueError, match="features"):
            s.observe_behaviour(bad, names)
        assert s.behaviour is None
    s.observe_behaviour(good, NAMES)
    with pytest.raises(ValueError, match="already observed"):
        s.observe_behaviour(good, NAMES)
    s.tell(np.full(7, 0.5))
    with pytest.raises(ValueError, match="names"):
        s.observe_behaviour(_features(np.asarray(s.population)), ("x", "y", "z"))


def test_half_life_discounts_old_ratings() -> None:
    """The same features rated high long ago and low now: a short half-life follows the new."""

    def last_estimates(half_life: float | None) -> float:
        config = EvolutionConfig(estimation_space="behaviour", rating_half_life=half_life)
        s = make_strategy("hmhe", config, seed=6)
        for g in range(4):
            f = _features(np.asarray(s.population))
            s.observe_behaviour(f, NAMES)
            s.tell(np.full(7, 0.9 if g < 3 else 0.1))
        record = s.history[-1]
        return float(record.fitness[record.estimated].mean())

    assert last_estimates(0.5) < last_estimates(None) - 0.1


def test_paper_config_and_plain_iec_need_no_features_and_journal_as_before() -> None:
    paper = make_strategy("hmhe", EvolutionConfig(), seed=7)
    assert not paper.behaviour_due
    state = paper.state_dict()
    assert "behaviour" not in state and "behaviour_names" not in state
    paper.tell(np.full(7, 0.5))
    assert "features" not in paper.history[0].to_dict()
    assert "estimate_sd" not in paper.history[0].to_dict()
    config = EvolutionConfig(
        estimation_space="behaviour", selection_space="behaviour", trust_kappa=1.0, selection="ucb"
    )
    iec = make_strategy("iec", config, seed=7)
    assert iec.config == EvolutionConfig.iec()
    assert not iec.behaviour_due


def test_behaviour_runs_are_deterministic() -> None:
    config = EvolutionConfig(estimation_space="behaviour", selection_space="behaviour")
    assert _run(config) == _run(config)


def test_ucb_selection_asks_about_the_genes_expected_best_and_spreads_them() -> None:
    from hmhe.behaviour_selection import upper_confidence_picks

    config = EvolutionConfig(
        estimation_space="behaviour", selection_space="behaviour", selection="ucb", ucb_kappa=0.0
    )
    s = make_strategy("hmhe", config, seed=8)
    f = _features(np.asarray(s.population))
    s.observe_behaviour(f, NAMES)
    s.tell(_liking(f[s.ask()]))  # generation 0: the SOM (nothing rated yet)
    f = _features(np.asarray(s.population))
    s.observe_behaviour(f, NAMES)
    picks = s.ask()
    liking = _liking(f)
    # The picks are liked better than the pool is on average (the estimate follows the liking).
    assert liking[picks].mean() > liking.mean()
    # Spread: a near-copy of a pick is not picked while farther genes score nearly as well.
    z = np.array([[0.0, 0.0], [0.01, 0.0], [3.0, 0.0], [0.0, 3.0]])
    chosen = upper_confidence_picks(z, np.array([0.9, 0.89, 0.5, 0.4]), np.zeros(4), 2, 0.0)
    assert chosen.tolist() == [0, 2]
    with pytest.raises(ValueError, match="selection"):
        EvolutionConfig(selection="ucb")

"""hmhe.behaviour: estimates of unrated genes from behaviour features, on synthetic data."""

from __future__ import annotations

import inspect

import numpy as np
import pytest
from scipy.stats import spearmanr

from hmhe.behaviour import (
    BEHAVIOUR_ESTIMATORS,
    drift_weights,
    estimate_in_behaviour,
    standardise,
)


def liking(x: np.ndarray) -> np.ndarray:
    """A smooth, monotone function of columns 0 and 1 only."""
    out: np.ndarray = 1.0 / (1.0 + np.exp(-(1.5 * x[:, 0] - np.tanh(2.0 * x[:, 1]))))
    return out


def rho(a: np.ndarray, b: np.ndarray) -> float:
    return float(spearmanr(a, b).statistic)


def test_the_default_method_is_listed_first() -> None:
    default = inspect.signature(estimate_in_behaviour).parameters["method"].default
    assert default == BEHAVIOUR_ESTIMATORS[0]
    assert set(BEHAVIOUR_ESTIMATORS) == {"gp", "ridge", "knn", "kernel"}


def test_drift_weights_halve_every_half_life() -> None:
    ages = np.array([0, 1, 2, 3])
    assert drift_weights(ages, 1.0) == pytest.approx([1.0, 0.5, 0.25, 0.125])
    assert drift_weights(ages, 2.0)[1] == pytest.approx(2.0**-0.5)
    assert np.array_equal(drift_weights(ages, None), np.ones(4))


@pytest.mark.parametrize(
    ("ages", "half_life", "name"),
    [([0, -1], 1.0, "ages"), ([0, np.nan], 1.0, "ages"), ([0, 1], 0.0, "half_life")],
)
def test_drift_weights_refuse_bad_input(ages: list[float], half_life: float, name: str) -> None:
    with pytest.raises(ValueError, match=f"^{name}"):
        drift_weights(np.array(ages), half_life)


def test_standardise_uses_the_reference_rows_and_zeroes_constant_columns() -> None:
    rng = np.random.default_rng(0)
    ref = np.column_stack([rng.normal(3.0, 2.0, 50), np.full(50, 7.0)])
    other = np.array([[3.0, 7.0], [5.0, 9.0]])
    z_ref, z_other = standardise(ref, ref, other)
    assert z_ref[:, 0].mean() == pytest.approx(0.0, abs=1e-12)
    assert z_ref[:, 0].std() == pytest.approx(1.0)
    assert np.array_equal(z_ref[:, 1], np.zeros(50))
    assert np.array_equal(z_other[:, 1], np.zeros(2))  # constant in the reference: 0 everywhere
    expected = (other[:, 0] - ref[:, 0].mean()) / ref[:, 0].std()
    assert z_other[:, 0] == pytest.approx(expected)


@pytest.mark.parametrize("method", BEHAVIOUR_ESTIMATORS)
def test_relevance_learning_finds_the_two_relevant_features(method: str) -> None:
    # 2 relevant columns among 13 (11 of noise): learning relevance must rank the unrated genes
    # better than treating every column alike, over several data sets.
    with_relevance, without = [], []
    for seed in range(10):
        rng = np.random.default_rng(seed)
        rated, query = rng.normal(size=(20, 13)), rng.normal(size=(28, 13))
        for flag, out in ((True, with_relevance), (False, without)):
            mean, _ = estimate_in_behaviour(
                query, rated, liking(rated), np.ones(20), method, relevance=flag
            )
            out.append(rho(mean, liking(query)))
    assert np.mean(with_relevance) > 0.7
    assert np.mean(with_relevance) > np.mean(without) + 0.02


@pytest.mark.parametrize("method", BEHAVIOUR_ESTIMATORS)
def test_discounted_old_ratings_give_way_to_new_ones(method: str) -> None:
    # The same 12 genes rated twice: long ago the opposite way round, now rising with column 0.
    rng = np.random.default_rng(1)
    genes = np.column_stack([np.linspace(-2.0, 2.0, 12), rng.normal(size=12)])
    now = np.linspace(0.1, 0.9, 12)
    features = np.vstack([genes, genes])
    ratings = np.concatenate([1.0 - now, now])
    query = np.column_stack([np.linspace(-1.8, 1.8, 10), np.zeros(10)])
    target = np.interp(query[:, 0], genes[:, 0], now)
    aged = drift_weights(np.repeat([6, 0], 12), 1.0)
    discounted, _ = estimate_in_behaviour(query, features, ratings, aged, method)
    equal, _ = estimate_in_behaviour(query, features, ratings, np.ones(24), method)
    assert rho(discounted, target) > 0.8
    assert np.abs(discounted - target).mean() < 0.5 * np.abs(equal - target).mean()


@pytest.mark.parametrize("method", ["gp", "ridge"])
def test_posterior_sd_is_larger_far_from_the_rated_genes(method: str) -> None:
    rng = np.random.default_rng(2)
    rated = rng.normal(size=(15, 3))
    ratings = np.clip(liking(rated), 0.0, 1.0)
    query = np.array([[0.1, 0.0, -0.1], [6.0, -6.0, 6.0]])
    _, sd = estimate_in_behaviour(query, rated, ratings, np.ones(15), method)
    assert 0.0 < sd[0] < sd[1]


def test_means_are_clipped_to_the_rating_scale() -> None:
    # Ratings rising linearly along the one feature: ridge extrapolates past 0 and 1 far out.
    rated = np.linspace(-1.0, 1.0, 9)[:, None]
    ratings = np.linspace(0.1, 0.9, 9)
    mean, _ = estimate_in_behaviour(np.array([[-20.0], [20.0]]), rated, ratings, np.ones(9))
    assert mean == pytest.approx([0.0, 1.0])


@pytest.mark.parametrize("method", BEHAVIOUR_ESTIMATORS)
def test_a_constant_feature_changes_nothing(method: str) -> None:
    rng = np.random.default_rng(3)
    rated, query = rng.normal(size=(12, 4)), rng.normal(size=(8, 4))
    ratings, weights = liking(rated), np.linspace(0.3, 1.0, 12)
    mean, sd = estimate_in_behaviour(query, rated, ratings, weights, method)
    padded = [np.column_stack([a, np.full(len(a), 2.5)]) for a in (rated, query)]
    mean_c, sd_c = estimate_in_behaviour(padded[1], padded[0], ratings, weights, method)
    assert np.all(np.isfinite(mean_c)) and np.all(np.isfinite(sd_c))
    assert mean_c == pytest.approx(mean)
    assert sd_c == pytest.approx(sd)


@pytest.mark.parametrize("method", BEHAVIOUR_ESTIMATORS)
def test_one_rating_is_every_estimate(method: str) -> None:
    rng = np.random.default_rng(4)
    mean, sd = estimate_in_behaviour(
        rng.normal(size=(5, 13)), rng.normal(size=(1, 13)), np.array([0.7]), np.array([0.5]), method
    )
    assert mean == pytest.approx(np.full(5, 0.7))
    assert np.all(np.isfinite(sd)) and np.all(sd >= 0)


@pytest.mark.parametrize("method", BEHAVIOUR_ESTIMATORS)
def test_shapes_range_and_determinism(method: str) -> None:
    rng = np.random.default_rng(5)
    rated, query = rng.normal(size=(30, 13)), 4.0 * rng.normal(size=(28, 13))
    ratings, weights = rng.uniform(0.0, 1.0, 30), drift_weights(np.arange(30) // 7, 2.0)
    before = [a.copy() for a in (rated, query, ratings, weights)]
    first = estimate_in_behaviour(query, rated, ratings, weights, method)
    second = estimate_in_behaviour(query, rated, ratings, weights, method)
    for a, b in zip(first, second, strict=True):
        assert a.shape == (28,) and np.array_equal(a, b)
    assert np.all((first[0] >= 0) & (first[0] <= 1))
    assert np.all(first[1] >= 0)
    for a, b in zip(before, (rated, query, ratings, weights), strict=True):
        assert np.array_equal(a, b)  # inputs untouched
    empty = estimate_in_behaviour(query[:0], rated, ratings, weights, method)
    assert empty[0].shape == (0,) and empty[1].shape == (0,)


GOOD = {
    "query": np.zeros((2, 3)),
    "features": np.ones((4, 3)) * np.arange(4)[:, None],
    "ratings": np.array([0.1, 0.4, 0.6, 0.9]),
    "weights": np.ones(4),
}


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("query", np.zeros((2, 4))),
        ("query", np.zeros(3)),
        ("query", np.full((2, 3), np.nan)),
        ("features", np.zeros((0, 3))),
        ("features", np.full((4, 3), np.inf)),
        ("ratings", np.array([0.1, 0.4, 0.6])),
        ("ratings", np.array([0.1, 0.4, 0.6, 1.2])),
        ("weights", np.array([1.0, 1.0, 0.0, 1.0])),
        ("weights", np.array([1.0, 1.0, 2.0, 1.0])),
        ("method", "paper"),
        ("k", 0),
    ],
)
def test_bad_input_names_the_argument(name: str, value: object) -> None:
    kwargs: dict[str, object] = {**GOOD, name: value}
    if name == "features" and np.shape(value)[0] == 0:
        kwargs["ratings"] = kwargs["weights"] = np.zeros(0)
    with pytest.raises(ValueError, match=f"^{name} "):
        estimate_in_behaviour(**kwargs)  # type: ignore[arg-type]

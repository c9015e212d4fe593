"""EvolutionConfig: defaults, dict round-trip, and refusal of impossible settings by field name."""

from __future__ import annotations

import dataclasses
import json

import pytest

from hmhe import EvolutionConfig


def test_defaults_follow_the_paper() -> None:
    c = EvolutionConfig()
    assert (c.pool_size, c.n_rated, c.elite_fraction, c.mutation_prob) == (35, 7, 0.4, 0.01)
    assert (c.crossover_points, c.init_low, c.init_high) == (2, -1.0, 1.0)
    assert (c.selection, c.estimator, c.estimation_pool) == ("som-corners", "paper", "generation")
    iec = EvolutionConfig.iec()
    assert (iec.pool_size, iec.n_rated) == (7, 7)


def test_dict_round_trip_through_json() -> None:
    c = EvolutionConfig(pool_size=50, estimator="idw", kernel_bandwidth=0.3, som_radius=2)
    back = EvolutionConfig.from_dict(json.loads(json.dumps(c.to_dict())))
    assert back == c
    assert EvolutionConfig.from_dict({}) == EvolutionConfig()


def test_ints_are_accepted_where_floats_are_due() -> None:
    c = EvolutionConfig.from_dict({"mutation_sigma": 1, "gene_low": -2, "gene_high": 2})
    assert isinstance(c.mutation_sigma, float) and c.gene_low == -2.0


def test_frozen() -> None:
    with pytest.raises(dataclasses.FrozenInstanceError):
        EvolutionConfig().pool_size = 3  # type: ignore[misc]


def test_unknown_key_is_refused_by_name() -> None:
    with pytest.raises(ValueError, match="^pool_sise: unknown"):
        EvolutionConfig.from_dict({"pool_sise": 35})


@pytest.mark.parametrize(
    ("settings", "field"),
    [
        ({"pool_size": 5}, "pool_size"),  # smaller than n_rated
        ({"pool_size": 0, "n_rated": 0}, "pool_size"),
        ({"n_rated": 0}, "n_rated"),
        ({"mutation_sigma": -0.1}, "mutation_sigma"),
        ({"elite_fraction": 1.5}, "elite_fraction"),
        ({"elite_fraction": -0.1}, "elite_fraction"),
        ({"mutation_prob": 2.0}, "mutation_prob"),
        ({"estimator": "magic"}, "estimator"),
        ({"selection": "corners"}, "selection"),
        ({"estimation_pool": "all"}, "estimation_pool"),
        ({"bound_handling": "wrap"}, "bound_handling"),
        ({"crossover_points": 28}, "crossover_points"),
        ({"crossover_points": -1}, "crossover_points"),
        ({"init_low": 1.0, "init_high": 0.0}, "init_high"),
        ({"gene_low": 0.0, "gene_high": -1.0}, "gene_high"),
        ({"gene_low": -0.5}, "init_low"),  # initial range outside the bounds
        ({"som_radius": 0}, "som_radius"),
        ({"som_radius": 1, "n_rated": 8, "pool_size": 10}, "som_radius"),  # 7 neurons < 8
        ({"som_epochs": 0}, "som_epochs"),
        ({"som_sigma_end": 0.0}, "som_sigma_end"),
        ({"som_sigma_start": -1.0}, "som_sigma_start"),
        ({"pool_size": "35"}, "pool_size"),
        ({"pool_size": True}, "pool_size"),
        ({"pool_size": 35.5}, "pool_size"),
        ({"mutation_sigma": float("nan")}, "mutation_sigma"),
        ({"mutation_sigma": None}, "mutation_sigma"),
        ({"shuffle_presentation": 1}, "shuffle_presentation"),
        ({"knn_k": 0}, "knn_k"),
        ({"idw_power": 0}, "idw_power"),
        ({"kernel_bandwidth": 0.0}, "kernel_bandwidth"),
    ],
)
def test_impossible_values_name_the_field(settings: dict, field: str) -> None:
    with pytest.raises(ValueError, match=f"^{field}:"):
        EvolutionConfig.from_dict(settings)


def test_for_condition_equalises_the_rating_workload() -> None:
    c = EvolutionConfig(pool_size=35, n_rated=5)
    assert c.for_condition("hmhe") is c
    assert c.for_condition("iec") == dataclasses.replace(c, pool_size=5)
    with pytest.raises(ValueError, match="^condition"):
        c.for_condition("ga")


def test_som_corners_only_needs_enough_neurons() -> None:
    # n_rated other than 7 is fine as long as the patch has that many neurons
    assert EvolutionConfig(n_rated=10, som_radius=2).n_rated == 10
    assert EvolutionConfig(n_rated=10, som_radius=1, selection="random").n_rated == 10


@pytest.mark.parametrize(
    ("name", "value"),
    [("som_radius", 200), ("som_radius", 13), ("pool_size", 10_001), ("som_epochs", 10**6)],
)
def test_sizes_are_bounded_by_what_a_session_can_run(name: str, value: int) -> None:
    """A radius of 200 once asked numpy for 217 GiB: a one-line refusal instead."""
    with pytest.raises(ValueError, match=rf"^{name}: must be in 1\.\.\d+, got {value}$"):
        EvolutionConfig(**{name: value})

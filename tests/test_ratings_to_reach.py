"""Ratings needed to reach plain IEC's final true score: the pairing, the first generation that
reaches it, the summary, and the elites' true score after every generation from a store."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from console.analysis.ground_truth import ground_truth
from console.analysis.method_comparison import reach_measures
from console.analysis.ratings_to_reach import ratings_to_reach, reach_summary
from console.config import ExperimentConfig
from console.export import load_study
from console.run.headless import run_session


def _trajectory(rows: list[tuple[str, int, str, list[float]]]) -> pd.DataFrame:
    """(participant, study seed, method, elite true score per generation) -> a trajectory."""
    out = []
    for participant, seed, method, scores in rows:
        for g, score in enumerate(scores):
            out.append(
                {
                    "session_id": f"{participant}-{seed}-{method}",
                    "participant_id": participant,
                    "sweep": "s",
                    "study_seed": seed,
                    "method": method,
                    "generation": g,
                    "generation_number": g + 1,
                    "ratings": 7 * (g + 1),
                    "elite_true_score": score,
                }
            )
    return pd.DataFrame(out).sample(frac=1.0, random_state=3)  # order must not matter


def test_ratings_to_reach_on_a_hand_built_trajectory() -> None:
    trajectory = _trajectory(
        [
            ("p1", 1, "iec", [0.5, 0.6, 0.7]),
            ("p1", 1, "hmhe", [0.4, 0.75, 0.6]),  # reaches 0.7 in generation 2
            ("p2", 1, "iec", [0.8, 0.5, 0.6]),  # IEC's final is 0.6: reached by its first
            ("p2", 1, "hmhe", [0.1, 0.2, 0.3]),  # never
            ("p3", 1, "iec", [0.3, 0.4, 0.5]),
            ("p3", 1, "hmhe", [0.5, 0.1, 0.1]),  # equal counts as reached
            ("p4", 1, "hmhe", [0.9, 0.9, 0.9]),  # no IEC session: not paired
            ("p1", 2, "hmhe", [0.9, 0.9, 0.9]),  # another study seed: another person
        ]
    )
    reach = ratings_to_reach(trajectory, "iec").set_index("session_id")
    assert set(reach.index) == {f"p{k}-1-{m}" for k in (1, 2, 3) for m in ("iec", "hmhe")}
    assert reach.loc["p1-1-hmhe", "baseline_final_score"] == 0.7
    assert reach.loc["p1-1-hmhe", "reached_generation"] == 2
    assert reach.loc["p1-1-hmhe", "ratings_to_reach"] == 14
    assert reach.loc["p1-1-iec", "ratings_to_reach"] == 21
    assert reach.loc["p2-1-iec", "ratings_to_reach"] == 7
    assert math.isnan(reach.loc["p2-1-hmhe", "ratings_to_reach"])
    assert pd.isna(reach.loc["p2-1-hmhe", "reached_generation"])
    assert reach.loc["p3-1-hmhe", "ratings_to_reach"] == 7
    summary = reach_summary(reach.reset_index()).set_index("method")
    hmhe, iec = summary.loc["hmhe"], summary.loc["iec"]
    assert hmhe["n_participants"] == 3 and hmhe["share_reached"] == pytest.approx(2 / 3)
    assert hmhe["median_ratings_to_reach"] == 14  # of 7, 14 and never
    assert hmhe["median_ratings_if_reached"] == 10.5
    assert iec["share_reached"] == 1 and iec["median_ratings_to_reach"] == 21  # of 21, 7, 21


def test_the_median_is_empty_when_half_never_reached() -> None:
    reach = pd.DataFrame(
        {"method": "hmhe", "baseline": "iec", "ratings_to_reach": [7.0, np.nan, 21.0, np.nan]}
    )
    row = reach_summary(reach).iloc[0]
    assert math.isnan(row["median_ratings_to_reach"])
    assert row["median_ratings_if_reached"] == 14 and row["share_reached"] == 0.5


@pytest.mark.slow
def test_elite_true_score_after_every_generation_from_a_store(tmp_path: Path) -> None:
    """The last generation's value is the final elites' true score with one trial (the same
    seeds), the ratings count up by n_rated, and HMHE is paired with IEC's session."""
    config = ExperimentConfig().with_overrides(
        {
            "evolution.pool_size": 10,
            "evolution.som_epochs": 5,
            "protocol.generations": 3,
            "protocol.trial_seconds": 1.0,
            "questionnaire.every": 0,
        }
    )
    for condition in ("hmhe", "iec"):
        run_session(tmp_path, "P01", condition, "approacher", config, seed=3)
    study = load_study(tmp_path)
    reached = reach_measures(study, "iec", seconds=1.0)
    trajectory = reached.trajectory.set_index(["session_id", "generation"])
    assert len(trajectory) == 2 * 3
    assert list(trajectory.loc["P01_hmhe", "ratings"]) == [7, 14, 21]
    final = ground_truth(study, trials_per_elite=1, seconds=1.0).sessions
    for sid, score in zip(final["session_id"], final["final_elite_score"], strict=True):
        assert trajectory.loc[(sid, 2), "elite_true_score"] == pytest.approx(score)
    assert trajectory["elite_true_score"].between(0, 1).all()
    reach = reached.reach.set_index("session_id")
    iec_final = trajectory.loc[("P01_iec", 2), "elite_true_score"]
    assert reach.loc["P01_hmhe", "baseline_final_score"] == iec_final
    assert 1 <= reach.loc["P01_iec", "reached_generation"] <= 3  # IEC reaches its own
    assert (
        reach.loc["P01_iec", "ratings_to_reach"] == 7 * reach.loc["P01_iec", "reached_generation"]
    )
    assert reach_measures(study, "iec no_selection=True", seconds=1.0).notes  # no such baseline

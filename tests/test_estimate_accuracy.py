"""Accuracy of the estimates per session: the paper's estimate recomputed is the one a paper
session ran, the later rating is the one the same genome got, the true score is a seeded
re-run, and rho / MAE are what an independent computation gives."""

from __future__ import annotations

import math
import statistics
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from console.analysis.estimate_accuracy import estimate_accuracy, estimate_rows, session_accuracy
from console.cli import main
from console.config import ExperimentConfig
from console.export import load_study
from console.run.headless import run_session

SMALL = {
    "evolution.pool_size": 10,
    "evolution.som_epochs": 5,
    "protocol.generations": 3,
    "protocol.trial_seconds": 1.0,
    "questionnaire.every": 0,
}
LOCI = [f"w{k:02d}" for k in range(28)]


@pytest.fixture(scope="module")
def store(tmp_path_factory) -> Path:
    """P01 runs HMHE with the paper's estimator and IEC; P02 HMHE with the estimates
    stretched to the ratings (`estimate_scale = "ratings"`)."""
    data = tmp_path_factory.mktemp("estimates") / "data"
    paper = ExperimentConfig().with_overrides(SMALL)
    stretched = paper.with_overrides({"evolution.estimate_scale": "ratings"})
    for condition in ("hmhe", "iec"):
        run_session(data, "P01", condition, "approacher", paper, seed=3)
    run_session(data, "P02", "hmhe", "approacher", stretched, seed=3)
    return data


@pytest.mark.slow
def test_the_paper_estimate_recomputed_is_what_a_paper_session_ran(store: Path) -> None:
    individuals = load_study(store).table("individuals")
    rows = estimate_rows(individuals)
    assert set(rows["session_id"]) == {"P01_hmhe", "P02_hmhe"}  # IEC estimates nothing
    paper = rows[rows["session_id"] == "P01_hmhe"]
    assert len(paper) == (10 - 7) * 3
    estimated = individuals[
        (individuals.session_id == "P01_hmhe") & (individuals.fitness_source == "estimated")
    ]
    assert np.array_equal(paper["estimate_as_run"].to_numpy(), estimated["fitness"].to_numpy())
    # bit for bit: the same genes, ratings and order the strategy used
    assert np.array_equal(paper["estimate_paper"].to_numpy(), paper["estimate_as_run"].to_numpy())
    stretched = rows[rows["session_id"] == "P02_hmhe"]
    assert not np.allclose(stretched["estimate_paper"], stretched["estimate_as_run"])
    # the stretch keeps the paper's ranks within a generation: the recomputation is the paper's
    for _, g in stretched.groupby("generation"):
        ranks = g["estimate_paper"].rank().to_numpy(), g["estimate_as_run"].rank().to_numpy()
        assert np.array_equal(*ranks)


def _later_rating_by_hand(individuals: pd.DataFrame, sid: str, g: int, i: int) -> float:
    s = individuals[individuals.session_id == sid]
    genome = s[(s.generation == g) & (s.individual == i)][LOCI].to_numpy()[0]
    later = s[(s.generation > g) & (s.fitness_source == "manual")]
    same = later[(later[LOCI].to_numpy() == genome).all(axis=1)]
    if same.empty:
        return math.nan
    return float(same.sort_values(["generation", "individual"]).iloc[0]["rating"])


@pytest.mark.slow
def test_later_ratings_true_scores_and_per_session_accuracy_from_a_store(store: Path) -> None:
    study = load_study(store)
    individuals = study.table("individuals")
    result = estimate_accuracy(study, truth_runs=1, seconds=1.0)
    genes = result.genes
    assert "P01_iec" not in {*genes.session_id, *result.sessions.session_id}
    for row in genes.itertuples():
        key = (row.session_id, row.generation, row.individual)
        expected = _later_rating_by_hand(individuals, *key)
        got = row.later_rating
        assert (math.isnan(expected) and math.isnan(got)) or got == expected
    assert genes["later_rating"].notna().any()
    assert genes["true_score"].between(0, 1).all()  # every estimated gene re-run
    # a genome estimated in several generations is re-run once: one score
    keyed = genes.merge(individuals[["session_id", "generation", "individual", *LOCI]])
    per_genome = keyed.groupby(["session_id", *LOCI])["true_score"].nunique()
    assert (per_genome == 1).all()
    again = estimate_accuracy(study, truth_runs=1, seconds=1.0)  # seeded: the same scores
    pd.testing.assert_frame_equal(genes, again.genes)
    by = result.sessions.set_index(["session_id", "reference", "estimator"])
    for sid, part in genes.groupby("session_id"):
        truth = part["true_score"].to_numpy(float)
        for estimator in ("as_run", "paper"):
            row = by.loc[(sid, "true_score", estimator)]
            estimate = part[f"estimate_{estimator}"].to_numpy(float)
            assert row["n_pairs"] == len(part)
            assert row["mean_abs_error"] == pytest.approx(np.mean(np.abs(estimate - truth)))
    summary = result.summary.set_index(["condition", "reference", "estimator", "measure"])
    mae = result.sessions[
        (result.sessions.reference == "true_score") & (result.sessions.estimator == "paper")
    ]["mean_abs_error"]
    assert summary.loc[("hmhe", "true_score", "paper", "mean_abs_error"), "mean"] == pytest.approx(
        mae.mean()
    )
    assert summary.loc[("hmhe", "true_score", "paper", "mean_abs_error"), "n"] == 2


def _ranks(values: list[float]) -> list[float]:
    """Ranks 1..n, ties given the mean of the ranks they span."""
    order = sorted(range(len(values)), key=lambda k: values[k])
    ranks = [0.0] * len(values)
    k = 0
    while k < len(order):
        j = k
        while j + 1 < len(order) and values[order[j + 1]] == values[order[k]]:
            j += 1
        for m in range(k, j + 1):
            ranks[order[m]] = (k + j) / 2 + 1
        k = j + 1
    return ranks


def test_rho_and_mae_per_session_equal_an_independent_computation() -> None:
    rng = np.random.default_rng(5)
    n = 12
    as_run = rng.uniform(size=n).round(2)  # rounded: some ties
    paper = rng.uniform(size=n).round(1)
    later = np.where(rng.uniform(size=n) < 0.4, np.nan, rng.uniform(size=n).round(2))
    truth = rng.uniform(size=n)
    genes = pd.DataFrame(
        {
            "session_id": ["s1"] * 8 + ["s2"] * 4,
            "participant_id": ["p1"] * 8 + ["p2"] * 4,
            "condition": "hmhe",
            "estimate_as_run": as_run,
            "estimate_paper": paper,
            "later_rating": later,
            "true_score": truth,
        }
    )
    got = session_accuracy(genes).set_index(["session_id", "reference", "estimator"])
    for sid, part in genes.groupby("session_id"):
        for reference in ("later_rating", "true_score"):
            for estimator in ("as_run", "paper"):
                pairs = [
                    (e, r)
                    for e, r in zip(part[f"estimate_{estimator}"], part[reference], strict=True)
                    if not math.isnan(r)
                ]
                row = got.loc[(sid, reference, estimator)]
                assert row["n_pairs"] == len(pairs)
                mae = statistics.mean(abs(e - r) for e, r in pairs) if pairs else math.nan
                assert row["mean_abs_error"] == pytest.approx(mae, nan_ok=True)
                if len(pairs) >= 3:
                    e, r = zip(*pairs, strict=True)
                    rho = statistics.correlation(_ranks(list(e)), _ranks(list(r)))
                    assert row["spearman_rho"] == pytest.approx(rho)
                else:
                    assert math.isnan(row["spearman_rho"])


def test_no_true_score_rows_without_re_runs_and_a_constant_estimate_has_no_rho() -> None:
    genes = pd.DataFrame(
        {
            "session_id": "s1",
            "participant_id": "p1",
            "condition": "hmhe",
            "estimate_as_run": [0.5] * 4,  # the no-selection control: every estimate equal
            "estimate_paper": [0.1, 0.2, 0.3, 0.4],
            "later_rating": [0.2, 0.1, 0.4, 0.3],
            "true_score": np.nan,
        }
    )
    got = session_accuracy(genes).set_index(["reference", "estimator"])
    assert set(got.index.get_level_values("reference")) == {"later_rating"}
    assert math.isnan(got.loc[("later_rating", "as_run"), "spearman_rho"])
    assert got.loc[("later_rating", "paper"), "spearman_rho"] == pytest.approx(0.6)


@pytest.mark.slow
def test_analyze_writes_the_estimate_accuracy_and_says_what_it_means(
    store: Path, tmp_path: Path
) -> None:
    out = tmp_path / "out"
    args = ["analyze", str(store), "--out", str(out), "--no-figures", "--elite-trials", "0"]
    assert main([*args, "--estimate-truth", "1"]) == 0
    sessions = pd.read_csv(out / "estimate_accuracy_sessions.csv")
    assert set(sessions.session_id) == {"P01_hmhe", "P02_hmhe"}
    assert set(sessions.reference) == {"later_rating", "true_score"}
    summary = pd.read_csv(out / "estimate_accuracy_summary.csv")
    report = (out / "report.md").read_text(encoding="utf-8")
    assert "## Accuracy of the estimates, per session" in report
    assert "Plain IEC rates every gene: its sessions have no" in report
    mae = summary[(summary.reference == "true_score") & (summary.measure == "mean_abs_error")]
    assert f"{mae['mean'].iloc[0]:.3g}" in report
    assert main([*args, "--estimate-truth", "-1", "--force"]) == 2

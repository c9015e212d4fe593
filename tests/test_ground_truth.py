"""Ground truth end to end: the score is stored and never steers the protocol; the
no-selection control keeps the rating budget; the diagnostics and true-score analysis read it;
the tuned config loads in run, simulate and sweep."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from console.analysis.estimator_diagnostics import estimate_correlations, estimator_measures
from console.analysis.ground_truth import final_elites, ground_truth, truth_comparison
from console.cli import main
from console.config import ExperimentConfig, load_config
from console.export import load_study
from console.run.headless import run_session

ROOT = Path(__file__).resolve().parents[1]
SMALL = {
    "evolution.pool_size": 10,
    "evolution.som_epochs": 5,
    "protocol.generations": 2,
    "protocol.trial_seconds": 1.0,
    "questionnaire.every": 0,
}
LIAR = (
    "from sim.participants import Approacher\n"
    "class Liar(Approacher):\n"
    "    def score(self, features):\n"
    "        return 1.0 - super().score(features)  # the opposite truth: must change nothing\n"
)


def _tables(data: Path, sid: str) -> dict[str, pd.DataFrame]:
    folder = data / "sessions" / sid
    out = {}
    for name in ("trials", "individuals", "generations"):
        frame = pd.read_parquet(folder / f"{name}.parquet")
        out[name] = frame.drop(columns=[c for c in frame if c.endswith("_at")])
    return out


@pytest.fixture(scope="module")
def two_truths(tmp_path_factory) -> tuple[Path, Path]:
    base = tmp_path_factory.mktemp("truth")
    (base / "lab_truth.py").write_text(LIAR)
    sys.path.insert(0, str(base))
    config = ExperimentConfig().with_overrides(SMALL)
    try:
        for subject, folder in (("approacher", "a"), ("lab_truth:Liar", "b")):
            for condition in ("hmhe", "iec"):
                run_session(base / folder, "P01", condition, subject, config, seed=3)
    finally:
        sys.path.remove(str(base))
        sys.modules.pop("lab_truth", None)
    return base / "a", base / "b"


@pytest.mark.slow
def test_score_is_stored_and_never_reaches_the_protocols_decisions(two_truths) -> None:
    a, b = two_truths
    for sid in ("P01_hmhe", "P01_iec"):
        ta, tb = _tables(a, sid), _tables(b, sid)
        score_a = ta["trials"].pop("participant_score")
        score_b = tb["trials"].pop("participant_score")
        assert score_a.between(0, 1).all() and score_a.notna().all()
        np.testing.assert_allclose(score_b, 1.0 - score_a)  # the other truth was stored...
        for name in ta:  # ...and everything else, ratings, estimates, elites, genes, is equal
            pd.testing.assert_frame_equal(ta[name], tb[name])


@pytest.mark.slow
def test_no_selection_keeps_the_rating_budget_and_uniform_fitness(tmp_path: Path) -> None:
    for flag in ("false", "true"):
        assert (
            main(
                [
                    "simulate",
                    "--participants",
                    "P01",
                    "--conditions",
                    "hmhe,iec",
                    "--generations",
                    "2",
                    "--trial-seconds",
                    "1",
                    "--seed",
                    "2",
                    "--set",
                    "evolution.pool_size=10",
                    "--set",
                    "evolution.som_epochs=5",
                    "--set",
                    "questionnaire.every=0",
                    "--set",
                    f"evolution.no_selection={flag}",
                    "--data",
                    str(tmp_path / flag),
                    "--quiet",
                ]  # fmt: skip
            )
            == 0
        )
    study_on, study_off = load_study(tmp_path / "true"), load_study(tmp_path / "false")
    trials_on, trials_off = study_on.table("trials"), study_off.table("trials")
    assert len(trials_on) == len(trials_off) == 2 * 2 * 7  # same ratings and trials
    ind = study_on.table("individuals")
    spread = ind.groupby(["session_id", "generation"])["fitness"].agg(np.ptp)
    assert (spread == 0).all()  # uniform fitness in every generation
    assert (study_off.table("individuals").groupby(["session_id", "generation"])["fitness"]
            .agg(np.ptp) > 0).all()  # fmt: skip
    cfg = study_on.sessions[0].meta["config"]["evolution"]
    assert cfg["no_selection"] is True


@pytest.mark.slow
def test_diagnostics_and_true_scores_from_a_store(two_truths) -> None:
    a, _ = two_truths
    study = load_study(a)
    ind = study.table("individuals")
    m = estimator_measures(ind).set_index(["condition", "generation"])
    hmhe0 = m.loc[("hmhe", 0)]
    manual = ind[(ind.condition == "hmhe") & (ind.generation == 0)]
    unrated = manual[manual.fitness_source != "manual"]
    assert hmhe0["estimate_sd"] == pytest.approx(unrated.fitness.std(ddof=1))
    assert hmhe0["unrated_roulette_mass"] == pytest.approx(
        unrated.fitness.sum() / manual.fitness.sum()
    )
    elites = manual[manual.elite]
    assert hmhe0["unrated_elite_share"] == pytest.approx((elites.fitness_source != "manual").mean())
    assert m.loc[("iec", 0)]["unrated_elite_share"] == 0
    truth = ground_truth(study, n_elites=2, seconds=1.0)
    s = truth.sessions.set_index("session_id")
    trials = study.table("trials")
    last = trials[trials.generation == 1].groupby("session_id").participant_score.mean()
    assert s.loc["P01_hmhe", "rated_true_score"] == pytest.approx(last["P01_hmhe"])
    assert s["final_elite_score"].between(0, 1).all()
    again = ground_truth(study, n_elites=2, seconds=1.0)  # seeded re-runs: the same scores
    pd.testing.assert_frame_equal(truth.sessions, again.sessions)
    assert len(final_elites(ind, 2)["P01_hmhe"]) == 2


def test_truth_comparison_pairs_participants_within_a_cell() -> None:
    sessions = pd.DataFrame(
        {
            "participant_id": ["p1", "p1", "p2", "p2", "p3", "p3"],
            "condition": ["hmhe", "iec"] * 3,
            "cell": [""] * 6,
            "rated_true_score": [0.6, 0.5, 0.7, 0.4, 0.5, 0.45],
            "final_elite_score": [0.5, 0.5, 0.6, 0.6, np.nan, 0.3],
        }
    )
    c = truth_comparison(sessions).set_index("measure")
    assert c.loc["rated_true_score", "n_pairs"] == 3
    assert c.loc["rated_true_score", "mean_diff"] == pytest.approx((0.1 + 0.3 + 0.05) / 3)
    assert c.loc["final_elite_score", "n_pairs"] == 2  # p3 has no elite score in hmhe


def test_estimate_correlations_per_generation() -> None:
    pairs = pd.DataFrame(
        {
            "condition": ["hmhe"] * 4,
            "generation": [0, 0, 0, 0],
            "estimate_as_run": [0.1, 0.2, 0.3, 0.4],
            "rating": [0.2, 0.1, 0.4, 0.3],
            "participant_score": [0.1, 0.2, 0.3, 0.4],
        }
    )
    c = estimate_correlations(pairs).set_index("reference")
    assert c.loc["later_rating", "spearman_rho"] == pytest.approx(0.6)
    assert c.loc["true_score", "spearman_rho"] == pytest.approx(1.0)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["hmhe-tuned.toml", "hmhe-behaviour.toml"])
def test_the_shipped_configs_load_in_run_simulate_and_sweep(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, name: str
) -> None:
    path = ROOT / "config" / name
    config = load_config(path)
    assert config.evolution != ExperimentConfig().evolution  # not the paper's method...
    assert ExperimentConfig().evolution.estimator == "paper"  # the default stays the paper's
    spec = tmp_path / "spec.toml"
    spec.write_text(
        f'[sweep]\nbase = "{path}"\nconditions = ["hmhe"]\nsubjects = ["keeper"]\n'
        "replicates = 1\nseed = 1\ngenerations = 1\ntrial_seconds = 1\n"
    )
    assert main(["sweep", str(spec), "--data", str(tmp_path / "sw"), "--dry-run"]) == 0
    args = ["--participants", "P01", "--conditions", "hmhe", "--generations", "1",
            "--trial-seconds", "1", "--set", "questionnaire.every=0", "--quiet"]  # fmt: skip
    assert main(["simulate", *args, "--config", str(path), "--data", str(tmp_path / "s")]) == 0
    meta = load_study(tmp_path / "s").sessions[0].meta
    assert meta["config"]["evolution"] == config.evolution.to_dict()
    from console.commands import run as run_command

    opened = {}
    monkeypatch.setattr(run_command, "require_terminal", lambda: None)
    monkeypatch.setattr(run_command, "run_app", lambda **kw: opened.update(kw) or 0)
    argv = ["run", "--participant", "P01", "--condition", "hmhe", "--config", str(path)]
    assert main([*argv, "--data", str(tmp_path / "r")]) == 0
    assert opened["protocol"].config.evolution == config.evolution
    opened["protocol"].close()


def test_compare_to_pairs_each_method_with_the_baseline_over_participants() -> None:
    from console.analysis.method_comparison import compare_to, method_label, method_summary

    assert method_label("hmhe", {"evolution.estimator": "gp"}) == "hmhe estimator=gp"
    rows = []
    for p, (iec, gp) in enumerate([(0.5, 0.7), (0.4, 0.5), (0.6, 0.55)]):
        for method, value in (("iec", iec), ("hmhe estimator=gp", gp)):
            rows.append(
                {"participant_id": f"p{p}", "subject": "keeper", "method": method}
                | dict.fromkeys(("final_elite_score", "rated_true_score", "final_rating"), value)
                | {"rated_gene_sd": 0.3, "pool_gene_sd": 0.3}
                | {"final_elite_score_sd": value / 10, "final_elite_runs": 9}
            )
    measures = pd.DataFrame(rows)
    c = compare_to(measures, "iec").set_index("measure").loc["final_elite_score"]
    assert c["n_pairs"] == 3 and c["wins"] == 2
    assert c["mean_diff"] == pytest.approx((0.2 + 0.1 - 0.05) / 3)
    assert "final_elite_score_sd" not in set(compare_to(measures, "iec")["measure"])  # not tested
    summary = method_summary(measures).set_index("method")
    assert summary.loc["iec", "n"] == 3
    # the spread per method is the mean of the per-session SDs
    assert summary.loc["iec", "final_elite_score_sd"] == pytest.approx((0.05 + 0.04 + 0.06) / 3)
    assert summary.loc["iec", "final_elite_runs"] == 9


def test_the_elite_rerun_builds_the_participant_the_session_played(
    tmp_path: Path, monkeypatch
) -> None:
    """The re-run's participant has the seed `run_session` gave it (participant_seed of the
    study seed and the participant id), not the raw study seed."""
    import sim.participants
    from console.analysis.ground_truth import rerun_elite_scores
    from console.seeds import participant_seed
    from console.store.dataset_rows import SessionInfo

    config = ExperimentConfig().with_overrides({"protocol.trial_seconds": 1.0})
    result = run_session(tmp_path, "P07", "iec", "keeper", config=config.to_dict(), seed=11)
    meta = json.loads((result.path / "session.json").read_text())
    seeds: list[int] = []
    real = sim.participants.load_participant

    def spy(spec: str, seed: int):
        seeds.append(seed)
        return real(spec, seed)

    monkeypatch.setattr(sim.participants, "load_participant", spy)
    info = SessionInfo("P07_iec", "P07", "iec", "complete", result.path, meta)
    score = rerun_elite_scores(info, np.zeros((1, 28)), trials_per_elite=2, seconds=1.0)
    assert np.isfinite(score)
    assert seeds == [participant_seed(11, "P07")] * 2
    assert participant_seed(11, "P07") != 11


@pytest.mark.slow
def test_final_elites_are_re_run_three_times_by_default_with_their_spread(two_truths) -> None:
    """Default 3 trials per elite: the SD (ddof 1) and count over every re-run of the session,
    recomputed here from the re-runs themselves; the first trial keeps the one-trial seeds."""
    import statistics

    from console.analysis.ground_truth import rerun_scores

    a, _ = two_truths
    study = load_study(a)
    truth = ground_truth(study, n_elites=2, seconds=1.0)
    s = truth.sessions.set_index("session_id")
    assert (s["final_elite_runs"] == 2 * 3).all()
    assert (s["final_elite_score_sd"] > 0).all()
    one = ground_truth(study, n_elites=2, trials_per_elite=1, seconds=1.0).sessions
    one = one.set_index("session_id")
    states = study.participant_states()
    info = {x.session_id: x for x in study.sessions}
    for sid, genes in final_elites(study.table("individuals"), 2).items():
        runs = rerun_scores(info[sid], genes, 3, 1.0, states[sid])
        flat = [float(v) for v in runs.ravel()]
        assert s.loc[sid, "final_elite_score"] == pytest.approx(statistics.mean(flat))
        assert s.loc[sid, "final_elite_score_sd"] == pytest.approx(statistics.stdev(flat))
        assert one.loc[sid, "final_elite_score"] == pytest.approx(statistics.mean(runs[:, 0]))
        assert one.loc[sid, "final_elite_runs"] == 2
    summary = truth.summary.set_index(["condition", "measure"])
    assert summary.loc[("hmhe", "final_elite_score_sd"), "mean"] == pytest.approx(
        s.loc["P01_hmhe", "final_elite_score_sd"]
    )

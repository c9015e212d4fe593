"""`analyze`: every number in its CSVs recomputed here from the store's tables, by other means.

The recomputations use the standard library's `statistics` and plain loops over the Parquet files
(read with pyarrow, not through `console.export`), and the statistics are compared with scipy's
on the very same vectors.
"""

from __future__ import annotations

import math
import statistics
from collections import defaultdict
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
from scipy import __version__ as scipy_version
from scipy import stats
from test_export_helpers import HAGA, simulated_store, write_session, write_study

from console.analysis import session_curves
from console.analysis.questionnaire_stats import fig8_questionnaire
from console.cli import main
from console.errors import ConsoleError
from console.export import load_study


def _rows(data: Path, table: str) -> list[dict]:
    rows: list[dict] = []
    for path in sorted(data.glob(f"sessions/*/{table}.parquet")):
        rows += pq.read_table(path).to_pylist()
    return rows


def _complete(data: Path) -> set[str]:
    import json

    out = set()
    for path in data.glob("sessions/*/session.json"):
        meta = json.loads(path.read_text())
        if meta["status"] == "complete":
            out.add(meta["session_id"])
    return out


def scipy_as_r(a: np.ndarray, b: np.ndarray) -> tuple[float, float, float, str]:
    """(R+, R-, p, method) with scipy told explicitly what R's wilcox.test does by default:
    exact without ties or zeros for n < 50, else the normal approximation, corrected."""
    d = a - b
    nonzero = d[d != 0]
    ranks = stats.rankdata(np.abs(nonzero))
    exact = len(set(ranks)) == len(ranks) and nonzero.size == d.size and d.size < 50
    w = stats.wilcoxon(a, b, method="exact" if exact else "approx", correction=True)
    method = "exact" if exact else "normal approximation, continuity corrected"
    return ranks[nonzero > 0].sum(), ranks[nonzero < 0].sum(), float(w.pvalue), method


def _close(a: float, b: float) -> bool:
    if isinstance(a, float) and math.isnan(a):
        return isinstance(b, float) and math.isnan(b)
    return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)


def _synthetic_store(root: Path) -> Path:
    data = write_study(root / "data", participants=5, generations=4)
    write_session(data, "P06-hmhe", "P06", "hmhe", status="interrupted", seed=60, generations=2)
    return data


@pytest.fixture(
    scope="module", params=["synthetic", pytest.param("simulated", marks=pytest.mark.slow)]
)
def study_dir(request, tmp_path_factory) -> Path:
    if request.param == "simulated":
        return simulated_store(tmp_path_factory)
    return _synthetic_store(tmp_path_factory.mktemp(request.param))


@pytest.fixture(scope="module")
def analysed(study_dir: Path, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("analysis")
    assert main(["analyze", str(study_dir), "--out", str(out)]) == 0
    return out


def _incomplete(data: Path) -> set[str]:
    return {p.parent.name for p in data.glob("sessions/*/session.json")} - _complete(data)


def _summary_by_hand(data: Path, measures: tuple[str, ...]) -> dict:
    values: dict[tuple, list[float]] = defaultdict(list)
    keep = _complete(data)
    for row in _rows(data, "generations"):
        if row["session_id"] in keep:
            for m in measures:
                values[(row["condition"], row["generation"], m)].append(row[m])
    return values


@pytest.mark.parametrize(
    ("csv", "measures"),
    [
        ("fig6_diversity", ("rated_gene_sd", "pool_gene_sd")),
        ("fig7_fitness", ("mean_fitness", "max_fitness", "mean_rating", "max_rating")),
    ],
)
def test_fig6_fig7_recomputed(study_dir: Path, analysed: Path, csv: str, measures) -> None:
    table = pd.read_csv(analysed / f"{csv}.csv")
    by_hand = _summary_by_hand(study_dir, measures)
    assert len(table) == len(by_hand)
    for row in table.itertuples():
        v = by_hand[(row.condition, row.generation, row.measure)]
        assert row.n == len(v) >= 1  # the interrupted session is left out (see _complete)
        assert _close(row.mean, statistics.mean(v))
        assert _close(row.sd, statistics.stdev(v))
        assert _close(row.se, statistics.stdev(v) / math.sqrt(len(v)))


def _administration_totals(data: Path) -> dict[tuple, float]:
    """(session, participant, condition, category, generation) -> sum of the item scores."""
    keep = _complete(data)
    totals: dict[tuple, float] = defaultdict(float)
    for row in _rows(data, "questionnaire"):
        if row["session_id"] in keep:
            key = (row["session_id"], row["participant_id"], row["condition"], row["category"])
            totals[(*key, row["generation"])] += row["score"]
    return totals


def _category_scores_by_hand(data: Path) -> dict[tuple[str, str, str], float]:
    """(participant, condition, category) -> mean over administrations of the item sums."""
    per: dict[tuple, list[float]] = defaultdict(list)
    for (_, p, c, cat, _), total in _administration_totals(data).items():
        per[(p, c, cat)].append(total)
    return {k: statistics.mean(v) for k, v in per.items()}


def test_fig8_scores_and_statistics_equal_scipy(study_dir: Path, analysed: Path) -> None:
    scores = _category_scores_by_hand(study_dir)
    fig8 = pd.read_csv(analysed / "fig8_questionnaire.csv")
    assert set(fig8.category) == set(HAGA)  # the instrument's seven categories
    assert set(fig8.condition_a) == {"hmhe"} and set(fig8.condition_b) == {"iec"}
    both = sorted(
        {p for p, c, _ in scores if c == "hmhe"} & {p for p, c, _ in scores if c == "iec"}
    )
    assert len(both) >= 2
    p_values = {}
    for row in fig8.itertuples():
        a = np.array([scores[(p, "hmhe", row.category)] for p in both])
        b = np.array([scores[(p, "iec", row.category)] for p in both])
        assert row.n_pairs == row.n_a == row.n_b == len(both)
        assert _close(row.mean_a, statistics.mean(a)) and _close(row.sd_a, statistics.stdev(a))
        assert _close(row.mean_b, statistics.mean(b)) and _close(row.sd_b, statistics.stdev(b))
        d = a - b
        assert _close(row.mean_diff, statistics.mean(d))
        if np.any(d != 0):
            plus, minus, p, method = scipy_as_r(a, b)
            assert _close(row.wilcoxon_V, plus) and row.wilcoxon_method == method
            assert _close(row.wilcoxon_p, p)
            assert _close(row.rank_biserial, (plus - minus) / (plus + minus))
        else:  # no difference at all: no test, rather than scipy's warning
            assert math.isnan(row.wilcoxon_p) and math.isnan(row.rank_biserial)
        if statistics.stdev(d) > 0:
            t = stats.ttest_rel(a, b)
            assert _close(row.t_statistic, float(t.statistic)) and _close(row.t_p, float(t.pvalue))
            assert row.t_df == len(both) - 1
            assert _close(row.cohens_dz, statistics.mean(d) / statistics.stdev(d))
        else:
            assert math.isnan(row.t_p) and math.isnan(row.cohens_dz)
        p_values[row.category] = row.wilcoxon_p
    # Holm by hand: sorted p times (m - rank), running max, capped at 1
    ordered = sorted(
        ((c, p) for c, p in p_values.items() if not math.isnan(p)), key=lambda kv: kv[1]
    )
    running, holm = 0.0, {}
    for rank, (category, p) in enumerate(ordered):
        running = max(running, (len(ordered) - rank) * p)
        holm[category] = min(running, 1.0)
    for row in fig8.itertuples():
        assert _close(row.wilcoxon_p_holm, holm.get(row.category, math.nan))
    per_participant = pd.read_csv(analysed / "fig8_participant_scores.csv")
    assert len(per_participant) == len(scores)
    for row in per_participant.itertuples():
        assert _close(row.score, scores[(row.participant_id, row.condition, row.category)])


def _figure_summaries_by_hand(data: Path) -> dict[tuple[str, str, str], float]:
    """(participant, condition, summary) -> value, with plain loops over the generations rows."""
    curves: dict[tuple[str, str], dict[int, dict]] = defaultdict(dict)
    keep = _complete(data)
    for row in _rows(data, "generations"):
        if row["session_id"] in keep:
            curves[(row["participant_id"], row["condition"])][row["generation"]] = row
    out = {}
    for (participant, condition), by_generation in curves.items():
        rows = [by_generation[g] for g in sorted(by_generation)]
        out[(participant, condition, "diversity_mean")] = statistics.mean(
            r["rated_gene_sd"] for r in rows
        )
        for m in ("mean_fitness", "max_fitness", "mean_rating", "max_rating"):
            out[(participant, condition, f"final_{m}")] = rows[-1][m]
            area = 0.0
            for left, right in zip(rows, rows[1:], strict=False):
                area += (left[m] + right[m]) / 2
            out[(participant, condition, f"auc_{m}")] = area
    return out


@pytest.mark.parametrize("figure", ["fig6", "fig7"])
def test_fig6_fig7_tests_recomputed(study_dir: Path, analysed: Path, figure: str) -> None:
    by_hand = _figure_summaries_by_hand(study_dir)
    scores = pd.read_csv(analysed / f"{figure}_participant_scores.csv")
    tests = pd.read_csv(analysed / f"{figure}_tests.csv")
    expected = (
        {"diversity_mean"}
        if figure == "fig6"
        else {
            f"{k}_{m}"
            for k in ("final", "auc")
            for m in ("mean_fitness", "max_fitness", "mean_rating", "max_rating")
        }
    )
    assert set(tests.summary) == set(scores.summary) == expected
    for row in scores.itertuples():
        assert _close(row.value, by_hand[(row.participant_id, row.condition, row.summary)])
    p_values = []
    for row in tests.itertuples():
        both = sorted(
            p
            for (p, c, s) in by_hand
            if c == "hmhe" and s == row.summary
            if (p, "iec", s) in by_hand
        )
        a = np.array([by_hand[(p, "hmhe", row.summary)] for p in both])
        b = np.array([by_hand[(p, "iec", row.summary)] for p in both])
        assert row.n_pairs == len(both) >= 2
        plus, minus, p, method = scipy_as_r(a, b)
        assert _close(row.wilcoxon_V, plus) and _close(row.wilcoxon_p, p)
        assert row.wilcoxon_method == method
        t = stats.ttest_rel(a, b)
        assert _close(row.t_p, float(t.pvalue))
        assert _close(row.cohens_dz, statistics.mean(a - b) / statistics.stdev(a - b))
        assert _close(row.rank_biserial, (plus - minus) / (plus + minus))
        assert row.scipy_version == scipy_version and row.numpy_version == np.__version__
        p_values.append(p)
    order = np.argsort(p_values)
    m = len(p_values)
    holm = np.maximum.accumulate([(m - k) * p_values[i] for k, i in enumerate(order)])
    for k, i in enumerate(order):
        assert _close(tests.wilcoxon_p_holm.iloc[i], min(1.0, holm[k]))


def test_fig8_by_generation_recomputed(study_dir: Path, analysed: Path) -> None:
    groups: dict[tuple, list[float]] = defaultdict(list)
    for (_, _, condition, category, generation), total in _administration_totals(study_dir).items():
        groups[(condition, category, generation)].append(total)
    table = pd.read_csv(analysed / "fig8_questionnaire_by_generation.csv")
    assert len(table) == len(groups)
    for row in table.itertuples():
        v = groups[(row.condition, row.category, row.generation)]
        assert row.n == len(v) and _close(row.mean, statistics.mean(v))
        assert _close(row.se, statistics.stdev(v) / math.sqrt(len(v)))


def test_behaviour_split_recomputed(study_dir: Path, analysed: Path) -> None:
    keep = _complete(study_dir)
    counts: dict[tuple, dict[str, int]] = defaultdict(lambda: defaultdict(int))
    speeds: dict[tuple, list[float]] = defaultdict(list)
    ratings: dict[tuple, list[float]] = defaultdict(list)
    sessions: dict[tuple, set[str]] = defaultdict(set)
    for row in _rows(study_dir, "trials"):
        if row["session_id"] in keep:
            v = row["robot_approach_speed"]
            cls = "approaching" if v > 0.05 else "evading" if v < -0.05 else "neutral"
            key = (row["condition"], row["generation"])
            counts[key][cls] += 1
            speeds[key].append(v)
            ratings[(*key, cls)].append(row["rating"])
            sessions[key].add(row["session_id"])
    table = pd.read_csv(analysed / "behaviour_split.csv")
    assert len(table) == len(counts)
    for row in table.itertuples():
        key = (row.condition, row.generation)
        c = counts[key]
        assert row.n_trials == sum(c.values()) and row.n_sessions == len(sessions[key])
        for cls in ("approaching", "evading", "neutral"):
            assert getattr(row, f"n_{cls}") == c[cls]
            assert _close(getattr(row, f"fraction_{cls}"), c[cls] / row.n_trials)
            mine = ratings[(*key, cls)]
            assert _close(
                getattr(row, f"mean_rating_{cls}"), statistics.mean(mine) if mine else math.nan
            )
        assert _close(row.mean_approach_speed, statistics.mean(speeds[key]))


def test_estimation_pairs_and_accuracy_recomputed(study_dir: Path, analysed: Path) -> None:
    from hmhe import ESTIMATORS, estimate_fitness

    keep = _complete(study_dir)
    by_session: dict[str, list[dict]] = defaultdict(list)
    for row in _rows(study_dir, "individuals"):
        if row["session_id"] in keep:
            by_session[row["session_id"]].append(row)
    expected = []
    for sid, rows in by_session.items():
        genome = {id(r): tuple(r[f"w{k:02d}"] for k in range(28)) for r in rows}
        for r in rows:
            if r["fitness_source"] != "estimated":
                continue
            later = [
                q
                for q in rows
                if q["fitness_source"] == "manual"
                and q["generation"] > r["generation"]
                and genome[id(q)] == genome[id(r)]
            ]
            if later:
                first = min(later, key=lambda q: (q["generation"], q["individual"]))
                rated = [
                    q
                    for q in rows
                    if q["generation"] == r["generation"] and q["fitness_source"] == "manual"
                ]
                estimates = {
                    m: estimate_fitness(
                        np.array([genome[id(r)]]),
                        np.array([genome[id(q)] for q in rated]),
                        np.array([q["fitness"] for q in rated]),
                        method=m,
                    )[0]
                    for m in ESTIMATORS
                }
                expected.append(
                    {
                        "key": (sid, r["generation"], r["individual"]),
                        "condition": r["condition"],
                        "rated_generation": first["generation"],
                        "rating": first["fitness"],
                        "as_run": r["fitness"],
                        **estimates,
                    }
                )
    assert len(expected) >= 1
    pairs = pd.read_csv(analysed / "estimation_pairs.csv")
    assert len(pairs) == len(expected)
    got = {(r["session_id"], r["generation"], r["individual"]): r for r in pairs.to_dict("records")}
    for e in expected:
        row = got[e["key"]]
        assert row["rated_generation"] == e["rated_generation"]
        assert _close(row["rating"], e["rating"])
        for m in ("as_run", *ESTIMATORS):
            assert _close(row[f"estimate_{m}"], e[m]), m
    accuracy = pd.read_csv(analysed / "estimation_accuracy.csv")
    assert set(accuracy.estimator) == {"as_run", *ESTIMATORS}
    # simulated participants with a score() also give the true-score reference
    trials = load_study(study_dir).table("trials")
    scored = "participant_score" in trials and trials["participant_score"].notna().any()
    with_truth = {"participant_score"} if scored else set()
    assert set(accuracy.reference) == {"later_rating"} | with_truth
    for row in accuracy[accuracy.reference == "later_rating"].itertuples():
        mine = [e for e in expected if e["condition"] == row.condition]
        truth = np.array([e["rating"] for e in mine])
        estimate = np.array([e[row.estimator] for e in mine])
        assert row.n_pairs == len(mine)
        assert row.n_sessions == len({e["key"][0] for e in mine})
        if len(mine) >= 3:
            rho, p = stats.spearmanr(estimate, truth)
            assert _close(row.spearman_rho, float(rho)) and _close(row.spearman_p, float(p))
            assert _close(row.mean_abs_error, float(np.mean(np.abs(estimate - truth))))
        else:
            assert math.isnan(row.spearman_rho) and math.isnan(row.mean_abs_error)


def test_generation_measures_are_the_generations_table(study_dir: Path, analysed: Path) -> None:
    keep = _complete(study_dir)
    expected = {
        (r["session_id"], r["generation"]): r
        for r in _rows(study_dir, "generations")
        if r["session_id"] in keep
    }
    table = pd.read_csv(analysed / "generation_measures.csv")
    assert len(table) == len(expected)
    for row in table.itertuples():
        source = expected[(row.session_id, row.generation)]
        for m in ("rated_gene_sd", "pool_gene_sd", "mean_fitness", "max_fitness", "mean_rating"):
            assert _close(getattr(row, m), source[m])
        assert row.session_status == "complete"


def test_report_figures_and_terminal(analysed: Path, study_dir: Path, capsys) -> None:
    report = (analysed / "report.md").read_text(encoding="utf-8")
    for name in (
        "fig6_diversity.csv",
        "fig7_fitness.csv",
        "fig8_questionnaire.csv",
        "behaviour_split.csv",
        "estimation_accuracy.csv",
        "fig6_diversity.png",
        "fig8_questionnaire.png",
    ):
        assert name in report
    (incomplete,) = _incomplete(study_dir)
    assert f"{incomplete} (interrupted)" in report and "left out" in report
    for png in analysed.glob("*.png"):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(list(analysed.glob("*.png"))) == 4
    # a p-value of the CSV appears, as formatted, in the report
    fig8 = pd.read_csv(analysed / "fig8_questionnaire.csv")
    assert f"{fig8.wilcoxon_p.iloc[0]:.3g}" in report
    for name in ("fig6_tests", "fig7_tests"):
        tests = pd.read_csv(analysed / f"{name}.csv")
        assert f"{tests.wilcoxon_p_holm.iloc[0]:.3g}" in report
    assert "V = R+" in report and f"scipy {scipy_version}" in report
    sessions = pd.read_csv(analysed / "sessions.csv")
    included = dict(zip(sessions.session_id, sessions.included, strict=True))
    assert included == {sid: sid not in _incomplete(study_dir) for sid in included}


def test_include_incomplete_counts_what_is_there(tmp_path: Path, capsys) -> None:
    study_dir = _synthetic_store(tmp_path)
    out = tmp_path / "all"
    assert (
        main(["analyze", str(study_dir), "--out", str(out), "--include-incomplete", "--no-figures"])
        == 0
    )
    assert "1 incomplete session INCLUDED: P06-hmhe (interrupted)" in capsys.readouterr().out
    fig6 = pd.read_csv(out / "fig6_diversity.csv")
    hmhe = fig6[(fig6.condition == "hmhe") & (fig6.measure == "rated_gene_sd")]
    # P06 ran two generations of four: n is 6 for those, 5 after
    assert hmhe.set_index("generation")["n"].to_dict() == {0: 6, 1: 6, 2: 5, 3: 5}
    assert not list(out.glob("*.png"))


def test_one_participant_one_condition_gets_what_can_be_computed(tmp_path: Path, capsys) -> None:
    data = write_study(tmp_path / "d1", participants=1, conditions=("hmhe",))
    assert main(["analyze", str(data), "--out", str(tmp_path / "o1"), "--no-figures"]) == 0
    out = capsys.readouterr().out
    assert "only one participant" in out and "only one condition (hmhe)" in out
    fig6 = pd.read_csv(tmp_path / "o1" / "fig6_diversity.csv")
    assert (fig6.n == 1).all() and fig6.se.isna().all() and fig6["mean"].notna().all()
    fig8 = pd.read_csv(tmp_path / "o1" / "fig8_questionnaire.csv")
    assert fig8.mean_a.notna().all() and fig8.wilcoxon_p.isna().all()


def test_one_participant_both_conditions_no_tests(tmp_path: Path, capsys) -> None:
    data = write_study(tmp_path / "d", participants=1)
    assert main(["analyze", str(data), "--out", str(tmp_path / "o"), "--no-figures"]) == 0
    assert "1 participants did both hmhe and iec" in capsys.readouterr().out
    fig8 = pd.read_csv(tmp_path / "o" / "fig8_questionnaire.csv")
    assert (fig8.n_pairs == 1).all() and fig8.t_p.isna().all() and fig8.mean_b.notna().all()


def test_only_interrupted_sessions_is_a_clear_error(tmp_path: Path, capsys) -> None:
    write_session(tmp_path, "S1", "P01", "hmhe", status="interrupted")
    assert main(["analyze", str(tmp_path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--include-incomplete" in err[0] and "S1 (interrupted)" in err[0]


def test_bad_input_is_one_line_exit_2(tmp_path: Path, capsys) -> None:
    assert main(["analyze", str(tmp_path / "missing"), "--out", str(tmp_path / "o")]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    (tmp_path / "empty" / "sessions").mkdir(parents=True)
    assert main(["analyze", str(tmp_path / "empty"), "--out", str(tmp_path / "o")]) == 2
    assert "no readable sessions" in capsys.readouterr().err
    data = write_study(tmp_path / "d", participants=1, conditions=("iec",), generations=1)
    (tmp_path / "blocker").write_text("")
    assert main(["analyze", str(data), "--out", str(tmp_path / "blocker" / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cannot write to output folder" in err[0]
    assert main(["analyze", str(data), "--out", str(tmp_path / "o"), "--band", "-1"]) == 2


def test_session_curves_match_the_generations_table(study_dir: Path) -> None:
    folder = sorted(study_dir.glob("sessions/*hmhe*"))[0]
    curves = session_curves(folder)
    rows = pq.read_table(folder / "generations.parquet").to_pylist()
    assert curves.condition == "hmhe" and curves.status == "complete"
    assert curves.generation.tolist() == [r["generation"] for r in rows]
    assert curves.mean_fitness.tolist() == [r["mean_fitness"] for r in rows]
    assert curves.rated_gene_sd.tolist() == [r["rated_gene_sd"] for r in rows]
    assert list(curves.to_frame().columns)[:2] == ["generation", "rated_gene_sd"]
    with pytest.raises(ConsoleError, match="not a session folder"):
        session_curves(study_dir)


def test_measures_fall_back_to_individuals_and_trials(tmp_path: Path) -> None:
    from hmhe.record import gene_sd

    full = write_session(tmp_path / "a", "S1", "P01", "hmhe", seed=3)
    part = write_session(
        tmp_path / "b", "S1", "P01", "hmhe", seed=3, tables=("trials", "individuals")
    )
    expected = pq.read_table(full / "generations.parquet").to_pandas()
    curves = session_curves(part)
    assert np.allclose(curves.mean_fitness, expected.mean_fitness)
    assert np.allclose(curves.max_rating, expected.max_rating)
    assert np.allclose(curves.rated_gene_sd, expected.rated_gene_sd)
    individuals = pq.read_table(part / "individuals.parquet").to_pandas()
    g0 = individuals[individuals.generation == 0]
    loci = [f"w{k:02d}" for k in range(28)]
    assert curves.pool_gene_sd[0] == pytest.approx(gene_sd(g0[loci].to_numpy()))


def test_questionnaire_other_version_and_missing_item(tmp_path: Path) -> None:
    write_session(tmp_path, "S1", "P01", "hmhe", generations=2)
    q = load_study(tmp_path).table("questionnaire")
    installed = fig8_questionnaire(q)
    other = q.assign(instrument_version="0.9-lab")
    fallback = fig8_questionnaire(other)
    assert any("not scored by its instrument" in n for n in fallback.notes)
    assert not any("not scored" in n for n in installed.notes)
    merged = installed.scores.merge(fallback.scores, on=["session_id", "generation", "category"])
    assert np.allclose(merged.score_x, merged.score_y)
    # an item without an answer: its category is missing for that administration, others are not
    dropped = q[~((q.generation == 0) & (q.item == "q04"))]  # q04 is in tiredness
    for frame in (dropped, dropped.assign(instrument_version="0.9-lab")):
        scores = fig8_questionnaire(frame).scores
        g0 = scores[scores.generation == 0].set_index("category")["score"]
        assert math.isnan(g0["tiredness"]) and g0.drop("tiredness").notna().all()


def test_sessions_under_different_configs_are_not_pooled_silently(tmp_path: Path, capsys) -> None:
    data = write_study(tmp_path / "d", participants=2, generations=2)
    write_session(data, "P03-hmhe", "P03", "hmhe", pool=14, generations=2, seed=30)
    assert main(["analyze", str(data), "--out", str(tmp_path / "o"), "--no-figures"]) == 0
    out = capsys.readouterr().out
    assert "hmhe sessions ran under different configs" in out
    assert "evolution.pool_size: 10, 14" in out
    assert "iec sessions ran under" not in out
    assert "evolution.pool_size: 10, 14" in (tmp_path / "o" / "report.md").read_text()


@pytest.mark.slow
def test_a_rerun_leaves_no_stale_figure(tmp_path: Path) -> None:
    data = write_study(tmp_path / "d", participants=2, generations=2)
    out = tmp_path / "o"
    assert main(["analyze", str(data), "--out", str(out)]) == 0
    assert (out / "fig8_questionnaire.png").exists()
    for path in data.glob("sessions/*/questionnaire.parquet"):
        path.unlink()
    assert main(["analyze", str(data), "--out", str(out), "--force"]) == 0
    assert not (out / "fig8_questionnaire.png").exists()
    report = (out / "report.md").read_text()
    assert "fig8_questionnaire.png" not in report and "fig6_diversity.png" in report


def test_behaviour_falls_back_to_the_distance_trend_and_says_so() -> None:
    from console.analysis.behaviour import approach_evade

    trials = pd.DataFrame(
        {
            "session_id": ["S1"] * 4,
            "condition": ["hmhe"] * 4,
            "generation": [0, 0, 0, 1],
            "approach_trend": [-0.2, 0.2, 0.01, -0.3],  # negative: the gap closes
            "rating": [0.9, 0.1, 0.5, 0.7],
        }
    )
    split, notes = approach_evade(trials)
    assert any("approach_trend" in n for n in notes)
    g0 = split[split.generation == 0].iloc[0]
    assert (g0.n_approaching, g0.n_evading, g0.n_neutral) == (1, 1, 1)
    assert g0.mean_rating_approaching == 0.9 and g0.mean_rating_evading == 0.1


def test_no_estimated_gene_means_no_accuracy_and_a_note(tmp_path: Path, capsys) -> None:
    data = write_study(tmp_path / "d", participants=2, conditions=("iec",))
    assert main(["analyze", str(data), "--out", str(tmp_path / "o"), "--no-figures"]) == 0
    assert "no estimated gene was rated in a later generation" in capsys.readouterr().out
    assert pd.read_csv(tmp_path / "o" / "estimation_accuracy.csv").empty


def test_too_few_pairs_for_significance_is_said(tmp_path: Path) -> None:
    write_study(tmp_path, participants=3, generations=1)
    fig8 = fig8_questionnaire(load_study(tmp_path).table("questionnaire"))
    assert any("cannot fall below 0.25" in n for n in fig8.notes)
    # and it is true: the smallest p scipy gives for 3 pairs, all differences one way
    assert stats.wilcoxon([1.0, 2.0, 3.0], [0.0, 0.0, 0.0]).pvalue == 0.25


def test_fig8_panels_say_what_the_table_says(tmp_path: Path) -> None:
    from console.analysis.figures import fig8_plot

    write_study(tmp_path, participants=4, generations=3)
    fig8 = fig8_questionnaire(load_study(tmp_path).table("questionnaire"))
    table = fig8.comparison
    # an untestable category: every participant's difference 0
    table.loc[0, ["testable", "note"]] = (False, "all differences 0: not testable")
    figure = fig8_plot(fig8.by_generation, table)
    axes = [ax for ax in figure.axes if ax.get_visible()]
    assert len(axes) == len(table) == 7
    titles = {ax.get_title().split("\n")[0]: ax for ax in axes}
    for row in table.itertuples():
        ax = titles[row.label]  # the instrument's label, not the raw id
        assert row.label != row.category
        assert ax.get_ylim()[0] < 0 + 1e-9 and ax.get_ylim()[1] >= 200  # the Haga scale 0..200
        ticks = [int(t) for t in ax.get_xticks()]
        assert ticks == sorted(set(fig8.by_generation.after_generation)) and 0 not in ticks
        if row.testable:
            assert f"Wilcoxon p (Holm) = {row.wilcoxon_p_holm:.3g}" in ax.get_title()
        else:
            assert "NOT TESTABLE" in ax.get_title()
    legend = axes[0].get_legend().get_texts()
    assert all("n = " in t.get_text() for t in legend)
    assert "±1 SE" in figure.get_supxlabel()


def test_analysis_dictionary_lists_every_column_of_every_csv(analysed: Path) -> None:
    dictionary = pd.read_csv(analysed / "analysis_dictionary.csv", keep_default_na=False)
    assert list(dictionary.columns) == ["file", "name", "type", "unit", "description"]
    for path in sorted(analysed.glob("*.csv")):
        if path.name == "analysis_dictionary.csv":
            continue
        listed = dictionary.loc[dictionary.file == path.name, "name"].tolist()
        assert listed == list(pd.read_csv(path, nrows=0).columns), path.name
    undescribed = dictionary[dictionary.description.str.contains("see the module docs")]
    assert undescribed.empty, undescribed[["file", "name"]].to_dict("records")
    types = dict(zip(dictionary.file + ":" + dictionary.name, dictionary.type, strict=True))
    assert types["fig7_tests.csv:testable"] == "boolean"
    assert types["fig8_questionnaire_by_generation.csv:after_generation"] == "integer"
    assert types["fig6_tests.csv:wilcoxon_p_holm"] == "number"
    # booleans spelt as every CSV here spells them
    assert set(pd.read_csv(analysed / "fig7_tests.csv", dtype=str)["testable"]) <= {"TRUE", "FALSE"}

"""Sweep analysis on a store with known numbers: every summary, interval and ranking recomputed
independently here from the same vectors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from console.analysis.sweep_cells import (
    cell_summary,
    list_sweeps,
    load_sweep,
    rank_cells,
    session_summaries,
    sweep_curves,
)
from console.analysis.sweep_report import write_sweep_report
from console.errors import ConsoleError
from console.sweep.grid import expand_grid, plan_sessions
from console.sweep.manifest import build_manifest, sweep_dir, write_manifest
from console.sweep.spec import parse_spec

MEASURES = ["rated_gene_sd", "pool_gene_sd", "mean_fitness", "max_fitness", "mean_rating"]
GENERATIONS = 3


def make_sweep(data: Path, seeding: str = "common"):
    spec = parse_spec(
        {
            "sweep": {
                "name": "toy",
                "conditions": ["hmhe", "iec"],
                "subjects": ["a", "b"],
                "replicates": 3,
                "seed": 1,
                "seeding": seeding,
            },
            "grid": {"evolution.pool_size": [14, 35, 70]},
        }
    )
    cells = expand_grid(spec)
    plans = plan_sessions(spec, cells)
    write_manifest(sweep_dir(data, "toy"), build_manifest(spec, cells, plans, None))
    rng = np.random.default_rng(5)
    pool = {c.cell_id: c.overrides["evolution.pool_size"] for c in cells}
    truth = []
    for plan in plans:
        folder = data / "sessions" / plan.session_id
        folder.mkdir(parents=True)
        status = "complete"
        meta = {
            "session_id": plan.session_id,
            "participant_id": plan.participant_id,
            "condition": plan.condition,
            "status": status,
        }
        (folder / "session.json").write_text(json.dumps(meta))
        rows = {
            "session_id": [plan.session_id] * GENERATIONS,
            "participant_id": [plan.participant_id] * GENERATIONS,
            "condition": [plan.condition] * GENERATIONS,
            "generation": list(range(GENERATIONS)),
        }
        # A rating that grows with the pool size, plus noise per session.
        for m in [*MEASURES, "max_rating"]:
            rows[m] = list(pool[plan.cell_id] / 100 + rng.random(GENERATIONS) * 0.2)
        pd.DataFrame(rows).to_parquet(folder / "generations.parquet")
        for g in range(GENERATIONS):
            truth.append(
                {
                    **plan.__dict__,
                    "status": status,
                    "generation": g,
                    **{m: rows[m][g] for m in [*MEASURES, "max_rating"]},
                }
            )
    return cells, pd.DataFrame(truth)


def test_summaries_and_intervals_match_an_independent_computation(tmp_path: Path) -> None:
    cells, truth = make_sweep(tmp_path)
    sweep = load_sweep(tmp_path, "toy")
    assert list_sweeps(tmp_path) == ["toy"]
    per = session_summaries(sweep)
    assert len(per) == 3 * 2 * 2 * 3
    final = truth[truth["generation"] == GENERATIONS - 1].set_index("session_id")
    mean = truth.groupby("session_id")["mean_rating"].mean()
    got = per.set_index("session_id")
    assert np.allclose(got["mean_rating_final"], final.loc[got.index, "mean_rating"])
    assert np.allclose(got["mean_rating_mean"], mean.loc[got.index])

    summary = cell_summary(sweep)
    cell = cells[1].cell_id
    row = summary[
        (summary["cell_id"] == cell)
        & (summary["condition"] == "iec")
        & (summary["measure"] == "rated_gene_sd_final")
    ].iloc[0]
    values = final[(final["cell_id"] == cell) & (final["condition"] == "iec")]["rated_gene_sd"]
    low, high = stats.t.interval(0.95, len(values) - 1, values.mean(), stats.sem(values))
    assert row["n"] == 6 and row["incomplete"] == 0
    assert row["mean"] == pytest.approx(values.mean())
    assert (row["ci_low"], row["ci_high"]) == (pytest.approx(low), pytest.approx(high))
    assert row["evolution.pool_size"] == 35

    curves = sweep_curves(sweep)
    c = curves[
        (curves["cell_id"] == cell)
        & (curves["condition"] == "hmhe")
        & (curves["generation"] == 1)
        & (curves["measure"] == "max_fitness")
    ].iloc[0]
    part = truth[(truth["cell_id"] == cell) & (truth["condition"] == "hmhe")]
    part = part[part["generation"] == 1]["max_fitness"]
    assert c["mean"] == pytest.approx(part.mean()) and c["n"] == 6
    assert c["se"] == pytest.approx(stats.sem(part))


@pytest.mark.parametrize("seeding", ["common", "independent"])
def test_ranking_orders_cells_and_compares_each_with_the_best(tmp_path: Path, seeding: str) -> None:
    cells, truth = make_sweep(tmp_path, seeding=seeding)
    ranking = rank_cells(load_sweep(tmp_path, "toy"))
    hmhe = ranking[ranking["condition"] == "hmhe"]
    assert list(hmhe["rank"]) == [1, 2, 3]
    assert list(hmhe["evolution.pool_size"]) == [70, 35, 14]  # as built into the numbers
    final = truth[(truth["generation"] == GENERATIONS - 1) & (truth["condition"] == "hmhe")]
    best = final[final["cell_id"] == hmhe["cell_id"].iloc[0]].set_index(["subject", "replicate"])
    other = final[final["cell_id"] == hmhe["cell_id"].iloc[2]].set_index(["subject", "replicate"])
    last = hmhe.iloc[2]
    if seeding == "common":
        d = (other["mean_rating"] - best.loc[other.index, "mean_rating"]).to_numpy()
        low, high = stats.t.interval(0.95, len(d) - 1, d.mean(), stats.sem(d))
        assert last["diff_method"] == "paired" and last["diff_n"] == 6
    else:
        a, b = best["mean_rating"].to_numpy(), other["mean_rating"].to_numpy()
        res = stats.ttest_ind(b, a, equal_var=False)
        ci = res.confidence_interval(0.95)
        low, high, d = ci.low, ci.high, b - a.mean()
        assert last["diff_method"] == "welch"
    assert last["diff_vs_best"] == pytest.approx(d.mean())
    assert (last["diff_ci_low"], last["diff_ci_high"]) == (pytest.approx(low), pytest.approx(high))
    assert hmhe.iloc[0]["diff_vs_best"] == 0.0


def test_incomplete_sessions_are_counted_not_summarised(tmp_path: Path) -> None:
    spec_cells, truth = make_sweep(tmp_path)
    victim = truth["session_id"].iloc[0]
    meta = tmp_path / "sessions" / victim / "session.json"
    meta.write_text(json.dumps({**json.loads(meta.read_text()), "status": "interrupted"}))
    sweep = load_sweep(tmp_path, "toy")
    assert victim not in set(sweep.measures["session_id"])
    row = truth[truth["session_id"] == victim].iloc[0]
    summary = cell_summary(sweep, ["mean_rating_final"])
    hit = summary[
        (summary["cell_id"] == row["cell_id"]) & (summary["condition"] == row["condition"])
    ]
    assert int(hit["n"].iloc[0]) == 5 and int(hit["incomplete"].iloc[0]) == 1


def test_report_files_and_bad_requests(tmp_path: Path) -> None:
    make_sweep(tmp_path)
    _, ranking, files = write_sweep_report(tmp_path, tmp_path / "out", "toy")
    names = sorted(p.name for p in files)
    assert names == sorted(
        [
            "curves.csv",
            "cells.csv",
            "sessions.csv",
            "ranking.csv",
            "report.md",
            "fig6_cells.png",
            "fig7_cells.png",
        ]
    )
    back = pd.read_csv(tmp_path / "out" / "sweep-toy" / "ranking.csv")
    assert list(back["cell_id"]) == list(ranking["cell_id"])
    assert "## Ranking by mean_rating_final" in (tmp_path / "out/sweep-toy/report.md").read_text()
    with pytest.raises(ConsoleError, match="cannot rank by 'speed'"):
        rank_cells(load_sweep(tmp_path, "toy"), by="speed")
    with pytest.raises(ConsoleError, match="no sweep 'other'.*toy"):
        load_sweep(tmp_path, "other")

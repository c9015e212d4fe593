"""A small synthetic session store in the store's layout, for export and analysis tests.

`write_study(root, [...])` writes DATA/sessions/<id>/session.json and the Parquet tables with the
columns the store writes (issue contract: every table has session_id, participant_id, condition,
generation). The data follow the evolutionary core's rules where the analysis depends on them:
elites are exact copies of the previous generation's best genes (so an estimated gene can be rated
later), rated_gene_sd is the mean over loci of the SD across rated genes, and so on.

The tests at the bottom check the reader on this layout.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import questionnaires
from console.errors import ConsoleError
from console.export import load_study

N_LOCI = 28
_HAGA = questionnaires.load("haga-workload")
#: category -> item ids, and item id -> its wording, as the store takes them from the instrument
HAGA = _HAGA.categories
HAGA_TEXT = {item.id: item.text for item in _HAGA.items}
ITEM_CATEGORY = {item: cat for cat, items in HAGA.items() for item in items}
ALL_TABLES = ("trials", "individuals", "generations", "questionnaire", "events", "telemetry")
FEATURES = ("mean_distance", "approach_trend", "robot_approach_speed", "activity")


def _true_score(genes: np.ndarray) -> np.ndarray:
    return np.clip(0.5 + 0.4 * np.tanh(genes[:, 0] - genes[:, 1]), 0.0, 1.0)


def write_session(
    root: Path,
    session_id: str,
    participant: str,
    condition: str,
    *,
    generations: int = 3,
    status: str = "complete",
    seed: int = 0,
    pool: int | None = None,
    n_rated: int = 4,
    questionnaire_every: int = 1,
    tables: tuple[str, ...] = ALL_TABLES,
) -> Path:
    """Write one synthetic session; returns its folder."""
    rng = np.random.default_rng(seed)
    pool = pool or (10 if condition == "hmhe" else n_rated)
    folder = root / "sessions" / session_id
    folder.mkdir(parents=True)
    key = {"session_id": session_id, "participant_id": participant, "condition": condition}
    trials, individuals, gens, answers, events, ticks = [], [], [], [], [], []
    genes = rng.uniform(-1, 1, (pool, N_LOCI))
    parents = np.full((pool, 2), -1)
    elite_prev = np.zeros(pool, bool)
    for g in range(generations):
        rated = rng.permutation(pool)[:n_rated] if pool > n_rated else np.arange(pool)
        true = _true_score(genes)
        ratings = np.clip(true[rated] + rng.normal(0, 0.05, n_rated), 0, 1)
        fitness = np.clip(true + rng.normal(0, 0.15, pool), 0, 1)
        fitness[rated] = ratings
        manual = np.zeros(pool, bool)
        manual[rated] = True
        n_elite = max(1, round(0.4 * pool))
        elite = np.zeros(pool, bool)
        elite[np.argsort(-fitness, kind="stable")[:n_elite]] = True
        for i in range(pool):
            individuals.append(
                {
                    **key,
                    "generation": g,
                    "individual": i,
                    **{f"w{k:02d}": genes[i, k] for k in range(N_LOCI)},
                    "fitness": fitness[i],
                    "fitness_source": "manual" if manual[i] else "estimated",
                    "representative": bool(manual[i]),
                    "som_node": int(i % 7) if condition == "hmhe" else -1,
                    "elite": bool(elite[i]),
                    "parent_a": int(parents[i, 0]),
                    "parent_b": int(parents[i, 1]),
                }
            )
        for order, i in enumerate(rated):
            approach = float(np.tanh(genes[i, 2]) * 0.3)
            trials.append(
                {
                    **key,
                    "generation": g,
                    "trial": order,
                    "individual": int(i),
                    "started_at": f"2026-01-01T10:{g:02d}:{order:02d}.000Z",
                    "ended_at": f"2026-01-01T10:{g:02d}:{order:02d}.500Z",
                    "duration_s": float(rng.uniform(5, 10)),
                    "ended_by": "participant" if order % 2 else "time_limit",
                    "rating": float(fitness[i]),
                    "rating_rt_s": float(rng.uniform(0.5, 3)),
                    "mean_distance": float(rng.uniform(1, 4)),
                    "approach_trend": -approach,
                    "robot_approach_speed": approach,
                    "activity": float(rng.uniform(0, 0.5)),
                }
            )
            for tick in range(3):
                ticks.append(
                    {
                        **key,
                        "generation": g,
                        "trial": order,
                        "tick": tick,
                        "t": tick * 0.05,
                        "human_x": float(rng.normal()),
                        "robot_x": float(rng.normal()),
                        "robot_battery": 1.0 - tick * 0.01,
                        "cmd_vx": 0.1,
                    }
                )
        rated_genes = genes[rated]
        gens.append(
            {
                **key,
                "generation": g,
                "pool_size": pool,
                "n_rated": len(rated),
                "rated_gene_sd": float(rated_genes.std(axis=0, ddof=1).mean()),
                "pool_gene_sd": float(genes.std(axis=0, ddof=1).mean()),
                "mean_fitness": float(fitness.mean()),
                "max_fitness": float(fitness.max()),
                "mean_rating": float(ratings.mean()),
                "max_rating": float(ratings.max()),
            }
        )
        if (g + 1) % questionnaire_every == 0:
            for item in HAGA_TEXT:
                answers.append(
                    {
                        **key,
                        "generation": g,
                        "instrument": "haga-workload",
                        "instrument_version": "1.0",
                        "item": item,
                        "item_text": HAGA_TEXT[item],
                        "category": ITEM_CATEGORY[item],
                        "score": float(rng.integers(0, 101)),
                        "rt_s": float(rng.uniform(1, 5)),
                    }
                )
        events.append(
            {
                **key,
                "generation": g,
                "kind": "generation_end",
                "at": f"2026-01-01T10:{g:02d}:59.000Z",
            }
        )
        # breed: elites copied exactly (the estimation-accuracy analysis relies on it)
        order_best = np.argsort(-fitness, kind="stable")
        new = np.empty_like(genes)
        new_parents = np.full((pool, 2), -1)
        new[:n_elite] = genes[order_best[:n_elite]]
        new_parents[:n_elite, 0] = order_best[:n_elite]
        for j in range(n_elite, pool):
            a, b = rng.choice(pool, 2)
            new[j] = np.where(rng.random(N_LOCI) < 0.5, genes[a], genes[b])
            new[j] += rng.normal(0, 0.05, N_LOCI)
            new_parents[j] = (a, b)
        genes, parents, elite_prev = new, new_parents, elite
    del elite_prev
    frames = {
        "trials": trials,
        "individuals": individuals,
        "generations": gens,
        "questionnaire": answers,
        "events": events,
        "telemetry": ticks,
    }
    for name in tables:
        if frames[name]:
            pd.DataFrame(frames[name]).to_parquet(folder / f"{name}.parquet", index=False)
    meta = {
        **key,
        "seed": seed,
        "status": status,
        **({} if status == "complete" else {"reason": "SIGHUP"}),
        "started_at": "2026-01-01T10:00:00.000Z",
        "ended_at": "2026-01-01T11:00:00.000Z" if status == "complete" else None,
        "config": {
            "evolution": {"pool_size": pool, "n_rated": n_rated, "estimator": "paper"},
            "protocol": {"generations": generations},
        },
        "versions": {"hmhe-console": "0.1.0"},
    }
    (folder / "session.json").write_text(json.dumps(meta), encoding="utf-8")
    return folder


def write_study(
    root: Path,
    participants: int = 4,
    conditions: tuple[str, ...] = ("hmhe", "iec"),
    **kwargs,
) -> Path:
    """Every participant in every condition; returns DATA."""
    seed = 0
    for p in range(1, participants + 1):
        for condition in conditions:
            seed += 1
            write_session(
                root, f"P{p:02d}-{condition}", f"P{p:02d}", condition, seed=seed, **kwargs
            )
    return root


SIM_OVERRIDES = {
    "evolution.pool_size": 10,
    "protocol.generations": 3,
    "protocol.trial_seconds": 1.0,
    "questionnaire.every": 1,
}
_SIMULATED: dict[str, Path] = {}


def simulated_store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A tiny study run by `simulate` (3 participants, both conditions, 3 generations of 1 s
    trials, pool 10), plus one HMHE session the protocol interrupted after 9 ratings.

    Built once per test process and shared: tests must only read it.
    """
    if "data" in _SIMULATED:
        return _SIMULATED["data"]
    from console.cli import main
    from console.config import ExperimentConfig
    from console.run.headless import run_session
    from console.run.signals import StopRequest

    data = tmp_path_factory.mktemp("simulated") / "data"
    sets = [arg for key, value in SIM_OVERRIDES.items() for arg in ("--set", f"{key}={value}")]
    assert main(["simulate", "--participants", "3", "--data", str(data), "--quiet", *sets]) == 0
    stop = StopRequest()

    def stop_after_nine(done: int, total: int) -> None:
        if done == 9:
            stop.set("experimenter stopped the session")

    config = ExperimentConfig().with_overrides(SIM_OVERRIDES)
    result = run_session(
        data, "S04", "hmhe", config=config, seed=4, on_rating=stop_after_nine, stop=stop
    )
    assert result.status == "interrupted"
    _SIMULATED["data"] = data
    return data


# --- the reader on this layout ---------------------------------------------------------------


def test_load_study_reads_every_session_and_tags_rows(tmp_path: Path) -> None:
    data = write_study(tmp_path, participants=2)
    write_session(data, "P03-hmhe", "P03", "hmhe", status="interrupted", seed=99)
    study = load_study(data)
    assert [s.session_id for s in study.sessions] == [
        "P01-hmhe",
        "P01-iec",
        "P02-hmhe",
        "P02-iec",
        "P03-hmhe",
    ]
    trials = study.table("trials")
    assert list(trials.columns[:5]) == [
        "session_id",
        "participant_id",
        "condition",
        "session_status",
        "generation",
    ]
    assert set(trials.loc[trials.session_id == "P03-hmhe", "session_status"]) == {"interrupted"}
    assert [s.session_id for s in study.select().sessions] == [
        "P01-hmhe",
        "P01-iec",
        "P02-hmhe",
        "P02-iec",
    ]
    # the same rows as reading each file by hand
    by_hand = sum(len(pd.read_parquet(p)) for p in data.glob("sessions/*/trials.parquet"))
    assert len(trials) == by_hand


def test_missing_optional_tables_are_tolerated(tmp_path: Path) -> None:
    write_session(tmp_path, "S1", "P01", "hmhe", tables=("trials", "generations"))
    study = load_study(tmp_path)
    assert study.table("questionnaire").empty
    assert not study.has_table("questionnaire")
    assert len(study.table("generations")) == 3


def test_bad_store_is_one_clear_error(tmp_path: Path) -> None:
    with pytest.raises(ConsoleError, match="does not exist"):
        load_study(tmp_path / "nope")
    with pytest.raises(ConsoleError, match="no sessions"):
        load_study(tmp_path)
    (tmp_path / "sessions" / "broken").mkdir(parents=True)
    (tmp_path / "sessions" / "broken" / "session.json").write_text("{not json")
    with pytest.raises(ConsoleError, match="no readable sessions.*broken"):
        load_study(tmp_path)


def test_unreadable_session_is_reported_not_guessed(tmp_path: Path) -> None:
    write_session(tmp_path, "S1", "P01", "hmhe")
    (tmp_path / "sessions" / "S2").mkdir()
    (tmp_path / "sessions" / "S2" / "session.json").write_text("[]")
    study = load_study(tmp_path)
    assert [s.session_id for s in study.sessions] == ["S1"]
    assert any("S2" in note for note in study.notes)

"""HMHE in behaviour space, run headless end to end: the pool's background runs are journalled
and tabled, estimates and selection use them, and a session stopped while they were due resumes
to the same tables."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from table_digest import store_digest

from console.behaviour.runner import InlineRunner, ProcessRunner
from console.cli import main
from console.config import ExperimentConfig
from console.protocol import BehaviourRequest
from console.run.headless import run_session
from console.run.signals import StopRequest
from sim import WorldConfig

BEHAVIOUR = ExperimentConfig().with_overrides(
    {
        "evolution.pool_size": 8,
        "evolution.n_rated": 3,
        "evolution.som_radius": 1,
        "evolution.som_epochs": 5,
        "evolution.estimation_space": "behaviour",
        "evolution.selection_space": "behaviour",
        "protocol.generations": 3,
        "protocol.trial_seconds": 3.0,
        "protocol.min_trial_seconds": 0.0,
        "questionnaire.every": 0,
        "behaviour.trial_seconds": 2.0,
    }
)


def journal(path: Path, kind: str) -> list[dict]:
    lines = (path / "journal.jsonl").read_text().splitlines()
    return [r for r in map(json.loads, lines) if r["kind"] == kind]


def test_a_behaviour_session_runs_its_pool_and_estimates_from_what_it_saw(tmp_path: Path) -> None:
    result = run_session(tmp_path, "S01", "hmhe", "keeper", BEHAVIOUR, seed=3)
    assert result.status == "complete"
    observed = journal(result.path, "behaviour_observed")
    assert [r["generation"] for r in observed] == [0, 1, 2]
    assert observed[0]["traces"] == 0 and observed[1]["traces"] == 3  # gen 0's trials
    assert observed[1]["partner"]["kind"] == "reactive"
    behaviour = pd.read_parquet(result.path / "behaviour.parquet")
    assert len(behaviour) == 3 * 8
    names = observed[0]["names"]
    assert np.isfinite(behaviour[names].to_numpy()).all()
    assert behaviour["duration_s"].isna().all()  # not a feature HMHE uses
    individuals = pd.read_parquet(result.path / "individuals.parquet")
    estimated = individuals[individuals["fitness_source"] == "estimated"]
    # Estimates differ gene to gene (the genome-space estimate is nearly constant).
    assert estimated.groupby("generation")["fitness"].std().min() > 1e-3
    merged = behaviour.merge(individuals, on=["generation", "individual"])
    assert (merged["estimate_sd"].notna() == (merged["fitness_source"] == "estimated")).all()
    # What the estimator saw goes out with the data, described in the dictionary.
    out = tmp_path / "out"
    assert main(["export", str(tmp_path), "--out", str(out), "--format", "csv"]) == 0
    exported = pd.read_csv(out / "behaviour.csv")
    assert len(exported) == 3 * 8
    assert np.allclose(exported[names].to_numpy(), behaviour[names].to_numpy())
    dictionary = pd.read_csv(out / "data_dictionary.csv")
    described = dictionary[dictionary["table"] == "behaviour"].set_index("name")
    assert set(names) | {"partner", "estimate_sd", "runs"} <= set(described.index)
    assert described.loc["run_seconds", "unit"] == "s"


def test_plain_iec_with_the_same_config_runs_nothing_in_the_background(tmp_path: Path) -> None:
    result = run_session(tmp_path, "S01", "iec", "keeper", BEHAVIOUR, seed=3)
    assert result.status == "complete"
    assert journal(result.path, "behaviour_observed") == []
    assert len(pd.read_parquet(result.path / "behaviour.parquet")) == 0
    # The strategy that ran is plain IEC: a pool of n_rated, nothing estimated or run.
    ran = journal(result.path, "session_started")[0]["strategy_state"]["config"]
    assert ran["pool_size"] == 3
    assert ran["estimation_space"] == ran["selection_space"] == "genome"


@pytest.mark.parametrize("stop_after", [3, 4])
def test_a_session_stopped_while_its_runs_are_due_resumes_to_the_same_tables(
    tmp_path: Path, stop_after: int
) -> None:
    """Stopped after generation 0's last rating (its end waits for the runs) or in the middle
    of generation 1 (its features in): the resumed session's tables equal the uninterrupted."""
    whole = run_session(tmp_path / "whole", "S01", "hmhe", "keeper", BEHAVIOUR, seed=3)
    stop = StopRequest()

    def after(done: int, total: int) -> None:
        if done == stop_after:
            stop.set("test")

    cut = run_session(
        tmp_path / "cut", "S01", "hmhe", "keeper", BEHAVIOUR, seed=3, stop=stop, on_rating=after
    )
    assert cut.status == "interrupted"
    resumed = run_session(tmp_path / "cut", "S01", "hmhe", "keeper", BEHAVIOUR, seed=3, resume=True)
    assert resumed.status == "complete"
    a, b = store_digest(tmp_path / "whole"), store_digest(tmp_path / "cut")
    for table in a:
        if not table.endswith("events.parquet"):  # the stop and resume are events of their own
            assert a[table] == b[table], table
    assert whole.path.name == resumed.path.name


def test_a_background_process_sees_what_this_process_sees() -> None:
    rng = np.random.default_rng(1)
    request = BehaviourRequest(
        generation=0,
        genes=rng.uniform(-1, 1, size=(2, 28)),
        world_config=WorldConfig(),
        seconds=1.5,
        partner="builtin",
        seeds=((11,), (12,)),
        traces=(),
        step_id="g0/behaviour",
    )
    inline, process = InlineRunner(), ProcessRunner()
    try:
        inline.start(request)
        process.start(request)
        here, there = inline.result(), process.result(wait=True)
    finally:
        process.close()
    assert here is not None and there is not None
    assert here.features == there.features and here.names == there.names
    assert here.features[0] != here.features[1]


SLOW_RUNS = [
    "--participants", "P01", "--conditions", "hmhe", "--generations", "2",
    "--trial-seconds", "2", "--subject", "chaser", "--seed", "4", "--quiet",
    "--set", "evolution.pool_size=8", "--set", "evolution.n_rated=3",
    "--set", "evolution.som_radius=1", "--set", "evolution.estimation_space=behaviour",
    "--set", "questionnaire.every=0", "--set", "protocol.min_trial_seconds=0",
    # Runs long enough (8 genes x 25 s, about 1.5 s of CPU) that a kill lands while they run.
    "--set", "behaviour.trial_seconds=25",
]  # fmt: skip


@pytest.mark.slow
def test_a_kill_during_the_background_runs_resumes_to_the_same_tables(tmp_path: Path) -> None:
    import subprocess
    import sys
    import time

    assert main(["simulate", *SLOW_RUNS, "--data", str(tmp_path / "whole")]) == 0
    cut = tmp_path / "cut"
    proc = subprocess.Popen(
        [sys.executable, "-m", "console.cli", "simulate", *SLOW_RUNS, "--data", str(cut)],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    deadline = time.monotonic() + 120
    session = cut / "sessions" / "P01_hmhe"
    while proc.poll() is None and time.monotonic() < deadline:
        # Generation 0 rated: its end waits for the runs, which this process runs now.
        if (session / "journal.jsonl").exists() and len(journal(session, "rating")) == 3:
            break
        time.sleep(0.01)
    time.sleep(0.3)
    assert proc.poll() is None, "the session ended before the kill"
    proc.kill()
    proc.wait(timeout=30)
    assert journal(session, "behaviour_observed") == []  # killed while the runs ran
    assert main(["simulate", *SLOW_RUNS, "--data", str(cut), "--resume"]) == 0
    a, b = store_digest(tmp_path / "whole"), store_digest(cut)
    assert set(a) == set(b)
    for table in a:
        if not table.endswith("events.parquet"):
            assert a[table] == b[table], table


class CountingWorld:
    """A `sim.World` that counts its resets (one per background run)."""

    def __init__(self, config: object, seed: int) -> None:
        from sim import World

        self.world = World(config, seed)  # type: ignore[arg-type]
        self.resets = 0

    def reset(self, genome: np.ndarray, trial_seed: int | None = None):  # noqa: ANN201
        self.resets += 1
        return self.world.reset(genome, trial_seed=trial_seed)

    def step(self, command):  # noqa: ANN001, ANN201
        return self.world.step(command)

    def close(self) -> None:
        self.world.close()


def test_each_gene_runs_once_per_seed() -> None:
    from console.behaviour.runs import run_request

    worlds: list[CountingWorld] = []

    def make(config: object, seed: int) -> CountingWorld:
        worlds.append(CountingWorld(config, seed))
        return worlds[-1]

    genes = np.random.default_rng(2).uniform(-1, 1, size=(3, 28))
    request = BehaviourRequest(
        0, genes, WorldConfig(), 1.0, "builtin", ((1, 2), (3, 4), (5, 6)), (), "g0/behaviour"
    )
    result = run_request(request, make)
    assert worlds[0].resets == 6 and len(result.features) == 3

"""`analyze` on an export folder (Parquet, CSV, Psych-DS) gives the report of the store it came
from: every analysis CSV byte for byte."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from test_export_helpers import write_session, write_study

from console.analysis.method_comparison import method_measures
from console.cli import main
from console.store.dataset import read_dataset


def analyze_both(store: Path, tmp_path: Path, fmt: str, flags: list[str]) -> Path:
    """`analyze` on STORE and on its export in FMT (returned): every CSV of the two reports
    equal, byte for byte."""
    assert main(["analyze", str(store), "--out", str(tmp_path / "from-store"), *flags]) == 0
    exported = tmp_path / "export"
    assert main(["export", str(store), "--out", str(exported), "--format", fmt]) == 0
    assert main(["analyze", str(exported), "--out", str(tmp_path / "from-export"), *flags]) == 0
    expected = sorted((tmp_path / "from-store").glob("*.csv"))
    assert len(expected) > 10
    for path in expected:
        got = tmp_path / "from-export" / path.name
        assert got.read_bytes() == path.read_bytes(), path.name
    return exported


@pytest.fixture(scope="module")
def store(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("exports")
    data = write_study(root / "data", participants=5, generations=3)
    write_session(data, "P06-hmhe", "P06", "hmhe", status="interrupted", seed=60, generations=2)
    return data


@pytest.mark.parametrize("fmt", ["parquet", "csv", "psych-ds"])
@pytest.mark.parametrize("incomplete", [False, True])
def test_analyze_an_export_gives_the_stores_numbers(
    store: Path, tmp_path: Path, fmt: str, incomplete: bool
) -> None:
    flags = ["--no-figures", *(["--include-incomplete"] if incomplete else [])]
    analyze_both(store, tmp_path, fmt, flags)
    report = (tmp_path / "from-export" / "report.md").read_text()
    assert f"read from a {'parquet' if fmt == 'parquet' else 'csv'} export" in report


def test_a_folder_that_is_neither_is_one_line(tmp_path: Path, capsys) -> None:
    (tmp_path / "empty").mkdir()
    assert main(["analyze", str(tmp_path / "empty"), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error:") and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("fmt", ["parquet", "csv", "psych-ds"])
def test_a_simulated_studys_export_gives_its_true_scores_too(
    tmp_path_factory, tmp_path: Path, fmt: str
) -> None:
    import pandas as pd
    from test_export_helpers import simulated_store

    store = simulated_store(tmp_path_factory)
    analyze_both(store, tmp_path, fmt, ["--no-figures"])
    truth = pd.read_csv(tmp_path / "from-export" / "true_scores.csv")
    assert truth["final_elite_score"].notna().all()
    tests = pd.read_csv(tmp_path / "from-export" / "true_score_comparison.csv")
    assert set(tests["measure"]) == {"rated_true_score", "final_elite_score"}


def test_an_export_without_participant_states_says_what_it_could_not_compute(
    tmp_path_factory, tmp_path: Path
) -> None:
    import pandas as pd
    from test_export_helpers import simulated_store

    from console.export.formats import write_manifest

    store = simulated_store(tmp_path_factory)
    exported = tmp_path / "export"
    assert main(["export", str(store), "--out", str(exported), "--format", "parquet"]) == 0
    sessions = pd.read_parquet(exported / "sessions.parquet")
    sessions.drop(columns=["participant_state_json"]).to_parquet(exported / "sessions.parquet")
    # Changed after the export: refused, until its manifest says these are its files (as an
    # export by a version without the column would).
    assert main(["analyze", str(exported), "--out", str(tmp_path / "o"), "--no-figures"]) == 2
    write_manifest(exported, "parquet")
    assert main(["analyze", str(exported), "--out", str(tmp_path / "o"), "--no-figures"]) == 0
    report = (tmp_path / "o" / "report.md").read_text()
    assert "final_elite_score NOT computed for 6 sessions" in report
    assert "the export holds no participant state" in report


@pytest.fixture(scope="module")
def sweep_store(tmp_path_factory) -> Path:
    """The sweep of test_sweep_runs: two cells, each with an HMHE and an IEC session of one
    simulated subject."""
    from test_sweep_runs import N_SESSIONS, SPEC

    from console.sweep import LocalEngine, load_spec, run_sweep

    root = tmp_path_factory.mktemp("sweep")
    (root / "tiny.toml").write_text(SPEC)
    data = root / "data"
    outcome = run_sweep(load_spec(root / "tiny.toml"), data, LocalEngine(1), show_progress=False)
    assert outcome.counts.completed == N_SESSIONS and not outcome.failures
    return data


@pytest.mark.parametrize("fmt", ["parquet", "csv", "psych-ds"])
def test_a_sweeps_export_keeps_each_sessions_cell(
    sweep_store: Path, tmp_path: Path, fmt: str
) -> None:
    import pandas as pd

    exported = analyze_both(sweep_store, tmp_path, fmt, ["--no-figures"])
    cells = {
        f"tiny/{json.loads(p.read_text())['sweep']['cell_id']}"
        for p in sweep_store.glob("sessions/*/session.json")
    }
    truth = pd.read_csv(tmp_path / "from-export" / "true_scores.csv")
    assert len(cells) == 2 and set(truth["cell"]) == cells
    methods = [
        sorted(method_measures(read_dataset(source))["method"])
        for source in (sweep_store, exported)
    ]
    assert methods[1] == methods[0]
    assert set(methods[1]) == {
        f"{c} pool_size={n} questionnaire.every=1" for c in ("hmhe", "iec") for n in (14, 21)
    }

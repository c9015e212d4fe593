"""The sweep spec and its grid: bad specs refused naming the key, stable cell ids, documented
session ids and seeds."""

from __future__ import annotations

from pathlib import Path

import pytest

from console.cli import main
from console.errors import ConsoleError
from console.seeds import derive_seed
from console.sweep.grid import cell_configs, cell_id, expand_grid, plan_sessions
from console.sweep.spec import load_spec, parse_spec

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sweep.toml"

GOOD = {
    "sweep": {
        "conditions": ["hmhe", "iec"],
        "subjects": ["approacher", "chaser"],
        "replicates": 2,
        "generations": 2,
        "trial_seconds": 1,
        "seed": 7,
    },
    "grid": {"evolution.pool_size": [14, 35], "evolution": {"estimator": ["paper", "idw"]}},
}


def with_sweep(**changes: object) -> dict:
    sweep = {**GOOD["sweep"], **changes}
    return {"sweep": {k: v for k, v in sweep.items() if v is not None}, "grid": GOOD["grid"]}


def test_the_issue_form_parses_and_nested_grid_tables_are_dotted_keys() -> None:
    spec = parse_spec(GOOD, source=Path("study/pools.toml"))
    assert spec.name == "pools" and spec.conditions == ("hmhe", "iec")
    assert spec.grid == {"evolution.pool_size": (14, 35), "evolution.estimator": ("paper", "idw")}
    assert spec.trial_seconds == 1.0 and spec.generations == 2 and spec.seeding == "common"


@pytest.mark.parametrize(
    ("data", "named"),
    [
        (with_sweep(replicate=3), "[sweep] replicate: unknown key"),
        (with_sweep(replicates=0), "[sweep] replicates: must be at least 1"),
        (with_sweep(replicates=True), "[sweep] replicates: expected an integer"),
        (with_sweep(seed=None), "[sweep] seed: missing"),
        (with_sweep(conditions=["hmhe", "plain"]), "[sweep] conditions: unknown condition"),
        (with_sweep(subjects=[]), "[sweep] subjects: expected a non-empty list"),
        (with_sweep(subjects=["a", "a"]), "[sweep] subjects: duplicate"),
        (with_sweep(trial_seconds=-1), "[sweep] trial_seconds: expected a positive number"),
        (with_sweep(seeding="random"), "[sweep] seeding:"),
        (with_sweep(name="../x"), "[sweep] name:"),
        (with_sweep(base="no/such.toml"), "[sweep] base: config file"),
        ({**GOOD, "grdi": {}}, "unknown section [grdi]"),
        ({"grid": GOOD["grid"]}, "missing [sweep]"),
        ({**GOOD, "grid": {"evolution.pool_size": []}}, "'evolution.pool_size': needs at least"),
        ({**GOOD, "grid": {"evolution.pool_size": [14, 14]}}, "'evolution.pool_size': duplicate"),
        ({**GOOD, "grid": {"world.x": [[1, 2]]}}, "'world.x': values must be"),
    ],
)
def test_bad_spec_is_refused_naming_the_key(data: dict, named: str) -> None:
    with pytest.raises(ConsoleError) as err:
        parse_spec(data, source=Path("s.toml"))
    assert named in str(err.value)
    assert "\n" not in str(err.value)


def test_cell_ids_depend_only_on_the_cell() -> None:
    spec = parse_spec(GOOD)
    ids = {tuple(c.overrides.items()): c.cell_id for c in expand_grid(spec)}
    assert len(set(ids.values())) == 4
    # Reordering the grid and adding a level keeps every existing cell's id.
    grown = {
        **GOOD,
        "grid": {"evolution.estimator": ["idw", "knn", "paper"], "evolution.pool_size": [35, 14]},
    }
    regrown = {c.cell_id for c in expand_grid(parse_spec(grown))}
    assert set(ids.values()) < regrown and len(regrown) == 6
    assert (
        cell_id({"evolution.pool_size": 14, "evolution.estimator": "paper"})
        == ids[(("evolution.pool_size", 14), ("evolution.estimator", "paper"))]
    )


def test_session_ids_and_seeds_follow_the_documented_rule() -> None:
    spec = parse_spec(GOOD, source=Path("pools.toml"))
    cells = expand_grid(spec)
    plans = plan_sessions(spec, cells)
    assert len(plans) == 4 * 2 * 2 * 2
    assert len({p.session_id for p in plans}) == len(plans)
    first = plans[0]
    assert first.session_id == f"pools-{cells[0].cell_id}-approacher-r1-hmhe"
    assert first.participant_id == "pools-approacher-r1"
    # The headless runner's own rule, with the spec's seed as the study seed.
    assert first.study_seed == 7
    assert first.seed == derive_seed(7, "pools-approacher-r1", "hmhe")
    # Common random numbers: one simulated person per subject and replicate, the same session
    # seed in every cell.
    people = {(p.subject, p.replicate): {p.participant_id} for p in plans}
    for p in plans:
        people[(p.subject, p.replicate)].add(p.participant_id)
    assert all(len(ids) == 1 for ids in people.values()) and len(people) == 4
    assert len({p.seed for p in plans}) == 4 * 2
    independent = plan_sessions(parse_spec(with_sweep(seeding="independent")), cells)
    assert len({p.participant_id for p in independent}) == 4 * 2 * 2
    assert len({p.seed for p in independent}) == len(independent)
    assert independent[0].participant_id == f"sweep-{cells[0].cell_id}-approacher-r1"


def test_participant_ids_too_long_are_refused() -> None:
    spec = parse_spec(with_sweep(name="n" * 40, subjects=["package.module:" + "A" * 30]))
    with pytest.raises(ConsoleError, match="invalid participant id .*shorten"):
        plan_sessions(spec, expand_grid(spec))


def test_subjects_that_give_the_same_id_are_refused() -> None:
    spec = parse_spec(with_sweep(subjects=["my.mod:A", "my_mod:A"]))
    with pytest.raises(ConsoleError, match="give the same id"):
        plan_sessions(spec, expand_grid(spec))


def test_empty_grid_is_one_cell_of_the_base_config() -> None:
    spec = parse_spec({"sweep": GOOD["sweep"]})
    (cell,) = expand_grid(spec)
    assert cell.overrides == {} and cell.label() == "(base config)"


def test_example_spec_is_valid() -> None:
    spec = load_spec(EXAMPLE)
    assert spec.grid and expand_grid(spec)


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "spec.toml"
    path.write_text(text)
    return path


HEAD = '[sweep]\nconditions=["hmhe"]\nsubjects=["approacher"]\nreplicates=1\nseed=1\n'


@pytest.mark.parametrize(
    ("text", "named"),
    [
        (HEAD + '[grid]\n"evolution.pool_siz" = [14, 35]\n', "evolution.pool_siz"),
        (
            HEAD + '[grid]\n"evolution.pool_size" = [14, -3]\n',
            "[grid] evolution.pool_size: must be in 1..10000, got -3 (in the cell "
            "evolution.pool_size=-3)",
        ),
        (
            HEAD + 'generations=2\n[grid]\n"protocol.generations" = [1, 2]\n',
            "'protocol.generations': also set by [sweep] generations",
        ),
        (
            HEAD.replace('["approacher"]', '["approacher", "nobody"]'),
            "[sweep] subjects: cannot load 'nobody'",
        ),
    ],
)
def test_cli_refuses_a_bad_spec_before_anything_runs(
    tmp_path: Path, capsys, text: str, named: str
) -> None:
    data = tmp_path / "data"
    assert main(["sweep", str(write(tmp_path, text)), "--data", str(data)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and named in err[0]
    assert not data.exists()


def test_cli_refuses_a_bad_toml_file_and_a_missing_one(tmp_path: Path, capsys) -> None:
    assert main(["sweep", str(write(tmp_path, "[sweep\n")), "--data", str(tmp_path)]) == 2
    assert "not valid TOML" in capsys.readouterr().err
    assert main(["sweep", str(tmp_path / "none.toml")]) == 2
    assert "not found" in capsys.readouterr().err


def test_dry_run_lists_the_cells_and_runs_nothing(tmp_path: Path, capsys) -> None:
    assert main(["sweep", str(EXAMPLE), "--data", str(tmp_path / "d"), "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert "6 cells, 72 sessions (0 complete, 72 to run)" in out
    assert "evolution.pool_size=70, evolution.estimator=idw  [0/12 complete]" in out
    assert not (tmp_path / "d").exists()


def test_base_config_relative_to_the_spec_then_sweep_keys_then_cells(tmp_path: Path) -> None:
    (tmp_path / "lab.toml").write_text("[protocol]\ngenerations = 4\ntrial_seconds = 30\n")
    path = write(
        tmp_path,
        '[sweep]\nbase = "lab.toml"\nconditions=["hmhe"]\nsubjects=["approacher"]\n'
        'replicates=1\nseed=1\ntrial_seconds=5\n[grid]\n"evolution.pool_size" = [14, 21]\n',
    )
    spec = load_spec(path)
    assert spec.base == (tmp_path / "lab.toml").resolve()
    configs = cell_configs(spec, expand_grid(spec))
    assert [c["evolution"]["pool_size"] for c in configs.values()] == [14, 21]
    assert {c["protocol"]["generations"] for c in configs.values()} == {4}  # from the base
    assert {c["protocol"]["trial_seconds"] for c in configs.values()} == {5.0}  # [sweep] wins

"""The experiment config: one TOML file, every key documented, bad keys and values refused by
their dotted name before anything starts."""

from __future__ import annotations

import dataclasses
import re
import tomllib
from pathlib import Path

import pytest

from console.cli import main
from console.config import (
    ConfigError,
    ExperimentConfig,
    ProtocolConfig,
    QuestionnaireConfig,
    load_config,
)

EXAMPLE = Path(__file__).resolve().parents[1] / "config" / "example.toml"


def uncommented_example() -> dict:
    """The example with its commented-out keys and tables switched on."""
    lines = []
    for line in EXAMPLE.read_text(encoding="utf-8").splitlines():
        m = re.fullmatch(r"# ((\[[\w.]+\])|([a-z_]+ = .*))", line)
        lines.append(m.group(1) if m else line)
    return tomllib.loads("\n".join(lines))


def test_example_loads_and_gives_the_defaults() -> None:
    assert load_config(EXAMPLE).to_dict() == ExperimentConfig().to_dict()


def test_example_documents_every_key_with_a_valid_value() -> None:
    data = uncommented_example()
    config = ExperimentConfig.from_dict(data)  # every documented value is accepted
    defaults = ExperimentConfig()
    for section, obj in (
        ("evolution", defaults.evolution),
        ("world", defaults.world),
        ("protocol", defaults.protocol),
        ("questionnaire", defaults.questionnaire),
        ("behaviour", defaults.behaviour),
    ):
        documented = set(data[section])
        missing = {f.name for f in dataclasses.fields(obj)} - documented
        assert not missing, f"{section} keys missing from the example: {sorted(missing)}"
    assert set(data["world"]["agents"]) == set(defaults.world.agents)
    assert config.protocol == ProtocolConfig() and config.questionnaire == QuestionnaireConfig()


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ("[protocl]\ngenerations = 3", "protocl"),
        ("[protocol]\ngenerationz = 3", "protocol.generationz"),
        ("[questionnaire]\nevery_k = 3", "questionnaire.every_k"),
        ("[evolution]\npool = 3", "evolution.pool"),
        ("[world]\nphysics = 3", "world.physics"),
        ("[protocol]\ntrial_seconds = -1", "protocol.trial_seconds"),
        ("[protocol]\ngenerations = 0", "protocol.generations"),
        ("[protocol]\ngenerations = 2.5", "protocol.generations"),
        ("[protocol]\ntelemetry = 'yes'", "protocol.telemetry"),
        ("[protocol]\nmin_trial_seconds = 500", "protocol.min_trial_seconds"),
        ("[questionnaire]\nevery = -1", "questionnaire.every"),
        ("[questionnaire]\ninstrument = 'no-such-instrument'", "questionnaire.instrument"),
        ("[evolution]\npool_size = 3", "evolution.pool_size"),
        ("[evolution]\nestimator = 'magic'", "evolution.estimator"),
        ("[world]\nsonar_engine = 'laser'", "world.sonar_engine"),
        ("protocol = 3", "protocol"),
    ],
)
def test_bad_keys_and_values_are_refused_naming_the_dotted_key(tmp_path, text, key) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ConfigError) as err:
        load_config(path)
    message = str(err.value)
    assert "\n" not in message and str(path) in message
    assert re.search(rf"(^|\s){re.escape(key)}\b", message), message


def test_not_toml_and_missing_file_are_one_line(tmp_path) -> None:
    bad = tmp_path / "x.toml"
    bad.write_text("[protocol\n")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_config(bad)
    with pytest.raises(ConfigError, match="no such config file"):
        load_config(tmp_path / "missing.toml")


def test_overrides_are_validated_like_the_file() -> None:
    config = ExperimentConfig().with_overrides(
        {"evolution.pool_size": 14, "protocol.trial_seconds": 5}
    )
    assert config.evolution.pool_size == 14 and config.protocol.trial_seconds == 5.0
    with pytest.raises(ConfigError, match="evolution.pool_size"):
        ExperimentConfig().with_overrides({"evolution.pool_size": 2})
    with pytest.raises(ConfigError, match="nonsense"):
        ExperimentConfig().with_overrides({"nonsense": 1})


def test_round_trip_and_condition_pool_sizes() -> None:
    config = ExperimentConfig().with_overrides({"world.control_hz": 10, "evolution.n_rated": 5})
    assert ExperimentConfig.from_dict(config.to_dict()) == config
    assert config.evolution_for("hmhe").pool_size == 35
    assert config.evolution_for("iec").pool_size == 5


def test_shuffled_items_need_an_instrument_that_allows_it(tmp_path) -> None:
    path = tmp_path / "c.toml"
    path.write_text('[questionnaire]\nshuffle_items = true\ninstrument = "haga-workload"\n')
    assert load_config(path).questionnaire.shuffle_items


def test_questionnaire_schedule() -> None:
    q = QuestionnaireConfig(every=3)
    assert [g for g in range(10) if q.due_after(g, 10)] == [2, 5, 8]
    q = QuestionnaireConfig(every=3, at_end=True)
    assert [g for g in range(10) if q.due_after(g, 10)] == [2, 5, 8, 9]
    assert not any(QuestionnaireConfig(every=0).due_after(g, 10) for g in range(10))


def test_command_line_refuses_a_bad_config_before_creating_anything(tmp_path, capsys) -> None:
    path = tmp_path / "bad.toml"
    path.write_text("[protocol]\ntrial_seconds = 0\n")
    data = tmp_path / "data"
    code = main(["simulate", "--config", str(path), "--data", str(data), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "protocol.trial_seconds" in err[0]
    assert not data.exists()


def _documented_keys() -> dict[str, object]:
    """Every key the example documents, as a dotted key with its documented value."""

    def flat(table: dict, prefix: str) -> dict[str, object]:
        out: dict[str, object] = {}
        for key, value in table.items():
            if isinstance(value, dict):
                out.update(flat(value, f"{prefix}{key}."))
            else:
                out[f"{prefix}{key}"] = value
        return out

    return flat(uncommented_example(), "")


def _set_value(value: object) -> str:
    """A value as one would type it after `--set KEY=` (TOML)."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, str):
        return f'"{value}"'
    return repr(value)


SWEEP = {"subjects": ["approacher"], "conditions": ["iec"], "replicates": 1, "seed": 1}


def test_every_documented_key_is_overridable_by_set_and_by_a_grid() -> None:
    from console.commands.simulate import parse_overrides
    from console.sweep.grid import cell_configs, expand_grid
    from console.sweep.spec import parse_spec

    keys = _documented_keys()
    assert "world.agents.neck.lam" in keys and len(keys) > 60
    # A changed value where the key allows one, so the override is seen to land.
    changed = {"world.agents.neck.lam": 2.0, "protocol.generations": 4, "evolution.n_rated": 5}
    for dotted, value in keys.items():
        value = changed.get(dotted, value)
        pairs = parse_overrides([f"{dotted}={_set_value(value)}"])
        by_set = ExperimentConfig().with_overrides(pairs).to_dict()
        section, *path = dotted.split(".")
        node = by_set[section]
        for key in path[:-1]:
            node = node[key]
        assert node[path[-1]] == (tuple(value) if isinstance(value, list) else value) or (
            node[path[-1]] == value
        ), dotted
        if isinstance(value, list):
            continue  # a grid's levels are scalars: a list is its levels (see console.sweep.spec)
        spec = parse_spec(
            {
                "sweep": {**SWEEP, "name": "k"},
                "grid": {dotted: [value]},
            }
        )
        (by_grid,) = cell_configs(spec, expand_grid(spec)).values()
        assert by_grid == by_set, dotted


def test_an_override_is_refused_as_the_file_refuses_it(tmp_path) -> None:
    path = tmp_path / "c.toml"
    path.write_text('[world.agents.neck]\nlam = "x"\n')
    with pytest.raises(ConfigError) as from_file:
        load_config(path)
    with pytest.raises(ConfigError) as from_set:
        ExperimentConfig().with_overrides({"world.agents.neck.lam": "x"})
    assert str(from_file.value) == f"{path}: {from_set.value}"
    with pytest.raises(ConfigError, match=r"world.arena_length is a value, not a table"):
        ExperimentConfig().with_overrides({"world.arena_length.x": 1.0})
    with pytest.raises(ConfigError, match="unknown keys in agents.neck: foo"):
        ExperimentConfig().with_overrides({"world.agents.neck.foo": 1.0})


@pytest.mark.parametrize(
    "text",
    [
        "[world]\narena_length = 1e308",
        "[protocol]\ntrial_seconds = 1e300",
        "[world]\nrobot_mass = -2e9",
    ],
)
def test_absurd_magnitudes_are_refused(tmp_path, text) -> None:
    path = tmp_path / "c.toml"
    path.write_text(text)
    with pytest.raises(ConfigError, match="beyond any sensible magnitude"):
        load_config(path)


def test_a_config_with_several_errors_reports_every_one_a_line_each(tmp_path, capsys) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(
        "[protocol]\ngenerations = 0\ntrial_seconds = 300\nmin_trial_seconds = 200\n"
        "[world]\narena_length = 1e308\nbogus = 1\n[evolution]\nn_rated = 0\n"
        "[questionnaire]\nevery = -1\n[extra]\n"
    )
    code = main(["simulate", "--config", str(path), "--data", str(tmp_path / "d"), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    named = ["protocol.generations", "world.arena_length", "world.bogus", "evolution.n_rated"]
    named += ["questionnaire.every", "extra"]
    assert code == 2 and len(err) == len(named), err
    for key in named:
        assert sum(f": {key}" in line for line in err) == 1, (key, err)
    # min_trial_seconds is right beside the trial_seconds given with it: not reported.
    assert all(line.startswith(f"error: {path}: ") for line in err)
    assert not any("min_trial_seconds" in line for line in err)


def test_a_config_file_that_is_not_utf8_is_one_line(tmp_path, capsys) -> None:
    path = tmp_path / "latin1.toml"
    path.write_bytes("[protocol]\n# réglages\ngenerations = 2\n".encode("latin-1"))
    code = main(["simulate", "--config", str(path), "--data", str(tmp_path / "d"), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "not UTF-8" in err[0] and str(path) in err[0]


@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", "--data", ""],
        ["simulate", "--config", " "],
        ["export", "", "--out", "x"],
        ["analyze", "d", "--out", ""],
        ["sweep", ""],
        ["resume", ""],
        ["study", "--data", "", "show"],
    ],
)
def test_empty_paths_are_refused(tmp_path, monkeypatch, capsys, argv) -> None:
    monkeypatch.chdir(tmp_path)
    code = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "an empty path" in err[0]
    assert list(tmp_path.iterdir()) == []

"""The command line reports bad input as one line and a non-zero exit, never a traceback."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from console.cli import main


def test_unknown_command_is_one_line_error(capsys) -> None:
    assert main(["no-such-command"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown command 'no-such-command'" in err[0]


def test_bad_option_is_one_line_error(capsys) -> None:
    assert main(["tui", "--no-such-option"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unrecognized arguments" in err[0]


def test_installed_script_runs_help() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "console.cli", "--help"], capture_output=True, text=True, check=True
    )
    assert "tui" in out.stdout


def test_options_without_a_command_go_to_the_console(monkeypatch) -> None:
    seen = {}

    def fake_run(args) -> int:
        seen["data"] = args.data
        return 0

    import console.commands.tui as tui

    monkeypatch.setattr(tui, "run", fake_run)
    assert main(["--data", "elsewhere"]) == 0
    assert seen == {"data": "elsewhere"}


def test_a_headless_command_loads_neither_textual_nor_pybullet() -> None:
    code = (
        "import sys; from console.cli import build_parser; "
        "build_parser(only='export').parse_args(['export', 'data', '--out', 'out']); "
        "print(sorted(m for m in ('textual', 'pybullet') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize(
    "bad", ["protocol.trial_seconds=abc", "protocol.trial_seconds=nan",
            "protocol.trial_seconds=-5", "protocol.generations=true"],
)  # fmt: skip
def test_a_bad_set_value_is_refused_even_where_a_flag_sets_the_same_key(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], bad: str
) -> None:
    args = ["simulate", "--participants", "1", "--generations", "1", "--trial-seconds", "1"]
    assert main([*args, "--set", bad, "--data", str(tmp_path / "d"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {bad.split('=')[0]}: ") and "\n" not in err
    assert not (tmp_path / "d").exists()


def test_quiet_simulate_prints_nothing_when_all_goes_well(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    args = ["simulate", "--participants", "1", "--generations", "1", "--trial-seconds", "1"]
    assert main([*args, "--data", str(tmp_path / "d"), "--quiet"]) == 0
    out = capsys.readouterr()
    assert out.out == "" and out.err == ""
    assert main([*args, "--data", str(tmp_path / "e")]) == 0
    assert "simulated sessions" in capsys.readouterr().err  # without --quiet: the table

"""`run`, `demo` and `tui` check every argument before a screen opens: one line, exit 2, and
nothing written."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from console.cli import main


def one_line_error(capsys, argv: list[str]) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


@pytest.mark.parametrize(
    ("extra", "expected"),
    [
        (["--participant", "../etc", "--condition", "hmhe"], "invalid participant id"),
        (["--participant", "P01", "--condition", "ga"], "invalid choice: 'ga'"),
        (["--participant", "P01", "--condition", "hmhe", "--config", "nope.toml"], "nope.toml"),
        (
            ["--participant", "P01", "--condition", "iec", "--gamepad", "/dev/input/js9"],
            "does not exist",
        ),
        (["--participant", "P01", "--condition", "iec"], "needs a terminal"),
    ],
)
def test_run_refuses_bad_arguments_before_anything_opens(
    capsys, tmp_path: Path, extra: list[str], expected: str
) -> None:
    data = tmp_path / "data"
    line = one_line_error(capsys, ["run", "--data", str(data), *extra])
    assert expected in line
    assert not data.exists()


def test_run_names_a_bad_config_key(capsys, tmp_path: Path) -> None:
    config = tmp_path / "bad.toml"
    config.write_text("[protocol]\ntrial_secs = 3\n")
    line = one_line_error(
        capsys, ["run", "--participant", "P01", "--condition", "hmhe", "--config", str(config)]
    )
    assert "protocol.trial_secs" in line


def test_gamepad_path_needs_a_known_kind(capsys, tmp_path: Path) -> None:
    pad = tmp_path / "pad"
    os.mkfifo(pad)
    line = one_line_error(
        capsys, ["run", "--participant", "P01", "--condition", "hmhe", "--gamepad", str(pad)]
    )
    assert "--gamepad-kind" in line
    line = one_line_error(capsys, ["tui", "--input", "keyboard", "--gamepad", str(pad)])
    assert "drop one" in line


def test_demo_refuses_an_unknown_subject_and_bad_values(capsys) -> None:
    assert "--subject" in one_line_error(capsys, ["demo", "--subject", "nobody"])
    assert "protocol.trial_seconds" in one_line_error(capsys, ["demo", "--trial-seconds", "-1"])


def test_run_follows_the_study_plan(capsys, tmp_path: Path) -> None:
    data = tmp_path / "data"
    assert main(["study", "--data", str(data), "init", "--participants", "P01..P02"]) == 0
    capsys.readouterr()
    from console.plan.study_plan import load_plan

    first, second = load_plan(data).orders["P02"]
    line = one_line_error(
        capsys, ["run", "--data", str(data), "--participant", "P02", "--condition", second]
    )
    assert "study plan gives P02" in line
    line = one_line_error(
        capsys, ["run", "--data", str(data), "--participant", "P99", "--condition", first]
    )
    assert "not in the study plan" in line


def test_building_the_command_line_loads_neither_textual_nor_the_world() -> None:
    import subprocess
    import sys

    code = (
        "import sys\nfrom console.cli import build_parser\nbuild_parser()\n"
        "print(sorted(m for m in ('textual', 'pybullet', 'sim') if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_the_display_options_are_checked_and_a_locale_forced_ascii_is_said(
    capsys, monkeypatch: pytest.MonkeyPatch
) -> None:
    import argparse

    from console.input.options import display_caps
    from console.render.terminal_caps import TerminalCaps

    err = one_line_error(capsys, ["run", "--participant", "P01", "--condition", "hmhe",
                                  "--charset", "latin1"])  # fmt: skip
    assert "invalid choice: 'latin1'" in err
    for name in ("LC_ALL", "LC_CTYPE", "PYTHONUTF8", "NO_COLOR"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setenv("LANG", "C")
    monkeypatch.setenv("TERM", "xterm-256color")
    caps = display_caps(argparse.Namespace(charset="auto", colour="auto"))
    assert caps == TerminalCaps(charset="ascii", colour="256")
    assert "draws in ASCII" in capsys.readouterr().err
    # Asked for explicitly, it is no surprise: nothing is said.
    caps = display_caps(argparse.Namespace(charset="ascii", colour="none"))
    assert caps == TerminalCaps(charset="ascii", colour="none")
    assert capsys.readouterr().err == ""


def test_run_app_turns_the_mouse_off_and_gives_textual_the_colour_choice(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import console.tui.app
    from console.commands.run import run_app
    from console.render.terminal_caps import TerminalCaps

    seen: list[tuple[str | None, dict]] = []

    class App:
        protocol, exit_note, return_code = None, "", 0

        def run(self, **options):
            seen.append((os.environ.get("NO_COLOR"), options))
            return 0

    monkeypatch.setattr(console.tui.app, "create_app", lambda **kw: App())
    # Recorded before run_app sets it, so the NO_COLOR it sets does not leak into later tests.
    monkeypatch.setenv("NO_COLOR", "1")
    monkeypatch.delenv("NO_COLOR")
    assert run_app(caps=TerminalCaps(colour="none")) == 0
    monkeypatch.setenv("NO_COLOR", "1")
    assert run_app(caps=TerminalCaps(colour="256")) == 0  # asked for explicitly: colours
    assert seen == [("1", {"mouse": False}), (None, {"mouse": False})]

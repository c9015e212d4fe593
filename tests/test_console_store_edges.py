"""The store's edges: folder identity, the lock before judging, symbolic links, one-line errors,
permissions as another user, owner-only outputs, what a closed session leaves behind."""

from __future__ import annotations

import json
import os
import shutil
import stat
import subprocess
import sys
import tempfile
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from console.cli import main
from console.config import ExperimentConfig
from console.errors import ConsoleError
from console.run.headless import run_session
from console.run.signals import StopRequest
from console.store import SessionStore, StoreError
from sim.participants import Chaser

CONFIG = ExperimentConfig().with_overrides(
    {
        "protocol.generations": 2,
        "protocol.trial_seconds": 1.0,
        "evolution.som_epochs": 5,
        "questionnaire.every": 1,
    }
)
PYTHON = sys.executable
ROOT = Path(__file__).resolve().parents[1]


def _interrupted(data: Path, after: int = 3) -> Path:
    stop = StopRequest()

    def rated(done: int, total: int) -> None:
        if done == after:
            stop.set("test")

    result = run_session(data, "S01", "iec", "chaser", CONFIG, seed=2, stop=stop, on_rating=rated)
    assert result.status == "interrupted"
    return result.path


@pytest.fixture(scope="module")
def template(tmp_path_factory) -> Path:
    """DATA with one interrupted session (S01_iec) and one complete one (S02_iec)."""
    data = tmp_path_factory.mktemp("template")
    _interrupted(data)
    run_session(data, "S02", "iec", "chaser", CONFIG, seed=2)
    return data


@pytest.fixture
def data(template, tmp_path) -> Path:
    out = tmp_path / "data"
    shutil.copytree(template, out, symlinks=True)
    return out


def _err_lines(capsys) -> list[str]:
    return capsys.readouterr().err.strip().splitlines()


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(folder)): p.read_bytes()
        for p in sorted(folder.rglob("*"))
        if p.is_file() and not p.is_symlink()
    }


# -- what a closed session leaves ------------------------------------------------------------
def test_a_closed_session_leaves_no_lock_and_no_empty_folder(data) -> None:
    for name in ("S01_iec", "S02_iec"):
        folder = data / "sessions" / name
        assert not (folder / ".lock").exists()
        assert not [p for p in folder.iterdir() if p.is_dir() and not any(p.iterdir())]


# -- never delete or replace a folder holding data -------------------------------------------
@pytest.mark.parametrize("journal", ["empty", "missing"])
def test_tables_beside_an_empty_journal_are_refused_and_kept(data, capsys, journal) -> None:
    folder = data / "sessions" / "S01_iec"
    if journal == "empty":
        (folder / "journal.jsonl").write_bytes(b"")
    else:
        (folder / "journal.jsonl").unlink()
    before = _snapshot(folder)
    args = ["simulate", "--participants", "S01", "--conditions", "iec", "--subject", "chaser"]
    args += ["--seed", "2", "--generations", "2", "--trial-seconds", "1", "--quiet"]
    args += ["--set", "evolution.som_epochs=5", "--set", "questionnaire.every=1"]
    code = main([*args, "--data", str(data), "--resume"])
    err = _err_lines(capsys)
    assert code == 2 and len(err) == 1, err
    assert f"journal.jsonl is {journal}" in err[0] and "restore journal.jsonl" in err[0]
    assert _snapshot(folder) == before
    assert main(["resume", str(folder)]) == 2
    assert "restore journal.jsonl" in _err_lines(capsys)[0]
    assert _snapshot(folder) == before


def test_a_folder_killed_while_being_created_is_taken_over(tmp_path) -> None:
    folder = tmp_path / "sessions" / "S01_iec"
    folder.mkdir(parents=True)
    (folder / "session.json").write_text("{}")
    (folder / "journal.jsonl").write_bytes(b"")
    (folder / "telemetry.parts").mkdir()
    result = run_session(tmp_path, "S01", "iec", "chaser", CONFIG, seed=2, resume=True)
    assert result.status == "complete" and result.path == folder


def test_the_lock_is_taken_before_the_folder_is_judged(tmp_path) -> None:
    meta = {"participant_id": "S01", "condition": "iec", "config": {}}
    first = SessionStore.create(tmp_path, "S01_iec", meta, now=0.0)
    try:
        with pytest.raises(ConsoleError, match="in use by another process"):
            SessionStore.create(tmp_path, "S01_iec", meta, now=0.0)
        assert (first.path / "session.json").exists() and (first.path / ".lock").exists()
    finally:
        first.close()
    assert not (first.path / ".lock").exists()


@pytest.mark.slow
def test_two_runs_into_one_fresh_folder(tmp_path) -> None:
    """Both start at once: one runs the session, the other is refused in one line."""
    args = [PYTHON, "-m", "console.cli", "simulate", "--participants", "S01", "--quiet"]
    args += ["--conditions", "iec", "--generations", "2", "--trial-seconds", "2"]
    args += ["--data", str(tmp_path), "--resume"]
    procs = [
        subprocess.Popen(args, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        for _ in range(2)
    ]
    outcomes = [(p.wait(timeout=120), p.stderr.read()) for p in procs]
    for code, err in outcomes:
        assert "Traceback" not in err and "No such file" not in err, err
        assert code == 0 or "in use by another process" in err or "complete" in err, err
    assert sorted(code for code, _ in outcomes)[0] == 0
    folder = tmp_path / "sessions" / "S01_iec"
    assert json.loads((folder / "session.json").read_text())["status"] == "complete"
    assert pq.read_metadata(folder / "trials.parquet").num_rows == 14


# -- a folder is its own identity ------------------------------------------------------------
def test_resume_works_in_the_folder_given_not_the_one_its_id_names(data, tmp_path, capsys) -> None:
    original = data / "sessions" / "S01_iec"
    backup = tmp_path / "backup" / "sessions" / "S01_iec"
    shutil.copytree(original, backup)
    before = _snapshot(original)
    assert main(["resume", str(backup), "--quiet"]) == 0
    assert _snapshot(original) == before
    assert json.loads((backup / "session.json").read_text())["status"] == "complete"
    assert pq.read_metadata(backup / "trials.parquet").num_rows == 14


def test_a_renamed_copy_is_resumed_only_when_asked(data, tmp_path, capsys) -> None:
    original = data / "sessions" / "S01_iec"
    copy = tmp_path / "S01_iec-copy"
    shutil.copytree(original, copy)
    before = _snapshot(copy)
    assert main(["resume", str(copy), "--quiet"]) == 2
    err = _err_lines(capsys)
    assert len(err) == 1 and "'S01_iec'" in err[0] and "--allow-renamed" in err[0]
    assert _snapshot(copy) == before
    untouched = _snapshot(original)
    assert main(["resume", str(copy), "--quiet", "--allow-renamed"]) == 0
    assert _snapshot(original) == untouched
    trials = pq.read_table(copy / "trials.parquet").to_pydict()
    assert set(trials["session_id"]) == {"S01_iec"} and len(trials["session_id"]) == 14


# -- one line for every bad file -------------------------------------------------------------
@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("[1, 2]", "a JSON object is expected"),
        ('"running"', "a JSON object is expected"),
        ("{not json", "not JSON"),
        ('{"session_id": "S01_iec"}', "no 'participant_id' key"),
    ],
)
def test_a_bad_session_json_is_one_line(data, capsys, text, words) -> None:
    folder = data / "sessions" / "S01_iec"
    (folder / "session.json").write_text(text)
    journal = (folder / "journal.jsonl").read_bytes()
    for argv in (["resume", str(folder)], ["export", str(data), "--out", str(data / "x")]):
        code = main(argv)
        err = _err_lines(capsys)
        if argv[0] == "resume":
            assert code == 2 and len(err) == 1 and words in err[0], err
            assert str(folder / "session.json") in err[0]
        else:
            assert "Traceback" not in "\n".join(err)
    assert (folder / "journal.jsonl").read_bytes() == journal


def test_a_subject_that_cannot_be_imported_leaves_the_journal_as_found(data, capsys) -> None:
    folder = data / "sessions" / "S01_iec"
    meta = json.loads((folder / "session.json").read_text())
    meta["subject"] = "no_such_module_xyz:Person"
    (folder / "session.json").write_text(json.dumps(meta))
    before = _snapshot(folder)
    assert main(["resume", str(folder), "--quiet"]) == 2
    err = _err_lines(capsys)
    assert len(err) == 1 and "subject" in err[0] and "session.json" in err[0], err
    assert _snapshot(folder) == before


def test_a_refused_resume_keeps_a_torn_journal_tail(data, capsys) -> None:
    folder = data / "sessions" / "S01_iec"
    with open(folder / "journal.jsonl", "ab") as fh:
        fh.write(b'{"seq": 999, "kind": "tor')
    before = (folder / "journal.jsonl").read_bytes()
    meta = json.loads((folder / "session.json").read_text())
    meta["status"] = "paused"  # no such status: refused by the protocol, after the read
    (folder / "session.json").write_text(json.dumps(meta))
    assert main(["resume", str(folder), "--quiet"]) == 2
    err = _err_lines(capsys)
    assert len(err) == 1 and "unknown session status 'paused'" in err[0], err
    assert (folder / "journal.jsonl").read_bytes() == before


# -- symbolic links --------------------------------------------------------------------------
def test_a_symlinked_session_folder_is_refused_in_one_line(data, tmp_path, capsys) -> None:
    real = tmp_path / "elsewhere"
    shutil.move(data / "sessions" / "S01_iec", real)
    (data / "sessions" / "S01_iec").symlink_to(real)
    before = _snapshot(real)
    assert main(["resume", str(data / "sessions" / "S01_iec"), "--quiet"]) == 2
    err = _err_lines(capsys)
    assert len(err) == 1 and "symbolic link" in err[0], err
    args = ["simulate", "--participants", "S01", "--conditions", "iec", "--subject", "chaser"]
    args += ["--seed", "2", "--generations", "2", "--trial-seconds", "1", "--quiet", "--resume"]
    assert main([*args, "--data", str(data)]) == 2
    err = _err_lines(capsys)
    assert len(err) == 1 and "symbolic link" in err[0], err
    assert _snapshot(real) == before


@pytest.mark.parametrize("name", ["journal.jsonl", ".lock"])
def test_no_write_through_a_symlinked_journal_or_lock(data, tmp_path, capsys, name) -> None:
    folder = data / "sessions" / "S01_iec"
    target = tmp_path / f"outside-{name}"
    if (folder / name).exists():
        shutil.move(folder / name, target)
    else:
        target.write_bytes(b"")
    os.chmod(target, 0o644)
    (folder / name).symlink_to(target)
    before = target.read_bytes()
    assert main(["resume", str(folder), "--quiet"]) == 2
    err = _err_lines(capsys)
    assert len(err) == 1 and "symbolic link" in err[0] and name in err[0], err
    assert target.read_bytes() == before
    assert stat.S_IMODE(target.stat().st_mode) == 0o644  # not chmodded through the link


def test_an_output_file_that_is_a_symlink_is_replaced_not_written_through(data, tmp_path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    victim = tmp_path / "victim.csv"
    victim.write_text("keep me\n")
    (out / "trials.csv").symlink_to(victim)
    assert main(["export", str(data), "--out", str(out), "--format", "csv", "--force"]) == 0
    assert victim.read_text() == "keep me\n"
    assert not (out / "trials.csv").is_symlink()


# -- owner-only outputs ----------------------------------------------------------------------
def _modes(folder: Path) -> dict[str, int]:
    return {str(p.relative_to(folder)): stat.S_IMODE(p.lstat().st_mode) for p in folder.rglob("*")}


@pytest.mark.slow
def test_analyze_export_and_sweep_write_owner_only_whatever_the_umask(data, tmp_path) -> None:
    spec = tmp_path / "sweep.toml"
    spec.write_text(
        '[sweep]\nname = "tiny"\nconditions = ["iec"]\nsubjects = ["chaser"]\nreplicates = 1\n'
        "generations = 1\ntrial_seconds = 1\nseed = 1\n"
        '[grid]\n"evolution.som_epochs" = [5]\n'
    )
    old = os.umask(0)
    try:
        outs = {
            "analyze": ["analyze", str(data), "--out", str(tmp_path / "a" / "analyze")],
            "csv": ["export", str(data), "--out", str(tmp_path / "e" / "csv"), "--format", "csv"],
            "psych": ["export", str(data), "--out", str(tmp_path / "p"), "--format", "psych-ds"],
            "sweep": ["sweep", str(spec), "--data", str(tmp_path / "sd"), "--workers", "1"],
        }
        outs["sweep"] += ["--no-progress", "--report", str(tmp_path / "r")]
        for argv in outs.values():
            assert main(argv) == 0, argv
    finally:
        os.umask(old)
    for root in ("a", "e", "p", "sd", "r"):
        modes = _modes(tmp_path / root)
        assert any(name.endswith(".png") for name in modes) or root not in ("a", "r")
        wrong = {
            name: oct(mode)
            for name, mode in modes.items()
            if mode != (0o700 if (tmp_path / root / name).is_dir() else 0o600)
        }
        assert not wrong, (root, wrong)


# -- permissions, as another user ------------------------------------------------------------
_NOBODY = 65534
# The interpreter lives under /root here, out of another user's reach, so the command runs in a
# forked child (no exec) with what it imports loaded before it becomes that user. Run by a user
# other than root, the store is closed to that user (mode 000) instead.
_PRELOAD = (
    "console.commands.simulate",
    "console.commands.resume",
    "console.commands.export",
    "console.commands.analyze",
    "console.commands.study",
    "console.run.headless",
    "console.export",
    "console.analysis",
    "console.plan.study_plan",
    "console.sweep.local_pool",  # it imports multiprocessing.forkserver, as nobody cannot
    "rich.progress",
    "rich.table",
)


def _run_as_nobody(argv: list[str]) -> tuple[int, str]:
    import importlib

    for name in _PRELOAD:
        importlib.import_module(name)
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: become nobody, run the command, report its status
        code = 99
        try:
            os.close(read)
            os.dup2(write, 2)
            sys.stderr = os.fdopen(2, "w", closefd=False)
            if os.geteuid() == 0:
                os.setgroups([])
                os.setgid(_NOBODY)
                os.setuid(_NOBODY)
            code = main(argv)
        except BaseException as exc:  # noqa: BLE001 - reported to the parent as text
            import traceback

            sys.stderr.write("Traceback\n" + "".join(traceback.format_exception(exc)))
        finally:
            sys.stderr.flush()
            os._exit(code)
    os.close(write)
    with os.fdopen(read) as fh:
        err = fh.read()
    _pid, status = os.waitpid(pid, 0)
    return os.waitstatus_to_exitcode(status), err


@pytest.fixture
def shared(template) -> Path:
    """A copy of the template in a folder anyone may enter (the store itself stays 0700)."""
    place = Path(tempfile.mkdtemp(prefix="hmhe-perm-"))
    os.chmod(place, 0o755)
    shutil.copytree(template, place / "data", symlinks=True)
    os.chmod(place / "data", 0o700)
    yield place
    shutil.rmtree(place)


@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", "--data", "{data}", "--resume", "--participants", "S01", "--quiet"],
        ["resume", "{data}/sessions/S01_iec", "--quiet"],
        ["export", "{data}", "--out", "{place}/out"],
        ["analyze", "{data}", "--out", "{place}/out"],
        ["study", "--data", "{data}", "show"],
    ],
)
def test_another_user_gets_one_line_naming_the_path(shared, argv) -> None:
    argv = [a.format(data=shared / "data", place=shared) for a in argv]
    before = _snapshot(shared / "data")
    if os.geteuid() != 0:  # not root: the store is closed to its own user instead
        os.chmod(shared / "data", 0)
    try:
        code, err_text = _run_as_nobody(argv)
    finally:
        os.chmod(shared / "data", 0o700)
    err = err_text.strip().splitlines()
    assert code == 2 and len(err) == 1, err_text
    assert err[0].startswith("error: ") and "Permission denied" in err[0], err
    assert str(shared / "data") in err[0]
    assert _snapshot(shared / "data") == before


def test_a_store_error_is_not_a_traceback_for_an_unreadable_session(data, capsys) -> None:
    folder = data / "sessions" / "S01_iec"
    (folder / "session.json").unlink()
    (folder / "session.json").mkdir()
    with pytest.raises(StoreError, match="session.json"):
        SessionStore.open(folder, now=0.0)


# -- loose ends: the phase of a drop, the status after a failed write ------------------------
def test_a_drop_during_a_trial_is_journalled_in_that_trial(tmp_path) -> None:
    from console_fakes import FakeClock, drive, small_config, snapshot

    from console.protocol import ExperimentProtocol

    clock = FakeClock()
    proto = ExperimentProtocol.create(tmp_path, "P01", "hmhe", small_config(), seed=1, clock=clock)
    drive(proto, clock, max_steps=2)  # one trial and its rating
    step = proto.start_trial()
    for tick in range(1, 6):
        clock.advance(0.05)
        proto.record_tick(snapshot(tick))
    proto.interrupt("signal SIGHUP")
    proto.close()
    lines = (proto.session_dir / "journal.jsonl").read_text().splitlines()
    last = json.loads(lines[-1])
    assert last["kind"] == "session_interrupted" and last["phase"] == "trial"
    assert (last["generation"], last["trial"]) == (step.generation, step.trial)
    assert last["t_trial"] > 0


@pytest.mark.slow
def test_after_a_failed_write_the_status_is_not_running_and_resume_completes(tmp_path) -> None:
    """A file-size limit makes the store's writes fail part way, as a full disk does."""
    import resource
    import signal

    def limited() -> None:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write fails (EFBIG) instead
        resource.setrlimit(resource.RLIMIT_FSIZE, (64 * 1024, 64 * 1024))

    args = [PYTHON, "-m", "console.cli", "simulate", "--participants", "S01", "--quiet"]
    args += ["--conditions", "iec", "--generations", "2", "--trial-seconds", "6"]
    args += ["--data", str(tmp_path)]
    proc = subprocess.run(
        args, cwd=ROOT, capture_output=True, text=True, preexec_fn=limited, timeout=300
    )
    err = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(err) == 1 and "File too large" in err[0], proc.stderr
    folder = tmp_path / "sessions" / "S01_iec"
    assert json.loads((folder / "session.json").read_text())["status"] == "interrupted"
    journal = [json.loads(line) for line in (folder / "journal.jsonl").read_text().splitlines()]
    assert journal[-1]["kind"] == "session_interrupted"
    assert main([*args[3:], "--resume"]) == 0
    assert pq.read_metadata(folder / "trials.parquet").num_rows == 14


def test_simulate_resume_refuses_a_copy_put_in_another_session_s_place(data, capsys) -> None:
    sessions = data / "sessions"
    shutil.copytree(sessions / "S01_iec", sessions / "S03_iec")
    before = _snapshot(sessions / "S03_iec")
    args = ["simulate", "--participants", "S03", "--conditions", "iec", "--subject", "chaser"]
    args += ["--seed", "2", "--generations", "2", "--trial-seconds", "1", "--quiet"]
    args += ["--set", "evolution.som_epochs=5", "--set", "questionnaire.every=1"]
    assert main([*args, "--data", str(data), "--resume"]) == 2
    err = _err_lines(capsys)
    assert len(err) == 1 and "says it is session 'S01_iec'" in err[0], err
    assert _snapshot(sessions / "S03_iec") == before


class Unrestorable(Chaser):
    """A simulated participant whose saved state cannot be loaded back (see the test below)."""

    def load_state_dict(self, state):
        raise ValueError("this participant's state cannot be restored")


def test_a_resume_that_fails_after_opening_still_ends_what_it_began(data) -> None:
    from console.run.headless import run_session as run

    folder = data / "sessions" / "S01_iec"
    meta = json.loads((folder / "session.json").read_text())
    meta["subject"] = "test_console_store_edges:Unrestorable"
    (folder / "session.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="cannot be restored"):
        run(data, "S01", "iec", resume=True)
    kinds = [json.loads(x)["kind"] for x in (folder / "journal.jsonl").read_text().splitlines()]
    assert kinds[-2:] == ["session_resumed", "session_interrupted"]
    assert json.loads((folder / "session.json").read_text())["status"] == "interrupted"
    assert not (folder / ".lock").exists()


def test_a_torn_telemetry_file_is_one_line_then_set_aside_the_session_completes(
    data, tmp_path, capsys
) -> None:
    """Killed after its last rating, before its status: the resume only completes it, and a
    torn telemetry.parquet stops that in one line, leaving the status interrupted."""
    folder = data / "sessions" / "S02_iec"
    meta = json.loads((folder / "session.json").read_text())
    (folder / "session.json").write_text(json.dumps({**meta, "status": "running"}))
    telemetry = folder / "telemetry.parquet"
    if telemetry.exists():  # the single-file layout; per-trial files never need a merge
        telemetry.write_bytes(telemetry.read_bytes()[:100])
        assert main(["resume", str(folder), "--quiet"]) == 2
        err = _err_lines(capsys)
        assert len(err) == 1 and "telemetry.parquet: damaged" in err[0], err
        assert json.loads((folder / "session.json").read_text())["status"] == "interrupted"
        assert not (folder / ".lock").exists()
        shutil.move(telemetry, tmp_path / "aside.parquet")
    assert main(["resume", str(folder), "--quiet"]) == 0
    assert json.loads((folder / "session.json").read_text())["status"] == "complete"
    assert pq.read_metadata(folder / "trials.parquet").num_rows == 14


def test_a_store_folder_of_another_user_is_refused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """Another user who made DATA/sessions first (any mode) could move sessions out of it:
    the console refuses the folder, naming it and its owner, and writes nothing."""
    import os

    from console.cli import main

    (tmp_path / "sessions").mkdir(mode=0o777)
    me = os.geteuid()
    monkeypatch.setattr(os, "geteuid", lambda: me + 1)  # the folder is now someone else's
    args = ["simulate", "--participants", "1", "--generations", "1", "--trial-seconds", "1"]
    assert main([*args, "--data", str(tmp_path), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert str(tmp_path / "sessions") in err and f"uid {me}" in err and "\n" not in err
    assert list((tmp_path / "sessions").iterdir()) == []

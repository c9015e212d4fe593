"""The monitor under Textual's Pilot against sessions driven in the same test, the status file,
and the experimenter's channel (permissions, refusals, the console's answers)."""

from __future__ import annotations

import json
import os
import stat
import threading
from pathlib import Path

import pytest
from console_fakes import DT, FakeClock, run_trial, small_config, snapshot
from textual.widgets import DataTable
from tui_helpers import advance_frames, short_session, sync

from console.cli import main
from console.errors import ConsoleError
from console.live.channel import SOCKET_FILE, ControlChannel, send_action
from console.live.link import SessionLink
from console.live.session_rows import scan_sessions
from console.live.status import STATUS_FILE, read_status
from console.protocol import ExperimentProtocol
from console.tui.monitor.action_dialog import ActionDialog
from console.tui.monitor.app import MonitorApp
from console.tui.monitor.mirror_screen import MirrorScreen
from console.tui.screens.dialogs import PauseScreen
from console.tui.screens.ready_screen import ReadyScreen
from console.tui.screens.trial_screen import TrialScreen
from console.tui.widgets.arena_view import ArenaView

WALL = 1.7e9


class Wall:
    """A wall clock the test moves (the monitor's idle time and staleness read it)."""

    def __init__(self) -> None:
        self.now = WALL

    def __call__(self) -> float:
        return self.now


def journal(session_dir: Path, kind: str) -> list[dict]:
    lines = (session_dir / "journal.jsonl").read_text().splitlines()
    return [r for r in map(json.loads, lines) if r["kind"] == kind]


def cell(app: MonitorApp, session_id: str, column: str) -> str:
    return str(app.query_one("#sessions", DataTable).get_cell(session_id, column))


def open_session(data: Path, clock: FakeClock, wall: Wall, participant: str = "P01"):
    proto = ExperimentProtocol.create(
        data, participant, "hmhe", small_config(), seed=4, clock=clock, wall_clock=wall
    )
    return proto, SessionLink(proto, clock, wall)


async def until(pilot, condition, timeout_s: float = 10.0) -> None:
    """Let the app run until `condition()` holds (a loaded machine may delay its timers); the
    tmux test measures the real refresh delay."""
    for _ in range(int(timeout_s / 0.05)):
        if condition():
            return
        await pilot.pause(0.05)
    assert condition()


async def served(app, pilot, clock: FakeClock, action: str, reason: str) -> str:
    """Send ACTION from a thread (as the monitor does) while the console runs its frames; the
    session's answer, or the refusal's one line."""
    answers: list[str] = []

    def call() -> None:
        try:
            answers.append(send_action(app.protocol.session_dir, action, reason, timeout_s=5))
        except ConsoleError as exc:
            answers.append(f"refused: {exc}")

    thread = threading.Thread(target=call)
    thread.start()
    while thread.is_alive():
        advance_frames(app, clock, 0.05)
        await pilot.pause(0.01)
    return answers[-1]


@sync
async def test_monitor_follows_a_session_driven_by_the_protocol(tmp_path: Path) -> None:
    clock, wall = FakeClock(), Wall()
    proto, link = open_session(tmp_path, clock, wall)
    done, done_link = open_session(tmp_path, clock, wall, participant="P02")
    done.abort("test")
    done_link.close()
    done.close()
    step = proto.start_trial()
    for tick in range(1, 11):
        clock.advance(DT)
        proto.record_tick(snapshot(tick, float(step.genome.sum())))
    link.publish(snapshot(10), force=True)
    sid = proto.session_id
    app = MonitorApp(tmp_path, wall_clock=wall, refresh_s=0.1, idle_after_s=30)
    async with app.run_test(size=(80, 24)) as pilot:
        await until(pilot, lambda: cell(app, sid, "state") == "running")
        assert cell(app, sid, "state") == "running"
        assert cell(app, sid, "trial") == f"1/{step.n_trials}"
        assert cell(app, sid, "t").strip() == "0.5s"
        assert cell(app, sid, "cond") == "hmhe"  # the experimenter's screen shows it
        assert cell(app, done.session_id, "state") == "aborted"
        # The trial changes: the monitor shows it at its next refresh (well under a second).
        tick = 10
        while proto.record_tick(snapshot(tick := tick + 1, 0.0)):
            clock.advance(DT)
        proto.submit_rating(0.8)
        link.note_rating(0, 0, 0.8)
        run_trial(proto, clock, end_after=12)
        link.publish(None, force=True)
        await until(pilot, lambda: cell(app, sid, "trial") == f"2/{step.n_trials}")
        assert cell(app, sid, "trial") == f"2/{step.n_trials}"
        assert cell(app, sid, "rating") == "0.80"
        assert cell(app, sid, "t") == "rating"
        # No input for longer than the idle threshold: flagged.
        wall.now += 31
        link.publish(None, force=True)
        await until(pilot, lambda: cell(app, sid, "idle").endswith("IDLE"))
        assert cell(app, sid, "idle").endswith("IDLE")
        # The mirror: the same arena renderer, fed from the status file.
        app.query_one("#sessions", DataTable).move_cursor(row=0)
        await pilot.press("enter")
        await until(pilot, lambda: isinstance(app.screen, MirrorScreen))
        assert isinstance(app.screen, MirrorScreen)
        assert not app.screen.query(ArenaView)  # no arena published in the rating phase
        proto.submit_rating(0.5)
        next_step = proto.start_trial()
        for tick in range(1, 4):
            proto.record_tick(snapshot(tick, float(next_step.genome.sum())))
        link.publish(snapshot(3, float(next_step.genome.sum())), force=True)
        await until(pilot, lambda: bool(app.screen.query(ArenaView)))
        arena = app.screen.query(ArenaView).first()
        await until(pilot, lambda: arena.snapshot is not None and arena.rows_refreshed > 0)
        assert arena.snapshot is not None and arena.snapshot.tick == 3
        assert arena.rows_refreshed > 0
        await pilot.press("escape")
        # The session's process goes away without closing (a crash): interrupted, by the lock.
        proto._store.close()
        await until(pilot, lambda: cell(app, sid, "state") == "interrupted")
        assert cell(app, sid, "state") == "interrupted"
        # Resumed elsewhere: running again, from the new process's status file.
        again = ExperimentProtocol.reopen(proto.session_dir, clock=clock, wall_clock=wall)
        link2 = SessionLink(again, clock, wall)
        link2.publish(None, force=True)
        await until(pilot, lambda: cell(app, sid, "state") == "running")
        assert cell(app, sid, "state") == "running"
        again.close()
        link2.close()
        await until(pilot, lambda: cell(app, sid, "state") == "interrupted")
        assert cell(app, sid, "state") == "interrupted"


def test_status_file_and_channel_are_owner_only(tmp_path: Path) -> None:
    clock, wall = FakeClock(), Wall()
    proto, link = open_session(tmp_path, clock, wall)
    link.publish(None, force=True)
    folder = proto.session_dir
    for name in (STATUS_FILE, SOCKET_FILE):
        assert stat.S_IMODE(os.lstat(folder / name).st_mode) == 0o600, name
    assert stat.S_ISSOCK(os.lstat(folder / SOCKET_FILE).st_mode)
    status = read_status(folder)
    assert status is not None and status["pid"] == os.getpid()
    assert status["session_id"] == proto.session_id and status["phase"] == "trial"
    proto.close()
    link.close()  # as the console does: the session first, then its final status
    assert not (folder / SOCKET_FILE).exists()
    assert read_status(folder)["status"] == "interrupted"
    with pytest.raises(ConsoleError, match=r"is not running: pause refused$"):
        send_action(folder, "pause", "why")


def test_channel_refuses_another_user_and_bad_requests(tmp_path: Path, monkeypatch) -> None:
    folder = tmp_path / ("deep-" * 30)  # a socket path past the 108-byte limit still works
    folder.mkdir(mode=0o700)
    channel = ControlChannel(folder)
    answers: list[str] = []

    def ask(action: str) -> None:
        try:
            answers.append(send_action(folder, action, "r", timeout_s=3))
        except ConsoleError as exc:
            answers.append(str(exc))

    try:
        with pytest.raises(ConsoleError, match="unknown action"):
            send_action(folder, "explode", "r")
        # The server sees a caller whose uid is not its own: refused, nothing delivered.
        monkeypatch.setattr("console.live.channel.os.getuid", lambda: os.geteuid() + 1)
        caller = threading.Thread(target=ask, args=("pause",))
        caller.start()
        got = []
        while caller.is_alive():
            got += channel.poll()
        caller.join()
        monkeypatch.undo()
        assert got == [] and "only the session's owner" in answers[-1]
        caller = threading.Thread(target=ask, args=("pause",))
        caller.start()
        while not got:
            got += channel.poll()
        assert (got[0].action, got[0].reason) == ("pause", "r")
        got[0].reply(True, "paused")
        caller.join()
        assert answers[-1] == "paused"
    finally:
        channel.close()


@sync
async def test_the_console_pauses_resumes_and_aborts_at_the_monitors_request(
    tmp_path: Path,
) -> None:
    app, proto, clock = short_session(tmp_path)
    folder = proto.session_dir
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        await pilot.press("space")  # the first trial starts when the participant is ready
        advance_frames(app, clock, 0.6)
        assert await served(app, pilot, clock, "pause", "participant asked a question") == "paused"
        assert proto.paused and isinstance(app.screen, PauseScreen)
        assert (await served(app, pilot, clock, "pause", "again")).endswith("already paused")
        # In a trial the world goes on when the participant is ready again.
        text = await served(app, pilot, clock, "resume", "question answered")
        assert text == "resumed: the participant's ready screen is up"
        assert isinstance(app.screen, ReadyScreen)
        await pilot.press("space")
        assert not proto.paused and isinstance(app.screen, TrialScreen)
        [pause] = journal(folder, "pause")
        assert pause["reason"] == "monitor: participant asked a question"
        [resume] = journal(folder, "resume")
        assert resume["note"] == "monitor: question answered"
        assert (await served(app, pilot, clock, "resume", "x")).endswith(
            "not paused by the experimenter"
        )
        text = await served(app, pilot, clock, "abort", "fire alarm")
        assert "saved (aborted)" in text
    assert proto.status == "aborted"
    [aborted] = journal(folder, "session_aborted")
    assert aborted["reason"] == "monitor: fire alarm"
    with pytest.raises(ConsoleError, match="is not running: abort refused"):
        send_action(folder, "abort", "again")


@sync
async def test_monitor_confirms_each_action_with_a_reason(tmp_path: Path) -> None:
    clock, wall = FakeClock(), Wall()
    proto, link = open_session(tmp_path, clock, wall)
    link.publish(None, force=True)
    sent: list[tuple[str, str, str]] = []

    def send(folder: Path, action: str, reason: str) -> str:
        sent.append((folder.name, action, reason))
        return "paused"

    app = MonitorApp(tmp_path, wall_clock=wall, refresh_s=0.1, send=send)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause(0.2)
        await pilot.press("p")
        assert isinstance(app.screen, ActionDialog)
        await pilot.press("escape")  # cancelled: nothing sent
        await pilot.press("p")
        await pilot.press("enter")  # no reason: not confirmed yet
        assert isinstance(app.screen, ActionDialog)
        await pilot.press(*"wrong key", "enter")
        await until(pilot, lambda: bool(app.message))
        assert sent == [(proto.session_id, "pause", "wrong key")]
        assert app.message == f"{proto.session_id}: paused"
        link.close()
        proto.close()
        await until(pilot, lambda: not app.rows[proto.session_id].running)
        await pilot.press("x")  # not running: refused in one line, no dialog
        assert not isinstance(app.screen, ActionDialog)
        assert app.message == f"session {proto.session_id} is not running: abort refused"
    assert len(sent) == 1


def test_scan_without_a_status_file_and_monitor_command_errors(tmp_path: Path, capsys) -> None:
    clock, wall = FakeClock(), Wall()
    proto = ExperimentProtocol.create(
        tmp_path, "P05", "iec", small_config(), seed=1, clock=clock, wall_clock=wall
    )
    [row] = scan_sessions(tmp_path, WALL)
    assert (row.state, row.live) == ("running", False)  # the lock is held: a headless run
    proto.close()
    [row] = scan_sessions(tmp_path, WALL)
    assert row.state == "interrupted"
    assert main(["monitor", str(tmp_path / "nowhere")]) == 2
    assert main(["monitor", str(tmp_path), "--idle-seconds", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(line.startswith("error: ") for line in err)


@sync
async def test_the_console_retracts_the_last_rating_at_the_monitors_request(
    tmp_path: Path,
) -> None:
    from console.tui.screens.rating_screen import RatingScreen

    app, proto, clock = short_session(tmp_path, **{"evolution.n_rated": 3})
    folder = proto.session_dir
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        assert (await served(app, pilot, clock, "retract", "pressed 9 for 4")).endswith(
            "no rating of the open generation to retract"
        )
        await pilot.press("space")  # the session's first trial waits for the participant
        advance_frames(app, clock, 0.6)
        await pilot.press("enter", "9", "enter")
        await pilot.pause()
        assert isinstance(app.screen, TrialScreen) and app.screen.step.trial == 1
        advance_frames(app, clock, 0.5)
        assert (
            await served(app, pilot, clock, "retract", "pressed 9 for 4")
        ) == "rating of trial 1 retracted: it is rated again"
        await pilot.pause()
        assert isinstance(app.screen, RatingScreen) and app.screen.step.trial == 0
        await pilot.press("4", "enter")
        await pilot.pause()
        assert isinstance(app.screen, TrialScreen)
        assert (app.screen.step.trial, app.screen.step.restarts) == (1, 1)
    records = [json.loads(x) for x in (folder / "journal.jsonl").read_text().splitlines()]
    kinds = ("rating", "rating_retracted")
    ratings = [(r["kind"], r["rating"]) for r in records if r["kind"] in kinds]
    assert ratings == [("rating", 0.9), ("rating_retracted", 0.9), ("rating", 0.4)]

"""The console in a real terminal, with the real pybullet world: under tmux, start a session with
`hmhe-console run`, drive, end a trial, rate it, and find the rating in the store; in a pty, a
hang-up or SIGTERM interrupts the session with everything saved."""

from __future__ import annotations

import fcntl
import json
import os
import pty
import select
import shutil
import signal
import struct
import subprocess
import sys
import termios
import time
from pathlib import Path

import pytest

CONFIG = """
[protocol]
generations = 1
trial_seconds = 60.0
min_trial_seconds = 1.0
[evolution]
pool_size = 4
n_rated = 2
"""


class Tmux:
    """One private tmux server (its own socket), so nothing else running tmux is touched."""

    def __init__(self, socket: str) -> None:
        self.base = ["tmux", "-L", socket]

    def __call__(self, *args: str) -> str:
        out = subprocess.run([*self.base, *args], capture_output=True, text=True, timeout=10)
        return out.stdout

    target = "console"

    def screen(self) -> str:
        return self("capture-pane", "-p", "-t", self.target)

    def wait_for(self, text: str, timeout: float = 30.0) -> str:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            screen = self.screen()
            if text in screen:
                return screen
            time.sleep(0.1)
        raise AssertionError(f"{text!r} never appeared; the screen was:\n{self.screen()}")


def console_in_tmux(
    tmp_path: Path,
    config: str,
    participant: str,
    size: tuple[int, int],
    after: str,
    options: str = "",
    env: tuple[str, ...] = (),
    condition: str = "iec",
) -> tuple[Tmux, Path]:
    """`hmhe-console run` of a session (iec unless told) with `config` in a private tmux server
    at `size`;
    `after` runs in the pane once the console exits; `options` are more of `run`'s, `env` more
    NAME=value for the pane. Returns the server and the data folder."""
    assert shutil.which("tmux"), "tmux is required (CI installs it)"
    (tmp_path / "console.toml").write_text(config)
    data = tmp_path / "data"
    command = (
        f"{sys.executable} -m console.cli run --participant {participant} --condition {condition} "
        f"--config {tmp_path / 'console.toml'} --data {data} {options}; {after}"
    )
    tmux = Tmux(f"hmhe-test-{participant}-{os.getpid()}")
    x, y = size
    tmux(
        "new-session", "-d", "-s", "console", "-x", str(x), "-y", str(y),
        "-e", "TERM=xterm-256color", *(f"-e{e}" for e in env), command,
    )  # fmt: skip
    return tmux, data


def start_first_trial(tmux: Tmux) -> None:
    """From the ready screen of a fresh session to its first trial, as a participant does: wait
    out the screen's settle time (a key the instant it appears is dropped), then space."""
    tmux("set-option", "-t", "console", "status", "off")
    tmux.wait_for("press space to start")
    time.sleep(0.5)
    tmux("send-keys", "-t", "console", "Space")
    tmux.wait_for("Trial      1/2")


@pytest.mark.slow
def test_drive_end_rate_and_the_rating_is_stored(tmp_path: Path) -> None:
    tmux, data = console_in_tmux(tmp_path, CONFIG, "P09", (100, 30), "sleep 5")
    try:
        start_first_trial(tmux)
        time.sleep(0.5)
        tmux("send-keys", "-t", "console", "w", "w", "q")
        screen = tmux.wait_for("forward 0.40")  # two presses of w: half of max_speed 0.8
        assert "turn ↺" in screen  # q: a turn to the left, shown by its direction
        time.sleep(1.5)  # let the world run past the minimum trial time
        tmux("send-keys", "-t", "console", "Enter")
        tmux.wait_for("How much did you like")
        time.sleep(0.5)
        tmux("send-keys", "-t", "console", "Enter")  # unset: refused
        tmux.wait_for("move the marker first")
        tmux("send-keys", "-t", "console", "8", "Right")
        tmux.wait_for("0.85")
        tmux("send-keys", "-t", "console", "Enter")
        tmux.wait_for("Trial      2/2")
        (session,) = (data / "sessions").iterdir()
        lines = (session / "journal.jsonl").read_text().splitlines()
        ratings = [r for r in map(json.loads, lines) if r["kind"] == "rating"]
        assert [r["rating"] for r in ratings] == [pytest.approx(0.85)]
        assert ratings[0]["rt_s"] > 0
        started = [r for r in map(json.loads, lines) if r["kind"] == "trial_started"]
        assert len(started) == 2
        # The experimenter aborts; everything is saved and the console says so, in words that
        # name neither the session nor the condition (the participant reads them).
        tmux("send-keys", "-t", "console", "C-x")
        tmux.wait_for("Abort the session?")
        tmux("send-keys", "-t", "console", "y")
        screen = tmux.wait_for("Session saved (aborted)")
        assert "iec" not in screen.lower() and session.name not in screen
        meta = json.loads((session / "session.json").read_text())
        assert meta["status"] == "aborted"
    finally:
        tmux("kill-server")


@pytest.mark.slow
def test_a_c_locale_without_colour_gets_an_ascii_arena(tmp_path: Path) -> None:
    """LC_ALL=C and NO_COLOR=1 at 80x24, as over a bare SSH link: the arena is pure ASCII.
    Beside it, the same console told `--charset unicode` shows braille in the same capture,
    so the capture would show a non-ASCII character if there were one."""
    (tmp_path / "short.toml").write_text(CONFIG)
    tmux = Tmux(f"hmhe-ascii-{os.getpid()}")

    def start(window: str, charset: str) -> None:
        command = (
            f"{sys.executable} -m console.cli run --participant {window} --condition hmhe "
            f"--config {tmp_path / 'short.toml'} --data {tmp_path / window} {charset}; sleep 5"
        )
        env = ["-e", "LC_ALL=C", "-e", "LANG=C", "-e", "NO_COLOR=1", "-e", "TERM=xterm-256color"]
        if window == "A1":
            tmux("new-session", "-d", "-s", "console", "-n", window, "-x", "80", "-y", "24",
                 *env, command)  # fmt: skip
        else:
            tmux("new-window", "-t", "console", "-n", window, *env, command)

    start("A1", "")
    start("U1", "--charset unicode")
    try:
        tmux("set-option", "-g", "status", "off")
        panes = {}
        for window in ("A1", "U1"):
            tmux.target = f"console:{window}"
            tmux.wait_for("press space to start")
            time.sleep(0.5)
            tmux("send-keys", "-t", tmux.target, "Space")
            tmux.wait_for("Trial      1/2")
            time.sleep(0.5)
            tmux("send-keys", "-t", tmux.target, "w", "w", "a", "q", "f", "c")
            time.sleep(1.0)
            panes[window] = tmux("capture-pane", "-p", "-t", tmux.target).splitlines()
        # The arena is everything left of the HUD's border (column 52 at 80 columns).
        ascii_arena = [line[:51] for line in panes["A1"][:23]]
        assert all(line.isascii() for line in ascii_arena), "\n".join(ascii_arena)
        arena_text = "".join(ascii_arena)
        assert "+----" in arena_text and "#" in arena_text  # the walls and "you"
        assert all(line.isascii() for line in panes["A1"])  # HUD and footer too
        assert "# you" in panes["A1"][0] and "@ robot" in panes["A1"][0]
        assert any("\u2800" < ch <= "\u28ff" for line in panes["U1"] for ch in line)
    finally:
        tmux("kill-server")


@pytest.mark.slow
def test_mouse_tracking_stays_off_and_sync_output_follows_the_terminal(tmp_path: Path) -> None:
    """In a pty: no mouse tracking is switched on; the terminal is asked whether it supports
    synchronized output (DEC mode 2026) and, once it says yes, every update is wrapped."""
    (tmp_path / "short.toml").write_text(CONFIG)
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 80, 0, 0))
    proc = subprocess.Popen(
        [sys.executable, "-m", "console.cli", "run", "--participant", "M1", "--condition",
         "hmhe", "--config", str(tmp_path / "short.toml"), "--data", str(tmp_path / "data")],
        stdin=slave, stdout=slave, stderr=slave, start_new_session=True,
        env={**os.environ, "TERM": "xterm-256color"},
    )  # fmt: skip
    os.close(slave)
    begin, finish = b"\x1b[?2026h", b"\x1b[?2026l"

    def read_until(done, timeout: float = 30.0) -> bytes:
        got, end = b"", time.monotonic() + timeout
        while time.monotonic() < end and not done(got):
            if select.select([master], [], [], 0.1)[0]:
                got += os.read(master, 65536)
        return got

    try:
        # Until the terminal answers, nothing is wrapped: the trial runs, unsynchronized.
        seen = read_until(lambda got: b"press space" in got and b"\x1b[?2026$p" in got)
        time.sleep(0.5)  # past the ready screen's settle time: space starts the trial
        os.write(master, b" ")
        seen += read_until(lambda got: b"Trial" in got)
        seen += read_until(lambda got: False, timeout=1.0)
        assert b"\x1b[?2026$p" in seen, "the terminal was never asked about sync output"
        assert begin not in seen
        os.write(master, b"\x1b[?2026;2$y")  # DECRPM: mode 2026 known, currently reset
        after = read_until(lambda got: got.count(finish) >= 5)
        opened, closed = after.count(begin), after.count(finish)
        assert opened >= 5 and closed in (opened, opened - 1)
        for mode in (b"1000", b"1002", b"1003"):  # any mouse tracking at all
            assert b"\x1b[?" + mode + b"h" not in seen + after
    finally:
        proc.send_signal(signal.SIGTERM)
        proc.wait(20)
        os.close(master)


@pytest.mark.slow
@pytest.mark.parametrize("signum", [signal.SIGHUP, signal.SIGTERM])
def test_a_dropped_link_or_sigterm_interrupts_with_everything_saved(
    tmp_path: Path, signum: int
) -> None:
    # SIGHUP is what an SSH session's terminal sends when the link drops.
    (tmp_path / "short.toml").write_text(CONFIG)
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 80, 0, 0))
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "console.cli",
            "run",
            "--participant",
            "H1",
            "--condition",
            "hmhe",
            "--config",
            str(tmp_path / "short.toml"),
            "--data",
            str(tmp_path / "data"),
        ],
        stdin=slave,
        stdout=slave,
        stderr=slave,
        start_new_session=True,
        env={**os.environ, "TERM": "xterm-256color"},
    )
    os.close(slave)
    try:
        seen, end = b"", time.monotonic() + 30
        while b"press space" not in seen and time.monotonic() < end:
            if select.select([master], [], [], 0.2)[0]:
                seen += os.read(master, 65536)
        assert b"press space" in seen
        proc.send_signal(signum)
        end = time.monotonic() + 15
        while proc.poll() is None and time.monotonic() < end:
            if select.select([master], [], [], 0.2)[0]:
                try:
                    os.read(master, 65536)
                except OSError:
                    break
        proc.wait(15)
    finally:
        if proc.poll() is None:
            proc.kill()
        os.close(master)
    (session,) = (tmp_path / "data" / "sessions").iterdir()
    assert json.loads((session / "session.json").read_text())["status"] == "interrupted"
    kinds = [json.loads(line)["kind"] for line in (session / "journal.jsonl").open()]
    assert kinds[-1] == "session_interrupted"


BURST_CONFIG = """
[protocol]
generations = 1
trial_seconds = 60.0
min_trial_seconds = 1.0
[evolution]
pool_size = 4
n_rated = 2
[questionnaire]
every = 1
"""


@pytest.mark.slow
def test_key_bursts_in_one_packet_confirm_one_thing_each(tmp_path: Path) -> None:
    # `6 Enter Enter` on a rating and `5 Enter Enter` on a questionnaire item, each sent in one
    # tmux call (one write to the terminal, as a laggy SSH link delivers them).
    tmux, data = console_in_tmux(tmp_path, BURST_CONFIG, "P10", (80, 24), "echo EXIT=$?; sleep 30")
    try:
        start_first_trial(tmux)
        time.sleep(1.5)
        tmux("send-keys", "-t", "console", "Enter")
        tmux.wait_for("How much did you like")
        time.sleep(0.5)
        tmux("send-keys", "-t", "console", "6", "Enter", "Enter")
        tmux.wait_for("Trial      2/2")
        time.sleep(1.0)
        assert "Trial      2/2" in tmux.screen()  # the burst's 2nd Enter did not end trial 2
        time.sleep(0.5)
        tmux("send-keys", "-t", "console", "Enter")
        tmux.wait_for("How much did you like")
        time.sleep(0.5)
        tmux("send-keys", "-t", "console", "3", "Enter", "Enter")
        tmux.wait_for("questionnaire comes in a moment")
        tmux.wait_for("Item 1 of 14", timeout=15)
        time.sleep(0.5)
        tmux("send-keys", "-t", "console", "5", "Enter", "Enter")
        tmux.wait_for("Item 2 of 14")
        time.sleep(1.0)
        assert "Item 2 of 14" in tmux.screen() and "not set" in tmux.screen()
        (session,) = (data / "sessions").iterdir()
        records = [json.loads(line) for line in (session / "journal.jsonl").open()]
        ratings = [r for r in records if r["kind"] == "rating"]
        answers = [r for r in records if r["kind"] == "answer"]
        assert [r["rating"] for r in ratings] == [pytest.approx(0.6), pytest.approx(0.3)]
        assert [(a["item"], a["score"]) for a in answers] == [("q01", 50.0)]
        assert answers[0]["rt_s"] >= 0.3
        assert any(r["kind"] == "ignored_input" for r in records)
        tmux("send-keys", "-t", "console", "C-x")
        tmux.wait_for("Abort the session?")
        tmux("send-keys", "-t", "console", "y")
        tmux.wait_for("EXIT=3")
    finally:
        tmux("kill-server")


BEHAVIOUR_CONFIG = """
[protocol]
generations = 1
trial_seconds = 60.0
min_trial_seconds = 1.0
transition_seconds = 2.0
[evolution]
pool_size = 8
n_rated = 2
som_radius = 1
estimation_space = "behaviour"
[questionnaire]
every = 0
[behaviour]
trial_seconds = 3.0
"""


@pytest.mark.slow
def test_background_runs_in_a_real_terminal(tmp_path: Path) -> None:
    """HMHE in behaviour space under a real terminal: the pool runs in a helper process while
    the participant plays (Textual's captured stderr once made that process fail to start),
    the session ends normally, and the screen never shows anything but the participant's."""
    tmux, data = console_in_tmux(
        tmp_path, BEHAVIOUR_CONFIG, "P11", (80, 24), "echo EXIT=$?; sleep 30",
        env=("LC_ALL=C", "NO_COLOR=1"), condition="hmhe",
    )  # fmt: skip
    try:
        start_first_trial(tmux)
        for trial in (1, 2):
            time.sleep(1.5)
            tmux("send-keys", "-t", "console", "Enter")
            tmux.wait_for("How much did you like")
            time.sleep(0.5)
            tmux("send-keys", "-t", "console", "7", "Enter")
            if trial == 1:
                tmux.wait_for("Trial      2/2")
        tmux.wait_for("The session is over", timeout=60)
        assert "Traceback" not in tmux.screen()
        (session,) = (data / "sessions").iterdir()
        records = [json.loads(line) for line in (session / "journal.jsonl").open()]
        observed = [r for r in records if r["kind"] == "behaviour_observed"]
        assert len(observed) == 1 and len(observed[0]["features"]) == 8
        time.sleep(0.5)
        tmux("send-keys", "-t", "console", "Enter")
        tmux.wait_for("EXIT=0")
    finally:
        tmux("kill-server")

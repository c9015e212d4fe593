"""What the render benchmarks share: the arena's share of a terminal, and `hmhe-console run` in
a real pty (bytes written, CPU share, key-to-screen time), with the machine's figures."""

from __future__ import annotations

import fcntl
import os
import platform
import pty
import select
import signal
import struct
import subprocess
import sys
import tempfile
import termios
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import psutil

# The HUD's columns and the key footer's rows: the arena's cells are the terminal's less these.
HUD_COLS, FOOTER_ROWS = 29, 1

CONFIG = """
[protocol]
generations = 1
trial_seconds = 600.0
[evolution]
pool_size = 4
n_rated = 2
"""


# The terminals the traffic is measured on: (label, environment, answers the synchronized-output
# query). A UTF-8 colour terminal that does not answer (tmux, most SSH terminals today), the
# same answering "supported" (then Textual wraps every update in DEC mode 2026), and a C locale
# without colour (ASCII arena, monochrome).
_UTF8_COLOUR = {"LANG": "C.UTF-8", "TERM": "xterm-256color", "COLORTERM": "truecolor"}
TERMINALS: dict[str, tuple[dict[str, str], bool]] = {
    "utf-8, colour": (_UTF8_COLOUR, False),
    "utf-8, colour, sync": (_UTF8_COLOUR, True),
    "LC_ALL=C, NO_COLOR": ({"LC_ALL": "C", "NO_COLOR": "1", "TERM": "xterm-256color"}, False),
}
SYNC_QUERY, SYNC_SUPPORTED = b"\x1b[?2026$p", b"\x1b[?2026;2$y"
# The HUD's forward command after 3 and 2 presses of w (max_speed 0.8, 4 steps).
KEY_SHOWS = [(b"w", b"forward 0.60"), (b"s", b"forward 0.40")]


@dataclass
class PtyConsole:
    """A console run in a pseudo-terminal of a given size, read as a terminal would read it."""

    proc: subprocess.Popen[bytes]
    master: int
    answers_sync: bool

    @classmethod
    def start(cls, cols: int, rows: int, fps: int, terminal: str, config: str) -> PtyConsole:
        tmp = Path(tempfile.mkdtemp(prefix="hmhe-bench-"))
        (tmp / "c.toml").write_text(config)
        master, slave = pty.openpty()
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))
        term_env, answers_sync = TERMINALS[terminal]
        keep = {
            k: v for k, v in os.environ.items() if not k.startswith(("LC_", "LANG", "NO_COLOR"))
        }
        command = [sys.executable, "-m", "console.cli", "run", "--participant", "B01"]
        command += ["--condition", "hmhe", "--config", str(tmp / "c.toml")]
        command += ["--data", str(tmp / "data"), "--fps", str(fps)]
        proc = subprocess.Popen(
            command,
            stdin=slave,
            stdout=slave,
            stderr=slave,
            env={**keep, **term_env},
            start_new_session=True,
        )
        os.close(slave)
        return cls(proc, master, answers_sync)

    def send(self, keys: bytes) -> None:
        os.write(self.master, keys)

    def read_for(self, duration: float, until: bytes | None = None) -> tuple[int, float | None]:
        """Bytes read in `duration` s, and how long until `until` appeared (None: it did not)."""
        total, found, buf = 0, None, b""
        end = time.monotonic() + duration
        t0 = time.monotonic()
        while (now := time.monotonic()) < end:
            ready, _, _ = select.select([self.master], [], [], end - now)
            if not ready:
                continue
            try:
                chunk = os.read(self.master, 65536)
            except OSError:
                break
            if self.answers_sync and SYNC_QUERY in chunk:
                os.write(self.master, SYNC_SUPPORTED)
            total += len(chunk)
            if until is not None and found is None:
                buf = (buf + chunk)[-4096:]
                if until in buf:
                    found = time.monotonic() - t0
                    break
        return total, found

    def stop(self) -> None:
        os.killpg(self.proc.pid, signal.SIGTERM)
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            os.killpg(self.proc.pid, signal.SIGKILL)
        os.close(self.master)


def _into_a_turning_trial(console: PtyConsole, warmup: float) -> None:
    console.read_for(warmup)  # start-up, first full paint of the ready screen
    console.send(b" ")  # the ready screen: space starts the first trial
    console.read_for(1.0)  # past the trial screen's settle time, the world's first steps
    console.send(b"ww")
    console.read_for(0.5)
    console.send(b"q")  # turning: the whole arena keeps changing
    console.read_for(1.0)


def _key_to_screen(console: PtyConsole) -> list[float]:
    """w and s in turn move the forward setpoint between +0.60 and +0.40; each press is timed
    until the HUD shows its value (NaN when it never does)."""
    latencies = []
    for key, shows in KEY_SHOWS * 4:
        console.read_for(0.3)
        console.send(key)
        _, latency = console.read_for(2.0, until=shows)
        latencies.append(latency if latency is not None else float("nan"))
    return latencies


def pty_bench(
    cols: int,
    rows: int,
    fps: int,
    seconds: float,
    warmup: float,
    terminal: str = "utf-8, colour",
    config: str = CONFIG,
) -> dict[str, float]:
    """Traffic, CPU and key-to-screen latency of a console playing a trial in a pty."""
    console = PtyConsole.start(cols, rows, fps, terminal, config)
    try:
        ps = psutil.Process(console.proc.pid)
        _into_a_turning_trial(console, warmup)
        cpu0, t0 = ps.cpu_times(), time.monotonic()
        nbytes, _ = console.read_for(seconds)
        cpu1, t1 = ps.cpu_times(), time.monotonic()
        latencies = _key_to_screen(console)
        cpu = (cpu1.user - cpu0.user + cpu1.system - cpu0.system) / (t1 - t0)
        return {
            "bytes_per_s": nbytes / (t1 - t0),
            "cpu": cpu,
            "latency_s": float(np.median(latencies)),
            "latency_max_s": float(np.max(latencies)),
        }
    finally:
        console.stop()


def print_machine() -> None:
    """The figures a reading needs beside it: versions, cores and the load at the start."""
    print(f"python {platform.python_version()}, numpy {np.__version__}, {os.cpu_count()} cpus")
    print(f"load average {os.getloadavg()[0]:.1f} (1 min) at the start")

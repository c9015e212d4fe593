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


def pty_bench(
    cols: int,
    rows: int,
    fps: int,
    seconds: float,
    warmup: float,
    terminal: str = "utf-8, colour",
    config: str = CONFIG,
) -> dict[str, float]:
    tmp = Path(tempfile.mkdtemp(prefix="hmhe-bench-"))
    (tmp / "c.toml").write_text(config)
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))
    term_env, answers_sync = TERMINALS[terminal]
    keep = {k: v for k, v in os.environ.items() if not k.startswith(("LC_", "LANG", "NO_COLOR"))}
    env = {**keep, **term_env}
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "console.cli",
            "run",
            "--participant",
            "B01",
            "--condition",
            "hmhe",
            "--config",
            str(tmp / "c.toml"),
            "--data",
            str(tmp / "data"),
            "--fps",
            str(fps),
        ],
        stdin=slave,
        stdout=slave,
        stderr=slave,
        env=env,
        start_new_session=True,
    )
    os.close(slave)
    ps = psutil.Process(proc.pid)

    def read_for(duration: float, until: bytes | None = None) -> tuple[int, float | None]:
        total, found, buf = 0, None, b""
        end = time.monotonic() + duration
        t0 = time.monotonic()
        while (now := time.monotonic()) < end:
            ready, _, _ = select.select([master], [], [], end - now)
            if not ready:
                continue
            try:
                chunk = os.read(master, 65536)
            except OSError:
                break
            if answers_sync and SYNC_QUERY in chunk:
                os.write(master, SYNC_SUPPORTED)
            total += len(chunk)
            if until is not None and found is None:
                buf = (buf + chunk)[-4096:]
                if until in buf:
                    found = time.monotonic() - t0
                    break
        return total, found

    try:
        read_for(warmup)  # start-up, first full paint of the ready screen
        os.write(master, b" ")  # the ready screen: space starts the first trial
        read_for(1.0)  # past the trial screen's settle time, the world's first steps
        os.write(master, b"ww")
        read_for(0.5)
        os.write(master, b"q")  # turning: the whole arena keeps changing
        read_for(1.0)
        cpu0, t0 = ps.cpu_times(), time.monotonic()
        nbytes, _ = read_for(seconds)
        cpu1, t1 = ps.cpu_times(), time.monotonic()
        # Key to screen: w and s in turn move the forward setpoint between +0.60 and +0.40;
        # each press is timed until the HUD shows its value.
        latencies = []
        for key, shows in KEY_SHOWS * 4:
            read_for(0.3)
            os.write(master, key)
            _, latency = read_for(2.0, until=shows)
            latencies.append(latency if latency is not None else float("nan"))
        cpu = (cpu1.user - cpu0.user + cpu1.system - cpu0.system) / (t1 - t0)
        return {
            "bytes_per_s": nbytes / (t1 - t0),
            "cpu": cpu,
            "latency_s": float(np.median(latencies)),
            "latency_max_s": float(np.max(latencies)),
        }
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
        os.close(master)


def print_machine() -> None:
    """The figures a reading needs beside it: versions, cores and the load at the start."""
    print(f"python {platform.python_version()}, numpy {np.__version__}, {os.cpu_count()} cpus")
    print(f"load average {os.getloadavg()[0]:.1f} (1 min) at the start")

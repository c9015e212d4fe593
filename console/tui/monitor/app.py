"""`hmhe-console monitor`: every session of a store, live, from a second terminal.

Read-only: the monitor reads session.json, the status file each running console publishes
(`console.live.status`) and /proc/locks; it never takes a session's lock, so it can start,
stop and restart at any time, and it goes on showing a session that ends, crashes or is resumed
by another process (it finds the new process by its lock and status file). It refreshes every
`refresh_s` (0.25 s); a running console publishes every 0.5 s, so what the monitor shows is
under a second old.

The experimenter's actions (pause/resume, abort with save, retract the last rating) go through
the session's owner-only channel (`console.live.channel`), each after a confirmation that
asks for a reason; the reason is journalled by the session with the action. A session that is
not running refuses in one line.

The monitor shows each session's condition: it is the experimenter's screen. Nothing of it is
sent to the participant's console except the actions themselves.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from textual import on, work
from textual.app import App, ComposeResult
from textual.binding import Binding
from textual.widgets import DataTable, Static

from console.errors import ConsoleError
from console.live.channel import send_action
from console.live.format import COLUMNS, WIDTHS, row_cells
from console.live.session_rows import IDLE_S, STALE_S, SessionRow, scan_sessions
from console.render.terminal_caps import TerminalCaps
from console.tui.monitor.action_dialog import ActionDialog
from console.tui.monitor.mirror_screen import MirrorScreen

KEYS = ("enter open", "p pause/resume", "x abort", "r retract rating", "q quit")
Sender = Callable[[Path, str, str], str]


class MonitorApp(App[int]):
    """The monitor of the store DATA_DIR (see the module's docstring)."""

    CSS_PATH = "monitor.tcss"
    TITLE = "HMHE monitor"
    ENABLE_COMMAND_PALETTE = False
    BINDINGS = [
        Binding("q", "quit", "quit", show=False),
        Binding("p", "act('pause')", "pause / resume", show=False),
        Binding("x", "act('abort')", "abort", show=False),
        Binding("r", "act('retract')", "retract", show=False),
    ]

    def __init__(
        self,
        data_dir: str | Path,
        *,
        idle_after_s: float = IDLE_S,
        stale_s: float = STALE_S,
        refresh_s: float = 0.25,
        wall_clock: Callable[[], float] = time.time,
        send: Sender = send_action,
        caps: TerminalCaps | None = None,
    ) -> None:
        super().__init__()
        self.caps = caps or TerminalCaps()  # what the terminal shows, as in the console
        self.dot = self.caps.glyph("·", "-")
        self.data_dir = Path(data_dir)
        self.row_options = {"idle_after_s": idle_after_s, "stale_s": stale_s}
        self.refresh_s = refresh_s
        self.wall_clock = wall_clock
        self.send = send
        self.rows: dict[str, SessionRow] = {}
        self.message = ""

    def compose(self) -> ComposeResult:
        yield Static(
            f"HMHE monitor {self.dot} {self.data_dir}", classes="dialog-title", markup=False
        )
        yield DataTable(id="sessions", cursor_type="row", zebra_stripes=False)
        yield Static("", id="message", classes="error", markup=False)
        yield Static(f" {self.dot} ".join(KEYS), classes="key-footer")

    def on_mount(self) -> None:
        table = self.query_one("#sessions", DataTable)
        for name in COLUMNS:
            table.add_column(name, key=name, width=WIDTHS.get(name))
        self.refresh_sessions()
        self.set_interval(self.refresh_s, self.refresh_sessions)

    def refresh_sessions(self) -> None:
        """Read the store again; the table keeps its cursor on the same session."""
        rows = scan_sessions(self.data_dir, self.wall_clock(), **self.row_options)
        table = self.query_one("#sessions", DataTable)
        keys = [r.session_id for r in rows]
        if keys == list(self.rows):
            for row in rows:
                for name, cell in zip(COLUMNS, row_cells(row), strict=True):
                    if cell != row_cells(self.rows[row.session_id])[COLUMNS.index(name)]:
                        table.update_cell(row.session_id, name, cell)
        else:
            current = self.selected()
            table.clear()
            for row in rows:
                table.add_row(*row_cells(row), key=row.session_id)
            if current is not None and current.session_id in keys:
                table.move_cursor(row=keys.index(current.session_id))
        self.rows = {r.session_id: r for r in rows}
        if isinstance(self.screen, MirrorScreen):
            self.screen.refresh_row()

    def selected(self) -> SessionRow | None:
        """The session the table's cursor is on (or the open session's)."""
        if isinstance(self.screen, MirrorScreen):
            return self.screen.row
        table = self.query_one("#sessions", DataTable)
        if not self.rows or table.cursor_row < 0 or table.cursor_row >= len(self.rows):
            return None
        return list(self.rows.values())[table.cursor_row]

    @on(DataTable.RowSelected, "#sessions")
    def _open(self, event: DataTable.RowSelected) -> None:
        row = self.rows.get(str(event.row_key.value))
        if row is not None:
            self.push_screen(MirrorScreen(row.path))

    def action_act(self, action: str) -> None:
        row = self.selected()
        if row is None:
            return
        if action == "pause" and row.state == "paused":
            action = "resume"
        if not row.running:
            self.show_message(f"session {row.session_id} is not running: {action} refused")
            return

        def confirmed(reason: str | None) -> None:
            if reason:
                self._send(row.path, action, reason)

        self.push_screen(ActionDialog(action, row.session_id), confirmed)

    @work(thread=True, exclusive=True, group="actions")
    def _send(self, folder: Path, action: str, reason: str) -> None:
        """In a thread: the session answers within a frame, but the monitor never waits on it."""
        try:
            text = f"{folder.name}: {self.send(folder, action, reason)}"
        except ConsoleError as exc:
            text = str(exc)
        self.call_from_thread(self.show_message, text)

    def show_message(self, text: str) -> None:
        self.message = text.splitlines()[0] if text else ""
        for widget in self.screen.query("#message"):
            if isinstance(widget, Static):
                widget.update(self.message)


def run_monitor(data_dir: str | Path, **options: Any) -> int:
    """Run the monitor in this terminal; returns its exit status."""
    return int(MonitorApp(data_dir, **options).run() or 0)

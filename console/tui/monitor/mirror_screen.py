"""One session in the monitor: a live mirror of its arena and its curves so far.

The arena is drawn by the console's own renderer (`ArenaView`) from the snapshot the session
publishes in its status file (about twice a second: a low-rate mirror, not the participant's
view). The curves are the summary's
(`console.analysis.session_summary.SessionSummary.from_folder`), read again
whenever the session's generations table changes.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from types import SimpleNamespace
from typing import Any, Protocol, cast

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widgets import Static

from console.errors import ConsoleError
from console.live.format import describe
from console.live.session_rows import SessionRow, session_row
from console.live.status import snapshot_from_dict
from console.render.plot import Series
from console.render.terminal_caps import TerminalCaps
from console.render.world_geometry import world_geometry
from console.tui.widgets.arena_view import ArenaView
from console.tui.widgets.line_plot import LinePlot

KEYS = ("p pause/resume", "x abort", "r retract rating", "escape back", "q quit")


class MirrorHost(Protocol):
    """What the screen needs of the app that shows it (the monitor's `MonitorApp`)."""

    caps: TerminalCaps
    dot: str
    row_options: dict[str, float]
    wall_clock: Callable[[], float]


class MirrorScreen(Screen[None]):
    """The session in FOLDER, refreshed by the app's timer (`refresh_row`)."""

    BINDINGS = [
        Binding("escape", "back", "back", show=False),
        Binding("backspace", "back", show=False),
    ]

    def __init__(self, folder: Path) -> None:
        super().__init__()
        self.folder = folder
        self.row: SessionRow | None = None
        self._arena: ArenaView | None = None
        self._tick: tuple[Any, ...] | None = None
        self._curves_mtime: float | None = None

    @property
    def monitor(self) -> MirrorHost:
        return cast(MirrorHost, self.app)

    def compose(self) -> ComposeResult:
        yield Static("", id="mirror-status", markup=False)
        with Horizontal(id="mirror-body"):
            yield Static("no arena published yet", id="arena-slot")
            with Vertical(id="mirror-curves"):
                caps = self.monitor.caps
                yield LinePlot("Fitness", [], y_min=0.0, caps=caps, id="fitness")
                yield LinePlot("Diversity (gene s.d.)", [], 0.0, caps, id="diversity")
        yield Static("", id="message", classes="error", markup=False)
        yield Static(f" {self.monitor.dot} ".join(KEYS), classes="key-footer")

    def on_mount(self) -> None:
        self.refresh_row()

    def action_back(self) -> None:
        self.dismiss()

    def refresh_row(self) -> None:
        """Read the session's files again and redraw what changed."""
        options = self.monitor.row_options
        row = session_row(
            self.folder,
            self.monitor.wall_clock(),
            idle_after_s=options["idle_after_s"],
            stale_s=options["stale_s"],
        )
        if row is None:
            self.query_one("#mirror-status", Static).update(f"{self.folder.name}: unreadable")
            return
        self.row = row
        self.query_one("#mirror-status", Static).update(describe(row, self.monitor.dot))
        self._show_arena(row)
        self._show_curves()

    def _show_arena(self, row: SessionRow) -> None:
        data = (row.status or {}).get("arena") if row.live else None
        if not data:
            return
        key = (row.generation, row.trial, data.get("tick"))
        if key == self._tick:
            return
        try:
            snapshot = snapshot_from_dict(data)
        except (KeyError, TypeError, ValueError):
            return  # a status file of another version: no mirror
        if self._arena is None:
            world = (row.status or {}).get("world") or {}
            geometry, style = world_geometry(SimpleNamespace(**world))
            self._arena = ArenaView(geometry, style, self.monitor.caps, id="mirror-arena")
            slot = self.query_one("#arena-slot", Static)
            self.query_one("#mirror-body", Horizontal).mount(self._arena, before=slot)
            slot.remove()
        if self._tick is None or self._tick[:2] != key[:2]:
            self._arena.reset()  # a new trial: no lingering effects from the last
        self._tick = key
        self._arena.show(snapshot)

    def _show_curves(self) -> None:
        # Here, not at the top: console.analysis costs about a second to import, and the
        # monitor's table must come up at once.
        from console.analysis.session_summary import SessionSummary

        table = self.folder / "generations.parquet"
        try:
            mtime = table.stat().st_mtime
        except OSError:
            return
        if mtime == self._curves_mtime:
            return
        try:
            s = SessionSummary.from_folder(self.folder)
        except (ConsoleError, OSError, ValueError):
            return  # caught mid-write or unreadable: the next refresh tries again
        self._curves_mtime = mtime
        fitness = self.query_one("#fitness", LinePlot)
        fitness.series = [
            Series("mean", s.mean_fitness, "bright_cyan"),
            Series("max", s.max_fitness, "bright_yellow"),
            Series("rated mean", s.mean_rating, "bright_magenta"),
        ]
        diversity = self.query_one("#diversity", LinePlot)
        diversity.series = [
            Series("rated", s.rated_gene_sd, "bright_cyan"),
            Series("pool", s.pool_gene_sd, "bright_yellow"),
        ]
        fitness.refresh()
        diversity.refresh()

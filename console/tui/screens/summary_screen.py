"""End of session: fitness and diversity by generation, as terminal plots, the best gene's
ancestry, and where the data is.

At the end of a live session the participant reads this screen, often before their session in
the other condition, so by default (`protocol.feedback` off) it shows only their thanks: nothing
that differs between conditions (not the condition, nor the session id or folder, which name it,
nor curves whose values follow the method). The console prints where the data is after it
closes, and the experimenter sees the whole summary when opening a stored session.
"""

from __future__ import annotations

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.widgets import Static

from console.analysis.session_summary import SessionSummary
from console.render.plot import Series
from console.tui.screens.session_screen import SessionScreen
from console.tui.widgets.line_plot import LinePlot


class SummaryScreen(SessionScreen):
    """Mean and max fitness, and the spread of the rated and the whole pool's genes (paper
    Figs. 6 and 7), per generation, and the best gene's ancestry (`console.lineage`).

    Without `summary` it shows the app's session (the end of a live session: `q` or enter
    closes the console). With one (a stored session opened again from the start screen), `q`
    or enter just closes the screen.
    """

    BINDINGS = [
        Binding("q", "close", "close", show=False),
        Binding("enter", "close", show=False),
    ]

    def __init__(self, summary: SessionSummary | None = None) -> None:
        super().__init__()
        self.summary = summary
        self.reopened = summary is not None

    def compose(self) -> ComposeResult:
        proto = self.console_app.protocol
        if not self.reopened and not proto.config.protocol.feedback:
            with Vertical(id="summary"):
                yield Static("The session is over. Thank you for taking part.", classes="question")
                yield Static("Please tell the experimenter that you have finished.")
            yield Static("enter or q closes the console.", classes="key-footer")
            return
        s = self.summary or SessionSummary.from_protocol(proto)
        self.summary = s
        caps = self.console_app.caps
        dot = caps.glyph("·", "-")
        with Vertical(id="summary"):
            yield Static(
                f"Session {s.session_id} {dot} {s.condition} {dot} {s.status} {dot} "
                f"{s.generations} generation{'s' if s.generations != 1 else ''}",
                classes="dialog-title",
            )
            with Horizontal(id="plots"):
                yield LinePlot(
                    "Fitness by generation",
                    [
                        Series("mean", s.mean_fitness, "bright_cyan"),
                        Series("max", s.max_fitness, "bright_yellow"),
                        Series("rated mean", s.mean_rating, "bright_magenta"),
                    ],
                    y_min=0.0,
                    caps=caps,
                )
                yield LinePlot(
                    "Diversity (gene s.d.)",
                    [
                        Series("rated", s.rated_gene_sd, "bright_cyan"),
                        Series("pool", s.pool_gene_sd, "bright_yellow"),
                    ],
                    y_min=0.0,
                    caps=caps,
                )
            if s.ancestry:
                yield Static("\n".join(s.ancestry), id="ancestry", markup=False)
            yield Static(f"Saved in {s.where}", classes="where")
        # The participant sees the end of a live session; the experimenter a reopened one.
        footer = (
            "enter or q closes this summary."
            if self.reopened
            else ("Thank you. enter or q closes the console.")
        )
        yield Static(footer, classes="key-footer")

    def action_close(self) -> None:
        if self.reopened:
            self.dismiss()
        else:
            self.console_app.finish()

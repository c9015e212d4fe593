"""What the end-of-session summary shows, from a live protocol or from a stored session folder.

The summary screen draws a `SessionSummary`; it is built from the protocol at the end of a
session (`from_protocol`), and from a session folder when the start screen or the monitor opens
a finished session again (`from_folder`). No Textual here.

The best gene's ancestry (`console.lineage.ancestry_text`) is shown without the rated/estimated
marks at the end of a live session, where the participant may still be at the screen: under
plain IEC every gene is rated, so the marks would tell them their condition. Reopened by the
experimenter, the summary shows the marks.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from console.errors import ConsoleError


@dataclass(frozen=True)
class SessionSummary:
    """Per-generation curves (aligned lists) and the best gene's ancestry as text lines."""

    session_id: str
    condition: str
    status: str
    where: Path
    mean_fitness: list[float]
    max_fitness: list[float]
    mean_rating: list[float]
    rated_gene_sd: list[float]
    pool_gene_sd: list[float]
    ancestry: list[str]

    @property
    def generations(self) -> int:
        return len(self.mean_fitness)

    @classmethod
    def from_protocol(cls, proto: Any, *, marks: bool = False) -> SessionSummary:
        """The session a protocol holds (its history so far)."""
        history = proto.history
        fit = [np.asarray(r.fitness, dtype=float) for r in history]
        return cls(
            session_id=str(proto.session_id),
            condition=str(proto.condition),
            status=str(proto.status),
            where=Path(proto.session_dir),
            mean_fitness=[float(f.mean()) for f in fit],
            max_fitness=[float(f.max()) for f in fit],
            mean_rating=[float(np.mean(r.ratings)) for r in history],
            rated_gene_sd=[float(r.rated_gene_sd) for r in history],
            pool_gene_sd=[float(r.pool_gene_sd) for r in history],
            ancestry=_ancestry(lambda: _genealogy().from_history(history), marks),
        )

    @classmethod
    def from_folder(cls, folder: str | Path, *, marks: bool = True) -> SessionSummary:
        """A stored session (complete or not), read from its tables; readable while it runs."""
        from console.analysis import session_curves

        path = Path(folder)
        curves = session_curves(path)
        return cls(
            session_id=curves.session_id,
            condition=curves.condition,
            status=curves.status,
            where=path,
            mean_fitness=curves.mean_fitness.tolist(),
            max_fitness=curves.max_fitness.tolist(),
            mean_rating=curves.mean_rating.tolist(),
            rated_gene_sd=curves.rated_gene_sd.tolist(),
            pool_gene_sd=curves.pool_gene_sd.tolist(),
            ancestry=_ancestry(lambda: _genealogy().from_session(path), marks),
        )


def _genealogy() -> Any:
    from console.lineage import Genealogy

    return Genealogy


def _ancestry(build: Any, marks: bool) -> list[str]:
    from console.lineage import ancestry_text

    try:
        genealogy = build()
    except ConsoleError:  # no generation completed yet
        return []
    return ancestry_text(genealogy, depth=3, max_lines=6, marks=marks)

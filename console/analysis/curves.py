"""One session's fitness and diversity curves, for the TUI's end-of-session summary.

    from console.analysis import session_curves
    c = session_curves("data/sessions/P01-hmhe-1")
    c.generation, c.mean_fitness, c.max_fitness, c.rated_gene_sd   # numpy arrays, one per gen

The numbers are the same as `analyze` reports for that session (`generation_measures`), read from
whatever the session folder holds, so a session still running gives the generations done so far.
No plotting here: the caller draws them (terminal plots in the TUI).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np
import pandas as pd

from console.analysis.generations import MEASURES, generation_measures
from console.errors import ConsoleError
from console.store import META
from console.store.dataset import read_dataset


@dataclass(frozen=True)
class SessionCurves:
    """Per-generation measures of one session; arrays aligned with `generation`."""

    session_id: str
    participant_id: str
    condition: str
    status: str
    generation: np.ndarray
    rated_gene_sd: np.ndarray
    pool_gene_sd: np.ndarray
    mean_fitness: np.ndarray
    max_fitness: np.ndarray
    mean_rating: np.ndarray
    max_rating: np.ndarray

    def to_frame(self) -> pd.DataFrame:
        arrays = {f.name: getattr(self, f.name) for f in fields(self) if f.name in MEASURES}
        return pd.DataFrame({"generation": self.generation, **arrays})


def session_curves(session_dir: str | Path) -> SessionCurves:
    """The curves of the session stored in SESSION_DIR (the folder holding session.json)."""
    folder = Path(session_dir)
    if not (folder / META).is_file():
        raise ConsoleError(f"{str(folder)!r} is not a session folder (no {META})")
    study = read_dataset(folder)
    info = study.sessions[0]
    frame = generation_measures(study)
    return SessionCurves(
        session_id=info.session_id,
        participant_id=info.participant_id,
        condition=info.condition,
        status=info.status,
        generation=frame["generation"].to_numpy(dtype=int),
        **{m: frame[m].to_numpy(dtype=float) for m in MEASURES},
    )

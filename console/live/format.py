"""How the monitor words a session's numbers (no Textual: the table and tests share it)."""

from __future__ import annotations

from console.live.session_rows import SessionRow

# Session last: it is the longest and the least needed at a glance (80 columns show the rest).
COLUMNS = (
    "participant",
    "cond",
    "state",
    "gen",
    "trial",
    "t",
    "rating",
    "quest",
    "idle",
    "session",
)
#: Fixed widths (cells change length as a session moves on; the session id takes the rest).
WIDTHS = {"participant": 11, "cond": 4, "state": 11, "gen": 5, "trial": 5, "t": 6, "rating": 6}
WIDTHS |= {"quest": 5, "idle": 9}


def _of(value: int | None, total: int | None) -> str:
    if value is None:
        return "-"
    return f"{value + 1}/{total}" if total else str(value + 1)


def row_cells(row: SessionRow) -> tuple[str, ...]:
    """The row's cells, in `COLUMNS` order; generations and trials shown from 1."""
    # t: simulated seconds into the trial; otherwise what the participant is doing.
    phase = (row.status or {}).get("phase") if row.live else None
    if phase == "trial" and row.trial_time_s is not None:
        t = f"{row.trial_time_s:5.1f}s"
    else:
        t = {"rating": "rating", "questionnaire": "quest", "done": "done"}.get(phase or "", "-")
    rating = f"{row.last_rating:.2f}" if row.last_rating is not None else "-"
    quest = f"{row.questionnaire[0]}/{row.questionnaire[1]}" if row.questionnaire else "-"
    idle = "-" if row.idle_s is None else f"{row.idle_s:4.0f}s" + (" IDLE" if row.idle else "")
    state = row.state if row.live or not row.running else f"{row.state}?"  # ?: no status file
    return (
        row.participant_id,
        row.condition,
        state,
        _of(row.generation, row.n_generations),
        _of(row.trial, row.n_trials),
        t,
        rating,
        quest,
        idle,
        row.session_id,
    )


def describe(row: SessionRow, dot: str = "·") -> str:
    """One line for the top of the session's screen (`dot` separates: "-" in ASCII)."""
    c = dict(zip(COLUMNS, row_cells(row), strict=True))
    parts = [
        row.session_id,
        c["state"],
        row.participant_id,
        row.condition,
        f"gen {c['gen']}",
        f"trial {c['trial']} {c['t'].strip()}",
        f"last rating {c['rating']}",
        f"questionnaire {c['quest']}",
        f"idle {c['idle'].strip()}",
    ]
    return f" {dot} ".join(parts)

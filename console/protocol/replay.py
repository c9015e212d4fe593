"""The replay of a session's journal: its state rebuilt by folding every record, nothing re-run.

Every record goes to the session's tables (`SessionTables.apply`) and to its state
(`SessionState.apply`), the same two folds a live rule applies to each record it journals, so a
reopened session stands where the uninterrupted one stood by construction: same next trial,
population, RNG state and table rows. `fold_journal` writes nothing; what a kill cut in two is
completed afterwards by `ExperimentProtocol.reopen` (`_complete_unfinished`).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from console.errors import ConsoleError
from console.protocol.state import SessionState
from console.store.tables import SessionTables


def fold_journal(
    records: Iterable[Mapping[str, Any]],
    state: SessionState,
    tables: SessionTables,
    source: Path,
) -> None:
    """Fold the journal's records, in order, into a fresh STATE and TABLES (`source`, the
    session folder, names the journal in errors)."""
    for record in records:
        tables.apply(record)
        try:
            state.apply(record)
        except ConsoleError as exc:
            raise ConsoleError(f"{source}: {exc}") from None
    if state.strategy is None:
        raise ConsoleError(f"{source}: journal has no session_started record")

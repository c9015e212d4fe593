"""The status file a running session publishes for the monitor: `status.json` in its folder.

What is in it: who and what (session, participant, condition), where the session stands
(status, paused, phase, generation and trial, simulated trial time, questionnaire position), the
last rating, the wall time of the participant's last input, the arena's latest snapshot (for the
monitor's mirror), the publishing process's pid and the time it was written.

Why a file: the monitor may start, stop and restart at any time, on another SSH login, and must
never hold anything the session waits for. The file is written to a temporary name and renamed
over the old one (readers see a whole file or the previous one), owner-only (0600) like all of
the session's files, and not fsynced: it is a view, never data (the journal is). Publishing is
throttled to `interval_s` (0.5 s), so it costs the session a small JSON dump twice a second.
"""

from __future__ import annotations

import json
import os
import socket
import tempfile
from collections.abc import Callable, Mapping
from dataclasses import asdict
from pathlib import Path
from typing import Any

STATUS_FILE = "status.json"
STATUS_VERSION = 1
PUBLISH_INTERVAL_S = 0.5


def snapshot_to_dict(snapshot: Any) -> dict[str, Any]:
    """A `sim.types.Snapshot` as plain JSON-able values (what the mirror needs to draw it)."""
    return asdict(snapshot)


def snapshot_from_dict(data: Mapping[str, Any]) -> Any:
    """The `Snapshot` back from `snapshot_to_dict`'s output."""
    from sim.types import Events, HumanCommand, RobotState, Sensors, Snapshot

    return Snapshot(
        tick=int(data["tick"]),
        t=float(data["t"]),
        human=RobotState(**data["human"]),
        robot=RobotState(**data["robot"]),
        sensors=Sensors(**data["sensors"]),
        motor=dict(data.get("motor", {})),
        command=HumanCommand(**data.get("command", {})),
        events=Events(**data.get("events", {})),
    )


def protocol_status(proto: Any) -> dict[str, Any]:
    """Where a protocol's session stands, read through its public API only."""
    from console.protocol import QuestionnaireStep, RatingStep, SessionDone, TrialStep

    out: dict[str, Any] = {
        "session_id": proto.session_id,
        "participant_id": proto.participant_id,
        "condition": proto.condition,
        "status": proto.status,
        "paused": bool(proto.paused),
        "generation": int(proto.generation),
        "n_generations": int(proto.n_generations),
        "progress": list(proto.progress),
        "trial": None,
        "n_trials": None,
        "trial_time_s": float(proto.trial_time_s),
        "questionnaire": None,
    }
    if proto.status != "running":
        out["phase"] = "stopped"
        return out
    step = proto.next_step()
    if isinstance(step, TrialStep | RatingStep):
        out.update(
            phase="trial" if isinstance(step, TrialStep) else "rating",
            generation=step.generation,
            trial=step.trial,
            n_trials=step.n_trials,
            time_limit_s=float(getattr(step, "time_limit_s", 0.0) or 0.0) or None,
        )
    elif isinstance(step, QuestionnaireStep):
        out.update(phase="questionnaire", generation=step.generation)
        out["questionnaire"] = {"position": step.position, "n_items": step.n_items}
    elif isinstance(step, SessionDone):
        out["phase"] = "done"
    return out


class StatusPublisher:
    """Writes a session's status file, at most once per `interval_s` of `clock`."""

    def __init__(
        self,
        session_dir: str | Path,
        clock: Callable[[], float],
        wall_clock: Callable[[], float],
        interval_s: float = PUBLISH_INTERVAL_S,
    ) -> None:
        self.path = Path(session_dir) / STATUS_FILE
        self.clock = clock
        self.wall_clock = wall_clock
        self.interval_s = interval_s
        self._last = float("-inf")
        self.host = socket.gethostname()
        self.failed = False

    def due(self) -> bool:
        return self.clock() - self._last >= self.interval_s

    def publish(self, fields: Mapping[str, Any], *, force: bool = False) -> bool:
        """Write `fields` (plus pid, host and time) if due or forced; True when written.

        A failure to write (a full disk) is remembered and never raised: the monitor's view
        must not stop a participant's session.
        """
        if not force and not self.due():
            return False
        self._last = self.clock()
        data = {
            "version": STATUS_VERSION,
            "pid": os.getpid(),
            "host": self.host,
            "updated_at": self.wall_clock(),
            **fields,
        }
        try:
            write_status(self.path, data)
        except (OSError, TypeError, ValueError):
            self.failed = True
            return False
        return True


def write_status(path: Path, data: Mapping[str, Any]) -> None:
    """Replace PATH with DATA as JSON, atomically, 0600 (mkstemp creates files 0600)."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(data, fh, separators=(",", ":"), default=_plain)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _plain(value: Any) -> Any:
    """numpy scalars and other number-likes as plain numbers."""
    if hasattr(value, "item"):
        return value.item()
    raise TypeError(f"not JSON-able: {type(value).__name__}")


def read_status(session_dir: str | Path) -> dict[str, Any] | None:
    """The session's status file, or None when there is none or it cannot be read."""
    try:
        data = json.loads((Path(session_dir) / STATUS_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None

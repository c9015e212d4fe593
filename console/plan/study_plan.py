"""The study plan: which participant does which condition first (counterbalanced).

`DATA/study.json` lists the participants and, for each, the order of conditions. Orders follow a
Latin square over the conditions, assigned in the order the participants are listed: with
hmhe,iec, the first participant gets hmhe then iec (AB), the second iec then hmhe (BA), and so on,
so that with an even number of participants each order is used equally often.

Starting a session goes through two checks here:
- `next_condition(data, participant)`: the first condition of the participant's order that has no
  complete session yet (an unfinished one must be resumed, not started again: ConsoleError);
- `check_new_session(data, participant, condition, force)`: refuses a second session of the same
  participant and condition, and a participant the plan does not list, unless forced.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from console.config import check_condition
from console.errors import ConsoleError
from console.ids import check_participant_id
from console.store.files import StoreError, atomic_write_bytes, make_private_dir
from console.store.sessions import COMPLETE, iter_sessions

PLAN = "study.json"


@dataclass(frozen=True)
class StudyPlan:
    """Participants and their condition orders."""

    conditions: tuple[str, ...]
    orders: dict[str, tuple[str, ...]]  # participant -> conditions in the order to run them

    @classmethod
    def counterbalanced(cls, participants: Sequence[str], conditions: Sequence[str]) -> StudyPlan:
        """Latin-square orders: participant i starts with condition i mod k."""
        conds = tuple(check_condition(c) for c in conditions)
        if not conds or len(set(conds)) != len(conds):
            raise ConsoleError("--conditions: give distinct conditions, e.g. hmhe,iec")
        if not participants:
            raise ConsoleError("--participants: the plan needs at least one participant")
        k = len(conds)
        orders = {
            check_participant_id(p): tuple(conds[(i + j) % k] for j in range(k))
            for i, p in enumerate(participants)
        }
        if len(orders) != len(participants):
            raise ConsoleError("--participants: a participant is listed twice")
        return cls(conds, orders)

    def to_dict(self) -> dict[str, Any]:
        return {
            "format": "hmhe-study-plan",
            "version": 1,
            "conditions": list(self.conditions),
            "participants": [{"id": p, "order": list(o)} for p, o in self.orders.items()],
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any], source: str) -> StudyPlan:
        try:
            if data.get("format") != "hmhe-study-plan":
                raise ValueError("not a study plan")
            conditions = tuple(check_condition(c) for c in data["conditions"])
            orders = {}
            for entry in data["participants"]:
                order = tuple(check_condition(c) for c in entry["order"])
                if sorted(order) != sorted(conditions):
                    raise ValueError(f"participant {entry['id']}: order {order} is incomplete")
                orders[check_participant_id(entry["id"])] = order
        except (KeyError, TypeError, ValueError) as exc:
            raise ConsoleError(f"{source}: bad study plan ({exc})") from None
        return cls(conditions, orders)


def plan_path(data_dir: str | Path) -> Path:
    return Path(data_dir) / PLAN


def write_plan(data_dir: str | Path, plan: StudyPlan, *, force: bool = False) -> Path:
    """Write DATA/study.json (0600); an existing plan is kept unless forced."""
    path = plan_path(data_dir)
    if path.exists() and not force:
        raise ConsoleError(f"{path} exists (use --force to replace the plan)")
    make_private_dir(Path(data_dir))
    text = json.dumps(plan.to_dict(), indent=2) + "\n"
    atomic_write_bytes(path, text.encode("utf-8"))
    return path


def load_plan(data_dir: str | Path) -> StudyPlan | None:
    """The plan in DATA, or None when there is none."""
    path = plan_path(data_dir)
    if not path.exists():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise StoreError(f"{path}: unreadable ({exc})") from None
    return StudyPlan.from_dict(data, str(path))


def sessions_of(data_dir: str | Path, participant_id: str) -> list[dict[str, Any]]:
    """session.json of every session of a participant (any status), oldest first; `_path` is
    its folder."""
    found = [
        {**entry.meta, "_path": str(entry.folder)}
        for entry in iter_sessions(data_dir)
        if entry.meta is not None and entry.meta.get("participant_id") == participant_id
    ]
    return sorted(found, key=lambda m: str(m.get("created_at", "")))


def next_condition(data_dir: str | Path, participant_id: str) -> str | None:
    """The participant's next condition by the plan; None when they have done them all.

    ConsoleError without a plan, for a participant not in it, or when the next condition has an
    unfinished session (resume that one instead).
    """
    check_participant_id(participant_id)
    plan = load_plan(data_dir)
    if plan is None:
        raise ConsoleError(f"no study plan in {data_dir} (hmhe-console study init ...)")
    if participant_id not in plan.orders:
        raise ConsoleError(f"participant {participant_id} is not in the study plan")
    sessions = sessions_of(data_dir, participant_id)
    for condition in plan.orders[participant_id]:
        mine = [m for m in sessions if m.get("condition") == condition]
        if any(m.get("status") == COMPLETE for m in mine):
            continue
        if mine:
            raise ConsoleError(
                f"participant {participant_id} has an unfinished {condition} session "
                f"({mine[-1]['_path']}); resume it"
            )
        return condition
    return None


def check_new_session(
    data_dir: str | Path, participant_id: str, condition: str, *, force: bool = False
) -> None:
    """Refuse (ConsoleError) a second session of a participant and condition, a participant the
    plan does not list, or a condition out of the plan's order, unless `force`."""
    check_participant_id(participant_id)
    check_condition(condition)
    if force:
        return
    existing = [m for m in sessions_of(data_dir, participant_id) if m.get("condition") == condition]
    if existing:
        raise ConsoleError(
            f"participant {participant_id} already has a {condition} session "
            f"({existing[-1]['_path']}, {existing[-1].get('status')}); use --force for another"
        )
    plan = load_plan(data_dir)
    if plan is None:
        return
    if participant_id not in plan.orders:
        raise ConsoleError(
            f"participant {participant_id} is not in the study plan; use --force to run anyway"
        )
    expected = next_condition(data_dir, participant_id)
    if expected is not None and expected != condition:
        raise ConsoleError(
            f"the study plan gives {participant_id} {expected} next, not {condition}; "
            "use --force to run out of order"
        )


def status_rows(data_dir: str | Path) -> list[dict[str, Any]]:
    """One row per participant of the plan: order, each condition's session status, next."""
    plan = load_plan(data_dir)
    if plan is None:
        raise ConsoleError(f"no study plan in {data_dir} (hmhe-console study init ...)")
    rows = []
    for pid, order in plan.orders.items():
        sessions = sessions_of(data_dir, pid)
        status = {
            c: next((m.get("status") for m in reversed(sessions) if m.get("condition") == c), "-")
            for c in order
        }
        try:
            nxt = next_condition(data_dir, pid) or "done"
        except ConsoleError:
            nxt = "resume"
        rows.append({"participant": pid, "order": "/".join(order), **status, "next": nxt})
    return rows

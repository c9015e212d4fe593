"""The study plan's progress on the start screen: who is next, and every participant's
conditions in their order, marked done, interrupted, next or to come (`console.plan.progress`).

Marks are ASCII (x done, ! interrupted, > next, . to come) so they read the same in every
terminal charset; the legend says what they mean.
"""

from __future__ import annotations

from pathlib import Path

from textual.widgets import Static

from console.plan.progress import DONE, INTERRUPTED, NEXT, TO_COME, plan_progress

MARK = {DONE: "x", INTERRUPTED: "!", NEXT: ">", TO_COME: "."}
LEGEND = "x done  ! interrupted  > next  . to come"


def next_line(data_dir: Path) -> str:
    """ "next: P03 iec" (or to resume, or all done); empty without a plan."""
    progress = plan_progress(data_dir)
    if progress is None:
        return ""
    upcoming = progress.next_session
    if upcoming is None:
        return "plan: all done"
    pid, condition, state = upcoming
    return f"next: {pid} {condition}" + (" (resume)" if state == INTERRUPTED else "")


def progress_text(data_dir: Path, width: int = 78) -> str:
    """The plan's participants as cells `P01 x hmhe > iec`, as many to a line as fit."""
    progress = plan_progress(data_dir)
    if progress is None:
        return "no study plan (hmhe-console study init ...)"
    cells = [
        f"{p.participant_id} " + " ".join(f"{MARK[s]} {c}" for c, s in p.conditions)
        for p in progress.participants
    ]
    size = max((len(c) for c in cells), default=0) + 2
    per_line = max(1, width // size) if size else 1
    lines = [
        "".join(c.ljust(size) for c in cells[i : i + per_line]).rstrip()
        for i in range(0, len(cells), per_line)
    ]
    done, total = progress.done
    return "\n".join([f"{done}/{total} done   {LEGEND}", *lines])


class PlanProgressView(Static):
    """The plan's progress; `reload()` reads the store again."""

    def __init__(self, data_dir: Path, **kw) -> None:  # type: ignore[no-untyped-def]
        super().__init__("", markup=False, **kw)
        self.data_dir = data_dir

    def on_mount(self) -> None:
        self.reload()

    def reload(self) -> None:
        self.update(progress_text(self.data_dir, max(20, self.size.width or 78)))

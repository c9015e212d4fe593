"""Running a sweep: check everything, write the manifest, skip what is done, run the rest.

Order of work, so nothing runs on a bad spec and nothing is lost on a bad run:
1. the spec and every cell's config are checked (`prepare_sweep`), and every session already in
   the store is checked to hold the config, participant and seed this run would give it (a
   changed base config or seed under the same sweep name is refused, never mixed in);
2. the sweep's lock is taken and the manifest written (cells and sessions, merged over runs);
3. sessions the store says are complete are skipped; interrupted ones are resumed by their task
   (the task asks the store again when it starts, so a retried task resumes rather than restarts);
4. every failure is appended to `failures.jsonl` and the run ends non-zero if any session failed.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rich.console import Console

from console.errors import ConsoleError
from console.sweep import session_store as sessions
from console.sweep.engines import Engine
from console.sweep.grid import Cell, SessionPlan, cell_configs, expand_grid, plan_sessions
from console.sweep.manifest import (
    build_manifest,
    read_manifest,
    record_failure,
    sweep_dir,
    sweep_lock,
    write_manifest,
)
from console.sweep.progress import SweepCounts, SweepProgress
from console.sweep.spec import SweepSpec
from console.sweep.task import DEFAULT_RUNNER, SessionTask, TaskResult


@dataclass
class PreparedSweep:
    spec: SweepSpec
    data_dir: Path
    cells: list[Cell]
    configs: dict[str, dict[str, Any]]
    plans: list[SessionPlan]
    status: dict[str, str | None]  # session id -> store status (None: not started)

    @property
    def to_run(self) -> list[SessionPlan]:
        return [p for p in self.plans if self.status[p.session_id] != sessions.COMPLETE]


@dataclass
class SweepOutcome:
    counts: SweepCounts
    results: list[TaskResult] = field(default_factory=list)  # this run's, in order of ending
    failures: list[TaskResult] = field(default_factory=list)
    resumed: int = 0
    directory: Path | None = None


def _first_difference(a: Any, b: Any, prefix: str = "") -> str | None:
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b)):
            found = _first_difference(a.get(key), b.get(key), f"{prefix}{key}.")
            if found:
                return found
        return None
    if a == b:
        return None

    def short(v: Any) -> str:
        text = repr(v)
        return text if len(text) <= 40 else text[:37] + "..."

    return f"{prefix.rstrip('.') or 'config'} ({short(a)} stored, {short(b)} now)"


def prepare_sweep(spec: SweepSpec, data_dir: str | Path) -> PreparedSweep:
    """Everything that can be checked before a session runs; raises ConsoleError."""
    data_dir = Path(data_dir).resolve()
    cells = expand_grid(spec)
    configs = cell_configs(spec, cells)
    plans = plan_sessions(spec, cells)
    sessions.check_subjects(spec.subjects)
    status: dict[str, str | None] = {}
    for plan in plans:
        meta = sessions.session_meta(data_dir, plan.session_id)
        status[plan.session_id] = None if meta is None else str(meta.get("status"))
        if meta is None:
            continue  # not started, or killed while being created: nothing was run yet
        # What makes the session this plan's session (a changed base config or seed under the
        # same sweep name would otherwise be mixed in silently).
        wanted = {
            "config": json.loads(json.dumps(configs[plan.cell_id])),
            "participant_id": plan.participant_id,
            "subject": plan.subject,
            "study_seed": plan.study_seed,
        }
        diff = _first_difference({k: meta.get(k) for k in wanted}, wanted)
        if diff is not None:
            raise ConsoleError(
                f"session {plan.session_id} in {data_dir} was run with another {diff}; "
                "give the sweep a new name or use another --data"
            )
    return PreparedSweep(spec, data_dir, cells, configs, plans, status)


def make_tasks(prepared: PreparedSweep, runner: str = DEFAULT_RUNNER) -> list[SessionTask]:
    cells = {c.cell_id: c for c in prepared.cells}
    return [
        SessionTask(
            data_dir=str(prepared.data_dir),
            plan=plan,
            config=prepared.configs[plan.cell_id],
            runner=runner,
            meta={
                "sweep": prepared.spec.name,
                "cell_id": plan.cell_id,
                "overrides": cells[plan.cell_id].overrides,
                "subject": plan.subject,
                "replicate": plan.replicate,
            },
        )
        for plan in prepared.to_run
    ]


def run_sweep(
    spec: SweepSpec,
    data_dir: str | Path,
    engine: Engine,
    *,
    runner: str = DEFAULT_RUNNER,
    show_progress: bool = True,
    console: Console | None = None,
    prepared: PreparedSweep | None = None,
) -> SweepOutcome:
    """Run every session of the sweep that is not complete yet; see the module docs.

    `prepared` is what `prepare_sweep(spec, data_dir)` gave, when the caller has it already.
    """
    if prepared is None:
        prepared = prepare_sweep(spec, data_dir)
    directory = sweep_dir(prepared.data_dir, spec.name)
    with sweep_lock(directory):
        manifest_path = directory / "manifest.json"
        previous = read_manifest(manifest_path) if manifest_path.exists() else None
        write_manifest(directory, build_manifest(spec, prepared.cells, prepared.plans, previous))
        tasks = make_tasks(prepared, runner)
        counts = SweepCounts(total=len(prepared.plans), skipped=len(prepared.plans) - len(tasks))
        outcome = SweepOutcome(
            counts=counts,
            resumed=sum(1 for t in tasks if prepared.status[t.plan.session_id] is not None),
            directory=directory,
        )
        if not tasks:
            return outcome
        with SweepProgress(counts, enabled=show_progress, console=console) as progress:

            def on_result(result: TaskResult) -> None:
                outcome.results.append(result)
                if not result.ok:
                    outcome.failures.append(result)
                    record_failure(directory, result.session_id, result.error)
                    first = result.error.strip().splitlines()[0] if result.error else "failed"
                    progress.note(f"[red]failed[/] {result.session_id}: {first}")
                progress.record(result)

            def on_note(message: str) -> None:
                record_failure(directory, "", message)
                progress.note(f"[yellow]{message}[/]")

            engine.run(tasks, on_result, on_note)
    return outcome

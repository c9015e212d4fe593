"""Grid expansion: cells with stable ids, and the sessions of each cell with their ids and seeds.

Cell id
    ``"c" + sha256(canonical JSON of the cell's overrides, keys sorted)[:8]``. It depends only on
    what the cell sets, not on the order of the grid nor on the other levels, so adding a level
    to a grid keeps every existing cell (and its finished sessions) as it is.

Participant and session ids, and seeds
    One simulated participant per (subject, replicate): ``participant_id =
    f"{name}-{subject}-r{replicate}"`` (the subject name reduced to letters, digits and ``_``),
    and ``session_id = f"{name}-{cell_id}-{subject}-r{replicate}-{condition}"``. Each session is
    run by `console.run.headless.run_session` with the spec's ``seed`` as its study seed, so its
    seeds
    follow `console.seeds` like any simulated session: session seed
    ``derive_seed(seed, participant_id, condition)``, participant seed
    ``derive_seed(seed, "participant", participant_id)``. Hence, by default
    (``seeding = "common"``), a participant is the same simulated person, meeting the same worlds
    and the same initial population, in every cell and in both conditions: cells differ only by
    what the grid changes (common random numbers, the usual variance reduction when
    configurations are compared), and the paired comparisons of the paper apply within a cell.
    With ``seeding = "independent"`` the participant id also names the cell
    (``f"{name}-{cell_id}-{subject}-r{replicate}"``): a fresh simulated person, and fresh seeds,
    in every cell. Nothing depends on which engine, worker or order ran a session, and any one
    session can be rerun alone with `simulate` from its participant id and the spec's seed.

Config
    A cell's config is the base config with, in order, ``protocol.generations`` and
    ``protocol.trial_seconds`` from ``[sweep]`` (when given) and then the cell's overrides, all
    validated by `console.config.ExperimentConfig.with_overrides`.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import re
from dataclasses import asdict, dataclass
from typing import Any

from console.errors import ConsoleError
from console.ids import check_participant_id, check_session_id
from console.seeds import session_seed
from console.sweep.spec import GridValue, SweepSpec

GENERATIONS_KEY = "protocol.generations"
TRIAL_SECONDS_KEY = "protocol.trial_seconds"

_SLUG = re.compile(r"[^A-Za-z0-9]+")


@dataclass(frozen=True)
class Cell:
    """One point of the grid: `overrides` maps dotted config keys to this cell's values."""

    index: int
    cell_id: str
    overrides: dict[str, GridValue]

    def label(self) -> str:
        return ", ".join(f"{k}={v}" for k, v in self.overrides.items()) or "(base config)"


@dataclass(frozen=True)
class SessionPlan:
    """One session of a sweep: everything a worker needs to know which session it runs."""

    session_id: str
    participant_id: str
    cell_id: str
    condition: str
    subject: str
    replicate: int
    seed: int  # the session's own seed (derived from the study seed, as run_session does)
    study_seed: int = 0  # the seed run_session is given


def cell_id(overrides: dict[str, GridValue]) -> str:
    canonical = json.dumps(overrides, sort_keys=True, separators=(",", ":"))
    return "c" + hashlib.sha256(canonical.encode()).hexdigest()[:8]


def expand_grid(spec: SweepSpec) -> list[Cell]:
    """Every combination of the grid's levels, in the spec's order (the last key varies fastest).

    An empty grid is one cell: the base config.
    """
    keys = list(spec.grid)
    cells = []
    for index, values in enumerate(itertools.product(*(spec.grid[k] for k in keys))):
        overrides = dict(zip(keys, values, strict=True))
        cells.append(Cell(index=index, cell_id=cell_id(overrides), overrides=overrides))
    return cells


def subject_slug(subject: str) -> str:
    return _SLUG.sub("_", subject).strip("_") or "subject"


def protocol_overrides(spec: SweepSpec) -> dict[str, GridValue]:
    """The config keys that `[sweep]` sets for every cell."""
    fixed: dict[str, GridValue] = {}
    if spec.generations is not None:
        fixed[GENERATIONS_KEY] = spec.generations
    if spec.trial_seconds is not None:
        fixed[TRIAL_SECONDS_KEY] = spec.trial_seconds
    return fixed


def cell_configs(spec: SweepSpec, cells: list[Cell]) -> dict[str, dict[str, Any]]:
    """Each cell's resolved config as a plain nested dict, by cell id; a bad grid key or value
    is refused here, naming the dotted key and the cell."""
    from console.config import ConfigError, load_config

    where = f"{spec.source}: " if spec.source is not None else ""
    fixed = protocol_overrides(spec)
    for key in fixed:
        if key in spec.grid:
            short = key.rpartition(".")[2]
            raise ConsoleError(f"{where}[grid] {key!r}: also set by [sweep] {short}; keep one")
    base = load_config(spec.base)
    try:
        base = base.with_overrides(fixed)
    except ConfigError as exc:
        raise ConsoleError("\n".join(f"{where}[sweep]: {line}" for line in exc.problems)) from None
    configs = {}
    for cell in cells:
        try:
            configs[cell.cell_id] = base.with_overrides(cell.overrides).to_dict()
        except ConfigError as exc:
            raise ConsoleError(
                "\n".join(
                    f"{where}[grid] {line} (in the cell {cell.label()})" for line in exc.problems
                )
            ) from None
    return configs


def plan_sessions(spec: SweepSpec, cells: list[Cell]) -> list[SessionPlan]:
    """All sessions, cell by cell, then subject, replicate and condition."""
    slugs: dict[str, str] = {}
    for subject in spec.subjects:
        slug = subject_slug(subject)
        if slug in slugs:
            raise ConsoleError(
                f"[sweep] subjects: {slugs[slug]!r} and {subject!r} give the same id {slug!r}"
            )
        slugs[slug] = subject
    plans = []
    for cell in cells:
        for subject in spec.subjects:
            for replicate in range(1, spec.replicates + 1):
                person = f"{subject_slug(subject)}-r{replicate}"
                if spec.seeding == "independent":
                    participant = f"{spec.name}-{cell.cell_id}-{person}"
                else:
                    participant = f"{spec.name}-{person}"
                try:
                    check_participant_id(participant)
                except ConsoleError as exc:
                    raise ConsoleError(
                        f"[sweep] {exc}; shorten [sweep] name or the subject's name"
                    ) from None
                for condition in spec.conditions:
                    session_id = check_session_id(
                        f"{spec.name}-{cell.cell_id}-{person}-{condition}"
                    )
                    plans.append(
                        SessionPlan(
                            session_id=session_id,
                            participant_id=participant,
                            cell_id=cell.cell_id,
                            condition=condition,
                            subject=subject,
                            replicate=replicate,
                            seed=session_seed(spec.seed, participant, condition),
                            study_seed=spec.seed,
                        )
                    )
    return plans


def plan_to_dict(plan: SessionPlan) -> dict[str, Any]:
    """The plan as the manifest keeps it: its fields, in their order."""
    return asdict(plan)

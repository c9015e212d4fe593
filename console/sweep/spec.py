"""The sweep spec: a TOML file naming a base config, a grid over config keys, the conditions,
the simulated participants and the replicate seeds.

    [sweep]
    name = "pool-vs-estimator"   # optional; default the spec file's stem
    base = "experiment.toml"     # optional; relative to the spec; default the built-in config
    conditions = ["hmhe"]        # any of "hmhe", "iec"
    subjects = ["approacher", "chaser"]   # simulated participants, by name or "module:Class"
    replicates = 3               # seeds per subject (replicates 1..R)
    generations = 10             # optional; default the base config's
    trial_seconds = 60           # optional; default the base config's
    seed = 1
    seeding = "common"           # "common" (default) or "independent", see console.sweep.grid

    [grid]
    "evolution.pool_size" = [14, 35, 70]
    "evolution.estimator" = ["paper", "idw"]

Grid keys are the dotted keys of the experiment config; a nested table (`[grid.evolution]`
`pool_size = [...]`) means the same. A key with one value fixes it for every cell. Everything
is checked here, before any session runs: unknown sections and keys, types and ranges, duplicate
levels, and each cell's overrides against the config itself, so a bad key or value is refused
naming it.
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from console.config import CONDITIONS
from console.errors import ConsoleError
from console.ids import safe_name

SEEDINGS = ("common", "independent")
SAFE_NAME = safe_name(40)
_SWEEP_KEYS = {
    "name",
    "base",
    "conditions",
    "subjects",
    "replicates",
    "generations",
    "trial_seconds",
    "seed",
    "seeding",
}
_REQUIRED = ("conditions", "subjects", "replicates", "seed")

GridValue = bool | int | float | str


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep spec. `grid` keeps the spec's key order (it orders the cells)."""

    name: str
    conditions: tuple[str, ...]
    subjects: tuple[str, ...]
    replicates: int
    seed: int
    grid: dict[str, tuple[GridValue, ...]] = field(default_factory=dict)
    base: Path | None = None
    generations: int | None = None
    trial_seconds: float | None = None
    seeding: str = "common"
    source: Path | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form, as kept in the sweep manifest."""
        return {
            "name": self.name,
            "base": None if self.base is None else str(self.base),
            "conditions": list(self.conditions),
            "subjects": list(self.subjects),
            "replicates": self.replicates,
            "generations": self.generations,
            "trial_seconds": self.trial_seconds,
            "seed": self.seed,
            "seeding": self.seeding,
            "grid": {k: list(v) for k, v in self.grid.items()},
        }


def _where(source: Path | None) -> str:
    return f"{source}: " if source is not None else ""


def _flatten(table: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested TOML tables to dotted keys, keeping order."""
    flat: dict[str, Any] = {}
    for key, value in table.items():
        dotted = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(_flatten(value, dotted + "."))
        else:
            flat[dotted] = value
    return flat


def _int(value: Any, key: str, where: str, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ConsoleError(f"{where}[sweep] {key}: expected an integer, got {value!r}")
    if value < minimum:
        raise ConsoleError(f"{where}[sweep] {key}: must be at least {minimum}, got {value}")
    return value


def _names(value: Any, key: str, where: str) -> tuple[str, ...]:
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list) or not value:
        raise ConsoleError(f"{where}[sweep] {key}: expected a non-empty list of names")
    if not all(isinstance(v, str) and v.strip() for v in value):
        raise ConsoleError(f"{where}[sweep] {key}: every entry must be a non-empty string")
    if len(set(value)) != len(value):
        raise ConsoleError(f"{where}[sweep] {key}: duplicate entries in {value!r}")
    return tuple(value)


def _grid(raw: Any, where: str) -> dict[str, tuple[GridValue, ...]]:
    if not isinstance(raw, Mapping):
        raise ConsoleError(f"{where}[grid] must be a table of config keys")
    grid: dict[str, tuple[GridValue, ...]] = {}
    for key, values in _flatten(raw).items():
        if not isinstance(values, list):
            values = [values]
        if not values:
            raise ConsoleError(f"{where}[grid] {key!r}: needs at least one value")
        for v in values:
            if not isinstance(v, bool | int | float | str):
                raise ConsoleError(
                    f"{where}[grid] {key!r}: values must be numbers, strings or booleans, got {v!r}"
                )
        seen = [(type(v), v) for v in values]
        if len(set(seen)) != len(seen):
            raise ConsoleError(f"{where}[grid] {key!r}: duplicate values in {values!r}")
        grid[key] = tuple(values)
    return grid


def parse_spec(data: Mapping[str, Any], source: Path | None = None) -> SweepSpec:
    """Check a parsed TOML document and build the spec (config keys not yet checked: see
    `console.sweep.grid.resolve_cells`, which applies every cell's overrides)."""
    where = _where(source)
    unknown = sorted(set(data) - {"sweep", "grid"})
    if unknown:
        raise ConsoleError(f"{where}unknown section [{unknown[0]}] (expected [sweep] and [grid])")
    sweep = data.get("sweep")
    if not isinstance(sweep, Mapping):
        raise ConsoleError(f"{where}missing [sweep] section")
    unknown = sorted(set(sweep) - _SWEEP_KEYS)
    if unknown:
        raise ConsoleError(
            f"{where}[sweep] {unknown[0]}: unknown key (known: {', '.join(sorted(_SWEEP_KEYS))})"
        )
    for key in _REQUIRED:
        if key not in sweep:
            raise ConsoleError(f"{where}[sweep] {key}: missing")

    name = _name(sweep, source, where)
    conditions = _names(sweep["conditions"], "conditions", where)
    bad = [c for c in conditions if c not in CONDITIONS]
    if bad:
        raise ConsoleError(
            f"{where}[sweep] conditions: unknown condition {bad[0]!r} "
            f"(one of: {', '.join(CONDITIONS)})"
        )
    subjects = _names(sweep["subjects"], "subjects", where)
    replicates = _int(sweep["replicates"], "replicates", where, 1)
    seed = _int(sweep["seed"], "seed", where, 0)
    generations = None
    if "generations" in sweep:
        generations = _int(sweep["generations"], "generations", where, 1)
    trial_seconds = _trial_seconds(sweep, where)
    seeding = sweep.get("seeding", "common")
    if seeding not in SEEDINGS:
        raise ConsoleError(
            f"{where}[sweep] seeding: {seeding!r} is not one of: {', '.join(SEEDINGS)}"
        )
    base = _base(sweep, source, where)
    grid = _grid(data.get("grid", {}), where)
    return SweepSpec(
        name=name,
        conditions=conditions,
        subjects=subjects,
        replicates=replicates,
        seed=seed,
        grid=grid,
        base=base,
        generations=generations,
        trial_seconds=trial_seconds,
        seeding=seeding,
        source=source,
    )


def _name(sweep: Mapping[str, Any], source: Path | None, where: str) -> str:
    default_name = source.stem if source is not None else "sweep"
    name = sweep.get("name", default_name)
    if not isinstance(name, str) or not SAFE_NAME.fullmatch(name):
        raise ConsoleError(
            f"{where}[sweep] name: {name!r} must be 1-40 letters, digits, '-' or '_' "
            "(it becomes part of every session id)"
        )
    return name


def _trial_seconds(sweep: Mapping[str, Any], where: str) -> float | None:
    if "trial_seconds" not in sweep:
        return None
    value = sweep["trial_seconds"]
    if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
        raise ConsoleError(
            f"{where}[sweep] trial_seconds: expected a positive number, got {value!r}"
        )
    return float(value)


def _base(sweep: Mapping[str, Any], source: Path | None, where: str) -> Path | None:
    """The base config file, relative to the spec's own folder."""
    if "base" not in sweep:
        return None
    if not isinstance(sweep["base"], str) or not sweep["base"]:
        raise ConsoleError(f"{where}[sweep] base: expected a path to a config TOML file")
    base = Path(sweep["base"]).expanduser()
    if not base.is_absolute() and source is not None:
        base = source.parent / base
    base = base.resolve()
    if not base.is_file():
        raise ConsoleError(f"{where}[sweep] base: config file {str(base)!r} not found")
    return base


def load_spec(path: str | Path) -> SweepSpec:
    """Read and check a sweep spec file; any problem is a one-line `ConsoleError`."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConsoleError(f"sweep spec {str(path)!r} not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConsoleError(f"cannot read sweep spec {str(path)!r}: {exc}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConsoleError(f"{path}: not valid TOML: {exc}") from None
    return parse_spec(data, source=path)

"""Reading and validating instrument files (TOML or JSON).

Every problem is refused with an `InstrumentError` naming the file and the field, e.g.
``lab.toml: items[3].id: duplicate item id 'q03' (also items[2])``. Unknown fields are refused
too, so a misspelt `max_lable` cannot silently fall back to a default.

File layout (see `instruments/haga-workload.toml` for a complete example)::

    id, version (a string), title, language, instructions, randomize, source, notes
    [scale]        min, max, step, min_label, max_label     defaults for every item
    [[items]]      id, text, and any [scale] field; reverse (category rules only)
    [scoring]      rule = "category-sum" | "category-mean" | "tlx", plus that rule's options
    [[categories]] name, label, items = [item ids]
"""

from __future__ import annotations

import json
import tomllib
from collections.abc import Mapping
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

from questionnaires.errors import InstrumentError
from questionnaires.instrument import Instrument

SUFFIXES = (".toml", ".json")


def parse(data: Mapping[str, Any], source: str) -> Instrument:
    """An `Instrument` from the parsed content of a file; `source` names it in errors."""
    return Instrument.from_spec(data, source)


def _read(path: Path, source: str) -> dict[str, Any]:
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise InstrumentError(source, "", f"cannot read: {exc.strerror or exc}") from None
    try:
        if path.suffix == ".json":
            data = json.loads(raw.decode("utf-8"))
        else:
            data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise InstrumentError(source, "", "not UTF-8 text") from None
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as exc:
        kind = "JSON" if path.suffix == ".json" else "TOML"
        raise InstrumentError(source, "", f"not valid {kind}: {exc}") from None
    if not isinstance(data, dict):
        raise InstrumentError(source, "", "must hold a table at the top level")
    return data


def _builtin_dir() -> Path:
    return Path(str(resources.files("questionnaires") / "instruments"))


def available() -> list[str]:
    """The names of the built-in instruments, sorted."""
    return sorted(p.stem for p in _builtin_dir().iterdir() if p.suffix in SUFFIXES)


@cache
def _load_builtin(name: str) -> Instrument:
    for suffix in SUFFIXES:
        path = _builtin_dir() / f"{name}{suffix}"
        if path.is_file():
            return parse(_read(path, path.name), path.name)
    known = ", ".join(available())
    raise InstrumentError(name, "", f"no built-in instrument of that name (built in: {known})")


def load(name_or_path: str | Path) -> Instrument:
    """A built-in instrument by name (``"haga-workload"``) or a lab's own file by path.

    A string is read as a path when it ends in .toml/.json or holds a path separator.
    Instruments are immutable, so built-ins are parsed once and shared.
    """
    text = str(name_or_path)
    is_path = isinstance(name_or_path, Path) or text.endswith(SUFFIXES) or "/" in text
    if not is_path:
        return _load_builtin(text)
    path = Path(name_or_path)
    if path.suffix not in SUFFIXES:
        raise InstrumentError(text, "", "an instrument file must end in .toml or .json")
    if not path.is_file():
        raise InstrumentError(text, "", "no such file")
    return parse(_read(path, text), text)

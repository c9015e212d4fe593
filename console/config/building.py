"""Building one section of the config from its table, and finding every problem of it."""

from __future__ import annotations

import difflib
import re
from collections.abc import Mapping
from dataclasses import fields
from typing import Any

from console.config.behaviour import BehaviourConfig
from console.config.sections import ProtocolConfig, QuestionnaireConfig
from console.config.values import MAX_MAGNITUDE, ConfigError, too_large


def _refuse_unknown(cls: type, data: Mapping[str, Any], section: str) -> None:
    names = {f.name for f in fields(cls)}
    for key in data:
        if key not in names:
            close = difflib.get_close_matches(str(key), sorted(names), n=1)
            hint = f"did you mean {close[0]}?" if close else "see config/example.toml"
            raise ConfigError(f"{section}.{key}: unknown key ({hint})")


def _section_dataclass(cls: type, data: Mapping[str, Any], section: str) -> Any:
    _refuse_unknown(cls, data, section)
    try:
        return cls(**data)
    except ConfigError:
        raise
    except (TypeError, ValueError) as exc:  # pragma: no cover - dataclass argument errors
        raise ConfigError(f"{section}: {exc}") from None


def _core_class(section: str) -> Any:
    """The class of a section the cores (or console.display) define."""
    # Here, not at the top: hmhe (scipy) and sim (pybullet) cost most of a second to import,
    # and only the section being built needs its own.
    if section == "evolution":
        from hmhe import EvolutionConfig

        return EvolutionConfig
    if section == "display":
        from console.display import DisplayConfig

        return DisplayConfig
    from sim import WorldConfig

    return WorldConfig


def core_config(section: str, data: Mapping[str, Any]) -> Any:
    """Build hmhe.EvolutionConfig, sim.WorldConfig or console.display.DisplayConfig, naming
    the dotted key on a bad one."""
    cls = _core_class(section)
    _refuse_unknown(cls, data, section)
    try:
        return cls.from_dict(dict(data))
    except (TypeError, ValueError, KeyError) as exc:
        # str() of a KeyError quotes its message; take the message itself.
        message = str(exc.args[0]) if isinstance(exc, KeyError) and exc.args else str(exc)
        # The core packages start their messages with the field's name ("pool_size: must ...");
        # prefixing the section makes it the dotted key of the TOML file.
        head = re.match(r"[A-Za-z_]\w*", message)
        named = head is not None and (
            head.group() in {f.name for f in fields(cls)} or head.group() in data
        )
        raise ConfigError(f"{section}.{message}" if named else f"{section}: {message}") from None


def build_section(section: str, data: Mapping[str, Any]) -> Any:
    if section in ("evolution", "world", "display"):
        return core_config(section, data)
    return _section_dataclass(_CONSOLE_SECTIONS[section], data, section)


_CONSOLE_SECTIONS: dict[str, type] = {
    "protocol": ProtocolConfig,
    "questionnaire": QuestionnaireConfig,
    "behaviour": BehaviourConfig,
}


def section_problems(section: str, data: Mapping[str, Any]) -> list[str]:
    """Every problem of one section, one line each (empty when it builds).

    The section's classes stop at their first error, so each key is tried on its own: a key is
    wrong when the section will not build with it beside every key that builds. Keys that fail
    only together (min_trial_seconds above trial_seconds) are found by trying the failed ones
    again once the rest is known; what still fails is reported with its own message.
    """
    try:
        build_section(section, data)
        problems: list[str] = []
    except ConfigError as exc:
        problems = exc.problems
    huge = [key for key, value in data.items() if too_large(value)]
    if not problems and not huge:
        return []
    good: dict[str, Any] = {}
    failed: dict[str, str] = {}
    for key, value in data.items():
        if key in huge:
            continue
        try:
            build_section(section, {**good, key: value})
            good[key] = value
        except ConfigError as exc:
            failed[key] = str(exc)
    changed = True
    while changed:  # a key refused beside a default may be right beside the key it depends on
        changed = False
        for key in list(failed):
            try:
                build_section(section, {**good, key: data[key]})
            except ConfigError as exc:
                failed[key] = str(exc)
            else:
                good[key] = data[key]
                del failed[key]
                changed = True
    lines = [
        f"{section}.{key}: {data[key]!r} is beyond any sensible magnitude "
        f"(at most {MAX_MAGNITUDE:g} in absolute value)"
        if key in huge
        else failed[key]
        for key in data
        if key in huge or key in failed
    ]
    return lines or problems

"""What the reader of a report must know about which sessions its numbers come from: the
sessions left out, a study too small for a part, and configs pooled within a condition."""

from __future__ import annotations

import json

from console.store.dataset import Dataset
from console.wording import count


def _flatten(config: object, prefix: str = "") -> dict[str, str]:
    if not isinstance(config, dict):
        return {prefix: json.dumps(config, sort_keys=True)}
    out: dict[str, str] = {}
    for key, value in config.items():
        out.update(_flatten(value, f"{prefix}.{key}" if prefix else str(key)))
    return out


def config_differences(study: Dataset) -> dict[str, dict[str, list[str]]]:
    """Per condition, the config keys whose values differ between its sessions."""
    by_condition: dict[str, list[dict[str, str]]] = {}
    for s in study.sessions:
        by_condition.setdefault(s.condition, []).append(_flatten(s.meta.get("config") or {}))
    out: dict[str, dict[str, list[str]]] = {}
    for condition, configs in sorted(by_condition.items()):
        keys = sorted(set().union(*configs))
        differ = {
            k: sorted({c.get(k, "(unset)") for c in configs})
            for k in keys
            if len({c.get(k, "(unset)") for c in configs}) > 1
        }
        if differ:
            out[condition] = differ
    return out


def study_notes(study: Dataset, chosen: Dataset, include_incomplete: bool) -> list[str]:
    """What the reader must know about which sessions the numbers come from."""
    notes = list(study.notes)
    incomplete = study.incomplete
    if incomplete:
        listed = ", ".join(f"{s.session_id} ({s.status})" for s in incomplete)
        if include_incomplete:
            notes.append(f"{count(len(incomplete), 'incomplete session')} INCLUDED: {listed}")
        else:
            notes.append(
                f"{count(len(incomplete), 'incomplete session')} left out: {listed} "
                "(--include-incomplete to analyse them)"
            )
    participants = {s.participant_id for s in chosen.sessions}
    conditions = sorted({s.condition for s in chosen.sessions})
    if len(participants) == 1:
        notes.append("only one participant: no SE across sessions and no paired tests")
    if len(conditions) == 1:
        notes.append(f"only one condition ({conditions[0]}): curves only, no comparison")
    # Sessions of one condition run under different configs (a sweep, a changed config file)
    # are pooled by condition here; say so, naming the keys, so it is never silent.
    for condition, differ in config_differences(chosen).items():
        listed = "; ".join(f"{k}: {', '.join(v)}" for k, v in differ.items())
        notes.append(
            f"{condition} sessions ran under different configs, pooled here ({listed}); "
            "a sweep's per-cell report separates them"
        )
    return notes

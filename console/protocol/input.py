"""Participant input at the protocol's boundary: the stale-input rule and the slider's history.

The stale-input rule: every participant action names the step it answers (`step_id` of the
TrialStep, RatingStep or QuestionnaireStep it came from). An action for a step that is no longer
the current one (the second Enter of a burst, a key that was on its way while the screen
changed), one that comes sooner than `protocol.settle_seconds` after its prompt, or one while
paused, is dropped and journalled as an `ignored_input` record (an events row of that kind,
detail: the step named, the action, the reason, the step current then). It is never raised:
no participant key can stop the console. ValueError and ProtocolError stay for front ends'
programming errors (a rating outside 0..1, starting a trial while a rating is due).

The slider's history: a front end passes every change of the slider as (clock time, value, key)
with the confirmed value; the journal keeps it as [seconds since the prompt appeared, value, key]
and it becomes the `slider` table (one row per change) and the first-move time beside the value.
Times are on the protocol's clock and include any pause on the prompt (the events table has it).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

IGNORED_INPUT = "ignored_input"
#: Times within this of a limit count as reaching it (float sums of control steps).
TIME_EPS = 1e-9


def slider_changes(changes: Sequence[Sequence[Any]] | None, prompt_clock: float) -> list[list[Any]]:
    """The journal's form of a slider history: [[t_s since the prompt, value, key], ...]."""
    out: list[list[Any]] = []
    for entry in changes or ():
        at, value, key = entry
        at, value = float(at), float(value)
        if not (math.isfinite(at) and math.isfinite(value)):
            raise ValueError(f"slider change {entry!r}: times and values must be finite")
        out.append([round(max(0.0, at - prompt_clock), 6), value, str(key)])
    return out


def check_finite(value: Any, name: str) -> float:
    """A front end's number as a float (ValueError unless finite: its bug, not a key)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name}: must be finite, got {value!r}")
    return v


def check_unit(value: Any, name: str) -> float:
    v = check_finite(value, name)
    if not 0.0 <= v <= 1.0:
        raise ValueError(f"{name}: must be in [0, 1], got {v}")
    return v


def check_nonnegative(value: Any, name: str) -> float:
    v = check_finite(value, name)
    if v < 0:
        raise ValueError(f"{name}: must be >= 0, got {v}")
    return v

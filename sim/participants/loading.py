"""`load_participant`: a simulated participant by built-in name or by import path."""

from __future__ import annotations

import importlib
import inspect

from sim.participants.base import SimulatedParticipant
from sim.participants.builtin import BUILTIN
from sim.participants.changing import CHANGING
from sim.participants.unseen import UNSEEN

#: Every participant loadable by name: the three built-ins, the harder ones of `changing` and the
#: held-out ones of `unseen`.
NAMED = {**BUILTIN, **CHANGING, **UNSEEN}


def load_participant(spec: str, seed: int) -> SimulatedParticipant:
    """A participant from `spec`, seeded: a built-in name (``"approacher"``, ``"chaser"``,
    ``"socialite"``, one of `changing`'s ``"keeper"``, ``"turncoat"``, ``"fickle"``, or one of
    `unseen`'s ``"midrange"``, ``"watcher"``, ``"anchorer"``; case and surrounding spaces
    ignored) or ``"package.module:Class"`` naming a concrete `SimulatedParticipant` subclass
    (``Class`` may be dotted, ``Outer.Inner``), which is constructed as ``Class(seed=seed)``.
    A bad spec raises ValueError with one clear line."""
    if not isinstance(spec, str) or not spec.strip():
        raise ValueError(f"participant spec must be a name or 'package.module:Class', got {spec!r}")
    spec = spec.strip()
    if ":" not in spec:
        cls = NAMED.get(spec.lower())
        if cls is None:
            known = ", ".join(sorted(NAMED))
            raise ValueError(
                f"unknown participant {spec!r}: use one of {known} or 'package.module:Class'"
            )
        return cls(seed=seed)
    module_name, _, attr = spec.partition(":")
    if not module_name or not attr:
        raise ValueError(f"participant spec {spec!r} must look like 'package.module:Class'")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise ValueError(f"participant module {module_name!r} cannot be imported: {exc}") from exc
    obj: object = module
    for part in attr.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            raise ValueError(f"participant module {module_name!r} has no {attr!r}") from None
    if not (inspect.isclass(obj) and issubclass(obj, SimulatedParticipant)):
        raise ValueError(f"{spec!r} is not a SimulatedParticipant subclass")
    if inspect.isabstract(obj):
        missing = ", ".join(sorted(obj.__abstractmethods__))
        raise ValueError(f"{spec!r} is abstract: it does not implement {missing}")
    return obj(seed=seed)

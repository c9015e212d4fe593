"""The partner kinds by name, and `fit_partner`: a partner model of a kind fitted to traces."""

from __future__ import annotations

from collections.abc import Sequence

from sim.partners.base import PartnerModel
from sim.partners.builtin import BuiltinPartner
from sim.partners.reactive import ReactivePartner
from sim.partners.replay import ReplayPartner
from sim.partners.trace import PartnerTrace

_MODELS = {cls.kind: cls for cls in (BuiltinPartner, ReplayPartner, ReactivePartner)}
PARTNER_KINDS: tuple[str, ...] = tuple(_MODELS)


def fit_partner(kind: str, traces: Sequence[PartnerTrace]) -> PartnerModel:
    """The partner model of `kind` (one of `PARTNER_KINDS`) fitted to the participant's traces
    (none: each kind's documented fallback). Deterministic: no random draw while fitting."""
    if kind not in _MODELS:
        raise ValueError(f"unknown partner kind {kind!r}; one of: {', '.join(PARTNER_KINDS)}")
    traces = tuple(traces)
    for k, trace in enumerate(traces):
        if not isinstance(trace, PartnerTrace):
            raise ValueError(f"partner trace {k} is a {type(trace).__name__}, not a PartnerTrace")
    return _MODELS[kind].fit(traces)

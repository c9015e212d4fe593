"""Partner models: what drives the participant's robot when the console runs a gene headless in
the background, to read its behaviour features.

A partner model learns only from what the participant's session shows of them, their commands
and poses in the trials they played (`PartnerTrace`, from the telemetry), never from a simulated
participant's object, score or code; and it drives from what a person would see
(`sim.types.ParticipantView`).

- `PartnerModel` (`base`): `reset(seed)`, `command(view)`, `describe()`, `kind`.
- `PartnerTrace` (`trace`): one trial's telemetry as arrays; `from_columns`, `from_snapshots`.
- Kinds (`PARTNER_KINDS`): `"builtin"` (`builtin`: the default driving style, traces unused),
  `"replay"` (`replay`: a recorded trial's commands, open-loop), `"reactive"` (`reactive`: the
  driving policy with a style fitted to the traces).
- `fit_partner(kind, traces)` (`kinds`).
"""

from sim.partners.base import PartnerModel
from sim.partners.builtin import BuiltinPartner
from sim.partners.kinds import PARTNER_KINDS, fit_partner
from sim.partners.reactive import FIT_BOUNDS, ReactivePartner, fit_style
from sim.partners.replay import ReplayPartner
from sim.partners.trace import TRACE_COLUMNS, PartnerTrace

__all__ = [
    "FIT_BOUNDS",
    "PARTNER_KINDS",
    "TRACE_COLUMNS",
    "BuiltinPartner",
    "PartnerModel",
    "PartnerTrace",
    "ReactivePartner",
    "ReplayPartner",
    "fit_partner",
    "fit_style",
]

"""The "builtin" partner: the default driving style, whoever the participant is.

It ignores the participant's traces: every participant's genes meet the same partner, a
`DrivingPolicy(DrivingStyle())` (keeps 1.5 m, circles slowly, presses the sound button now and
then, charges a flat robot) driving from its own seeded stream.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar

from sim.participants.driving import DrivingStyle
from sim.partners.base import PolicyPartner
from sim.partners.trace import PartnerTrace


class BuiltinPartner(PolicyPartner):
    """The default driving style; traces are not used."""

    kind: ClassVar[str] = "builtin"

    def __init__(self) -> None:
        super().__init__(DrivingStyle())

    @classmethod
    def fit(cls, traces: Sequence[PartnerTrace]) -> BuiltinPartner:
        """The builtin partner (the traces are not read)."""
        return cls()

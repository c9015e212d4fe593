"""The rules of background behaviour runs (HMHE in behaviour space): which runs are due, and
taking their features in.

The features of a generation's pool are journalled once, as `behaviour_observed`; the fold gives
them to the strategy (`SessionState`), so a reopened session estimates and selects with exactly
the features the uninterrupted one had. Runs that had not finished when the process stopped are
simply run again: they are seeded and read only durable data (the pool, published telemetry),
so they give the same features.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from console.protocol.steps import ProtocolError
from console.protocol.trial_rules import TrialRules


class BehaviourRules(TrialRules):
    """The background runs' part of `ExperimentProtocol` (the request is `ProtocolCore`'s:
    `behaviour_request`)."""

    def submit_behaviour(
        self,
        step_id: str,
        features: Sequence[Sequence[float]],
        names: Sequence[str],
        partner: Mapping[str, Any],
        cpu_s: float | None = None,
    ) -> bool:
        """Take the features of the request `step_id` (one row per pool gene, columns `names`);
        journalled, then the generation goes on (its selection, or its end if it is rated).

        Returns False, changing nothing, for a request that is no longer due (a run finished
        after a resume had already taken the same generation's features in). `partner`: the
        partner model's description (its fitted parameters), journalled with the features.
        """
        due = self.behaviour_request()
        if due is None or due.step_id != step_id:
            return False
        self._require_running("submit_behaviour")
        values = np.asarray(features, dtype=float)
        if values.shape != (len(due.genes), len(names)) or not np.isfinite(values).all():
            raise ProtocolError(
                f"submit_behaviour: features of shape {values.shape} for a pool "
                f"of {len(due.genes)} and {len(names)} names, or not finite"
            )
        self._journal(
            "behaviour_observed",
            generation=due.generation,
            names=[str(n) for n in names],
            features=values.tolist(),
            partner=dict(partner),
            seconds=due.seconds,
            runs=len(due.seeds[0]),
            traces=len(due.traces),
            cpu_s=None if cpu_s is None or not math.isfinite(cpu_s) else float(cpu_s),
        )
        if self._state.generation_rated:
            self._end_generation()
        return True

"""One `BehaviourRequest` run to its features, in whatever process calls it."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pyarrow.parquet as pq

from console.protocol.steps import BehaviourRequest
from sim.features import FEATURE_NAMES

#: The features HMHE estimates and selects with. Left out: `duration_s` (the run's length, the
#: same for every gene) and `sound_events` (the partner's presses, not the robot's doing).
BEHAVIOUR_FEATURES: tuple[str, ...] = tuple(
    n for n in FEATURE_NAMES if n not in ("duration_s", "sound_events")
)


@dataclass(frozen=True)
class BehaviourResult:
    """What the runs of one request saw."""

    step_id: str
    generation: int
    names: tuple[str, ...]
    features: list[list[float]]  # (N, F), one row per pool gene
    partner: dict[str, Any]  # the partner model's description (fitted parameters)
    cpu_s: float  # CPU seconds the runs took


def read_traces(paths: Sequence[str]) -> list[Any]:
    """The partner model's view of the session's played trials (`sim.partners.PartnerTrace`)."""
    from sim.partners import TRACE_COLUMNS, PartnerTrace

    traces = []
    for path in paths:
        # Only what a partner may read: the participant's commands and both robots' poses.
        table = pq.read_table(path, columns=list(TRACE_COLUMNS))
        columns = {n: table.column(n).to_numpy(zero_copy_only=False) for n in TRACE_COLUMNS}
        traces.append(PartnerTrace.from_columns(columns))
    return traces


def run_request(
    request: BehaviourRequest, make_world: Callable[[Any, int], Any] | None = None
) -> BehaviourResult:
    """Fit the partner, run every gene `len(seeds[i])` times, average the features."""
    import sim
    from sim.behaviour_run import run_behaviour
    from sim.partners import fit_partner

    started = time.process_time()
    partner = fit_partner(request.partner, read_traces(request.traces))
    build = make_world or (lambda config, seed: sim.World(config, seed))
    world = build(request.world_config, request.generation)
    try:
        rows = []
        for genome, seeds in zip(request.genes, request.seeds, strict=True):
            runs = []
            for seed in seeds:
                features = run_behaviour(world, genome, partner, request.seconds, seed)
                runs.append([features[n] for n in BEHAVIOUR_FEATURES])
            rows.append(np.mean(np.asarray(runs, dtype=float), axis=0).tolist())
    finally:
        world.close()
    return BehaviourResult(
        step_id=request.step_id,
        generation=request.generation,
        names=BEHAVIOUR_FEATURES,
        features=rows,
        partner=dict(partner.describe()),
        cpu_s=time.process_time() - started,
    )

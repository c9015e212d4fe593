"""One background behaviour run: a gene in the world with a partner model, its features read.

The console runs every gene of the pool this way, headless, to know each one's behaviour
without the participant (`sim.partners`). The caller owns the `World` (one pybullet client,
reused run after run); a run resets it, so nothing carries over from the run before.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from sim.features import behaviour_features
from sim.partners.base import PartnerModel

if TYPE_CHECKING:
    from sim.world import World


def run_behaviour(
    world: World, genome: np.ndarray, partner: PartnerModel, seconds: float, trial_seed: int
) -> dict[str, float]:
    """The behaviour features (`sim.features.behaviour_features`) of `genome` met by `partner`
    for `seconds` of simulated time: the world reset with `trial_seed`, the partner too, then
    stepped with the partner's command on each tick's `participant_view()` until t >= seconds.
    The features cover the stepped ticks (not the reset state), as a session's trials do.
    Deterministic: the same world config and seed, genome, partner, seconds and trial seed give
    bit-identical features."""
    if not (math.isfinite(seconds) and seconds > 0):
        raise ValueError(f"a behaviour run needs seconds > 0, got {seconds!r}")
    snap = world.reset(genome, trial_seed=trial_seed)
    partner.reset(trial_seed)
    snapshots = []
    while snap.t < seconds:
        snap = world.step(partner.command(snap.participant_view()))
        snapshots.append(snap)
    return behaviour_features(snapshots)

"""CPU cost of one background behaviour run (`sim.behaviour_run.run_behaviour`) per gene.

For each partner kind and trial length, `--genes` genes drawn as the evolution's first pool is
(uniform in the configured initial range) are each run once in one reused World, and the CPU
seconds of this process (pybullet DIRECT runs in it; steadier than wall time on a shared machine)
of each run are taken with `time.process_time`. The replay and reactive partners are fitted to
two 60 s trials driven by the builtin partner (not timed). Printed: mean, min and max CPU ms per
gene, and CPU ms per simulated second.

    .venv/bin/python bench/bench_behaviour_run.py                  # 10 genes, 20 s and 30 s
    .venv/bin/python bench/bench_behaviour_run.py --genes 5 --seconds 20
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from hmhe.config import EvolutionConfig
from sim import GENOME_LENGTH, World, WorldConfig
from sim.behaviour_run import run_behaviour
from sim.partners import PARTNER_KINDS, PartnerTrace, fit_partner


def recorded_traces(world: World, genes: np.ndarray) -> list[PartnerTrace]:
    """Two 60 s trials of the builtin partner, as a session's telemetry would hold them."""
    partner = fit_partner("builtin", [])
    traces = []
    for k, genome in enumerate(genes[:2]):
        snap = world.reset(genome, trial_seed=1000 + k)
        partner.reset(1000 + k)
        snaps = []
        while snap.t < 60.0:
            snap = world.step(partner.command(snap.participant_view()))
            snaps.append(snap)
        traces.append(PartnerTrace.from_snapshots(snaps))
    return traces


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--genes", type=int, default=10)
    parser.add_argument("--seconds", type=float, nargs="+", default=[20.0, 30.0])
    args = parser.parse_args()
    config = EvolutionConfig()
    genes = np.random.default_rng(0).uniform(
        config.init_low, config.init_high, size=(args.genes, GENOME_LENGTH)
    )
    with World(WorldConfig(), seed=0) as world:
        traces = recorded_traces(world, genes)
        heads = ("trial s", "mean ms", "min ms", "max ms", "ms/sim s")
        print(f"{'partner':<9} " + " ".join(f"{h:>8}" for h in heads))
        for seconds in args.seconds:
            for kind in PARTNER_KINDS:
                partner = fit_partner(kind, traces)
                costs = []
                for k, genome in enumerate(genes):
                    start = time.process_time()
                    run_behaviour(world, genome, partner, seconds, trial_seed=k)
                    costs.append(1000 * (time.process_time() - start))
                mean = statistics.mean(costs)
                row = (f"{seconds:8.0f}", f"{mean:8.1f}", f"{min(costs):8.1f}",
                       f"{max(costs):8.1f}", f"{mean / seconds:8.2f}")  # fmt: skip
                print(f"{kind:<9} " + " ".join(row))


if __name__ == "__main__":
    main()

"""Estimating unrated genes from their background behaviour: which estimator, measured.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python examples/findings/behaviour_estimators.py \
        [--cache /tmp/hmhe-behaviour.npz]

Builds the dataset once (cached at --cache; about 15 min on one core), then prints the tables
as markdown (about 20 s). hmhe/behaviour.py's docstring quotes them.

Dataset: 5 random pools (genes uniform in [-1, 1]^28) and 4 evolved-like pools (3-5 random
parents; each gene a copy of one parent, half of them crossed with a second parent between two
cut points, then 10 % of loci mutated by N(0, 0.1)), 35 genes each, 315 genes. Every gene is
run headless for 20 simulated seconds against the partner `DrivingPolicy(DrivingStyle())` with
a stream of its own (two trials; the first gives the background features, `duration_s`
dropped), and twice for 40 s driven by each tuning participant (`approacher`, `chaser`,
`keeper`) as they drive; the mean of their `score` of those two trials is the gene's true
liking. Only these three tuning participants are used; the others are held out.

Evaluation: per pool, participant and split (20), 7 genes of the 35 are rated (a random pick),
rating = true liking + N(0, 0.1) clipped to [0, 1]; the other 28 are estimated from the rated
genes' background features (`hmhe.behaviour.estimate_in_behaviour`, with and without relevance
learning) or from their genomes (`hmhe.estimate_fitness`: "paper", the paper's eq. 1-2, and
"gp", kriging in genome space); Spearman rho and MAE against the true liking, means over
splits. The archive settings add two older generations of 7 ratings from the next pools of the
same kind, under stable or drifting criteria (the taste's cue weights take a random walk of
1.5 logit per generation; the truth is today's taste), weighted by `drift_weights`. The
"ceiling" line: how well the score of the background trial itself ranks the true liking.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

PARTICIPANTS = ("approacher", "chaser", "keeper")  # tuning participants only
POOL = 35
RATED = 7
BACKGROUND_S = 20.0
OWN_S = 40.0
N_RANDOM_POOLS = 5
N_EVOLVED_POOLS = 4
SEED = 20240607
BACKGROUND_TRIALS = 2
OWN_TRIALS = 2

Drive = Callable[[Any], Any]  # snapshot -> command


def evolved_pool(rng: np.random.Generator, size: int = POOL) -> np.ndarray:
    """Genes alike: copies and two-point crosses of 3-5 parents, 10 % of loci mutated by 0.1."""
    parents = rng.uniform(-1.0, 1.0, (int(rng.integers(3, 6)), 28))
    a = parents[rng.integers(len(parents), size=size)]
    b = parents[rng.integers(len(parents), size=size)]
    cuts = np.sort(rng.integers(0, 29, (size, 2)), axis=1)
    loci = np.arange(28)
    from_b = (loci >= cuts[:, :1]) & (loci < cuts[:, 1:]) & (rng.random((size, 1)) < 0.5)
    genes = np.where(from_b, b, a)
    genes += (rng.random(genes.shape) < 0.1) * rng.normal(0.0, 0.1, genes.shape)
    return np.clip(genes, -1.0, 1.0)


def trial_features(
    genes: np.ndarray, driver: Callable[[int], Drive], seconds: float, seeds: np.ndarray
) -> np.ndarray:
    """Features (N, 14) of each gene i run for `seconds` against driver(i), a fresh driver made
    just before the trial (snapshot -> command), with world trial seed seeds[i]."""
    from sim import World, WorldConfig
    from sim.features import behaviour_features

    rows = []
    with World(WorldConfig(), seed=SEED) as world:
        steps = int(round(seconds / world.control_dt))
        for i, genome in enumerate(genes):
            drive = driver(i)
            snap = world.reset(genome, trial_seed=int(seeds[i]))
            snaps = []
            for _ in range(steps):
                snap = world.step(drive(snap))
                snaps.append(snap)
            rows.append(list(behaviour_features(snaps).values()))
    return np.array(rows)


def partner(stream: np.random.Generator) -> Drive:
    """The background partner: the default driving style with its own stream."""
    from sim.participants import DrivingPolicy, DrivingStyle

    policy = DrivingPolicy(DrivingStyle())
    policy.reset(stream)
    return lambda snap: policy.command(snap, stream)


def own_driver(person: Any, trial: int) -> Callable[[int], Drive]:
    """The participant driving their trial `trial` of gene i (their own driving stream)."""

    def drive(i: int) -> Drive:
        person.begin_trial(trial, i)
        return person.command

    return drive


def build_dataset(path: Path) -> None:
    """Run every gene (see the module doc) and cache genes, pools and features at `path`."""
    from sim.features import FEATURE_NAMES
    from sim.participants import load_participant

    rng = np.random.default_rng(SEED)
    pools = [rng.uniform(-1.0, 1.0, (POOL, 28)) for _ in range(N_RANDOM_POOLS)]
    pools += [evolved_pool(rng) for _ in range(N_EVOLVED_POOLS)]
    genes = np.concatenate(pools)
    n = len(genes)
    started = time.perf_counter()
    background = np.array(
        [
            trial_features(
                genes,
                lambda i, r=r: partner(np.random.default_rng([SEED, i, r])),
                BACKGROUND_S,
                1000 * r + np.arange(n),
            )
            for r in range(BACKGROUND_TRIALS)
        ]
    )
    print(f"  background trials: {time.perf_counter() - started:.0f} s", flush=True)
    own = np.zeros((OWN_TRIALS, len(PARTICIPANTS), n, len(FEATURE_NAMES)))
    for j, name in enumerate(PARTICIPANTS):
        person = load_participant(name, SEED + j)
        for r in range(OWN_TRIALS):
            seeds = 5000 + 1000 * j + 10000 * r + np.arange(n)
            own[r, j] = trial_features(genes, own_driver(person, r), OWN_S, seeds)
        print(f"  {name}'s own trials: {time.perf_counter() - started:.0f} s", flush=True)
    kind = np.repeat([0] * N_RANDOM_POOLS + [1] * N_EVOLVED_POOLS, POOL)
    np.savez(
        path, genes=genes, kind=kind, background=background, own=own, names=np.array(FEATURE_NAMES)
    )


def load_dataset(path: Path) -> dict[str, np.ndarray]:
    if path.exists():
        with np.load(path) as f:
            return {k: f[k] for k in f.files}
    print(f"building the dataset at {path} ...")
    build_dataset(path)
    return load_dataset(path)


def tastes() -> list[tuple[np.ndarray, float]]:
    """(w0, bias) of each tuning participant's rating model, in `PARTICIPANTS` order."""
    from sim.participants import load_participant

    models = [load_participant(name, 0).criteria for name in PARTICIPANTS]
    return [(m.base_weights, m.bias) for m in models]


def cues(features: np.ndarray) -> np.ndarray:
    """The rating cues (N, 8) of feature rows (N, 14)."""
    from sim.features import FEATURE_NAMES
    from sim.participants.rating import cue_vector

    return np.array([cue_vector(dict(zip(FEATURE_NAMES, row, strict=True))) for row in features])


def liking(cue: np.ndarray, taste: np.ndarray, bias: float) -> np.ndarray:
    """The participants' `score`: logistic(bias + taste . cue)."""
    out: np.ndarray = 0.5 * (1.0 + np.tanh(0.5 * (cue @ taste + bias)))
    return out


def spearman(a: np.ndarray, b: np.ndarray) -> float:
    """Spearman rho with ties shared; 0 when either side is constant."""
    from scipy.stats import spearmanr

    if np.ptp(a) == 0 or np.ptp(b) == 0:
        return 0.0
    return float(spearmanr(a, b).statistic)


Estimator = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def estimators(genes: np.ndarray, methods: tuple[str, ...]) -> dict[str, Estimator]:
    """name -> f(X, unrated, rated, ratings, weights): estimates of the unrated rows."""
    from hmhe import estimate_fitness
    from hmhe.behaviour import estimate_in_behaviour

    def behaviour(method: str, relevance: bool) -> Estimator:
        return lambda x, q, r, y, w: estimate_in_behaviour(
            x[q], x[r], y, w, method, relevance=relevance
        )[0]

    def genome(method: str) -> Estimator:
        return lambda x, q, r, y, w: estimate_fitness(genes[q], genes[r], y, method)

    table: dict[str, Estimator] = {}
    for name in methods:
        if name.endswith(" (genome)"):
            table[name] = genome(name.split()[0])
        else:
            table[name] = behaviour(name.split()[0], not name.endswith("no-relevance"))
    return table


def evaluate(
    d: dict[str, np.ndarray],
    methods: dict[str, Estimator],
    *,
    generations: int = 1,
    half_life: float | None = None,
    drift: float = 0.0,
    truth_of: str = "own",
    splits: int = 20,
) -> dict[tuple[str, int, int], list[tuple[float, float]]]:
    """(method, pool kind, participant) -> [(Spearman rho, MAE)] over pools and splits.

    Generation 0 is the pool whose 28 unrated genes are estimated; generations 1, 2, ... (ages)
    are the next pools of the same kind, each with 7 ratings. Under `drift` the taste of age a
    is w0 + z_a, z_0 = 0, z_a = z_{a-1} + N(0, drift^2) per cue (logit); the truth is age 0's.
    """
    from hmhe.behaviour import drift_weights

    kind = d["kind"][::POOL]
    out: dict[tuple[str, int, int], list[tuple[float, float]]] = {}
    for p in range(len(kind)):
        same = list(np.flatnonzero(kind == kind[p]))
        chain = [same[(same.index(p) + a) % len(same)] for a in range(generations)]
        for j, (w0, bias) in enumerate(tastes()):
            truth = d["truth_bg" if truth_of == "background" else "truth"][j]
            for s in range(splits):
                rng = np.random.default_rng([SEED, p, j, s, generations])
                z = np.cumsum(drift * rng.normal(size=(generations, len(w0))), axis=0)
                z -= z[0]
                rated, ratings, ages = [], [], []
                for age, pool in enumerate(chain):
                    picked = np.sort(
                        rng.choice(np.arange(pool * POOL, (pool + 1) * POOL), RATED, replace=False)
                    )
                    if drift:
                        liked = liking(d["own_cues"][:, j, picked], w0 + z[age], bias).mean(axis=0)
                    else:
                        liked = truth[picked]
                    ratings.append(np.clip(liked + rng.normal(0.0, 0.1, RATED), 0.0, 1.0))
                    rated.append(picked)
                    ages.append(np.full(RATED, age))
                r, y, a = (np.concatenate(v) for v in (rated, ratings, ages))
                q = np.setdiff1d(np.arange(p * POOL, (p + 1) * POOL), r[:RATED])
                w = drift_weights(a, half_life)
                for name, f in methods.items():
                    est = f(d["x"], q, r, y, w)
                    out.setdefault((name, int(kind[p]), j), []).append(
                        (spearman(est, truth[q]), float(np.abs(est - truth[q]).mean()))
                    )
    return out


def print_table(title: str, results: dict[tuple[str, int, int], list[tuple[float, float]]]) -> None:
    """A markdown table: rho per participant and pool kind, their means, and the MAE."""
    heads = [f"{k} {p}" for k in ("random", "evolved") for p in PARTICIPANTS]
    print(f"\n### {title}\n")
    print("| method | " + " | ".join(heads) + " | rho random | rho evolved | MAE |")
    print("|---" * (len(heads) + 4) + "|")
    for name in dict.fromkeys(key[0] for key in results):
        cells = [np.array(results[(name, k, j)]) for k in (0, 1) for j in range(len(PARTICIPANTS))]
        rho = [c[:, 0].mean() for c in cells]
        mae = np.mean([c[:, 1].mean() for c in cells])
        means = [np.mean(rho[:3]), np.mean(rho[3:])]
        print(f"| {name} | " + " | ".join(f"{v:+.2f}" for v in rho + means) + f" | {mae:.3f} |")


def prepare(data: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Background features without duration_s, true likings, the own trials' cues."""
    names = list(data["names"])
    keep = [i for i, n in enumerate(names) if n != "duration_s"]
    own_cues = np.array([[cues(trial) for trial in own] for own in data["own"]])  # (R, P, N, 8)
    t = tastes()
    truth = np.array([liking(own_cues[:, j], *t[j]).mean(axis=0) for j in range(len(t))])
    background = cues(data["background"][0])
    truth_bg = np.array([liking(background, *taste) for taste in t])
    return {
        "x": data["background"][0][:, keep],
        "genes": data["genes"],
        "kind": data["kind"],
        "truth": truth,
        "truth_bg": truth_bg,
        "own_cues": own_cues,
    }


ALL = (
    "ridge",
    "ridge no-relevance",
    "kernel",
    "kernel no-relevance",
    "gp",
    "gp no-relevance",
    "knn",
    "knn no-relevance",
    "paper (genome)",
    "gp (genome)",
)
ARCHIVE = ("ridge", "ridge no-relevance", "kernel", "gp", "knn", "paper (genome)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cache", type=Path, default=Path("/tmp/hmhe-behaviour.npz"))
    args = parser.parse_args()
    d = prepare(load_dataset(args.cache))
    ceiling = [
        spearman(d["truth"][j][d["kind"] == k], d["truth_bg"][j][d["kind"] == k])
        for k in (0, 1)
        for j in range(len(PARTICIPANTS))
    ]
    print("ceiling: rho(true liking, score of the background trial), random then evolved:")
    print("  " + " ".join(f"{v:+.2f}" for v in ceiling))
    every = estimators(d["genes"], ALL)
    print_table("7 ratings of this generation", evaluate(d, every))
    print_table(
        "7 ratings, truth = the score of the background trial itself",
        evaluate(d, every, truth_of="background"),
    )
    some = estimators(d["genes"], ARCHIVE)
    print_table(
        "archive: 3 x 7 ratings, stable criteria, unweighted", evaluate(d, some, generations=3)
    )
    for half_life in (None, 2.0, 1.0, 0.5):
        print_table(
            f"archive: 3 x 7 ratings, drifting criteria (1.5 logit per cue per generation), "
            f"half-life {half_life}",
            evaluate(d, some, generations=3, drift=1.5, half_life=half_life),
        )


if __name__ == "__main__":
    main()

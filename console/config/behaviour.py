"""The [behaviour] section: background runs of the pool for HMHE in behaviour space."""

from __future__ import annotations

from dataclasses import dataclass

from console.config.values import integer, number, require, string

#: Partner models (`sim.partners`), the default first.
PARTNERS = ("reactive", "replay", "builtin")
#: Bounds of the background trial: long enough for a behaviour to show, short enough that a
#: pool of 35 runs well inside one generation of the participant's trials.
MAX_BEHAVIOUR_SECONDS = 120.0
MAX_RUNS = 5


@dataclass(frozen=True)
class BehaviourConfig:
    """How the console sees what each gene of the pool does, when `evolution.estimation_space`
    or `evolution.selection_space` is "behaviour" (otherwise nothing here runs).

    Every gene of the pool, rated or not, is run headless in a background process with its own
    physics world, against a *partner model* standing in for the participant, and the features
    of those runs (`sim.features`) are what HMHE estimates and selects with.

    partner: "reactive" (a driver whose distance keeping, approach, circling and sound presses
        are fitted to the participant's own recorded trials), "replay" (a recorded command
        stream of the participant played back), or "builtin" (a fixed driver, fitted to
        nothing). Before the participant has played a trial, every model drives as "builtin".
        Partner models read the session's telemetry only (commands and poses), never a
        simulated participant.
    trial_seconds: simulated seconds of one background run (1..120).
    runs: background runs per gene (1..5), each with its own world seed; features averaged.
    """

    partner: str = PARTNERS[0]
    trial_seconds: float = 20.0
    runs: int = 1

    def __post_init__(self) -> None:
        b = "behaviour."
        string(self.partner, b + "partner")
        require(self.partner in PARTNERS, b + "partner", f"must be one of {', '.join(PARTNERS)}")
        s = number(self.trial_seconds, b + "trial_seconds")
        require(1.0 <= s <= MAX_BEHAVIOUR_SECONDS, b + "trial_seconds", "must be in 1..120")
        r = integer(self.runs, b + "runs")
        require(1 <= r <= MAX_RUNS, b + "runs", f"must be in 1..{MAX_RUNS}")

"""What the protocol tells a front end to do next, and the names the data uses for its states.

A front end asks `ExperimentProtocol.next_step()` and gets one of these frozen steps; it never
builds one itself.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from console.errors import ConsoleError
from console.store.sessions import ABORTED, COMPLETE, INTERRUPTED, RUNNING, UNFINISHED

Clock = Callable[[], float]

# The statuses are the store's (declared once, in console.store.sessions).
STATUS_RUNNING = RUNNING
STATUS_INTERRUPTED = INTERRUPTED
STATUS_ABORTED = ABORTED
STATUS_COMPLETE = COMPLETE
RESUMABLE = UNFINISHED


ENDED_BY_PARTICIPANT = "participant"
ENDED_BY_TIME_LIMIT = "time_limit"

#: Journal record kinds that say something about this run of the software rather than about the
#: experiment (they differ between an uninterrupted session and one that was resumed).
LIFECYCLE_KINDS = frozenset(
    {
        "session_resumed",
        "session_interrupted",
        "session_aborted",
        "trial_restarted",
        "journal_repaired",
        "telemetry_set_aside",
    }
)


#: Why a trial's ready screen comes first: the session's first trial, the first after a resume,
#: after a pause outside a trial, after a questionnaire, and (protocol.ready_between_trials) any.
READY_REASONS = (
    "session_start",
    "resume",
    "pause",
    "questionnaire",
    "practice",
    "between_trials",
)


def trial_step_id(generation: int, trial: int) -> str:
    """The identity of a trial step: the participant's end_trial names it."""
    return f"g{generation}/t{trial}/trial"


def rating_step_id(generation: int, trial: int) -> str:
    return f"g{generation}/t{trial}/rating"


def item_step_id(generation: int, visit: int) -> str:
    """A questionnaire item as shown for the `visit`-th time in its administration (an item
    shown again after going back is a new step: an answer meant for the first showing is stale).
    """
    return f"g{generation}/q{visit}"


def comparison_step_id(generation: int, position: int) -> str:
    return f"g{generation}/c{position}"


class ProtocolError(RuntimeError):
    """A front end called the protocol out of order (a programming error, not bad input)."""


class RefusedAction(ConsoleError):
    """An experimenter's action the protocol cannot take now (said in one line)."""


@dataclass(frozen=True)
class TrialStep:
    """Run one trial: the participant plays with a robot driven by `genome`."""

    generation: int
    trial: int  # position in this generation's presentation order, from 0
    n_trials: int  # trials in this generation (the number rated)
    individual: int  # pool index of the gene
    genome: np.ndarray  # (28,) Motor-Agent weights, in sim.CONNECTIONS order
    world_config: Any  # sim.WorldConfig
    world_seed: int
    time_limit_s: float
    min_trial_s: float
    restarts: int = 0  # times this trial was begun before and interrupted unrated
    step_id: str = ""  # the step's identity: what end_trial/start_trial name (see below)
    # Why a ready screen must come before this trial starts (READY_REASONS), None for none.
    ready: str | None = None
    practice: bool = False  # the practice trial (console.protocol.practice): never rated


@dataclass(frozen=True)
class RatingStep:
    """Take the participant's rating (0..1) of the trial that just ended."""

    generation: int
    trial: int
    n_trials: int
    individual: int
    ended_by: str
    duration_s: float
    features: Mapping[str, float]  # behaviour features of the trial (what a simulated rater uses)
    step_id: str = ""


@dataclass(frozen=True)
class QuestionnaireStep:
    """Ask one questionnaire item; items come one at a time, in the administration's order."""

    generation: int  # the generation after which it is given
    instrument: Any  # questionnaires.Instrument
    item: Any  # the item to ask now (.id, .text, .min, .max)
    position: int  # 0-based position of `item` in `items`
    items: tuple[Any, ...]  # all items, in presentation order
    answers: Mapping[str, float]  # item id -> score already given
    step_id: str = ""
    given: float | None = None  # its answer before the participant went back to it

    @property
    def n_items(self) -> int:
        return len(self.items)


@dataclass(frozen=True)
class ComparisonStep:
    """One pairwise comparison of a weighted instrument's subscales (NASA-TLX: 15 pairs after
    its six ratings): the participant chooses the one that contributed more to the workload."""

    generation: int
    instrument: Any
    pair: tuple[str, str]  # subscale ids, in the order shown (left, right)
    labels: tuple[str, str]  # their names as shown
    position: int  # 0-based, of n_pairs
    n_pairs: int
    answers: Mapping[str, float]  # the administration's item answers (a simulated chooser)
    step_id: str = ""


@dataclass(frozen=True)
class BehaviourRequest:
    """Run every gene of this generation's pool headless against a partner model and give
    back its behaviour features (`submit_behaviour`): what HMHE in behaviour space estimates
    and selects with. A front end starts it in the background as soon as it is offered.

    seeds[i][r] is the world seed of gene i's r-th run; `traces` are the session's published
    telemetry files of the trials played before this generation (what the partner model may
    be fitted to: a person's commands and poses, nothing else).
    """

    generation: int
    genes: np.ndarray  # (N, 28) the pool, in pool order
    world_config: Any  # sim.WorldConfig
    seconds: float  # simulated seconds of one run
    partner: str  # the partner model's kind (console.config.behaviour.PARTNERS)
    seeds: tuple[tuple[int, ...], ...]
    traces: tuple[str, ...]
    step_id: str = ""


@dataclass(frozen=True)
class BehaviourWait:
    """Nothing for the participant to do until the pool's background runs are in: the
    generation's first trial needs them (selection in behaviour space) or its end does
    (estimation). A front end keeps showing its between-generations screen meanwhile; the runs
    themselves are `ExperimentProtocol.behaviour_request()`'s (not built here: a waiting screen
    asks for the next step every frame)."""

    generation: int
    ending: bool = False  # the generation is rated: its end (tell) waits, not its first trial


@dataclass(frozen=True)
class SessionDone:
    """Nothing left to do: the session is complete."""

    session_id: str
    generations: int


Step = TrialStep | RatingStep | QuestionnaireStep | ComparisonStep | BehaviourWait | SessionDone


def behaviour_step_id(generation: int) -> str:
    return f"g{generation}/behaviour"

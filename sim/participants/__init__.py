"""Simulated participants: scripted stand-ins that drive, rate and answer questionnaires, so a
researcher can dry-run the whole protocol headless and compare methods in batch.

THESE ARE DRY-RUN AND TEST TOOLS, NEVER MODELS OF REAL PEOPLE. Their tastes, boredom and fatigue
are simple hand-written rules chosen to exercise the experiment (a taste to adapt to, criteria
that drift, ratings that fall for repeated behaviour, workload that builds up); nothing they
produce is evidence about how humans rate robots or feel during a session.

- `SimulatedParticipant` (`base`): the interface and the order the protocol calls it in.
- `ModelledParticipant` (`modelled`): taste + drift + boredom + fatigue + driving policy, the
  machinery of the built-ins; subclass it and set `RATING` / `DRIVING` to make a new taste.
- Built-ins (`builtin`): `approacher`, `chaser`, `socialite`.
- Harder ones (`changing`): `keeper` (noisy, tiring), `turncoat` and `fickle` (criteria change
  part-way through the session).
- Held out (`unseen`): `midrange` (a taste that peaks at a middle distance), `watcher` (sits
  still and far, darts off in bursts; likes lively eyes, sound and touch), `anchorer` (ratings
  anchored to the previous one, compressed, moody), for a final evaluation on participants no
  method was tuned on.
- `load_participant(spec, seed)` (`loading`): by name, or ``"package.module:Class"``.
- The plug-in contract, including the optional ground truth `score(features)`, is written once,
  in `sim.participants.base`.
"""

from sim.participants.base import QuestionnaireItem, SimulatedParticipant
from sim.participants.builtin import BUILTIN, Approacher, Chaser, Socialite
from sim.participants.bursts import BurstPolicy, BurstStyle
from sim.participants.changing import CHANGING, Fickle, Keeper, Turncoat
from sim.participants.driving import DrivingPolicy, DrivingStyle
from sim.participants.fatigue import FatigueModel, construct_of
from sim.participants.loading import load_participant
from sim.participants.modelled import ModelledParticipant
from sim.participants.peaked import PeakedRatingModel
from sim.participants.rating import CUE_NAMES, RatingModel, cue_vector
from sim.participants.unseen import UNSEEN, Anchorer, Midrange, Watcher

__all__ = [
    "BUILTIN",
    "CHANGING",
    "CUE_NAMES",
    "UNSEEN",
    "Anchorer",
    "Approacher",
    "BurstPolicy",
    "BurstStyle",
    "Chaser",
    "DrivingPolicy",
    "DrivingStyle",
    "Fickle",
    "FatigueModel",
    "Keeper",
    "Midrange",
    "ModelledParticipant",
    "PeakedRatingModel",
    "QuestionnaireItem",
    "RatingModel",
    "SimulatedParticipant",
    "Socialite",
    "Turncoat",
    "Watcher",
    "construct_of",
    "cue_vector",
    "load_participant",
]

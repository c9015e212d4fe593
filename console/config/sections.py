"""The console's own sections of the config: [protocol] and [questionnaire]."""

from __future__ import annotations

from dataclasses import dataclass

from console.config.values import boolean, integer, number, require, string

#: The minimum trial time when the config leaves it unset (see ProtocolConfig.min_trial_seconds).
DEFAULT_MIN_TRIAL_S = 5.0


@dataclass(frozen=True)
class ProtocolConfig:
    """The rules of a session.

    generations: how many generations a session runs. Default 10, an inference, not a figure
        of the paper: it gives no generation count, only that a session took about 120 min and
        one evaluation about 100 s, so 120 min / 100 s / 7 ratings per generation ≈ 10.
    trial_seconds: the time limit of one trial, in simulated seconds; when it is reached the
        rating prompt comes whether or not the participant asked for it. Paused time never counts.
    min_trial_seconds: the participant may not end a trial before this (0: any time). "auto"
        (the default) is `DEFAULT_MIN_TRIAL_S` (5 s), or half of trial_seconds when shorter:
        long enough that an Enter meant for the screen before cannot end a trial just begun, and
        it never forbids ending a short dry-run trial early. `min_trial_s` gives the value in force.
    settle_seconds: every participant screen ignores keys until this long has passed since it
        appeared with no key arriving (a burst sent as one packet, a double press, a held key's
        auto-repeat all land inside it); the dropped keys are journalled as `ignored_input`.
    ready_between_trials: also show the ready screen (start with space) before every trial of a
        generation, not only before the first trial, after a resume, a pause or a questionnaire.
    practice_seconds: a practice trial of this length before the first generation, with a fixed
        robot that is not part of the evolution (0: none); recorded as practice, never rated.
    feedback: show the participant the mean and best of their ratings between generations. Off
        by default: it invites the participant to steer the ratings rather than report them.
    telemetry: stream every control tick of every trial to `telemetry/` (Snapshot.flat() rows).
    telemetry_row_group: ticks buffered in memory before they are written out (memory bound).
    transition_seconds: the screen between generations stays at least this long, in every
        condition alike (0..60): HMHE in behaviour space may wait there for its background
        runs, and a participant must not tell the conditions apart by waiting times. Set it
        above the longest wait `bench/bench_behaviour.py` measures for the config.
    """

    generations: int = 10
    trial_seconds: float = 120.0
    min_trial_seconds: float | str = "auto"
    settle_seconds: float = 0.3
    ready_between_trials: bool = False
    practice_seconds: float = 0.0
    feedback: bool = False
    telemetry: bool = True
    telemetry_row_group: int = 1024
    transition_seconds: float = 4.0

    def __post_init__(self) -> None:
        p = "protocol."
        require(
            integer(self.generations, p + "generations") >= 1, p + "generations", "must be >= 1"
        )
        require(
            number(self.trial_seconds, p + "trial_seconds") > 0,
            p + "trial_seconds",
            "must be > 0",
        )
        if isinstance(self.min_trial_seconds, str):
            require(
                self.min_trial_seconds == "auto",
                p + "min_trial_seconds",
                'must be a number of seconds or "auto"',
            )
        else:
            m = number(self.min_trial_seconds, p + "min_trial_seconds")
            require(
                0 <= m <= self.trial_seconds,
                p + "min_trial_seconds",
                "must be between 0 and protocol.trial_seconds",
            )
        s = number(self.settle_seconds, p + "settle_seconds")
        require(0 <= s <= 5, p + "settle_seconds", "must be between 0 and 5")
        boolean(self.ready_between_trials, p + "ready_between_trials")
        require(
            number(self.practice_seconds, p + "practice_seconds") >= 0,
            p + "practice_seconds",
            "must be >= 0 (0: no practice trial)",
        )
        boolean(self.feedback, p + "feedback")
        boolean(self.telemetry, p + "telemetry")
        require(
            integer(self.telemetry_row_group, p + "telemetry_row_group") >= 16,
            p + "telemetry_row_group",
            "must be >= 16",
        )
        t = number(self.transition_seconds, p + "transition_seconds")
        require(0 <= t <= 60, p + "transition_seconds", "must be between 0 and 60")

    @property
    def min_trial_s(self) -> float:
        """The minimum trial time in force (see `min_trial_seconds`)."""
        if not isinstance(self.min_trial_seconds, str):
            return float(self.min_trial_seconds)
        return min(DEFAULT_MIN_TRIAL_S, float(self.trial_seconds) / 2)


@dataclass(frozen=True)
class QuestionnaireConfig:
    """When and what the participant answers between generations.

    instrument: an instrument name known to `questionnaires.load` ("haga-workload", "nasa-tlx")
        or a path to a lab's own instrument file.
    every: given after every `every`-th generation (3: after generations 3, 6, 9 counted from 1);
        0 never.
    at_end: also give it after the last generation when the schedule does not already.
    shuffle_items: present the items in an order shuffled per administration (seeded, stored);
        refused by the instrument if it forbids it.
    """

    instrument: str = "haga-workload"
    every: int = 3
    at_end: bool = False
    shuffle_items: bool = False

    def __post_init__(self) -> None:
        q = "questionnaire."
        string(self.instrument, q + "instrument")
        require(integer(self.every, q + "every") >= 0, q + "every", "must be >= 0 (0: never)")
        boolean(self.at_end, q + "at_end")
        boolean(self.shuffle_items, q + "shuffle_items")

    def due_after(self, generation: int, n_generations: int) -> bool:
        """Whether the questionnaire follows generation `generation` (0-based)."""
        # Here, not at the top: questionnaires (numpy) costs about 0.2 s to import, and a
        # config is read by commands that never give one.
        import questionnaires

        completed = generation + 1
        if questionnaires.is_due(completed, self.every):
            return True
        return self.at_end and completed == n_generations

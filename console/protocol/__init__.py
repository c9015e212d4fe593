"""The experiment protocol: every rule of a session, as a state machine that front ends drive.

A front end (the Textual console, the headless runner of simulated participants, a test) goes
through these steps; the protocol never draws, reads keys or steps the world itself:

    proto = ExperimentProtocol.create(data_dir, participant_id, condition, config, seed=...)
    #   or ExperimentProtocol.reopen(session_dir) to continue an interrupted session
    while True:
        step = proto.next_step()
        if isinstance(step, TrialStep):          # run a robot with this genome
            proto.start_trial()
            world = sim.World(step.world_config, step.world_seed)
            snap = world.reset(step.genome)
            while proto.record_tick(snap):      # False once the time limit ended the trial
                ...                             # the participant drives; the front end may
                snap = world.step(command)      #   pause()/resume() at any time
                if participant_pressed_enter and proto.can_end_trial:
                    proto.end_trial(); break
        elif isinstance(step, RatingStep):       # show the rating prompt (0..1)
            proto.submit_rating(value, rt_s=...)
        elif isinstance(step, QuestionnaireStep):# show step.item (step.position of step.n_items)
            proto.submit_answer(step.item.id, score, rt_s=...)
        else:                                    # SessionDone
            break
    proto.close()

Rules the protocol holds (and that no front end may re-implement):
- trial order: the individuals `ask()` names, in its presentation order; a trial counts once it
  is rated. A trial interrupted before its rating (crash, signal, abort) is run again from the
  start on resume, with the same world seed, and its partial telemetry is discarded; the journal
  keeps a `trial_restarted` record of it.
- the time limit: `protocol.trial_seconds` of simulated trial time (`Snapshot.t`); the world does
  not step while paused, so paused time never counts. `record_tick` ends the trial with
  `ended_by = "time_limit"` when the limit is reached. A participant may end it earlier
  (`ended_by = "participant"`), but not before `protocol.min_trial_seconds`.
- the rating: a finite float in [0, 1], given while not paused; its response time is measured from
  the moment the trial ended (the prompt appeared) to the submission, pauses excluded, unless the
  front end passes its own `rt_s`. After the last rating of a generation the protocol calls
  `tell`, journals the strategy's state and writes the tables.
- the questionnaire: after generation g (0-based) when `questionnaire.due_after(g)` says so; items
  in the instrument's order or a seeded shuffle; answered one by one, every answer journalled and
  fsynced the moment it is given; all required.
- participant input: every action names its step (`step_id` of the step it answers); one for
  a step no longer current, too soon after its prompt (`protocol.settle_seconds`), or while
  paused is dropped and journalled as `ignored_input`, never raised (`console.protocol.input`).
  A trial may need a ready screen first (`TrialStep.ready`: the session's first trial, after a
  resume, a pause or a questionnaire); its wait is recorded and is not trial time. Simulated
  participants' response times are null (nothing was measured).
- the questionnaire may go back one item at a time (`questionnaire_back`) until it closes: the
  new answer counts, the replaced one stays in the journal and the events table.
- pause/resume at any point; each pause is journalled with its duration; paused time is reported
  per trial (`paused_s`) and excluded from response times.
- abort (the experimenter stops, with everything saved: status "aborted") and interrupt (a signal
  or a crash the front end caught: status "interrupted"); both may be resumed later. A session
  that completed refuses to resume.

Time: `clock` (monotonic seconds, for durations and response times) and `wall_clock` (epoch
seconds, for timestamps) are injected, so tests and the headless runner drive time themselves.

Generations and trials are numbered from 0 in the data, as in `hmhe.GenerationRecord`; a front end
shows them from 1.

Telemetry: every snapshot passed to `record_tick` becomes one row of the trial's telemetry file:
`Snapshot.flat()` (tick, t, both robots' pose, velocities, joint angles and battery, the program
robot's sensors and motor outputs, the participant's command, the tick's events), preceded by
session_id, participant_id, condition, generation, trial and individual. Rows are written in
row groups of `protocol.telemetry_row_group` ticks, so memory stays flat whatever the trial length.

Where each part lives, so each can be read alone:
- `console.protocol.state`: the session's state (`SessionState`) and the fold of one journal
  record into it, the only thing that changes it, live and on replay alike.
- `console.protocol.replay`: the fold of a whole journal that `reopen` starts from.
- `console.protocol.moment`: what only the running process holds (the trial being recorded, the
  prompts' clocks, telemetry files).
- `console.protocol.core`, `stale_input`, `questionnaire_rules`, `trial_rules`, `interruptions`:
  the rules, each layer on the one before; `console.protocol.experiment`: `ExperimentProtocol`
  and its lifecycle (create, reopen, close).
- `console.protocol.input`: the stale-input rule's record kind, the slider history's form and
  the checks of a front end's numbers (the table rows come from journalled records in
  `console.store.tables.SessionTables`).
- `console.protocol.trial`: one trial as it is recorded (ticks, world events, its record).
- `console.protocol.steps`: the steps a front end is given, statuses and record kinds.
"""

from console.protocol.experiment import ExperimentProtocol
from console.protocol.steps import (
    ENDED_BY_PARTICIPANT,
    ENDED_BY_TIME_LIMIT,
    LIFECYCLE_KINDS,
    RESUMABLE,
    STATUS_ABORTED,
    STATUS_COMPLETE,
    STATUS_INTERRUPTED,
    STATUS_RUNNING,
    BehaviourRequest,
    BehaviourWait,
    Clock,
    ComparisonStep,
    ProtocolError,
    QuestionnaireStep,
    RatingStep,
    RefusedAction,
    SessionDone,
    Step,
    TrialStep,
)

__all__ = [
    "ENDED_BY_PARTICIPANT",
    "ENDED_BY_TIME_LIMIT",
    "LIFECYCLE_KINDS",
    "RESUMABLE",
    "STATUS_ABORTED",
    "STATUS_COMPLETE",
    "STATUS_INTERRUPTED",
    "STATUS_RUNNING",
    "BehaviourRequest",
    "BehaviourWait",
    "Clock",
    "ExperimentProtocol",
    "ComparisonStep",
    "ProtocolError",
    "RefusedAction",
    "QuestionnaireStep",
    "RatingStep",
    "SessionDone",
    "Step",
    "TrialStep",
]

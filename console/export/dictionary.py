"""The data dictionary: one row per exported column (table, name, type, unit, description).

Descriptions come from three places, most specific first: a table's own entry (the same name can
mean different things in two tables), a shared entry, then name patterns for families of columns
(the 28 genome loci, telemetry fields from `sim.types.Snapshot.flat()`). A column nobody
described is still listed, with its type, and says so plainly, so the dictionary never omits a
column that is in the data.
"""

from __future__ import annotations

import re

import pandas as pd
import pyarrow as pa

# name -> (unit, description). Units are SI symbols ("s", "m", "m/s", "rad", "N"); "" for counts,
# fractions, ratings, timestamps and categories (their description gives the range or zone).
_SEED_TEXT = (
    "; a 63-bit integer. In CSV it is text, s and the digits (s734846590218407594): base R "
    "and readr read anything that looks like a number as a double (53 bits) and would change "
    "its last digits; drop the s and read the rest as a 64-bit integer or keep it as text"
)
SHARED: dict[str, tuple[str, str]] = {
    "row_id": ("", "unique identifier of this row within the exported dataset"),
    "session_id": ("", "session identifier (one participant, one condition)"),
    "participant_id": ("", "participant identifier as entered by the experimenter"),
    "condition": ("", "experimental condition: hmhe (rate 7 of a larger pool) or iec (plain IEC)"),
    "session_status": (
        "",
        "status of the session in session.json: complete, or why it is not (e.g. interrupted)",
    ),
    "generation": ("", "generation number, 0-based (the first generation is 0)"),
    "after_generation": (
        "",
        "generations finished when the questionnaire was given, as participants counted them "
        "(1-based: the questionnaire after the third generation is 3)",
    ),
    "trial": ("", "order of the trial within its generation, 0-based"),
    "individual": ("", "index of the individual in the generation's pool, 0-based"),
    "t": ("s", "simulated time since the start of the trial"),
    "tick": ("", "control ticks since the start of the trial"),
    "started_at": ("", "wall-clock time the trial started (UTC)"),
    "ended_at": ("", "wall-clock time the trial ended (UTC)"),
    "duration_s": ("s", "trial time, excluding paused time"),
    "ended_by": ("", "what ended the trial: participant or time_limit"),
    "rating": ("", "the participant's rating of the robot's behaviour, 0 to 1"),
    "rating_rt_s": ("s", "time from the rating prompt to the rating (empty: not measured)"),
    "rating_first_move_s": ("s", "time from the rating prompt to the slider's first move"),
    "first_move_s": ("s", "time from the item's appearance to the slider's first move"),
    "prompt": ("", "what the slider answered: rating (of a trial) or item (of a questionnaire)"),
    "change": ("", "order of the slider's change within its prompt, 0-based"),
    "t_s": ("s", "time from the prompt's appearance to this change of the slider"),
    "key": ("", "what moved the slider: a key, start (its random first place), click, axis"),
    "confirmed_at": ("", "wall-clock time the answer this change led to was given (UTC)"),
    "participant_score": (
        "",
        "a simulated participant's noise-free, drift-free liking of the trial, 0 to 1 (its "
        "score(); empty for people): ground truth for evaluation, never used by the protocol",
    ),
    "fitness": (
        "",
        "fitness used for breeding, 0 to 1: the rating, or the estimate when not rated",
    ),
    "fitness_source": ("", "manual (rated by the participant) or estimated (HMHE estimation)"),
    "representative": ("", "TRUE when the individual was chosen to be rated this generation"),
    "som_node": ("", "index of the SOM neuron that best matches the gene (-1 when no SOM)"),
    "elite": ("", "TRUE when the individual is kept unchanged into the next generation"),
    "parent_a": ("", "pool index in the previous generation of the first parent (-1: none)"),
    "parent_b": ("", "pool index of the second parent (-1: none, or an elite copy)"),
    "pool_size": ("", "individuals in the pool this generation"),
    "n_rated": ("", "individuals rated by the participant this generation"),
    "rated_gene_sd": ("", "mean over the 28 loci of the SD across the rated genes (paper Fig. 6)"),
    "pool_gene_sd": ("", "mean over the 28 loci of the SD across the whole pool"),
    "mean_fitness": ("", "mean fitness over the pool (0 to 1)"),
    "max_fitness": ("", "highest fitness in the pool (0 to 1)"),
    "mean_rating": ("", "mean of the participant's ratings this generation (0 to 1)"),
    "max_rating": ("", "highest of the participant's ratings this generation (0 to 1)"),
    "representative_spread": ("", "mean pairwise distance between the rated genes"),
    "representative_coverage": ("", "mean distance from each gene to its nearest rated gene"),
    "instrument": ("", "questionnaire instrument id"),
    "instrument_version": ("", "version of the instrument (and of its scoring key)"),
    "item": ("", "item id within the instrument"),
    "item_text": ("", "item wording as shown"),
    "category": ("", "category the item is scored in"),
    "score": ("", "the participant's answer to the item, on the item's scale (Haga: 0 to 100)"),
    "rt_s": ("s", "time taken to answer the item"),
    "rated_at": ("", "wall-clock time the rating was given (UTC)"),
    "wall_duration_s": ("s", "clock time of the trial, excluding paused time"),
    "paused_s": ("s", "time the trial was paused by the experimenter"),
    "ticks": ("", "control ticks the trial ran (count)"),
    "world_seed": ("", "seed of the simulated world for this trial" + _SEED_TEXT),
    "restarts": ("", "times the trial was interrupted unrated and run again (count)"),
    "presentation": ("", "trial number at which the individual was rated (-1: not rated)"),
    "position": ("", "order in which the item was presented, 0-based"),
    "answered_at": ("", "wall-clock time the item was answered (UTC)"),
    "at": (
        "",
        "wall-clock time of the event, UTC; for in-trial world events (contact, sound, charge) "
        "the trial's start plus their t_trial and the pauses of the trial before them",
    ),
    "t_trial": ("s", "simulated time into the trial at which the event happened"),
    "kind": (
        "",
        "kind of event (practice, trial_started, contact, sound, charge, trial_ended, rating, "
        "rating_retracted, pause, resume, answer_replaced, tlx_comparison, ignored_input, "
        "questionnaire_completed, generation_completed, session_completed, ...)",
    ),
    "value": (
        "",
        "the event's value; its unit depends on kind (value_unit): contact: peak contact force "
        "(N); charge: battery level gained (fraction of a full battery, 1); rating and "
        "rating_retracted: the rating given or retracted (0 to 1, 1); pause / resume: time "
        "paused (s); practice: the practice trial's length (s); answer_replaced: the answer "
        "replaced, on its item's scale; empty for other kinds (their detail says more: "
        "tlx_comparison the pair and the choice, ignored_input the action and why, "
        "questionnaire_completed the scores, with NASA-TLX's weighted_tlx and raw_tlx)",
    ),
    "value_unit": (
        "",
        "unit of value for this row's kind (N, s, 1 for a fraction, item scale for an answer)",
    ),
    "detail": (
        "",
        "further details of the event, JSON (in a CSV export: events_detail.json by row_id)",
    ),
    # behaviour features of a trial (sim.features; computed from its telemetry)
    "mean_distance": ("m", "mean distance between the two robots"),
    "min_distance": ("m", "minimum distance between the two robots"),
    "approach_trend": ("m/s", "slope of the robots' distance over time; negative: gap closes"),
    "robot_approach_speed": (
        "m/s",
        "program robot's mean velocity towards the participant (+ approaches, - evades)",
    ),
    "human_approach_speed": ("m/s", "participant's mean velocity towards the program robot"),
    "activity": ("m/s", "mean translational speed of the program robot"),
    "gaze_on_partner": ("", "fraction of ticks the robot's gaze is on the participant"),
    "gaze_activity": ("rad/s", "mean angular speed of the robot's gaze direction"),
    "sound_response": ("rad/s", "gaze speed after a sound minus before (0 when no sound)"),
    "sound_events": ("", "onsets of the participant's sound button (count)"),
    "contacts": ("", "contact onsets between the two robots (count)"),
    "contacts_per_minute": ("1/min", "contact onsets per minute of trial"),
    "time_stopped": ("", "fraction of ticks the program robot stood on a flat battery"),
    # sessions table
    "status": ("", "status of the session: complete, or why it is not (e.g. interrupted)"),
    "seed": ("", "random seed of the session" + _SEED_TEXT),
    "subject": ("", "simulated participant model, when the session was simulated"),
    "estimator": ("", "fitness estimator configured for the session"),
    "config_json": (
        "",
        "the session's full configuration, JSON (in a CSV export: sessions_config.json)",
    ),
    "versions_json": (
        "",
        "software and dependency versions that ran the session, JSON (in a CSV export: "
        "sessions_config.json)",
    ),
    "participant_state_json": (
        "",
        "the simulated participant's state saved with the session's last rating or answer, "
        "JSON (null for people); what analyze re-runs the final elites with (in a CSV export: "
        "sessions_config.json)",
    ),
    "sweep_json": (
        "",
        "the sweep cell the session was run in: sweep name, cell_id, the cell's config "
        "overrides, subject and replicate, JSON (null outside a sweep); what analyze groups "
        "true scores and methods by (in a CSV export: sessions_config.json)",
    ),
}

TABLE_SPECIFIC: dict[tuple[str, str], tuple[str, str]] = {
    ("sessions", "started_at"): ("", "wall-clock time the session started (UTC)"),
    ("sessions", "ended_at"): ("", "wall-clock time the session ended, UTC (empty if not)"),
    ("sessions", "pool_size"): ("", "configured pool size"),
    ("sessions", "reason"): ("", "why the session stopped before its end (empty if it did not)"),
    ("sessions", "generations_planned"): ("", "generations the session was configured to run"),
    ("sessions", "generations_done"): ("", "generations completed and stored"),
    ("sessions", "resumed"): ("", "times the session was resumed after an interruption"),
    ("sessions", "study_seed"): ("", "seed of the study the session belongs to" + _SEED_TEXT),
    ("individuals", "rating"): ("", "the participant's rating, 0 to 1 (empty when not rated)"),
    ("trials", "duration_s"): ("s", "simulated trial time, excluding paused time"),
    ("telemetry", "individual"): ("", "pool index of the individual the trial presented"),
    ("sessions", "n_rated"): ("", "configured number of individuals rated per generation"),
    ("slider", "value"): ("prompt scale", "the slider's value after this change"),
    ("behaviour", "estimate_sd"): (
        "",
        "the estimator's uncertainty (SD, rating units) of this gene's estimated fitness; empty "
        "for a rated gene",
    ),
    ("behaviour", "partner"): (
        "",
        "the partner model that drove in the background runs: reactive (fitted to the "
        "participant's trials), replay (their commands played back) or builtin (fixed)",
    ),
    ("behaviour", "partner_json"): ("", "the partner model's fitted parameters (JSON)"),
    ("behaviour", "runs"): ("", "background runs of this gene (its features are their mean)"),
    ("behaviour", "run_seconds"): ("s", "simulated length of one background run"),
    ("behaviour", "traces"): (
        "",
        "played trials (of earlier generations) the partner model was fitted to",
    ),
    ("slider", "trial"): ("", "the rated trial (ratings; empty for questionnaire items)"),
    ("slider", "item"): ("", "the questionnaire item (items; empty for ratings)"),
}

_ROBOT = {"human": "the participant's robot", "robot": "the program robot"}
_ROBOT_FIELDS = {
    "x": ("m", "x position, world frame"),
    "y": ("m", "y position, world frame"),
    "yaw": ("rad", "heading, world frame"),
    "vx": ("m/s", "x velocity, world frame"),
    "vy": ("m/s", "y velocity, world frame"),
    "yaw_rate": ("rad/s", "turn rate"),
    "neck": ("rad", "neck pan angle"),
    "eye_left": ("rad", "left eye pan angle"),
    "eye_right": ("rad", "right eye pan angle"),
    "battery": ("", "battery level, fraction of a full battery"),
}


def _pattern(name: str) -> tuple[str, str] | None:
    if m := re.fullmatch(r"w(\d\d)", name):
        return "", f"genome locus {int(m[1])}: Motor-Agent connection weight (sim.CONNECTIONS)"
    if m := re.fullmatch(r"(human|robot)_(.+)", name):
        unit, what = _ROBOT_FIELDS.get(m[2], ("", m[2].replace("_", " ")))
        return unit, f"{_ROBOT[m[1]]}: {what}"
    if m := re.fullmatch(r"sonar_(\w+)", name):
        return "m", f"program robot's {m[1]} sonar range"
    if m := re.fullmatch(r"bump_(\w+)", name):
        return "", f"program robot's {m[1]} bumper (1 pressed, 0 not)"
    if m := re.fullmatch(r"ear_(\w+)", name):
        return "", f"sound intensity at the program robot's {m[1]} microphone"
    if m := re.fullmatch(r"motor_(\w+)", name):
        return "", f"Motor-Agent output θ of the {m[1]} agent"
    if m := re.fullmatch(r"cmd_(\w+)", name):
        return "", f"participant's command: {m[1]}"
    if m := re.fullmatch(r"event_(\w+)", name):
        return "", f"event this tick: {m[1].replace('_', ' ')}"
    return None


def describe(table: str, name: str) -> tuple[str, str]:
    """(unit, description) of one column."""
    found = TABLE_SPECIFIC.get((table, name)) or SHARED.get(name) or _pattern(name)
    return found or ("", f"{name.replace('_', ' ')} (recorded by the session store)")


def logical_type(dtype: pa.DataType) -> str:
    """A type name a reader of any language understands."""
    if pa.types.is_boolean(dtype):
        return "boolean"
    if pa.types.is_integer(dtype):
        return "integer"
    if pa.types.is_floating(dtype):
        return "number"
    if pa.types.is_timestamp(dtype) or pa.types.is_date(dtype):
        return "datetime"
    return "string"


def data_dictionary(schemas: dict[str, pa.Schema]) -> pd.DataFrame:
    """One row per column of every table: table, name, type, unit, description."""
    rows = []
    for table, schema in schemas.items():
        for f in schema:
            unit, description = describe(table, f.name)
            rows.append(
                {
                    "table": table,
                    "name": f.name,
                    "type": logical_type(f.type),
                    "unit": unit,
                    "description": description,
                }
            )
    return pd.DataFrame(rows, columns=["table", "name", "type", "unit", "description"])

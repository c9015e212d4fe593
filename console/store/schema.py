"""The session's Parquet tables: their columns, types, and how rows are built.

Every table starts with session_id, participant_id, condition, generation; types are fixed here
(not inferred) so that every session's file has the same schema and all of them read as one
dataset (`SELECT * FROM 'DATA/sessions/*/trials.parquet'`). Generations and trials count from 0.

trials        one row per rated trial: trial (order in the generation), individual (pool index),
              started_at / ended_at / rated_at (timestamp[us, UTC]), duration_s (simulated
              trial time, pauses excluded), wall_duration_s (clock time, pauses excluded),
              paused_s, ticks, ended_by (participant | time_limit), rating, rating_rt_s (null
              when not measured: a simulated participant), rating_first_move_s, world_seed, restarts
              (times the trial was interrupted unrated and run again), then the behaviour
              features in sim.FEATURE_NAMES order.
individuals   one row per gene per generation: individual, w00..w27, fitness, fitness_source
              (manual | estimated), representative (rated this generation), presentation (its
              trial number, -1 when not rated), rating (null when not rated), som_node, elite,
              parent_a, parent_b.
generations   one row per generation: pool_size, n_rated, rated_gene_sd, pool_gene_sd,
              mean_fitness, max_fitness, mean_rating, max_rating, representative_spread,
              representative_coverage.
questionnaire one row per item answer (long format): after_generation (generations finished,
              1-based, as the participant counted them), instrument, instrument_version, position
              (order presented), item, item_text, category, score, rt_s (null when not
              measured), first_move_s, answered_at (timestamp[us, UTC]); only the answers that
              count (an answer replaced by going back is an events row `answer_replaced`).
events        the session's timeline, in journal order (a trial's rows when it is rated): at
              (timestamp[us, UTC]; for in-trial world events the trial's start plus their
              t_trial and the trial's pauses before them), trial,
              t_trial (simulated seconds into the trial), kind (trial_started, contact, sound,
              charge, trial_ended, rating, rating_retracted (value: the
              rating retracted), generation_completed, questionnaire_completed, pause,
              resume, session_completed, ignored_input, answer_replaced), value (contact force
              N, battery charged, rating, paused seconds, replaced answer), detail (JSON).
slider        one row per change of a confirmed slider: prompt (rating | item), trial (ratings)
              or item (questionnaire), change (0, 1, ... in order), t_s (seconds since the prompt
              appeared), value, key (the key that moved it; "start" is the random first place,
              see console.tui.widgets.slider), confirmed_at (the answer it led to). Empty for
              simulated participants.
behaviour     one row per gene per generation whose pool was run in the background (HMHE in
              behaviour space; empty otherwise): individual, estimate_sd (the estimator's SD
              of an estimated gene, null for rated ones), partner (the partner model's kind),
              partner_json (its fitted parameters), runs (background runs per gene),
              run_seconds (simulated seconds of each), traces (played trials the partner was
              fitted to), then the features of the runs (mean over runs) in
              sim.FEATURE_NAMES order, null for those not used. (The runs' CPU seconds are a
              measurement of the machine, in the journal's behaviour_observed records only, so
              that a resumed session's tables equal an uninterrupted one's.)
telemetry     see console.store.telemetry.
"""

from __future__ import annotations

import pyarrow as pa

#: wall-clock columns: rows give them as ISO 8601 text (`console.store.iso_time`), stored typed
TIMESTAMP = pa.timestamp("us", tz="UTC")
KEYS: list[tuple[str, pa.DataType]] = [
    ("session_id", pa.string()),
    ("participant_id", pa.string()),
    ("condition", pa.string()),
    ("generation", pa.int64()),
]
_TRIAL_COLUMNS: list[tuple[str, pa.DataType]] = [
    ("trial", pa.int64()),
    ("individual", pa.int64()),
    ("started_at", TIMESTAMP),
    ("ended_at", TIMESTAMP),
    ("rated_at", TIMESTAMP),
    ("duration_s", pa.float64()),
    ("wall_duration_s", pa.float64()),
    ("paused_s", pa.float64()),
    ("ticks", pa.int64()),
    ("ended_by", pa.string()),
    ("rating", pa.float64()),
    ("rating_rt_s", pa.float64()),
    ("rating_first_move_s", pa.float64()),
    ("participant_score", pa.float64()),
    ("world_seed", pa.int64()),
    ("restarts", pa.int64()),
]
GENOME_LENGTH = 28
_INDIVIDUAL_COLUMNS: list[tuple[str, pa.DataType]] = [
    ("individual", pa.int64()),
    *[(f"w{i:02d}", pa.float64()) for i in range(GENOME_LENGTH)],
    ("fitness", pa.float64()),
    ("fitness_source", pa.string()),
    ("representative", pa.bool_()),
    ("presentation", pa.int64()),
    ("rating", pa.float64()),
    ("som_node", pa.int64()),
    ("elite", pa.bool_()),
    ("parent_a", pa.int64()),
    ("parent_b", pa.int64()),
]
_GENERATION_COLUMNS: list[tuple[str, pa.DataType]] = [
    ("pool_size", pa.int64()),
    ("n_rated", pa.int64()),
    ("rated_gene_sd", pa.float64()),
    ("pool_gene_sd", pa.float64()),
    ("mean_fitness", pa.float64()),
    ("max_fitness", pa.float64()),
    ("mean_rating", pa.float64()),
    ("max_rating", pa.float64()),
    ("representative_spread", pa.float64()),
    ("representative_coverage", pa.float64()),
]
_QUESTIONNAIRE_COLUMNS: list[tuple[str, pa.DataType]] = [
    ("after_generation", pa.int64()),
    ("instrument", pa.string()),
    ("instrument_version", pa.string()),
    ("position", pa.int64()),
    ("item", pa.string()),
    ("item_text", pa.string()),
    ("category", pa.string()),
    ("score", pa.float64()),
    ("rt_s", pa.float64()),
    ("first_move_s", pa.float64()),
    ("answered_at", TIMESTAMP),
]
_SLIDER_COLUMNS: list[tuple[str, pa.DataType]] = [
    ("prompt", pa.string()),
    ("trial", pa.int64()),
    ("item", pa.string()),
    ("change", pa.int64()),
    ("t_s", pa.float64()),
    ("value", pa.float64()),
    ("key", pa.string()),
    ("confirmed_at", TIMESTAMP),
]
_EVENT_COLUMNS: list[tuple[str, pa.DataType]] = [
    ("at", TIMESTAMP),
    ("trial", pa.int64()),
    ("t_trial", pa.float64()),
    ("kind", pa.string()),
    ("value", pa.float64()),
    ("detail", pa.string()),
]


_BEHAVIOUR_COLUMNS: list[tuple[str, pa.DataType]] = [
    ("individual", pa.int64()),
    ("estimate_sd", pa.float64()),
    ("partner", pa.string()),
    ("partner_json", pa.string()),
    ("runs", pa.int64()),
    ("run_seconds", pa.float64()),
    ("traces", pa.int64()),
]


def feature_names() -> tuple[str, ...]:
    from sim.features import FEATURE_NAMES

    return tuple(FEATURE_NAMES)


def schema(table: str) -> pa.Schema:
    """The Arrow schema of one table."""
    body = {
        "trials": lambda: (
            _TRIAL_COLUMNS
            + [(n, pa.float64()) for n in feature_names() if n not in dict(_TRIAL_COLUMNS)]
        ),
        "individuals": lambda: _INDIVIDUAL_COLUMNS,
        "generations": lambda: _GENERATION_COLUMNS,
        "questionnaire": lambda: _QUESTIONNAIRE_COLUMNS,
        "events": lambda: _EVENT_COLUMNS,
        "slider": lambda: _SLIDER_COLUMNS,
        "behaviour": lambda: _BEHAVIOUR_COLUMNS + [(n, pa.float64()) for n in feature_names()],
    }[table]()
    return pa.schema([pa.field(n, t) for n, t in KEYS + body])


TABLES: tuple[str, ...] = (
    "trials",
    "individuals",
    "generations",
    "questionnaire",
    "events",
    "slider",
    "behaviour",
)


#: Schema metadata key: the journal's size in bytes when the table was written from it. A table
#: whose stamp equals the journal's size holds exactly what the journal says (it only grows).
JOURNAL_BYTES_KEY = b"hmhe.journal_bytes"

"""How the session's table rows are built from its journal records (`SessionTables`), and
converted to Arrow in the types `console.store.schema` fixes."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import Any

import pyarrow as pa

from console.store.meta import iso_after
from console.store.rows import (
    behaviour_rows,
    category_of,
    first_move_s,
    generation_rows,
    individual_rows,
    optional_float,
    trial_row,
)
from console.store.schema import JOURNAL_BYTES_KEY, TIMESTAMP, schema


def to_arrow(
    table: str,
    rows: Sequence[Mapping[str, Any]],
    keys: Mapping[str, Any],
    journal_bytes: int | None = None,
) -> pa.Table:
    """Rows (dicts without the session keys) as an Arrow table of the table's schema, stamped
    with the size of the journal they come from when `journal_bytes` is given."""
    s = schema(table)
    body = pa.schema([f for f in s if f.name not in keys])
    text = pa.schema([f.with_type(pa.string()) if f.type == TIMESTAMP else f for f in body])
    data = pa.Table.from_pylist(list(rows), schema=text)
    n = len(rows)
    columns = [
        pa.array([keys[f.name]] * n, f.type) if f.name in keys else data.column(f.name).cast(f.type)
        for f in s
    ]
    if journal_bytes is not None:
        s = s.with_metadata({JOURNAL_BYTES_KEY: str(int(journal_bytes)).encode()})
    return pa.Table.from_arrays(columns, schema=s)


class ArrowTables:
    """`to_arrow` for a session whose tables are written again and again as they grow: rows
    already converted are kept as Arrow chunks and only the rows added since are converted
    (the tables are rewritten at every generation's end, so converting every row each time
    made a generation's end cost more at generation 50 than at 1).

    A chunk is reused while the rows at its place are still the very row objects it was made
    from; from the first chunk that no longer matches, the rows are converted again. Rows are
    never changed in place, only appended or removed (a retracted rating, a withdrawn answer),
    so a chunk whose first and last rows are still in place is whole: a row removed in it or
    before it would have shifted its last row. The result holds the same values, types and
    stamp as `to_arrow` of all the rows, in one chunk per column (Parquet writes one chunk
    faster than many, and the file's bytes are the same).
    """

    def __init__(self, keys: Mapping[str, Any]) -> None:
        self.keys = dict(keys)
        self._chunks: dict[str, list[tuple[list[Mapping[str, Any]], pa.Table]]] = {}

    def table(
        self, table: str, rows: Sequence[Mapping[str, Any]], journal_bytes: int | None = None
    ) -> pa.Table:
        """Every row of `table` as `to_arrow(table, rows, keys, journal_bytes)` gives it."""
        kept: list[tuple[list[Mapping[str, Any]], pa.Table]] = []
        done = 0
        for chunk_rows, arrow in self._chunks.get(table, []):
            end = done + len(chunk_rows)
            if end > len(rows):
                break
            if chunk_rows and (
                chunk_rows[0] is not rows[done] or chunk_rows[-1] is not rows[end - 1]
            ):
                break
            kept.append((chunk_rows, arrow))
            done = end
        if done < len(rows) or not kept:
            new = list(rows[done:])
            kept.append((new, to_arrow(table, new, self.keys)))
        self._chunks[table] = kept
        whole = pa.concat_tables([arrow for _, arrow in kept]).combine_chunks()
        if journal_bytes is not None:
            whole = whole.replace_schema_metadata(
                {JOURNAL_BYTES_KEY: str(int(journal_bytes)).encode()}
            )
        return whole


class SessionTables:
    """The tables' rows, built from journal records in journal order: `apply(record)` for
    each record, live (as it is journalled) and on replay alike, so the tables are a function of
    the journal and nothing else.

    Small: one row per trial, answer, event or gene, never a tick (telemetry goes to its own
    files as it is recorded). `instrument` gives the answers' item texts and categories;
    `n_generations` places the session_completed event.
    """

    def __init__(self, instrument: Any, n_generations: int) -> None:
        self.instrument = instrument
        self.n_generations = int(n_generations)
        self._items = {str(i.id): i for i in getattr(instrument, "items", ())}
        self.trials: list[dict[str, Any]] = []
        self.answers: list[dict[str, Any]] = []
        self.events: list[dict[str, Any]] = []
        self.individuals: list[dict[str, Any]] = []
        self.generations: list[dict[str, Any]] = []  # one per history record
        self._retracted: set[tuple[int, int]] = set()  # trials awaiting their new rating
        self.slider: list[dict[str, Any]] = []  # one per change of a confirmed slider
        self.behaviour: list[dict[str, Any]] = []  # one per gene of a run pool, once told
        self._observed: dict[int, Mapping[str, Any]] = {}  # generation -> behaviour_observed
        self._paused: dict[tuple[int, int], list[tuple[float | None, float]]] = {}

    def apply(self, record: Mapping[str, Any]) -> None:
        """The rows one journal record makes (none for most kinds)."""
        kind = record["kind"]
        if kind == "rating":
            self.rated_trial(
                record["trial_record"],
                float(record["rating"]),
                optional_float(record["rt_s"]),
                record["at"],
                record.get("slider"),
                record.get("participant_score"),  # older journals: None
            )
        elif kind == "answer":
            self.answer(record)
        elif kind == "answer_withdrawn":
            self.withdraw_answer(record)
        elif kind == "ignored_input":
            self.ignored_input(record)
        elif kind == "comparison":
            detail = {k: record.get(k) for k in ("pair", "chosen", "position", "rt_s")}
            g = int(record["generation"])
            self.event(g, None, None, "tlx_comparison", None, detail, record["at"])
        elif kind == "practice_ended":
            detail = {k: record[k] for k in ("ended_by", "ticks", "wall_duration_s")}
            self.event(0, None, None, "practice", record["duration_s"], detail, record["at"])
        elif kind == "generation_completed":
            g = int(record["generation"])
            self.event(g, None, None, "generation_completed", None, None, record["at"])
            self.add_history(record)
        elif kind == "questionnaire_completed":
            g = int(record["generation"])
            self.event(
                g, None, None, "questionnaire_completed", None, record["scores"], record["at"]
            )
        elif kind == "rating_retracted":
            self.retracted(record)
        elif kind in ("pause", "resume"):
            self.pause_event(record)
        elif kind == "behaviour_observed":
            self._observed[int(record["generation"])] = record
        elif kind == "session_completed":
            g = self.n_generations - 1
            self.event(g, None, None, "session_completed", None, None, record["at"])

    def event(
        self,
        generation: int,
        trial: int | None,
        t_trial: float | None,
        kind: str,
        value: float | None,
        detail: Any,
        at: str | None,
    ) -> None:
        """One row of the events table."""
        self.events.append(
            {
                "at": at,
                "generation": generation,
                "trial": trial,
                "t_trial": t_trial,
                "kind": kind,
                "value": None if value is None else float(value),
                "detail": None if detail is None else json.dumps(detail, sort_keys=True),
            }
        )

    def pause_event(self, record: Mapping[str, Any]) -> None:
        """The events row of a journalled pause or resume (live and on replay alike); a
        resume within a trial is kept to time that trial's world events."""
        if record["kind"] == "resume" and record.get("trial") is not None:
            key = (int(record["generation"]), int(record["trial"]))
            self._paused.setdefault(key, []).append(
                (record.get("t_trial"), float(record.get("paused_s") or 0.0))
            )
        self.event(
            record["generation"],
            record.get("trial"),
            record.get("t_trial"),
            record["kind"],
            record.get("paused_s"),
            # A resume keeps the pause's reason and, when one was given, its own.
            {"reason": record.get("reason", "")}
            | ({"resume_reason": record["note"]} if record.get("note") else {}),
            record["at"],
        )

    def retracted(self, record: Mapping[str, Any]) -> None:
        """A retracted rating: its trials row goes (the trial is rated again; the row of the
        new rating counts), the events table keeps the original `rating` row and gains a
        `rating_retracted` row (value: the rating retracted; detail: the reason)."""
        g, k = int(record["generation"]), int(record["trial"])
        self.trials = [r for r in self.trials if (r["generation"], r["trial"]) != (g, k)]
        self._retracted.add((g, k))
        detail = {"reason": record.get("reason", ""), "rated_at": record.get("rated_at")}
        self.event(g, k, None, "rating_retracted", record["rating"], detail, record["at"])

    def rated_trial(
        self,
        record: Mapping[str, Any],
        rating: float,
        rt: float | None,
        at: str,
        slider: Sequence[Sequence[Any]] | None = None,
        participant_score: float | None = None,
    ) -> None:
        """The trials row of a rated trial (its journalled `trial_record`), its events and its
        slider rows; `participant_score` is a simulated participant's ground truth (None: null).
        A trial rated again after a retraction adds its row and the new rating: its trial's
        events are in the table already."""
        g, k = int(record["generation"]), int(record["trial"])
        self.trials.append(trial_row(record, rating, rt, at, slider, participant_score))
        if (g, k) in self._retracted:
            self._retracted.discard((g, k))
            self.event(g, k, None, "rating", rating, None, at=at)
            self._slider_rows(g, "rating", k, None, slider, at)
            return
        self.event(g, k, 0.0, "trial_started", None, None, at=record["started_at"])
        paused = self._paused.pop((g, k), [])
        for t, kind, value in record["world_events"]:
            # Timed by t_trial; `at` is the trial's start plus it and the pauses before it in
            # the trial (their resume records), so that every row has a time.
            before = sum(s for at_t, s in paused if at_t is not None and at_t <= t)
            at = iso_after(record["started_at"], t + before)
            self.event(g, k, t, kind, value, None, at=at)
        self.event(
            g,
            k,
            float(record["duration_s"]),
            "trial_ended",
            None,
            {"ended_by": record["ended_by"]},
            at=record["ended_at"],
        )
        self.event(g, k, None, "rating", rating, None, at=at)
        self._slider_rows(g, "rating", k, None, slider, at)

    def answer(self, record: Mapping[str, Any]) -> None:
        """The questionnaire row of one journalled answer, and its slider rows."""
        item_id = str(record["item"])
        slider = record.get("slider")
        self.answers.append(
            {
                "generation": int(record["generation"]),
                # the count the participant saw: the questionnaire after their third is 3
                "after_generation": int(record["generation"]) + 1,
                "instrument": str(self.instrument.id),
                "instrument_version": str(self.instrument.version),
                "position": int(record["position"]),
                "item": item_id,
                "item_text": str(self._items[item_id].text),
                "category": category_of(self.instrument, item_id),
                "score": float(record["score"]),
                "rt_s": optional_float(record["rt_s"]),
                "first_move_s": first_move_s(slider),
                "answered_at": record["at"],
            }
        )
        generation = int(record["generation"])
        self._slider_rows(generation, "item", None, item_id, slider, record["at"])

    def withdraw_answer(self, record: Mapping[str, Any]) -> None:
        """The participant went back to an item: its answer no longer counts. The row leaves
        the questionnaire table (which holds the answers that count) for the events table, as
        `answer_replaced` with the old answer in its detail; the journal keeps both answers."""
        g, item_id = int(record["generation"]), str(record["item"])
        for i in range(len(self.answers) - 1, -1, -1):
            row = self.answers[i]
            if row["generation"] == g and row["item"] == item_id:
                del self.answers[i]
                old = {k: row[k] for k in ("item", "position", "score", "rt_s", "answered_at")}
                self.event(g, None, None, "answer_replaced", row["score"], old, record["at"])
                return

    def ignored_input(self, record: Mapping[str, Any]) -> None:
        """The events row of a journalled `ignored_input` (see console.protocol.input)."""
        detail = {k: record.get(k) for k in ("step_id", "action", "reason", "current", "phase")}
        self.event(
            record["generation"],
            record.get("trial"),
            record.get("t_trial"),
            "ignored_input",
            None,
            detail,
            record["at"],
        )

    def _slider_rows(
        self,
        generation: int,
        prompt: str,
        trial: int | None,
        item: str | None,
        slider: Sequence[Sequence[Any]] | None,
        at: str,
    ) -> None:
        for n, (t_s, value, key) in enumerate(slider or ()):
            self.slider.append(
                {
                    "generation": generation,
                    "prompt": prompt,
                    "trial": trial,
                    "item": item,
                    "change": n,
                    "t_s": float(t_s),
                    "value": float(value),
                    "key": str(key),
                    "confirmed_at": at,
                }
            )

    def rated_keys(self) -> list[tuple[int, int]]:
        """(generation, trial) of every rated trial (a retracted one too: its telemetry is
        whole, only its rating is given again)."""
        return [(int(r["generation"]), int(r["trial"])) for r in self.trials] + sorted(
            self._retracted
        )

    def add_history(self, record: Mapping[str, Any]) -> None:
        """Rows of the GenerationRecords a generation_completed record adds to the history."""
        from hmhe.record import GenerationRecord

        if "history_added" in record:
            added = record["history_added"]
        else:  # a record holding the whole state: the records not yet in the tables
            added = record["strategy_state"].get("history", [])[len(self.generations) :]
        new = [GenerationRecord.from_dict(dict(r)) for r in added]
        self.individuals += individual_rows(new)
        self.generations += generation_rows(new)
        for rec in new:
            observed = self._observed.get(int(rec.generation))
            if observed is not None and rec.features.shape[1]:
                self.behaviour += behaviour_rows(rec, observed)

    def by_table(self) -> dict[str, list[dict[str, Any]]]:
        """Every table's rows, by the store's table names."""
        return {
            "trials": self.trials,
            "individuals": self.individuals,
            "generations": self.generations,
            "questionnaire": self.answers,
            "events": self.events,
            "slider": self.slider,
            "behaviour": self.behaviour,
        }

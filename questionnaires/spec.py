"""The checking of an instrument's content (a file's, once read as TOML or JSON).

Every problem is refused with an `InstrumentError` naming the file and the field, in the order
a reader of the file meets them; the layout is described in `questionnaires.loader`.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from collections.abc import Mapping
from typing import Any, NoReturn

import numpy as np

from questionnaires.errors import InstrumentError
from questionnaires.item import Item
from questionnaires.rules import RULES, ScoringRule

# Ids end up as column values and wide-table column names: keep them plain.
_ID = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
_MISSING = object()

TOP_FIELDS = {
    "id",
    "version",
    "title",
    "language",
    "instructions",
    "randomize",
    "source",
    "notes",
    "scale",
    "items",
    "scoring",
    "categories",
}
SCALE_FIELDS = {"min", "max", "step", "min_label", "max_label"}
ITEM_FIELDS = {"id", "text", "reverse"} | SCALE_FIELDS
CATEGORY_FIELDS = {"name", "label", "items"}


class _Reader:
    """Typed access to one table of the file, naming `where` in every error."""

    def __init__(self, source: str, where: str, data: Any, allowed: set[str]) -> None:
        self.source, self.where = source, where
        if not isinstance(data, Mapping):
            self.fail("", f"must be a table, got {type(data).__name__}")
        unknown = sorted(set(data) - allowed)
        if unknown:
            self.fail(unknown[0], f"unknown field (known: {', '.join(sorted(allowed))})")
        self.data = data

    def fail(self, key: str, problem: str) -> NoReturn:
        field = ".".join(p for p in (self.where, key) if p)
        raise InstrumentError(self.source, field or "(top level)", problem)

    def text(self, key: str, default: Any = _MISSING, *, nonempty: bool = True) -> str:
        value = self.data.get(key, default)
        if value is _MISSING:
            self.fail(key, "required")
        if not isinstance(value, str):
            self.fail(key, f"must be a string, got {value!r}")
        if nonempty and not value.strip():
            self.fail(key, "must not be empty")
        return value

    def ident(self, key: str) -> str:
        value = self.text(key)
        if not _ID.match(value):
            self.fail(key, f"{value!r} is not a plain id (letters, digits, '_', '.', '-')")
        return value

    def tables(self, key: str, what: str) -> list[Any]:
        """A required, non-empty list (of `what` tables, checked one by one by the caller)."""
        value = self.data.get(key, _MISSING)
        if value is _MISSING:
            self.fail(key, "required")
        if not isinstance(value, list) or not value:
            self.fail(key, f"must be a non-empty list of {what} tables")
        return value

    def flag(self, key: str, default: bool) -> bool:
        value = self.data.get(key, default)
        if not isinstance(value, bool):
            self.fail(key, f"must be true or false, got {value!r}")
        return value

    def number(self, key: str, default: Any = _MISSING) -> Any:
        value = self.data.get(key, default)
        if value is _MISSING:
            self.fail(key, "required")
        if value is None:
            return None
        if isinstance(value, bool) or not isinstance(value, int | float):
            self.fail(key, f"must be a number, got {value!r}")
        if not math.isfinite(value):
            self.fail(key, f"must be finite, got {value!r}")
        return value


def _item(source: str, where: str, data: Any, scale: Mapping[str, Any]) -> Item:
    r = _Reader(source, where, data, ITEM_FIELDS)
    merged = _Reader(source, where, {**scale, **r.data}, ITEM_FIELDS)
    item_id = r.ident("id")
    lo, hi = merged.number("min"), merged.number("max")
    if not lo < hi:
        merged.fail("max", f"empty scale: max {hi} must be above min {lo}")
    step = merged.number("step", None)
    if step is not None:
        if step <= 0:
            merged.fail("step", f"must be positive, got {step}")
        intervals = (hi - lo) / step
        if not math.isclose(intervals, round(intervals), abs_tol=1e-9):
            merged.fail("step", f"{step} does not divide the scale {lo}..{hi}")
    return Item(
        id=item_id,
        text=r.text("text"),
        min=lo,
        max=hi,
        min_label=merged.text("min_label", "", nonempty=False),
        max_label=merged.text("max_label", "", nonempty=False),
        step=step,
        reverse=r.flag("reverse", False),
    )


def _header(top: _Reader, data: Mapping[str, Any]) -> dict[str, Any]:
    return {
        "id": top.ident("id"),
        "version": top.text("version"),
        "title": top.text("title", data.get("id", "")),
        "language": top.text("language"),
        "instructions": top.text("instructions").strip(),
        "randomize": top.flag("randomize", False),
        "source": top.text("source", "", nonempty=False),
        "notes": top.text("notes", "", nonempty=False),
    }


def _items(
    source: str, top: _Reader, data: Mapping[str, Any], scale: Mapping[str, Any]
) -> tuple[list[Item], dict[str, int]]:
    """The items in file order, and each id's index."""
    raw_items = top.tables("items", "item")
    items: list[Item] = []
    first_at: dict[str, int] = {}
    for i, raw in enumerate(raw_items):
        item = _item(source, f"items[{i}]", raw, scale)
        if item.id in first_at:
            top.fail(
                f"items[{i}].id", f"duplicate item id {item.id!r} (also items[{first_at[item.id]}])"
            )
        first_at[item.id] = i
        items.append(item)
    return items, first_at


def _scoring(
    source: str, top: _Reader, data: Mapping[str, Any], items: list[Item]
) -> tuple[type[ScoringRule], tuple[tuple[str, str], ...]]:
    """The scoring rule's class and its options."""
    scoring = data.get("scoring", _MISSING)
    if scoring is _MISSING:
        top.fail("scoring", "required (a table with at least `rule`)")
    if not isinstance(scoring, Mapping):
        top.fail("scoring", "must be a table")
    rule_name = scoring.get("rule", _MISSING)
    if rule_name is _MISSING:
        top.fail("scoring.rule", f"required (one of {', '.join(sorted(RULES))})")
    if not isinstance(rule_name, str) or rule_name not in RULES:
        top.fail("scoring.rule", f"unknown rule {rule_name!r} (known: {', '.join(sorted(RULES))})")
    rule_cls = RULES[rule_name]
    options = _Reader(source, "scoring", scoring, {"rule"} | set(rule_cls.options))
    rule_options = tuple((k, options.text(k)) for k in sorted(rule_cls.options) if k in scoring)
    if not rule_cls.allows_reverse:
        for i, item in enumerate(items):
            if item.reverse:
                top.fail(f"items[{i}].reverse", f"the {rule_name} rule has no reverse-keyed items")
    return rule_cls, rule_options


def _category_ids(r: _Reader, name: str, first_at: Mapping[str, int], home: dict[str, str]) -> Any:
    """One category's item ids, each recorded in `home` (item id -> its category)."""
    ids = r.data.get("items", _MISSING)
    if ids is _MISSING:
        r.fail("items", "required")
    if not isinstance(ids, list) or not ids or not all(isinstance(i, str) for i in ids):
        r.fail("items", "must be a non-empty list of item ids")
    for item_id in ids:
        if item_id not in first_at:
            r.fail("items", f"unknown item {item_id!r}")
        if home.get(item_id) == name:
            r.fail("items", f"item {item_id!r} is listed twice")
        if item_id in home:
            # Every rule here scores categories that partition the items.
            r.fail("items", f"item {item_id!r} is already in category {home[item_id]!r}")
        home[item_id] = name
    return ids


def _categories(
    source: str, top: _Reader, items: list[Item], first_at: Mapping[str, int]
) -> tuple[list[tuple[str, tuple[str, ...]]], list[tuple[str, str]]]:
    """Each category's items and each category's label, in file order."""
    raw_categories = top.tables("categories", "category")
    home: dict[str, str] = {}
    category_items: list[tuple[str, tuple[str, ...]]] = []
    labels: list[tuple[str, str]] = []
    for c, raw in enumerate(raw_categories):
        r = _Reader(source, f"categories[{c}]", raw, CATEGORY_FIELDS)
        name = r.ident("name")
        if any(name == other for other, _ in category_items):
            r.fail("name", f"duplicate category {name!r}")
        ids = _category_ids(r, name, first_at, home)
        category_items.append((name, tuple(ids)))
        labels.append((name, r.text("label", name)))
    for i, item in enumerate(items):
        if item.id not in home:
            top.fail(f"items[{i}]", f"item {item.id!r} is in no category")
    return category_items, labels


def _rule(
    top: _Reader,
    rule_cls: type[ScoringRule],
    category_items: list[tuple[str, tuple[str, ...]]],
    first_at: Mapping[str, int],
) -> ScoringRule:
    names = tuple(name for name, _ in category_items)
    member = np.zeros((len(first_at), len(names)), dtype=bool)
    for c, (_, ids) in enumerate(category_items):
        member[[first_at[i] for i in ids], c] = True
    rule = rule_cls(categories=names, member=member)
    problem = rule.structure_problem()
    if problem is not None:
        top.fail(*problem)
    return rule


def instrument_fields(data: Mapping[str, Any], source: str) -> dict[str, Any]:
    """The checked content of a file, as `Instrument`'s fields; `source` names it in errors."""
    top = _Reader(source, "", data, TOP_FIELDS)
    # The header first, so errors come in the order a reader of the file meets them.
    header = _header(top, data)
    scale = _Reader(source, "scale", data.get("scale", {}), SCALE_FIELDS).data
    items, first_at = _items(source, top, data, scale)
    rule_cls, rule_options = _scoring(source, top, data, items)
    category_items, labels = _categories(source, top, items, first_at)
    rule = _rule(top, rule_cls, category_items, first_at)
    canonical = json.dumps(data, sort_keys=True, ensure_ascii=False, default=str)
    return {
        **header,
        "items": tuple(items),
        "category_items": tuple(category_items),
        "category_labels": tuple(labels),
        "rule": rule,
        "scoring_options": rule_options,
        "origin": source,
        "digest": hashlib.sha256(canonical.encode()).hexdigest(),
        "spec_json": canonical,
    }

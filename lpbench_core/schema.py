"""Checking what users write against a declared shape, before anything runs.

A schema checks a value parsed from YAML (or given on the command line) and returns it normalised
(tuples for lists, floats for numbers): types are checked, never coerced (``1.5`` is not a count and
``true`` is not a number), numbers must be finite and within their range, mappings refuse unknown keys
with "did you mean", and every mistake is one :class:`~lpbench_core.errors.UserError` that says where
it is (``campaign.yaml: scenarios[2].variant: ...``). :func:`describe` renders a mapping schema as the
Markdown table the docs show.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from .errors import UserError
from .names import unknown_name_message


class Schema:
    """The shape of one value."""

    def check(self, value: Any, where: str) -> Any:
        raise NotImplementedError

    def describe(self) -> str:
        """The shape in a few words, for the docs (``a number > 0``)."""
        raise NotImplementedError


def fail(where: str, message: str) -> UserError:
    return UserError(f"{where} {message}" if where.endswith(":") else f"{where}: {message}")


def at(where: str, name: str) -> str:
    """Where ``name`` inside ``where`` is: ``c.yaml: scenarios`` at the top of a file, ``scenarios[2].label``
    below it."""
    return f"{where} {name}" if where.endswith(":") else f"{where}.{name}"


def _shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


@dataclass(frozen=True)
class Number(Schema):
    """A finite int or float (``integer``: an int only) within ``[minimum, maximum]`` or, with
    ``above``, strictly above ``minimum``."""

    integer: bool = False
    minimum: float | None = None
    maximum: float | None = None
    above: bool = False

    def check(self, value: Any, where: str) -> Any:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or (self.integer and isinstance(value, float)):
            raise fail(where, f"must be {self.describe()}, got {_shown(value)}")
        if not math.isfinite(value):
            raise fail(where, f"must be a finite number, got {value}")
        low, high = self.minimum, self.maximum
        if low is not None and (value <= low if self.above else value < low) or high is not None and value > high:
            raise fail(where, f"must be {self.describe()}, got {value}")
        return value if self.integer else float(value)

    def describe(self) -> str:
        noun = "a whole number" if self.integer else "a number"
        bounds = []
        if self.minimum is not None:
            bounds.append(f"{'>' if self.above else '>='} {self.minimum:g}")
        if self.maximum is not None:
            bounds.append(f"<= {self.maximum:g}")
        return " ".join([noun, " and ".join(bounds)]).strip()


@dataclass(frozen=True)
class Text(Schema):
    """A string: one of ``choices`` when given; never empty and free of ``forbidden`` characters."""

    choices: tuple[str, ...] = ()
    forbidden: str = ""

    def check(self, value: Any, where: str) -> Any:
        if not isinstance(value, str):
            raise fail(where, f"must be {self.describe()}, got {_shown(value)}")
        if self.choices and value not in self.choices:
            raise fail(where, unknown_name_message("value", value, self.choices))
        bad = sorted({c for c in value if c in self.forbidden or not c.isprintable()})
        if bad or not value.strip():
            raise fail(where, f"{value!r} must be non-empty text without {', '.join(map(repr, bad or self.forbidden))}")
        return value

    def describe(self) -> str:
        if self.choices:
            return "one of " + ", ".join(self.choices)
        return "text" + (f" without {' or '.join(repr(c) for c in self.forbidden)}" if self.forbidden else "")


@dataclass(frozen=True)
class Flag(Schema):
    def check(self, value: Any, where: str) -> Any:
        if not isinstance(value, bool):
            raise fail(where, f"must be true or false, got {_shown(value)}")
        return value

    def describe(self) -> str:
        return "true or false"


@dataclass(frozen=True)
class ListOf(Schema):
    """A list of ``item``, of ``min_length`` to ``max_length`` items."""

    item: Schema
    min_length: int = 0
    max_length: int | None = None

    def check(self, value: Any, where: str) -> Any:
        if not isinstance(value, (list, tuple)):
            raise fail(where, f"must be {self.describe()}, got {_shown(value)}")
        if len(value) < self.min_length or self.max_length is not None and len(value) > self.max_length:
            raise fail(where, f"must be {self.describe()}, got {len(value)} items")
        return tuple(self.item.check(v, f"{where}[{k}]") for k, v in enumerate(value))

    def describe(self) -> str:
        low, high = self.min_length, self.max_length
        count = (f"{low} " if low == high else f"{low} to {high} ") if high is not None else (f"{low}+ " if low else "")
        return f"a list of {count}({self.item.describe()})"


@dataclass(frozen=True)
class Anything(Schema):
    """Any value (checked later, by whom it belongs to: a component's parameters)."""

    what: str = "any value"

    def check(self, value: Any, where: str) -> Any:
        return value

    def describe(self) -> str:
        return self.what


@dataclass(frozen=True)
class Either(Schema):
    """The first of ``options`` whose type fits: e.g. a plugin name or a mapping."""

    options: tuple[Schema, ...]

    def check(self, value: Any, where: str) -> Any:
        fitting = [option for option in self.options if _fits(option, value)]
        if not fitting:
            raise fail(where, f"must be {self.describe()}, got {_shown(value)}")
        return fitting[0].check(value, where)

    def describe(self) -> str:
        return " or ".join(o.describe() for o in self.options)


def _fits(schema: Schema, value: Any) -> bool:
    if isinstance(schema, Text):
        return isinstance(value, str)
    if isinstance(schema, Fields):
        return isinstance(value, Mapping) or value is None and schema.empty_ok
    if isinstance(schema, MapOf):
        return isinstance(value, Mapping)
    if isinstance(schema, ListOf):
        return isinstance(value, (list, tuple))
    if isinstance(schema, Number):
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    return isinstance(value, bool) if isinstance(schema, Flag) else True


@dataclass(frozen=True)
class Key:
    """One key of a :class:`Fields` mapping: its schema, whether it must be there, what it means."""

    schema: Schema
    doc: str = ""
    required: bool = False


@dataclass(frozen=True)
class Fields(Schema):
    """A mapping with known keys; an unknown key is refused with the closest known ones."""

    keys: Mapping[str, Key]
    what: str = "a mapping"
    check_all: Callable[[dict[str, Any], str], None] | None = field(default=None, compare=False)
    empty_ok: bool = False
    """Whether nothing (YAML's null, an empty entry) stands for an empty mapping."""

    def check(self, value: Any, where: str) -> Any:
        if value is None and self.empty_ok:
            value = {}
        if not isinstance(value, Mapping):
            raise fail(where, f"must be {self.what}, got {_shown(value)}")
        for name in value:
            if name not in self.keys:
                raise fail(where, unknown_name_message("key", str(name), self.keys))
        missing = [name for name, key in self.keys.items() if key.required and name not in value]
        if missing:
            raise fail(where, f"needs {', '.join(repr(m) for m in missing)}")
        out = {name: self.keys[name].schema.check(v, at(where, name)) for name, v in value.items()}
        if self.check_all is not None:
            self.check_all(out, where)
        return out

    def describe(self) -> str:
        return self.what


@dataclass(frozen=True)
class MapOf(Schema):
    """A mapping from keys of ``key`` to values of ``value`` (``min_length`` entries or more)."""

    key: Schema
    value: Schema
    min_length: int = 0
    what: str = ""

    def check(self, value: Any, where: str) -> Any:
        if not isinstance(value, Mapping):
            raise fail(where, f"must be {self.describe()}, got {_shown(value)}")
        if len(value) < self.min_length:
            raise fail(where, f"must have at least {self.min_length} entries")
        return {self.key.check(k, f"{where} key"): self.value.check(v, at(where, str(k))) for k, v in value.items()}

    def describe(self) -> str:
        return self.what or f"a mapping of ({self.key.describe()}) to ({self.value.describe()})"


def describe(schema: Fields, defaults: Mapping[str, Any], prefix: str = "") -> list[str]:
    """Markdown table rows (``| key | value | default | meaning |``) of ``schema``, nested mappings
    flattened with dotted keys; ``defaults`` by dotted key (a required key shows "required")."""
    rows = []
    for name, key in schema.keys.items():
        path = f"{prefix}{name}"
        default = "required" if key.required else (f"`{defaults[path]}`" if path in defaults else "")
        rows.append(f"| `{path}` | {key.schema.describe()} | {default} | {key.doc} |")
        if isinstance(key.schema, Fields):
            rows += describe(key.schema, defaults, f"{path}.")
    return rows


def table(schema: Fields, defaults: Mapping[str, Any] = {}) -> str:
    """The Markdown table of ``schema``'s keys, with ``defaults`` by dotted key."""
    return "\n".join(["| key | value | default | meaning |", "|---|---|---|---|", *describe(schema, defaults)])

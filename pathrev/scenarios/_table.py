"""A validating reader for one TOML table: typed look-ups, clear errors, unknown keys caught.

Every error is a :class:`~pathrev.errors.ScenarioError` that names the file and the dotted key.

>>> t = Table({"size": [800, 600], "eps_rev": "inf"}, "box.toml")
>>> t.number("eps_rev", minimum=0)
inf
>>> t.numbers("size", length=2, minimum=1)
[800.0, 600.0]
>>> t.done()
>>> Table({"sise": 1}, "box.toml", "arena").done()
Traceback (most recent call last):
pathrev.errors.ScenarioError: box.toml: unknown key 'arena.sise'
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Iterable
from typing import Any

from pathrev.errors import ScenarioError

_MISSING = object()


def _as_number(value: Any) -> float | None:
    if isinstance(value, bool):
        return None
    if isinstance(value, int | float):
        return float(value)
    if isinstance(value, str) and value.strip().lower() in ("inf", "infinity", "+inf"):
        return math.inf
    return None


class Table:
    """One table of a scenario file, read key by key."""

    def __init__(self, data: dict, source: str, prefix: str = "") -> None:
        if not isinstance(data, dict):
            raise ScenarioError(f"{source}: '{prefix}' must be a table, got {type(data).__name__}")
        self.data = data
        self.source = source
        self.prefix = prefix
        self._used: set[str] = set()
        #: The keys the schema asked about, present or not: what a typo is compared with.
        self._known: set[str] = set()

    def key(self, name: str) -> str:
        """The dotted name of ``name`` in the file."""
        return f"{self.prefix}.{name}" if self.prefix else name

    def error(self, name: str, message: str) -> ScenarioError:
        """A :class:`ScenarioError` about key ``name``."""
        return ScenarioError(f"{self.source}: key '{self.key(name)}': {message}")

    def has(self, name: str) -> bool:
        """Whether the file sets ``name`` (a key of the schema, so a typo may be close to it)."""
        self._known.add(name)
        return name in self.data

    def allow(self, *names: str) -> None:
        """Declare keys of the schema that this reading did not ask about (a circle's ``size``),
        so that a misspelt one still gets a "did you mean"."""
        self._known.update(names)

    def raw(self, name: str, default: Any = _MISSING) -> Any:
        """The value as TOML gave it; required when no default is given."""
        self._used.add(name)
        self._known.add(name)
        if name not in self.data:
            if default is _MISSING:
                raise ScenarioError(f"{self.source}: missing key '{self.key(name)}'")
            return default
        return self.data[name]

    def number(self, name: str, default: Any = _MISSING, *, minimum: float | None = None,
               maximum: float | None = None, strict_minimum: bool = False, integer: bool = False) -> float:
        """A number (``"inf"`` allowed), checked against the bounds."""
        value = self.raw(name, default)
        if value is default and default is not _MISSING:
            return value
        v = _as_number(value)
        if v is None or math.isnan(v):
            raise self.error(name, f"expected a number, got {value!r}")
        if integer and (math.isinf(v) or v != int(v)):
            raise self.error(name, f"expected a whole number, got {value!r}")
        if minimum is not None and (v < minimum or (strict_minimum and v == minimum)):
            rel = ">" if strict_minimum else ">="
            raise self.error(name, f"must be {rel} {minimum:g}, got {value!r}")
        if maximum is not None and v > maximum:
            raise self.error(name, f"must be <= {maximum:g}, got {value!r}")
        return int(v) if integer else v

    def integer(self, name: str, default: Any = _MISSING, **bounds) -> int:
        """A whole number, checked against the bounds."""
        return self.number(name, default, integer=True, **bounds)

    def numbers(self, name: str, default: Any = _MISSING, *, length: int | None = None,
                minimum: float | None = None) -> list[float]:
        """A list of numbers, optionally of a fixed length."""
        value = self.raw(name, default)
        if value is default and default is not _MISSING:
            return value
        if not isinstance(value, list):
            raise self.error(name, f"expected a list of numbers, got {value!r}")
        out = []
        for item in value:
            v = _as_number(item)
            if v is None or math.isnan(v):
                raise self.error(name, f"expected numbers, got {item!r}")
            if minimum is not None and v < minimum:
                raise self.error(name, f"values must be >= {minimum:g}, got {item!r}")
            out.append(v)
        if length is not None and len(out) != length:
            raise self.error(name, f"expected {length} numbers, got {len(out)}")
        return out

    def string(self, name: str, default: Any = _MISSING, *, choices: Iterable[str] | None = None) -> str:
        """A string, optionally one of ``choices``."""
        value = self.raw(name, default)
        if value is default and default is not _MISSING:
            return value
        if not isinstance(value, str):
            raise self.error(name, f"expected a string, got {value!r}")
        if choices is not None:
            choices = list(choices)
            if value not in choices:
                raise self.error(name, f"unknown value {value!r} (known: {', '.join(choices)})")
        return value

    def strings(self, name: str, default: Any = _MISSING, *, choices: Iterable[str] | None = None,
                nonempty: bool = False) -> list[str]:
        """A list of strings, each optionally one of ``choices``."""
        value = self.raw(name, default)
        if value is default and default is not _MISSING:
            return value
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise self.error(name, f"expected a list of strings, got {value!r}")
        if nonempty and not value:
            raise self.error(name, "must not be empty")
        if choices is not None:
            choices = list(choices)
            for v in value:
                if v not in choices:
                    raise self.error(name, f"unknown value {v!r} (known: {', '.join(choices)})")
        return list(value)

    def boolean(self, name: str, default: Any = _MISSING) -> bool:
        value = self.raw(name, default)
        if not isinstance(value, bool):
            raise self.error(name, f"expected true or false, got {value!r}")
        return value

    def table(self, name: str, required: bool = False) -> Table | None:
        """A sub-table, or ``None`` when absent and not required."""
        if name not in self.data and not required:
            self._used.add(name)
            return None
        return Table(self.raw(name), self.source, self.key(name))

    def tables(self, name: str) -> list[Table]:
        """An array of tables (``[[name]]``); empty when absent."""
        value = self.raw(name, [])
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            raise self.error(name, "expected an array of tables ([[...]])")
        return [Table(v, self.source, f"{self.key(name)}[{i}]") for i, v in enumerate(value)]

    def check(self, name: str, ok: bool, message: str) -> None:
        """Raise an error about ``name`` unless ``ok``."""
        if not ok:
            raise self.error(name, message)

    def convert(self, name: str, fn: Callable[[Any], Any], default: Any = _MISSING) -> Any:
        """``fn(value)``, with a ``ValueError`` from ``fn`` turned into an error about ``name``."""
        value = self.raw(name, default)
        try:
            return fn(value)
        except ValueError as exc:
            raise self.error(name, str(exc)) from None

    def done(self) -> None:
        """Raise on the first key that nothing read: a typo, or a key pathrev does not know.

        The "did you mean" is the closest key the schema allows here (every key it read or
        asked about), not one of the keys the file happens to hold.

        >>> t = Table({"eps_rv": 1, "eps_orig": 2}, "x.toml", "local")
        >>> for key in ("eps_orig", "eps_rev", "alpha"):
        ...     _ = t.has(key)
        >>> _ = t.raw("eps_orig")
        >>> t.done()
        Traceback (most recent call last):
        pathrev.errors.ScenarioError: x.toml: unknown key 'local.eps_rv'; did you mean 'local.eps_rev'?
        """
        for name in self.data:
            if name not in self._used:
                close = difflib.get_close_matches(name, sorted(self._known), n=1)
                hint = f"; did you mean '{self.key(close[0])}'?" if close else ""
                raise ScenarioError(f"{self.source}: unknown key '{self.key(name)}'{hint}")

"""The grid of a sweep: ``--grid KEY=V1,V2,...`` and ``--seeds A-B``, parsed and expanded.

A grid key is a dotted path into the scenario's TOML (``local.eps_rev``, ``local.join``,
``explore.eps_local``, ...); the thesis' parameter names are short forms for the ``[local]``
table (:data:`SHORT_FORMS`). Values are TOML values (``100``, ``2.5``, ``inf``, ``true``,
``"median"``, ``[0, 1]``); a bare word is a string (``median``, ``euclidean``). A numeric range
``START:STOP:STEP`` counts from START up to STOP inclusive.

>>> axis = parse_axis("eps_rev=50:150:50,inf")
>>> axis.key, axis.values
('local.eps_rev', (50, 100, 150, inf))
>>> parse_axis("local.join=median,mean").values
('median', 'mean')
>>> parse_seeds("0-2,7")
(0, 1, 2, 7)
>>> [p.params for p in expand([parse_axis("alpha=0.1,0.2")], (0, 1))][:2]
[(('local.alpha', 0.1),), (('local.alpha', 0.1),)]
>>> [p.seed for p in expand([parse_axis("alpha=0.1,0.2")], (0, 1))]
[0, 1, 0, 1]
>>> parse_seeds("5-3")
Traceback (most recent call last):
pathrev.errors.UsageError: seeds='5-3': empty range (5 > 3)

Where the issue is silent, decided here: a value listed twice, a key given twice and a seed
given twice are errors (they would make the same run twice); the expansion order is the grid
keys' order on the command line, the first key varying slowest, seeds innermost.
"""

from __future__ import annotations

import hashlib
import itertools
import math
import re
from dataclasses import dataclass
from typing import Any

from pathrev.errors import UsageError
from pathrev.recording import dumps
from pathrev.scenarios.values import parse_value, split_items

#: The thesis' parameter names (§3.5, §3.6, §4.2.1) and the scenario keys they stand for.
SHORT_FORMS: dict[str, str] = {
    "eps_rev": "local.eps_rev",
    "eps_orig": "local.eps_orig",
    "eps_dest": "local.eps_dest",
    "eps_move": "local.eps_move",
    "alpha": "local.alpha",
}

_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_-]*(\.[A-Za-z_][A-Za-z0-9_-]*)*$")


@dataclass(frozen=True)
class Axis:
    """One grid key (resolved to its dotted scenario key) and the values it takes."""

    key: str
    values: tuple[Any, ...]
    given: str = ""

    def __post_init__(self) -> None:
        if not self.given:
            object.__setattr__(self, "given", self.key)


@dataclass(frozen=True)
class Point:
    """One run of a sweep: the grid values (``(key, value)`` in grid order) and a seed."""

    params: tuple[tuple[str, Any], ...]
    seed: int

    @property
    def key(self) -> str:
        """A stable name for the run: the seed and a hash of the parameters.

        >>> Point((("local.eps_rev", 100),), 3).key
        's3-675e33a8448c'
        """
        return run_key(self.params, self.seed)

    def overrides(self) -> dict[str, Any]:
        """The parameters as ``Scenario.with_overrides`` takes them."""
        return dict(self.params)


def run_key(params: tuple[tuple[str, Any], ...], seed: int) -> str:
    """``s<seed>-<12 hex digits>``: the same parameters and seed always give the same key."""
    digest = hashlib.sha256(dumps([[k, v] for k, v in params]).encode()).hexdigest()
    return f"s{seed}-{digest[:12]}"


def resolve_key(key: str) -> str:
    """The dotted scenario key a grid key names (a short form, or the key itself).

    >>> resolve_key("eps_orig"), resolve_key("local.k")
    ('local.eps_orig', 'local.k')
    """
    if key in SHORT_FORMS:
        return SHORT_FORMS[key]
    if not _KEY.match(key) or "." not in key:
        short = ", ".join(SHORT_FORMS)
        raise UsageError(
            f"unknown grid key {key!r} (a dotted scenario key such as 'local.eps_rev', or one of {short})"
        )
    return key


def _number(text: str, where: str) -> int | float:
    value = parse_value(text)
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise UsageError(f"{where}: {text!r} is not a finite number")
    return value


def parse_range(text: str, where: str) -> list[int | float]:
    """``START:STOP:STEP``, both ends included when reached; integers stay integers.

    >>> parse_range("0:1:0.25", "x")
    [0.0, 0.25, 0.5, 0.75, 1.0]
    >>> parse_range("100:500:200", "x")
    [100, 300, 500]
    """
    parts = text.split(":")
    if len(parts) != 3:
        raise UsageError(f"{where}: range {text!r} must be START:STOP:STEP")
    start, stop, step = (_number(p, where) for p in parts)
    if step <= 0:
        raise UsageError(f"{where}: range {text!r}: STEP must be > 0")
    if stop < start:
        raise UsageError(f"{where}: range {text!r} is empty ({start} > {stop})")
    n = math.floor((stop - start) / step + 1e-9) + 1
    if n > 100_000:
        raise UsageError(f"{where}: range {text!r} has {n} values; that is too many")
    if all(isinstance(v, int) for v in (start, stop, step)):
        return [start + i * step for i in range(n)]
    return [round(start + i * step, 12) for i in range(n)]


def parse_axis(text: str) -> Axis:
    """``KEY=V1,V2,...`` (values may be ranges ``START:STOP:STEP``) as an :class:`Axis`."""
    key, sep, rest = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise UsageError(f"grid={text!r}: expected KEY=V1,V2,...")
    where = f"grid={key}"
    resolved = resolve_key(key)
    if not rest.strip():
        raise UsageError(f"{where}: no values (expected {key}=V1,V2,...)")
    values: list[Any] = []
    for item in split_items(rest):
        if not item:
            raise UsageError(f"{where}: an empty value in {rest!r}")
        if re.fullmatch(r"[^\[\]\"':]+:[^\[\]\"':]+:[^\[\]\"':]+", item):
            values.extend(parse_range(item, where))
        else:
            values.append(parse_value(item))
    seen: set[str] = set()
    for v in values:
        canon = dumps(v)
        if canon in seen:
            raise UsageError(f"{where}: value {v!r} is listed twice")
        seen.add(canon)
    return Axis(resolved, tuple(values), key)


def parse_grid(texts: list[str]) -> list[Axis]:
    """Every ``--grid`` option, in order; a key named twice is an error."""
    axes = [parse_axis(t) for t in texts]
    keys = [a.key for a in axes]
    for k in keys:
        if keys.count(k) > 1:
            raise UsageError(f"grid key {k!r} is given more than once")
    return axes


def parse_seeds(text: str) -> tuple[int, ...]:
    """``A-B`` (inclusive), ``A``, or a comma-separated list of those."""
    seeds: list[int] = []
    for item in text.split(","):
        m = re.fullmatch(r"\s*(\d+)\s*(?:-\s*(\d+)\s*)?", item)
        if not m:
            raise UsageError(
                f"seeds={text!r}: expected A-B, A, or a list of them (seeds are whole numbers >= 0)"
            )
        a = int(m.group(1))
        b = a if m.group(2) is None else int(m.group(2))
        if b < a:
            raise UsageError(f"seeds={text!r}: empty range ({a} > {b})")
        seeds.extend(range(a, b + 1))
    if len(set(seeds)) != len(seeds):
        raise UsageError(f"seeds={text!r}: a seed is given more than once")
    return tuple(seeds)


def expand(axes: list[Axis], seeds: tuple[int, ...]) -> list[Point]:
    """Every combination of the grid values and the seeds, in a fixed order."""
    if not seeds:
        raise UsageError("seeds=(): no seeds")
    combos = itertools.product(*[[(a.key, v) for v in a.values] for a in axes])
    return [Point(tuple(combo), seed) for combo in combos for seed in seeds]

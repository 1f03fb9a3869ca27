"""The ``[local]`` table: a local 1D/2D experiment (thesis §4.6.1, §5.1).

Keys (all optional; ``scenarios/README.md`` has the full list):

- ``actions`` — ``"1d"`` (a1–a4), ``"2d"`` (a5–a8) or a list of action names. Default ``"1d"``.
  The dimension (1 or 2) picks the thesis' defaults for ``components``, ``eps_orig`` and
  ``eps_rev`` (§5.1); a list of names is 1D when it holds only a1–a4.
- ``steps`` — actions to execute (three per cycle), default 3000.
- ``predictors`` — names to run, default all of :data:`pathrev.predictors.NAMES`.
- ``censor`` — a predictor whose "will fail" refuses actions (see the Actor), default none.
- ``window`` — actions (steps) per point of the success-rate series, default 100: a window
  scores the scored actions among its steps (the thesis' x axis counts actions).
- ``logical`` — how the front and rear logical sensors combine their two sensors: ``"sum"``
  (default, 0–2046, what the thesis' 2D thresholds imply) or ``"mean"`` (0–1023); see
  :mod:`pathrev.environments.logical`.
- the predictors' parameters under the thesis' names: ``d_orig``, ``d_rev``, ``d_move``,
  ``eps_orig``, ``eps_rev``, ``eps_dest``, ``eps_move``, ``alpha``, ``components`` (indices or
  the names ``front``, ``rear``, ``left``, ``right``; ``"all"`` for every sensor),
  ``move_fraction``, ``regions``, ``sensor_max``, ``select``, ``k``, ``cluster``,
  ``cluster_gap``, ``join``, ``percentile``, ``on_unknown``, ``memory`` — see
  :class:`~pathrev.predictors.params.PredictorParams`. ``d_move``, ``eps_move``,
  ``move_fraction`` and ``cluster_gap`` may be ``"none"`` (TOML has no null).

>>> from pathrev.scenarios._table import Table
>>> spec = parse(Table({"actions": "2d", "eps_rev": 2000, "components": ["front", "left"]}, "x.toml", "local"))
>>> spec.actions, spec.dimension, spec.params.eps_rev, spec.params.eps_orig, spec.params.components
(('a5', 'a6', 'a7', 'a8'), 2, 2000.0, 10000.0, (0, 2))
>>> parse(Table({"eps_rev": -1}, "x.toml", "local"))
Traceback (most recent call last):
pathrev.errors.ScenarioError: x.toml: key 'local.eps_rev': a threshold must be >= 0 or inf, got -1
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from pathrev.environments.robot import LOGICAL_SENSORS
from pathrev.errors import ScenarioError
from pathrev.predictors.params import PredictorParams
from pathrev.scenarios._table import Table
from pathrev.theory.actions import ACTIONS, ACTIONS_1D, ACTIONS_2D

#: Default number of actions of a run.
STEPS = 3000
#: Default steps per window of the score series (one window per 100 steps).
WINDOW = 100
SHORTHANDS = {"1d": ACTIONS_1D, "2d": ACTIONS_2D}
#: The predictor parameters a ``[local]`` table may set.
PARAM_KEYS: tuple[str, ...] = tuple(f.name for f in fields(PredictorParams))


def _names():
    from pathrev.predictors import NAMES

    return tuple(NAMES)


@dataclass(frozen=True)
class LocalSpec:
    """A parsed ``[local]`` table."""

    actions: tuple[str, ...] = ACTIONS_1D
    dimension: int = 1
    steps: int = STEPS
    predictors: tuple[str, ...] = ()
    censor: str | None = None
    window: int = WINDOW
    logical: str = "sum"
    params: PredictorParams = field(default_factory=PredictorParams)


def _components(table: Table):
    value = table.raw("components")
    if value == "all":
        return None
    if not isinstance(value, list) or not value:
        raise table.error(
            "components", f'expected a list of sensor names or indices, or "all"; got {value!r}'
        )
    out = []
    for item in value:
        if isinstance(item, str) and item in LOGICAL_SENSORS:
            out.append(LOGICAL_SENSORS.index(item))
        elif (
            isinstance(item, int)
            and not isinstance(item, bool)
            and 0 <= item < len(LOGICAL_SENSORS)
        ):
            out.append(item)
        else:
            raise table.error(
                "components",
                f"unknown sensor {item!r} (known: {', '.join(LOGICAL_SENSORS)} or 0-3)",
            )
    return tuple(out)


def _number(table: Table, key: str):
    value = table.raw(key)
    if isinstance(value, str) and value.strip().lower() in ("inf", "infinity", "+inf"):
        return math.inf
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise table.error(key, f"expected a number, got {value!r}")
    return value


#: Parameters that ``"none"`` may unset (TOML has no null): the defaults that follow others.
_OPTIONAL_KEYS = ("d_move", "eps_move", "move_fraction", "cluster_gap")
#: Parameters given as names (metrics, selection and joining methods).
_STRING_KEYS = ("d_orig", "d_rev", "d_move", "select", "join", "on_unknown", "memory")


def from_table(data: dict, source: str) -> LocalSpec:
    """A ``[local]`` table given as a dict (e.g. a recording's), read and validated whole:
    an unknown key is an error naming ``source`` and the key."""
    table = Table(data, source, "local")
    spec = parse(table)
    table.done()
    return spec


def parse(table: Table) -> LocalSpec:
    """Read a ``[local]`` table into a :class:`LocalSpec`; errors name the file and key."""
    raw_actions = table.raw("actions", "1d")
    if isinstance(raw_actions, str):
        if raw_actions.lower() not in SHORTHANDS:
            raise table.error(
                "actions", f'expected "1d", "2d" or a list of action names, got {raw_actions!r}'
            )
        names = SHORTHANDS[raw_actions.lower()]
    else:
        names = tuple(table.strings("actions", choices=ACTIONS, nonempty=True))
        if len(set(names)) != len(names):
            raise table.error("actions", f"an action is listed twice in {list(names)!r}")
    dimension = 1 if set(names) <= set(ACTIONS_1D) else 2
    steps = table.integer("steps", STEPS, minimum=1)
    known = _names()
    predictors = tuple(table.strings("predictors", list(known), choices=known, nonempty=True))
    if len(set(predictors)) != len(predictors):
        raise table.error("predictors", f"a predictor is listed twice in {list(predictors)!r}")
    censor = table.raw("censor", None)
    if censor is not None:
        censor = table.string("censor", choices=known)
    window = table.integer("window", WINDOW, minimum=1)
    from pathrev.environments.logical import DEFAULT, DEFINITIONS

    logical = table.string("logical", DEFAULT, choices=DEFINITIONS)
    changes = {}
    for key in PARAM_KEYS:
        if not table.has(key):
            continue
        value = table.data[key]
        if key in _OPTIONAL_KEYS and isinstance(value, str) and value.lower() == "none":
            table.raw(key)
            changes[key] = None
        elif key == "components":
            changes[key] = _components(table)
        elif key in ("regions", "k"):
            changes[key] = table.integer(key, minimum=1)
        elif key == "cluster":
            changes[key] = table.boolean(key)
        elif key in _STRING_KEYS:
            changes[key] = table.string(key)
        else:
            changes[key] = _number(table, key)
    try:
        params = PredictorParams.thesis(dimension, **changes)
    except (ValueError, TypeError) as exc:
        message = str(exc)
        for key in changes:
            if message.startswith(f"{key}: "):
                raise table.error(key, message[len(key) + 2 :]) from None
            if key in message.split(" ")[:3] or message.split(" must")[0] == key:
                raise table.error(key, message) from None
        raise ScenarioError(f"{table.source}: [local]: {message}") from None
    return LocalSpec(
        actions=tuple(names),
        dimension=dimension,
        steps=steps,
        predictors=predictors,
        censor=censor,
        window=window,
        logical=logical,
        params=params,
    )

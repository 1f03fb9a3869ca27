"""The ``[local]`` table: a local 1D/2D experiment (thesis §4.6.1, §5.1).

Keys (all optional; ``scenarios/README.md`` has the full list):

- ``actions`` — ``"1d"`` (a1–a4), ``"2d"`` (a5–a8), a list of action names, or ``"wheels"``:
  continuous actions, random relative wheel moves (thesis §6, further work 2). Default
  ``"1d"``. The dimension (1 or 2) picks the thesis' defaults for ``components``, ``eps_orig``
  and ``eps_rev`` (§5.1); a list of names is 1D when it holds only a1–a4, wheel moves are 2D.
- ``move_range`` — with ``"wheels"`` only: ``[low, high]``, the whole pulses each wheel's
  random move is drawn from, uniformly and independently for the two wheels. Default
  :data:`MOVE_RANGE`. Beyond the robot's limit
  (:data:`~pathrev.environments.robot.MAX_MOVE_PULSES`) it is refused.
- ``eps_act`` — with ``"wheels"`` only: the action threshold in pulses (``d_act`` is the
  Euclidean distance of the wheel travels, :class:`~pathrev.theory.actions.WheelDistance`):
  an experience of the move ``a'`` answers a query about ``a`` when ``d_act(a, a') <=
  eps_act``. A number ``>= 0`` or ``"inf"``; default :data:`EPS_ACT`.
- ``steps`` — actions to execute (three per cycle), default 3000.
- ``predictors`` — names to run, default all of :data:`pathrev.predictors.NAMES`.
- ``censor`` — a predictor whose "will fail" refuses actions (see the Actor), default none.
- ``window`` — actions (steps) per point of the success-rate series, default 100: a window
  scores the scored actions among its steps (the thesis' x axis counts actions).
- ``logical`` — how the front and rear logical sensors combine their two sensors: ``"sum"``
  (default, 0–2046, what the thesis' 2D thresholds imply) or ``"mean"`` (0–1023); see
  :mod:`pathrev.experiments.sensors`.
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

Continuous actions:

>>> table = {"actions": "wheels", "move_range": [-250, 250], "eps_act": 60}
>>> spec = parse(Table(table, "x.toml", "local"))
>>> spec.continuous, spec.move_range, spec.space.eps, spec.dimension
(True, (-250, 250), 60.0, 2)
>>> parse(Table({"actions": "wheels", "move_range": [0, 2000000]}, "x.toml", "local"))
Traceback (most recent call last):
pathrev.errors.ScenarioError: x.toml: key 'local.move_range': a wheel move of 2000000 pulses is beyond the robot's limit of 1048576
>>> parse(Table({"actions": "2d", "eps_act": 50}, "x.toml", "local"))
Traceback (most recent call last):
pathrev.errors.ScenarioError: x.toml: key 'local.eps_act': only continuous actions (actions = "wheels") have an action threshold; discrete ones match by name
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from pathrev.environments.robot import LOGICAL_SENSORS, MAX_MOVE_PULSES
from pathrev.errors import ScenarioError
from pathrev.predictors.params import PredictorParams
from pathrev.scenarios._table import Table
from pathrev.theory.actions import ACTIONS, ACTIONS_1D, ACTIONS_2D, Discrete, WheelMoves

#: Default number of actions of a run.
STEPS = 3000
#: Default steps per window of the score series (one window per 100 steps).
WINDOW = 100
SHORTHANDS = {"1d": ACTIONS_1D, "2d": ACTIONS_2D}
#: The value of ``actions`` for continuous actions: random relative wheel moves.
WHEELS = "wheels"
#: Default ``move_range`` of continuous actions, pulses per wheel: local-2d-continuous.toml's,
#: which says why.
MOVE_RANGE = (-500, 500)
#: The action keys a replay may change: the threshold, not the moves that were made.
REPLAY_ACTION_KEYS: tuple[str, ...] = ("eps_act",)
#: Default ``eps_act`` of continuous actions, pulses: local-2d-continuous.toml's.
EPS_ACT = 250.0
#: The predictor parameters a ``[local]`` table may set.
PARAM_KEYS: tuple[str, ...] = tuple(f.name for f in fields(PredictorParams))


def _names():
    from pathrev.predictors import NAMES

    return tuple(NAMES)


@dataclass(frozen=True)
class LocalSpec:
    """A parsed ``[local]`` table.

    ``actions`` names the discrete actions (empty for continuous ones); ``space`` is the
    action space the predictors match actions in (:class:`~pathrev.theory.actions.Discrete`
    or :class:`~pathrev.theory.actions.WheelMoves`); ``move_range`` the range of each wheel's
    random move (continuous actions only).
    """

    actions: tuple[str, ...] = ACTIONS_1D
    dimension: int = 1
    steps: int = STEPS
    predictors: tuple[str, ...] = ()
    censor: str | None = None
    window: int = WINDOW
    logical: str = "sum"
    params: PredictorParams = field(default_factory=PredictorParams)
    space: Discrete | WheelMoves = field(default_factory=lambda: Discrete.thesis(ACTIONS_1D))
    move_range: tuple[int, int] | None = None

    @property
    def continuous(self) -> bool:
        """Whether the actions are random wheel moves (``actions = "wheels"``)."""
        return self.move_range is not None

    def choices(self):
        """What the Actor draws from: the named actions, or the random wheel moves."""
        from pathrev.experiments.actor import RandomMoves
        from pathrev.theory.actions import actions as named

        if self.move_range is not None:
            return RandomMoves(*self.move_range)
        return named(self.actions)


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


def parse(table: Table) -> LocalSpec:
    """Read a ``[local]`` table into a :class:`LocalSpec`; errors name the file and key."""
    raw_actions = table.raw("actions", "1d")
    wheels = isinstance(raw_actions, str) and raw_actions.lower() == WHEELS
    if wheels:
        names: tuple[str, ...] = ()
    elif isinstance(raw_actions, str):
        if raw_actions.lower() not in SHORTHANDS:
            raise table.error(
                "actions",
                f'expected "1d", "2d", "wheels" or a list of action names, got {raw_actions!r}',
            )
        names = SHORTHANDS[raw_actions.lower()]
    else:
        names = tuple(table.strings("actions", choices=ACTIONS, nonempty=True))
        if len(set(names)) != len(names):
            raise table.error("actions", f"an action is listed twice in {list(names)!r}")
    dimension = 2 if wheels else 1 if set(names) <= set(ACTIONS_1D) else 2
    if wheels:
        move_range = _move_range(table)
        eps_act = _eps_act(table)
        space: Discrete | WheelMoves = WheelMoves(limit=MAX_MOVE_PULSES, eps=eps_act)
    else:
        for key in ("move_range", "eps_act"):
            if table.has(key):
                table.raw(key)
                raise table.error(
                    key,
                    f'only continuous actions (actions = "{WHEELS}") have '
                    + ("a move range" if key == "move_range" else "an action threshold")
                    + "; discrete ones match by name",
                )
        move_range = None
        space = Discrete.thesis(names)
    steps = table.integer("steps", STEPS, minimum=1)
    known = _names()
    predictors = tuple(table.strings("predictors", list(known), choices=known, nonempty=True))
    if len(set(predictors)) != len(predictors):
        raise table.error("predictors", f"a predictor is listed twice in {list(predictors)!r}")
    censor = table.raw("censor", None)
    if censor is not None:
        censor = table.string("censor", choices=known)
    window = table.integer("window", WINDOW, minimum=1)
    from pathrev.experiments.sensors import DEFAULT, DEFINITIONS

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
        space=space,
        move_range=move_range,
    )


def _move_range(table: Table) -> tuple[int, int]:
    """``move_range``: ``[low, high]`` whole pulses, ``low <= high``, within the robot's limit."""
    value = table.raw("move_range", list(MOVE_RANGE))
    if (
        not isinstance(value, list)
        or len(value) != 2
        or not all(isinstance(v, int) and not isinstance(v, bool) for v in value)
    ):
        raise table.error(
            "move_range", f"expected [low, high], two whole numbers of pulses, got {value!r}"
        )
    low, high = value
    for v in (low, high):
        if abs(v) > MAX_MOVE_PULSES:
            raise table.error(
                "move_range",
                f"a wheel move of {v} pulses is beyond the robot's limit of {MAX_MOVE_PULSES}",
            )
    if low > high:
        raise table.error("move_range", f"low must be <= high, got {value!r}")
    if low == high == 0:
        raise table.error("move_range", "[0, 0] draws only the null move")
    return (low, high)


def _eps_act(table: Table) -> float:
    """``eps_act``: pulses, ``>= 0`` or ``"inf"``."""
    if not table.has("eps_act"):
        return EPS_ACT
    value = _number(table, "eps_act")
    if math.isnan(value) or value < 0:
        raise table.error("eps_act", f"a threshold must be >= 0 or inf, got {value!r}")
    return float(value)

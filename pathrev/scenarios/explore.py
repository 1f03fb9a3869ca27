"""The ``[explore]`` table: the global reversibility explorer (thesis §4.6.2, §5.2).

>>> from pathrev.scenarios._table import Table
>>> spec = parse(Table({"runs": 50, "eps_back_path": 400}, "box.toml", "explore"))
>>> spec.runs, spec.continuous, spec.max_move_mm, spec.eps_local, spec.eps_back_path
(50, True, 200.0, 150.0, 400.0)
>>> spec = parse(Table({"actions": ["a5", "a6", "a7", "a8"]}, "box.toml", "explore"))
>>> spec.continuous, spec.space().names
(False, ('a5', 'a6', 'a7', 'a8'))
>>> parse(Table({"max_move_mm": 0}, "box.toml", "explore"))
Traceback (most recent call last):
pathrev.errors.ScenarioError: box.toml: key 'explore.max_move_mm': must be > 0 (the longest straight move of a steered action), got 0
>>> spec = parse(Table({"predefined": [{"name": "wall", "sequence": ["a5", "a5"]}]}, "w.toml", "explore"))
>>> spec.predefined[0].prefixes()
(('a5',), ('a5', 'a5'))
>>> parse(Table({"components": ["front", "rear"]}, "box.toml", "explore")).components
(0, 1)
>>> parse(Table({"p_novel": 1.5}, "box.toml", "explore"))
Traceback (most recent call last):
pathrev.errors.ScenarioError: box.toml: key 'explore.p_novel': must be <= 1, got 1.5

Keys (all optional; see ``scenarios/README.md``):

- ``actions`` — the thesis' discrete actions the explorer may append to a sequence (the 2D set
  ``a5``..``a8``, thesis §4.6.2). Each needs its counter-action for the reverse path. Given,
  the session explores with these actions only; left out (the default), the directed strategy
  steers with continuous wheel moves (:mod:`pathrev.explorer.strategies`), and the thesis'
  walk (``strategy = "thesis"``) and ``weights`` still use ``a5``..``a8``.
- ``max_move_mm`` — continuous actions: the longest move of a steered action, mm of the
  centre's travel (default 200; > 0, within the robot's wheel limit).
- ``eps_act`` — continuous actions: the action metric's threshold, in pulses of wheel travel
  (default 20, >= 0): an action is novel at a node when no child's action lies within it.
- ``predictor_eps_act`` — steered wheel moves: the threshold by which the local predictor
  matches a query's move with the moves of its experiences (pulses, >= 0 or ``"inf"``;
  default 2000). Novelty wants a fine threshold (two moves 20 pulses apart end 2 mm apart),
  prediction a coarse one: few steered moves fall within 20 pulses of a move tried from a
  similar state, so a predictor on ``eps_act`` mostly abstains (docs/design.md, D20). It
  only changes what the predictor answers (and, with ``censor``, what is censored), never
  the tree otherwise. Ignored with discrete ``actions`` and by the thesis walk, whose actions
  match by name (as ``eps_act`` and ``max_move_mm`` are ignored there).
- ``weights`` — one relative weight per action, used when a novel action is drawn
  (default uniform). The thesis says only "pseudo-random"; the default box weighs the
  forward step higher so that sequences leave HOME's corner.
- ``runs`` — random runs of a session (default 1000; ``--runs`` overrides). May be 0 when the
  scenario has predefined runs.
- ``p_novel`` — at each node of the walk from HOME, the probability of trying an action not
  yet tried there instead of following a known child (default 0.05). A run ends at its first
  novel action, so every run but those that reach ``max_depth`` tests a new sequence.
- ``follow`` — how a known child is picked: ``"subtree"`` (default), in proportion to the
  size of its subtree, so walks deepen the paths already explored instead of spreading over
  short ones; ``"weights"``, by the action weights.
- ``max_depth`` — the longest sequence a random run may test (default 64,
  :data:`DEFAULT_MAX_DEPTH`).
- ``d_rev``, ``components`` — the (hemi)metric on logical-sensor states that both tests use
  (default ``"euclidean"`` over ``"all"`` four sensors; or a list of ``front``, ``rear``,
  ``left``, ``right``, or their indices 0..3).
- ``eps_local`` — the threshold of the local test: the state after the last action and its
  counter-action against the state before that action (default 150).
- ``eps_back_path`` — the threshold of the back-path test: the state at the end of the whole
  trivial reverse path against the HOME state of that run (default 150).
- ``territorial`` — never extend a sequence known to be irreversible (default false;
  ``--territorial`` turns it on).
- ``[[explore.predefined]]`` — runs along a fixed path (Fig. 16–18): ``name``,
  ``sequence`` (action names: thesis actions, or wheel moves ``"(left,right)"`` in pulses) and ``repeat`` (default 1). Every prefix of the path is one run;
  predefined runs come before the random ones.

The thresholds are not the thesis' 2D value (2200 in raw sensor units), decided here: the
simulated sensors read their baselines (33–70) away from walls and rise steeply within
~60 mm, so a Euclidean distance over four sensors stays near ~2000 at most and 2200 would
accept every test. On the default box, tests with no contact stay below ~90 (sensor noise),
while a last action that hit a wall gives a median of ~350: 150 separates the two.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any

from pathrev.environments.robot import kinematics as _robot
from pathrev.scenarios._table import Table
from pathrev.theory.actions import (
    ACTIONS,
    ACTIONS_2D,
    COUNTERS,
    Discrete,
    Kinematics,
    WheelMoves,
    parse_move,
)
from pathrev.theory.metrics import Distance, distance

#: Defaults of the ``[explore]`` table.
DEFAULT_RUNS = 1000
DEFAULT_P_NOVEL = 0.05
DEFAULT_MAX_DEPTH = 64
DEFAULT_EPS = 150.0
#: Continuous actions: the longest steered move (mm) and the action threshold (pulses).
DEFAULT_MAX_MOVE_MM = 200.0
DEFAULT_EPS_ACT = 20.0
#: Default ``predictor_eps_act``, pulses: the predictor's coarser action threshold (D20).
DEFAULT_PREDICTOR_EPS_ACT = 2000.0
#: How a walk picks among known children: in proportion to their subtrees, or to ``weights``.
FOLLOW = ("subtree", "weights")
#: The explorer's strategies (:mod:`pathrev.explorer.strategies`); the first is the default.
STRATEGIES = ("directed", "thesis")
#: The explorer's local predictors (:data:`pathrev.predictors.NAMES`, kept in step by a test).
PREDICTORS = ("IRR", "REW", "REW2", "RL", "RL2", "RND", "IRR-strong", "MAJ")


@dataclass(frozen=True)
class DirectedParams:
    """The directed strategy's parameters, the ``[explore.directed]`` table.

    Lengths and costs in mm (``turn_cost`` per radian, ``depth_cost`` per action); see
    :mod:`pathrev.explorer.strategies` for what each does. The defaults suit the Khepera's
    16 mm steps and 35° turns: a wall radius of about one step, a margin of five.
    The rest are for continuous actions only (:class:`~pathrev.explorer.strategies.Steered`):
    ``clearance`` (mm a steered path keeps from a known wall point), ``ahead`` (mm ahead of a
    contact's centre its wall point is put), ``probe`` (mm within which a node may still probe
    a contact), ``arc_deg`` (the largest bearing one arc steers to; beyond it the robot turns
    in place), ``travel_cost`` (mm per mm of the sequence's travel from HOME), ``frontier``
    (the share of targets drawn beyond the sparse edge of the known end points) and
    ``spread`` (mm: the radius within which end points count as a node's crowd),
    ``novel_tries`` (how many targets are drawn in the box for a novel one), ``reach`` (mm:
    the radius within which an end point makes a target known, and a wall point confirms a
    contact) and ``resolve`` (the share of targets put on an unconfirmed contact); ``scout``
    (mm: how far a move may go from the end points whose sensors read no wall, below
    ``quiet``; 0, the default, leaves moves whole).

    >>> DirectedParams(candidates=0)
    Traceback (most recent call last):
    ValueError: candidates must be an integer >= 1, got 0
    """

    margin: float = 80.0
    wall_radius: float = 15.0
    turn_cost: float = 26.5
    depth_cost: float = 0.5
    back_path_cost: float = 0.0
    candidates: int = 4
    hazard_limit: int = 2
    hazard_rate: float = 0.25
    clearance: float = 12.0
    probe: float = 40.0
    arc_deg: float = 60.0
    travel_cost: float = 0.3
    frontier: float = 0.2
    spread: float = 40.0
    ahead: float = 20.0
    novel_tries: int = 8
    reach: float = 25.0
    resolve: float = 0.3
    scout: float = 0.0
    quiet: float = 120.0

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name in ("candidates", "hazard_limit", "novel_tries"):
                low = 1 if f.name == "candidates" else 0
                if isinstance(v, bool) or not isinstance(v, int) or v < low:
                    raise ValueError(f"{f.name} must be an integer >= {low}, got {v!r}")
            elif f.name in ("hazard_rate", "frontier", "resolve") and not (isinstance(v, int | float) and 0 <= v <= 1):
                raise ValueError(f"{f.name} must be a number from 0 to 1, got {v!r}")
            elif isinstance(v, bool) or not isinstance(v, int | float) or not 0 <= v < math.inf:
                raise ValueError(f"{f.name} must be a finite number >= 0, got {v!r}")


@dataclass(frozen=True)
class PredefinedRun:
    """A fixed path from HOME; each of its prefixes is tested by one run (Fig. 16–18)."""

    name: str
    sequence: tuple[str, ...]
    repeat: int = 1

    def prefixes(self) -> tuple[tuple[str, ...], ...]:
        """Every non-empty prefix of the path, shortest first, ``repeat`` times over."""
        one = tuple(self.sequence[:k] for k in range(1, len(self.sequence) + 1))
        return one * self.repeat


@dataclass(frozen=True)
class ExploreSpec:
    """The explorer's settings, validated."""

    actions: tuple[str, ...] = ACTIONS_2D
    weights: tuple[float, ...] | None = None
    runs: int = DEFAULT_RUNS
    p_novel: float = DEFAULT_P_NOVEL
    follow: str = "subtree"
    max_depth: int = DEFAULT_MAX_DEPTH
    d_rev: str = "euclidean"
    components: tuple[int, ...] | None = None
    eps_local: float = DEFAULT_EPS
    eps_back_path: float = DEFAULT_EPS
    territorial: bool = False
    predefined: tuple[PredefinedRun, ...] = field(default=())
    strategy: str = "directed"
    directed: DirectedParams = field(default_factory=DirectedParams)
    predictor: str = "IRR"
    censor: bool = False
    continuous: bool = True
    max_move_mm: float = DEFAULT_MAX_MOVE_MM
    eps_act: float = DEFAULT_EPS_ACT
    predictor_eps_act: float = DEFAULT_PREDICTOR_EPS_ACT
    kinematics: Kinematics = field(default_factory=_robot)
    #: The action space an environment declares (not a scenario key; :meth:`declared_by`).
    declared: Any = field(default=None, compare=False)

    def space(self) -> Any:
        """The session's action space: the one the environment declares; else wheel moves
        within the robot's limit (continuous), or the thesis' discrete ``actions`` with their
        counters."""
        if self.declared is not None:
            return self.declared
        if self.continuous:
            return WheelMoves(limit=self.kinematics.limit, eps=self.eps_act)
        return Discrete.thesis(self.actions)

    def predictor_space(self) -> Any:
        """The action space the local predictor is given: :meth:`space`, with
        ``predictor_eps_act`` as its threshold when the strategy steers wheel moves.

        Discrete actions match by name, and so do the thesis walk's ``a5``..``a8`` (at
        ``eps_act``, each is its own action, as in the thesis): a coarse threshold would make
        them one."""
        space = self.space()
        if not isinstance(space, WheelMoves) or self.strategy == "thesis":
            return space
        return replace(space, eps=self.predictor_eps_act)

    def declared_by(self, space: Any, motion: Kinematics | None = None) -> ExploreSpec:
        """The settings for an environment that declares its action ``space`` (and, maybe, its
        ``motion`` model): a discrete space's named actions replace ``actions`` (drawn
        uniformly: the scenario's ``weights`` are for its own actions); a continuous space
        needs the motion model, which replaces ``kinematics``.

        A space pathrev cannot use is a ``TypeError`` naming it.

        >>> from pathrev.theory.actions import Action
        >>> space = Discrete((Action("up"), Action("down")), {"up": "down", "down": "up"})
        >>> spec = ExploreSpec().declared_by(space)
        >>> spec.actions, spec.continuous, spec.space() is space
        (('up', 'down'), False, True)
        >>> ExploreSpec().declared_by(WheelMoves(100))
        Traceback (most recent call last):
        TypeError: actions: the continuous space WheelMoves(limit=100, eps=0.0) needs the environment's motion model (motion = Kinematics(...))
        """

        for key in ("continuous", "parse", "undo", "near"):
            if not hasattr(space, key):
                raise TypeError(
                    f"actions: {space!r} is not an action space (it has no {key!r}; "
                    "use pathrev.theory.actions.Discrete or WheelMoves)"
                )
        if space.continuous:
            if not isinstance(motion, Kinematics):
                raise TypeError(
                    f"actions: the continuous space {space!r} needs the environment's motion "
                    "model (motion = Kinematics(...))"
                )
            return replace(self, continuous=True, kinematics=motion, declared=space)
        names = tuple(getattr(space, "names", ()) or ())
        if not names or not all(isinstance(n, str) for n in names):
            raise TypeError(
                f"actions: the discrete space {space!r} must name its actions (names)"
            )
        out = replace(self, actions=names, weights=None, continuous=False, declared=space)
        if motion is not None:
            out = replace(out, kinematics=motion)
        return out

    def action_weights(self) -> tuple[float, ...]:
        """The relative weight of each action when a novel one is drawn (uniform by default)."""
        return self.weights if self.weights is not None else (1.0,) * len(self.actions)

    def metric(self) -> Distance:
        """The (hemi)metric ``d_rev`` both tests use."""
        return distance(self.d_rev, self.components)

    def predictor_params(self):
        """The explorer's local predictor's parameters: its reversibility is the local test's.

        ``d_rev``, ``components`` and ``eps_rev = eps_local`` are the local test's, so that
        the predictor learns exactly what the local test measures; the rest are
        :class:`~pathrev.predictors.params.PredictorParams`' defaults (the 5 nearest
        experiences within ``eps_orig = 1000``, their median; abstain when nothing applies).
        """
        from pathrev.predictors.params import PredictorParams

        return PredictorParams(d_rev=self.d_rev, eps_rev=self.eps_local, components=self.components)


def _action_names(table: Table, key: str, default) -> tuple[str, ...]:
    names = table.strings(key, default, choices=ACTIONS, nonempty=True)
    for n in names:
        table.check(key, n in COUNTERS, f"action {n!r} has no counter-action")
    return tuple(names)


def _sequence(table: Table, kin: Kinematics) -> tuple[str, ...]:
    """A predefined path: thesis actions or wheel moves ``"(left,right)"`` within the limit."""
    raw = table.raw("sequence", None)
    ok = isinstance(raw, list) and bool(raw) and all(isinstance(n, str) for n in raw)
    table.check("sequence", ok, f"expected a non-empty list of action names, got {raw!r}")
    out = []
    for n in raw:
        try:
            act = parse_move(n)
        except ValueError as e:
            table.check("sequence", False, str(e))
        table.check("sequence", n not in ACTIONS or n in COUNTERS, f"action {n!r} has no counter-action")
        table.check(
            "sequence",
            WheelMoves(kin.limit).contains(act),
            f"action {n}: a wheel move beyond the robot's limit of {kin.limit} pulses",
        )
        out.append(act.name)
    return tuple(out)


def parse(table: Table, kinematics: Kinematics | None = None) -> ExploreSpec:
    """Read an ``[explore]`` table into an :class:`ExploreSpec`.

    ``kinematics`` is the robot's motion model (default the Khepera II's), against whose wheel
    limit ``max_move_mm`` and predefined moves are checked.
    """
    kin = kinematics or _robot()
    continuous = table.raw("actions", None) is None
    actions = _action_names(table, "actions", list(ACTIONS_2D))
    table.check("actions", len(set(actions)) == len(actions), f"repeated action in {list(actions)}")
    weights = table.numbers("weights", None, minimum=0)
    if weights is not None:
        table.check(
            "weights",
            len(weights) == len(actions),
            f"expected one weight per action ({len(actions)}), got {len(weights)}",
        )
        table.check("weights", sum(weights) > 0, "at least one weight must be > 0")
        weights = tuple(weights)
    runs = table.integer("runs", DEFAULT_RUNS, minimum=0)
    p_novel = table.number("p_novel", DEFAULT_P_NOVEL, minimum=0, maximum=1)
    table.check("p_novel", p_novel > 0, "must be > 0 (a run must be able to try something new)")
    follow = table.string("follow", "subtree", choices=FOLLOW)
    max_depth = table.integer("max_depth", DEFAULT_MAX_DEPTH, minimum=1)
    d_rev = table.string("d_rev", "euclidean")
    components = table.raw("components", None)
    if components == "all":
        components = None
    if components is not None:
        names = {"front": 0, "rear": 1, "left": 2, "right": 3}
        ok = isinstance(components, list) and bool(components)
        out = []
        for c in components if ok else ():
            if isinstance(c, str) and c in names:
                out.append(names[c])
            elif isinstance(c, int) and not isinstance(c, bool) and 0 <= c < 4:
                out.append(c)
            else:
                ok = False
        table.check(
            "components",
            ok,
            f'expected "all" or a list of front, rear, left, right (or 0..3), got {components!r}',
        )
        components = tuple(out)
    table.convert("d_rev", lambda name: distance(name, components), d_rev)
    eps_local = table.number("eps_local", DEFAULT_EPS, minimum=0)
    eps_back_path = table.number("eps_back_path", DEFAULT_EPS, minimum=0)
    territorial = table.boolean("territorial", False)
    predefined = []
    for t in table.tables("predefined"):
        name = t.string("name")
        seq = _sequence(t, kin)
        repeat = t.integer("repeat", 1, minimum=1)
        t.done()
        predefined.append(PredefinedRun(name, tuple(seq), repeat))
    names = [p.name for p in predefined]
    table.check(
        "predefined", len(set(names)) == len(names), f"repeated predefined run name in {names}"
    )
    strategy = table.string("strategy", STRATEGIES[0], choices=STRATEGIES)
    predictor = table.string("predictor", "IRR", choices=PREDICTORS)
    censor = table.boolean("censor", False)
    max_move = table.number("max_move_mm", DEFAULT_MAX_MOVE_MM)
    table.check(
        "max_move_mm",
        max_move > 0,
        f"must be > 0 (the longest straight move of a steered action), got {max_move:g}",
    )
    # The steered move's wheels: the straight part plus, at most, half a turn each way.
    pulses = (max_move + math.pi * kin.wheel_base_mm / 2) / kin.mm_per_pulse
    table.check(
        "max_move_mm",
        pulses <= kin.limit,
        f"{max_move:g} mm needs wheel moves of {pulses:.0f} pulses, beyond the robot's limit "
        f"of {kin.limit}",
    )
    eps_act = table.number("eps_act", DEFAULT_EPS_ACT)
    table.check("eps_act", eps_act >= 0, f"must be >= 0 (pulses of wheel travel), got {eps_act:g}")
    predictor_eps_act = table.number("predictor_eps_act", DEFAULT_PREDICTOR_EPS_ACT)
    table.check(
        "predictor_eps_act",
        predictor_eps_act >= 0,
        f"must be >= 0 (pulses of wheel travel) or \"inf\", got {predictor_eps_act:g}",
    )
    directed = DirectedParams()
    t = table.table("directed")
    if t is not None:
        table.check("directed", isinstance(t.data, dict), "expected a table ([explore.directed])")
        values = {}
        for f in fields(DirectedParams):
            default = getattr(directed, f.name)
            if f.name in ("candidates", "hazard_limit", "novel_tries"):
                values[f.name] = t.integer(
                    f.name, default, minimum=1 if f.name == "candidates" else 0
                )
            else:
                values[f.name] = t.number(
                    f.name, default, minimum=0, maximum=1 if f.name in ("hazard_rate", "frontier", "resolve") else None
                )
                t.check(f.name, values[f.name] < math.inf, "must be finite")
        t.done()
        directed = DirectedParams(**values)
    table.check("runs", runs > 0 or predefined, "must be >= 1 when there are no predefined runs")
    return ExploreSpec(
        actions=actions,
        weights=weights,
        runs=runs,
        p_novel=p_novel,
        follow=follow,
        max_depth=max_depth,
        d_rev=d_rev,
        components=components,
        eps_local=eps_local,
        eps_back_path=eps_back_path,
        territorial=territorial,
        predefined=tuple(predefined),
        strategy=strategy,
        directed=directed,
        predictor=predictor,
        censor=censor,
        continuous=continuous,
        max_move_mm=max_move,
        eps_act=eps_act,
        predictor_eps_act=predictor_eps_act,
        kinematics=kin,
    )

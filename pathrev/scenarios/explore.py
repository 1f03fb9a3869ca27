"""The ``[explore]`` table: the global reversibility explorer (thesis §4.6.2, §5.2).

>>> from pathrev.scenarios._table import Table
>>> spec = parse(Table({"runs": 50, "eps_back_path": 400}, "box.toml", "explore"))
>>> spec.runs, spec.actions, spec.eps_local, spec.eps_back_path
(50, ('a5', 'a6', 'a7', 'a8'), 150.0, 400.0)
>>> spec = parse(Table({"predefined": [{"name": "wall", "sequence": ["a5", "a5"]}]}, "w.toml", "explore"))
>>> spec.predefined[0].prefixes()
(('a5',), ('a5', 'a5'))
>>> parse(Table({"components": ["front", "rear"]}, "box.toml", "explore")).components
(0, 1)
>>> parse(Table({"p_novel": 1.5}, "box.toml", "explore"))
Traceback (most recent call last):
pathrev.errors.ScenarioError: box.toml: key 'explore.p_novel': must be <= 1, got 1.5

Keys (all optional; see ``scenarios/README.md``):

- ``actions`` — the actions the explorer may append to a sequence (default the 2D set
  ``a5``..``a8``, thesis §4.6.2). Each needs its counter-action for the reverse path.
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
  ``sequence`` (action names) and ``repeat`` (default 1). Every prefix of the path is one run;
  predefined runs come before the random ones.

The thresholds are not the thesis' 2D value (2200 in raw sensor units), decided here: the
simulated sensors read their baselines (33–70) away from walls and rise steeply within
~60 mm, so a Euclidean distance over four sensors stays near ~2000 at most and 2200 would
accept every test. On the default box, tests with no contact stay below ~90 (sensor noise),
while a last action that hit a wall gives a median of ~350: 150 separates the two.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from pathrev.scenarios._table import Table
from pathrev.theory.actions import ACTIONS, ACTIONS_2D, COUNTERS
from pathrev.theory.metrics import Distance, distance

#: Defaults of the ``[explore]`` table.
DEFAULT_RUNS = 1000
DEFAULT_P_NOVEL = 0.05
DEFAULT_MAX_DEPTH = 64
DEFAULT_EPS = 150.0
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

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name in ("candidates", "hazard_limit"):
                low = 1 if f.name == "candidates" else 0
                if isinstance(v, bool) or not isinstance(v, int) or v < low:
                    raise ValueError(f"{f.name} must be an integer >= {low}, got {v!r}")
            elif f.name == "hazard_rate" and not (isinstance(v, int | float) and 0 <= v <= 1):
                raise ValueError(f"hazard_rate must be a number from 0 to 1, got {v!r}")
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


def parse(table: Table) -> ExploreSpec:
    """Read an ``[explore]`` table into an :class:`ExploreSpec`."""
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
        seq = t.strings("sequence", choices=ACTIONS, nonempty=True)
        for n in seq:
            t.check("sequence", n in COUNTERS, f"action {n!r} has no counter-action")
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
    directed = DirectedParams()
    t = table.table("directed")
    if t is not None:
        table.check("directed", isinstance(t.data, dict), "expected a table ([explore.directed])")
        values = {}
        for f in fields(DirectedParams):
            default = getattr(directed, f.name)
            if f.name in ("candidates", "hazard_limit"):
                values[f.name] = t.integer(
                    f.name, default, minimum=1 if f.name == "candidates" else 0
                )
            else:
                values[f.name] = t.number(
                    f.name, default, minimum=0, maximum=1 if f.name == "hazard_rate" else None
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
    )

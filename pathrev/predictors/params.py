"""The predictors' parameters, under the thesis' names (§3.5, §3.6, §4.2, §5.1).

The defaults are the thesis' 1D setup (§5.1): Euclidean metrics over the front and rear
sensors, ``eps_orig = 1000``, ``eps_rev = 100``, ``eps_dest = inf``, ``alpha = 0.1``, 6 regions
per logical sensor. :meth:`PredictorParams.thesis` gives the 1D or 2D setup.

>>> p = PredictorParams()
>>> p.components, p.eps_orig, p.eps_rev, p.move_metric, p.move_threshold
((0, 1), 1000.0, 100.0, 'euclidean', 100.0)
>>> PredictorParams.thesis(2).eps_rev
2200.0
>>> PredictorParams(join="mode")
Traceback (most recent call last):
ValueError: unknown join 'mode' (known: percentile, mean, median)
>>> PredictorParams(eps_rev=-3)
Traceback (most recent call last):
ValueError: eps_rev: a threshold must be >= 0 or inf, got -3
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

from pathrev.theory.metrics import DISTANCES, threshold

#: Metrics the nearest-experience index supports for ``d_orig`` (Minkowski p = 2 and p = 1).
ORIG_METRICS: tuple[str, ...] = ("euclidean", "manhattan")
#: How experiences are selected among those with ``d_orig(S, s0) <= eps_orig`` (§4.2.2).
SELECTS: tuple[str, ...] = ("nearest", "within", "count")
#: How the selected values are joined into ``v_prediction`` (§4.2.2).
JOINS: tuple[str, ...] = ("percentile", "mean", "median")
#: What to answer when nothing is known (§4.2.1 step 2, §4.2.2 step 2).
UNKNOWNS: tuple[str, ...] = ("abstain", "random")
#: The nearest-experience search: the spatial index, or the plain scan it is checked against.
MEMORIES: tuple[str, ...] = ("indexed", "linear")


def _choice(name: str, value, known: tuple[str, ...]) -> None:
    if value not in known:
        raise ValueError(f"unknown {name} {value!r} (known: {', '.join(known)})")


def _threshold(name: str, value) -> float:
    try:
        return threshold(value)
    except ValueError as e:
        raise ValueError(f"{name}: {e}") from None


def _int(name: str, value, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
    return value


@dataclass(frozen=True)
class PredictorParams:
    """Parameters shared by all predictors; each predictor reads the ones it uses.

    - ``d_orig``, ``eps_orig``: which experiences apply to a state, ``d_orig(S, s0) <=
      eps_orig`` (a metric: ``"euclidean"`` or ``"manhattan"``).
    - ``d_rev``, ``eps_rev``: whether a reversibility holds, ``d_rev(s0, s2) <= eps_rev``
      (any (hemi)metric of :data:`pathrev.theory.metrics.DISTANCES`).
    - ``eps_dest``: must stay ``inf`` — the intermediate state ``s1`` of the reversibility a
      prediction would compare with is not known before the action is made, so a finite
      ``eps_dest`` cannot be applied (the thesis uses ``inf`` throughout, §4.6.1).
    - ``d_move``, ``eps_move``: the strong-holding test of §3.6 (IRR-strong); ``None`` means
      the same as ``d_rev`` / ``eps_rev``, the thesis' suggestion. Something moved when the
      sensors did (``d_move(s0, s1) > eps_move`` or ``d_move(s1, s2) > eps_move``) or, with
      ``move_fraction``, when the wheels did: either action achieved at least that fraction of
      its commanded travel. The wheel encoders are an internal sensor in §3.6's sense; without
      them every reversibility in free space, where the proximity sensors read nothing before
      and after, would count as a jam. ``None`` keeps the sensors-only test.
    - ``components``: the state components every metric and the regions look at; ``(0, 1)``
      (front, rear) in 1D, ``None`` (all four) in 2D.
    - ``alpha``: RL's learning rate, ``0 < alpha <= 1``.
    - ``regions``, ``sensor_max``: RL's discretisation, ``regions`` equal intervals of
      ``[0, sensor_max]`` per component. With front and rear as sums (0–2046) a value above
      ``sensor_max`` — both sensors past half range, a wall within ~20 mm — falls in the top
      region: a decision of ours, which keeps the thesis' 6 regions per sensor where the
      sensors tell places apart.
    - ``select``, ``k``: ``"nearest"`` (the ``k`` nearest), ``"within"`` (all within
      ``eps_orig``) or ``"count"`` (up to ``k`` of them: the ``k`` most recent); ties in
      distance go to the more recent experience.
    - ``cluster``, ``cluster_gap``: keep only the largest cluster of the selected values
      (values split where neighbours differ by more than the gap; ``None`` = ``eps_rev`` for
      reversibility values, 1 reward unit for rewards).
    - ``join``, ``percentile``: ``v_prediction`` is the ``percentile``-th percentile (linear
      interpolation), the mean, or the median of the selected values.
    - ``on_unknown``: ``"abstain"`` (answer ``None``) or ``"random"`` (a seeded coin) when
      nothing applies (IRR, REW: no experience within ``eps_orig``; RL: ``Q = 0``; MAJ: nothing
      seen yet).
    - ``memory``: ``"indexed"`` (the spatial index, which scans small memories itself: it is
      never the slower) or ``"linear"`` (the reference scan); both give identical answers.
    """

    d_orig: str = "euclidean"
    d_rev: str = "euclidean"
    d_move: str | None = None
    components: tuple[int, ...] | None = (0, 1)
    eps_orig: float = 1000.0
    eps_rev: float = 100.0
    eps_dest: float = math.inf
    eps_move: float | None = None
    move_fraction: float | None = 0.5
    alpha: float = 0.1
    regions: int = 6
    sensor_max: float = 1023.0
    select: str = "nearest"
    k: int = 5
    cluster: bool = False
    cluster_gap: float | None = None
    join: str = "median"
    percentile: float = 50.0
    on_unknown: str = "abstain"
    memory: str = "indexed"

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        _choice("d_orig metric", self.d_orig, ORIG_METRICS)
        _choice("d_rev metric", self.d_rev, tuple(DISTANCES))
        if self.d_move is not None:
            _choice("d_move metric", self.d_move, tuple(DISTANCES))
        if self.components is not None:
            comps = self.components
            if isinstance(comps, (str, bytes)) or not hasattr(comps, "__iter__"):
                raise ValueError(f"components must be a sequence of indices, got {comps!r}")
            comps = tuple(comps)
            if not comps or any(
                isinstance(c, bool) or not isinstance(c, int) or c < 0 for c in comps
            ):
                raise ValueError(f"components must be indices >= 0, at least one, got {comps!r}")
            if len(set(comps)) != len(comps):
                raise ValueError(f"components must not repeat, got {comps!r}")
            set_(self, "components", comps)
        for name in ("eps_orig", "eps_rev", "eps_dest"):
            set_(self, name, _threshold(name, getattr(self, name)))
        if self.eps_dest != math.inf:
            raise ValueError(
                f"eps_dest must be inf (the intermediate state is unknown when predicting), "
                f"got {self.eps_dest!r}"
            )
        if self.eps_move is not None:
            set_(self, "eps_move", _threshold("eps_move", self.eps_move))
        if self.move_fraction is not None:
            try:
                frac = float(self.move_fraction)
            except (TypeError, ValueError):
                frac = math.nan
            if not 0 < frac <= 1:
                raise ValueError(
                    f"move_fraction must be in (0, 1] or None, got {self.move_fraction!r}"
                )
            set_(self, "move_fraction", frac)
        if self.cluster_gap is not None:
            set_(self, "cluster_gap", _threshold("cluster_gap", self.cluster_gap))
        if not isinstance(self.cluster, bool):
            raise ValueError(f"cluster must be true or false, got {self.cluster!r}")
        try:
            alpha = float(self.alpha)
        except (TypeError, ValueError):
            alpha = math.nan
        if not 0 < alpha <= 1:
            raise ValueError(f"alpha must be in (0, 1], got {self.alpha!r}")
        set_(self, "alpha", alpha)
        _int("regions", self.regions, 1)
        try:
            smax = float(self.sensor_max)
        except (TypeError, ValueError):
            smax = math.nan
        if not 0 < smax < math.inf:
            raise ValueError(f"sensor_max must be a finite number > 0, got {self.sensor_max!r}")
        set_(self, "sensor_max", smax)
        _choice("select", self.select, SELECTS)
        _int("k", self.k, 1)
        _choice("join", self.join, JOINS)
        try:
            pct = float(self.percentile)
        except (TypeError, ValueError):
            pct = math.nan
        if not 0 <= pct <= 100:
            raise ValueError(f"percentile must be in [0, 100], got {self.percentile!r}")
        set_(self, "percentile", pct)
        _choice("on_unknown", self.on_unknown, UNKNOWNS)
        _choice("memory", self.memory, MEMORIES)

    @property
    def move_metric(self) -> str:
        """``d_move``, defaulting to ``d_rev`` (§3.6)."""
        return self.d_rev if self.d_move is None else self.d_move

    @property
    def move_threshold(self) -> float:
        """``eps_move``, defaulting to ``eps_rev`` (§3.6)."""
        return self.eps_rev if self.eps_move is None else self.eps_move

    @property
    def join_percentile(self) -> float:
        """The percentile the join takes (50 for the median; unused by the mean)."""
        return 50.0 if self.join == "median" else self.percentile

    @classmethod
    def thesis(cls, dimension: int, **changes) -> PredictorParams:
        """The thesis' setup for the 1D or 2D local experiment (§5.1), with ``changes``.

        >>> PredictorParams.thesis(2, k=3).components, PredictorParams.thesis(2).eps_orig
        (None, 10000.0)
        >>> PredictorParams.thesis(3)
        Traceback (most recent call last):
        ValueError: dimension must be 1 or 2, got 3
        """
        if dimension == 1:
            base = {"components": (0, 1), "eps_orig": 1000.0, "eps_rev": 100.0}
        elif dimension == 2:
            base = {"components": None, "eps_orig": 10000.0, "eps_rev": 2200.0}
        else:
            raise ValueError(f"dimension must be 1 or 2, got {dimension!r}")
        return cls(**{**base, **changes})

    @classmethod
    def from_dict(cls, table: dict) -> PredictorParams:
        """Parameters from a mapping of field names (a scenario's table); unknown keys are errors.

        >>> PredictorParams.from_dict({"eps_rev": 50, "components": [0]}).components
        (0,)
        >>> PredictorParams.from_dict({"epsilon": 1})
        Traceback (most recent call last):
        ValueError: unknown predictor parameter 'epsilon'
        """
        names = {f.name for f in fields(cls)}
        for key in table:
            if key not in names:
                raise ValueError(f"unknown predictor parameter {key!r}")
        return cls(**table)

    def replace(self, **changes) -> PredictorParams:
        """A copy with ``changes`` (validated again)."""
        return replace(self, **changes)

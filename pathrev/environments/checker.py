"""A conformance checker for environments, in the spirit of Gymnasium's ``check_env``.

:func:`check_environment` drives any :class:`~pathrev.environments.base.Environment` through
the interface and fails with a :class:`ConformanceError` naming the first broken promise.
Every environment kind (simulator, virtual Khepera over a pty, replay) must pass it.

>>> from pathrev.environments.simbox import SimBox, WorldSpec
>>> from pathrev.theory.actions import actions
>>> env = SimBox(WorldSpec(arena=((0, 0), (500, 0), (500, 350), (0, 350)), home=(250, 175, 0)))
>>> report = check_environment(env, actions(["a5", "a6", "a8", "a7"]))
>>> report["acts"], report["closed"]
(4, True)
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from pathrev.environments.base import Environment, Observation, Outcome, Pose
from pathrev.environments.robot import Reading
from pathrev.environments.robot import PROXIMITY_MAX
from pathrev.theory.actions import Action


class ConformanceError(AssertionError):
    """An environment broke a promise of the interface; the message says which."""


def _require(ok: bool, message: str) -> None:
    if not ok:
        raise ConformanceError(message)


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def check_reading(reading) -> None:
    """A :class:`Reading` of 8 ints within 0..1023 (ambient, when present, 8 ints too)."""
    _require(
        isinstance(reading, Reading), f"read() must return a Reading, got {type(reading).__name__}"
    )
    p = reading.proximity
    _require(
        isinstance(p, tuple) and len(p) == 8, f"proximity must be a tuple of 8 values, got {p!r}"
    )
    _require(
        all(_is_int(v) and 0 <= v <= PROXIMITY_MAX for v in p),
        f"proximity values must be ints 0..1023, got {p!r}",
    )
    if reading.ambient is not None:
        a = reading.ambient
        _require(
            isinstance(a, tuple) and len(a) == 8 and all(_is_int(v) for v in a),
            f"bad ambient {a!r}",
        )
    _require(len(reading.state) == 4, "Reading.state must be the 4 logical sensors")


def check_observation(obs, width: int | None = None) -> int:
    """An :class:`Observation` of finite numbers (``width`` of them, when given); returns its
    width. A Khepera's :class:`Reading` is checked as one (:func:`check_reading`)."""
    _require(
        isinstance(obs, Observation),
        f"read() must return an Observation, got {type(obs).__name__}",
    )
    if isinstance(obs, Reading):
        check_reading(obs)
    _require(
        all(isinstance(v, float) and math.isfinite(v) for v in obs.state),
        f"an observation's state must be finite numbers, got {obs.state!r}",
    )
    _require(
        width is None or len(obs.state) == width,
        f"the state has {len(obs.state)} components, an earlier one had {width}",
    )
    return len(obs.state)


def check_pose(pose, what: str) -> None:
    """A :class:`Pose` of finite floats."""
    _require(isinstance(pose, Pose), f"{what} must be a Pose, got {type(pose).__name__}")
    _require(
        all(
            isinstance(v, float | int) and math.isfinite(v) for v in (pose.x, pose.y, pose.heading)
        ),
        f"{what} must be finite numbers, got {pose!r}",
    )


def check_outcome(outcome, action: Action, *, wheels: bool = True) -> None:
    """An :class:`Outcome` of ``action`` with well-typed fields; ``wheels``: a Khepera-like
    robot's, with wheel counters and a pose (else each may be ``None``)."""
    _require(
        isinstance(outcome, Outcome), f"act() must return an Outcome, got {type(outcome).__name__}"
    )
    _require(
        outcome.action == action, f"outcome.action {outcome.action!r} is not the action {action!r}"
    )
    if wheels or outcome.commanded is not None:
        _require(
            outcome.commanded == (action.left, action.right),
            f"outcome.commanded {outcome.commanded!r} is not the action's wheels {action.wheels!r}",
        )
    a = outcome.achieved
    if wheels or a is not None:
        _require(
            isinstance(a, tuple) and len(a) == 2 and all(_is_int(v) for v in a),
            f"outcome.achieved must be 2 ints, got {a!r}",
        )
    _require(
        isinstance(outcome.collided, bool),
        f"outcome.collided must be a bool, got {outcome.collided!r}",
    )
    if wheels or outcome.pose is not None:
        check_pose(outcome.pose, "outcome.pose")
    if outcome.true_pose is not None:
        check_pose(outcome.true_pose, "outcome.true_pose")
    _require(isinstance(outcome.info, dict), f"outcome.info must be a dict, got {outcome.info!r}")
    e = outcome.error
    _require(all(_is_int(v) and v >= 0 for v in e), f"outcome.error must be 2 ints >= 0, got {e!r}")


def _near(p: Pose, q: Pose, tol: float = 1e-6) -> bool:
    return abs(p.x - q.x) <= tol and abs(p.y - q.y) <= tol and abs(p.heading - q.heading) <= tol


def check_environment(
    env: Environment, actions: Sequence[Action] | None = None, *, close: bool = True
) -> dict:
    """Drive ``env`` through the interface and check every promise; return a small report.

    Checks: ``read()`` gives an :class:`Observation` of one width (a Khepera-like robot's, a
    :class:`Reading`: 8 ints in 0..1023); each ``act(action)`` gives a well-typed
    :class:`Outcome` whose ``pose`` equals ``odometry()`` right after; ``home()`` zeroes the
    odometry; reading twice without acting is allowed; then (``close=True``) the context
    manager returns the environment and closes it, and ``close()`` may be called again.
    The environment is closed afterwards unless ``close=False``. ``actions`` (default: those
    of the discrete space the environment declares) are executed in turn. An environment
    that declares its ``actions`` may have no wheel counters and no odometry (``None``).
    """
    _require(isinstance(env, Environment), f"not an Environment: {type(env).__name__}")
    space = getattr(env, "actions", None)
    if actions is None:
        actions = tuple(getattr(space, "actions", ()) or ())
    _require(len(actions) > 0, "give at least one action to check")
    wheels = space is None  # a Khepera-like robot: wheel moves, counters and odometry

    def check_odometry(what: str) -> Pose | None:
        odo = env.odometry()
        if wheels or odo is not None:
            check_pose(odo, what)
        return odo

    def check_home() -> None:
        odo = check_odometry("odometry()")
        _require(
            odo is None or _near(odo, Pose(0.0, 0.0, 0.0)),
            f"home() must zero odometry, got {odo!r}",
        )

    env.home()
    check_home()
    width = check_observation(env.read())
    check_observation(env.read(), width)
    acts = 0
    for action in actions:
        outcome = env.act(action)
        acts += 1
        check_outcome(outcome, action, wheels=wheels)
        odo = check_odometry("odometry()")
        if outcome.pose is not None or odo is not None:
            _require(
                outcome.pose is not None and odo is not None and _near(outcome.pose, odo),
                f"outcome.pose {outcome.pose!r} differs from odometry() {odo!r}",
            )
        check_observation(env.read(), width)
    env.home()
    check_home()
    check_observation(env.read(), width)
    closed = False
    if close:
        calls = []
        original = env.close

        def counting_close() -> None:
            calls.append(1)
            original()

        env.close = counting_close  # type: ignore[method-assign]
        try:
            with env as entered:
                _require(entered is env, "__enter__ must return the environment itself")
            _require(len(calls) == 1, "leaving the context manager must close the environment")
        finally:
            del env.close
        env.close()  # a second close must be harmless
        closed = True
    return {"acts": acts, "closed": closed}

"""The global reversibility explorer (thesis §4.6.2, Fig. 7): runs action sequences from HOME.

One run:

1. The robot is at HOME (:meth:`Environment.home`: the simulator resets it with ~1–2 mm of
   placement noise; on a port the operator places it, or the reverse path is trusted). The
   HOME state ``s_home`` is read.
2. The strategy (:mod:`pathrev.explorer.strategies`: the thesis' walk, or the directed
   strategy) chooses a known node and the new actions to try there, best first; predefined
   runs test given sequences instead (territorial mode does not change them).
3. The node's sequence is executed (the way back to it). The local predictor is asked about
   the first candidate from the state the robot is in, and the verdict recorded; a censoring
   explorer refuses a novel action predicted irreversible (a ``refusal`` event) and asks about
   the next. The action kept, ``a_n``, is executed; the state ``s_before`` is the one before it.
   With no action kept (none proposed, every one refused) the run tests the node it returned
   to instead, its own last action being ``a_n`` (at HOME there is nothing to test).
4. Local test of ``a_n``: its counter-action ``-a_n`` is executed and the state compared with
   ``s_before``: ``d_local = d_rev(s_before, s_after) <= eps_local``. It is an experienced
   reversibility ``(s_before, a_n, s_1, -a_n, s_after)``, which teaches the predictor (the
   ``lesson``), and its outcome scores the predictor's verdict.
5. Back-path test: the rest of the trivial reverse path ``-a_(n-1) .. -a_0`` is driven and
   the end state compared with the HOME state: ``d_back_path = d_rev(s_home, s_end) <=
   eps_back_path``.
6. The observation (distances, verdicts, the odometry pose at the end of the sequence, and
   the ground truth where the environment knows it) goes to the node; the tree updates the
   verdicts of the node and its subtree.

An action a reboot cut carries ``rebooted`` and ``travel_known`` (see
:meth:`pathrev.environments.khepera.Khepera.act`). Everything that happens is handed, as a
plain JSON-able event, to ``record`` (the event log)
and then to every observer (the Rerun sink); the tree, the predictor and what the strategy
knows (refusals, collisions on the way back) are rebuilt from the ``run_end`` events alone
(:func:`pathrev.explorer.session.replay`, :class:`Explorer`'s ``events``).

Randomness: the choices of run ``r`` come from ``numpy.random.default_rng([seed, r])``, and
an environment that has ``reseed(run)`` (the simulator wrapped in :class:`Reseeded`) is
reseeded from ``(seed, r)`` before each run, so run ``r`` depends only on the seed, ``r`` and
the tree built by runs ``0 .. r-1``: a resumed session equals an uninterrupted one.

Territorial mode ("stay in a safe area", thesis §6): no node known to be irreversible
(``recursive`` or ``back_path`` false) is entered or extended (see each strategy).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from pathrev.environments.reseeded import Reseeded, run_seed
from pathrev.errors import ObservationError
from pathrev.explorer.strategies import Choice
from pathrev.explorer.tree import SequenceTree
from pathrev.theory.actions import Action, Kinematics, counter, parse_move
from pathrev.theory.metrics import Distance, within

__all__ = ["Explorer", "Learner", "ObservationError", "Planned", "Reseeded", "plan", "run_seed"]

Event = dict
Observer = Callable[[Event], object]


def _wheels(v) -> list | None:
    return None if v is None else list(v)


def _move(out, collided: bool | None = None) -> list:
    """An outcome as a lesson records it: ``[commanded, achieved, collided]`` (wheel
    counters ``None`` for a robot without them)."""
    hit = bool(out.collided) if collided is None else bool(collided)
    return [_wheels(out.commanded), _wheels(out.achieved), hit]


def _pose(p) -> list[float] | None:
    return None if p is None else [float(v) for v in p.as_list()]


@dataclass(frozen=True)
class Planned:
    """One run of the plan: a random walk, or a predefined sequence."""

    mode: str  # "random" | "predefined"
    sequence: tuple[str, ...] | None = None
    name: str | None = None


def plan(spec, runs: int | None = None) -> list[Planned]:
    """The runs of a session: every prefix of each predefined path, then the random runs.

    >>> from pathrev.scenarios.explore import ExploreSpec, PredefinedRun
    >>> p = plan(ExploreSpec(runs=2, predefined=(PredefinedRun("w", ("a5", "a7")),)))
    >>> [(x.mode, x.sequence) for x in p]
    [('predefined', ('a5',)), ('predefined', ('a5', 'a7')), ('random', None), ('random', None)]
    """
    runs = spec.runs if runs is None else runs
    out = [Planned("predefined", seq, r.name) for r in spec.predefined for seq in r.prefixes()]
    return out + [Planned("random")] * runs


class Learner:
    """The explorer's local predictor, taught by every local test and scored by it.

    Each local test is an experienced reversibility ``(s_before, a, s_1, -a, s_after)``: the
    predictor observes it as two transitions (the action, then its counter-action), the way
    the local experiments feed it (:mod:`pathrev.experiments.actor`). Before a novel action is
    tried, :meth:`predict` asks the predictor about it from the state the robot is in; the
    run's local test then scores that verdict (``True``: reversible). Everything it learns and
    predicts is carried by the ``run_end`` events, so :meth:`replay` rebuilds it exactly
    (the same calls in the same order) when a session resumes.

    ``predictor`` is a name (built with ``params``, ``seed`` and, for continuous actions,
    ``space``) or an object implementing :class:`~pathrev.predictors.base.Predictor`, which
    is asked about the parsed :class:`~pathrev.theory.actions.Action`. ``parse`` reads an
    action's name (default: a thesis action or a wheel move). The counter-action's transition
    is labelled :func:`~pathrev.theory.actions.counter` of the action (for a composite
    counter, its outcome is the composite's: collided if any of its actions did); a robot
    without wheel counters gives the predictor none (``None``).
    """

    def __init__(self, name, params, seed: int, space=None, parse=parse_move) -> None:
        from pathrev.predictors import build

        self.parse = parse
        if isinstance(name, str):
            self.name = name
            self.injected = False
            # Continuous actions: the predictor matches experiences by d_act <= eps_act.
            self.predictor = build(name, params, seed, space=space)
        else:
            for method in ("predict", "observe"):
                if not callable(getattr(name, method, None)):
                    raise TypeError(
                        f"predictor={name!r}: a predictor is a name or an object with "
                        "predict(state, action) and observe(transition)"
                    )
            self.name = str(getattr(name, "name", type(name).__name__))
            self.injected = True
            self.predictor = name

    def predict(self, state, name: str) -> bool | None:
        if self.injected:
            return self.predictor.predict(tuple(state), self.parse(name))
        return self.predictor.predict(tuple(state), name)

    def learn(self, lesson: dict) -> None:
        """Observe one local test, as recorded in a ``run_end`` event's ``lesson``."""
        from pathrev.predictors.base import Transition

        act = self.parse(lesson["action"])
        for role, before, a, after, (commanded, achieved, collided) in (
            ("action", lesson["before"], act, lesson["middle"], lesson["moves"][0]),
            ("counter", lesson["middle"], counter(act), lesson["after"], lesson["moves"][1]),
        ):
            self.predictor.observe(
                Transition(role, before, a, after, commanded, achieved, collided)
            )

    def replay(self, event: dict) -> None:
        """Make again the predictions and the learning one recorded run made."""
        for p in event.get("predictions") or ():
            self.predict(p["state"], p["action"])
        if event.get("lesson"):
            self.learn(event["lesson"])


class Explorer:
    """Drives an :class:`~pathrev.environments.base.Environment` through runs from HOME.

    ``spec`` is an :class:`~pathrev.scenarios.explore.ExploreSpec`; ``record`` receives each
    event first and returns it as written (e.g. ``EventLog.append``, which numbers it);
    ``observers`` then see the written event. ``strategy`` (default ``spec.strategy``) names
    how runs choose what to try (:mod:`pathrev.explorer.strategies`) or is an object
    implementing :class:`~pathrev.explorer.strategies.Strategy`; ``predictor`` (default
    ``spec.predictor``) names the local predictor every local test teaches, or is an object
    implementing :class:`~pathrev.predictors.base.Predictor`; ``censor`` (default
    ``spec.censor``) whether novel actions it predicts irreversible are refused. ``events``
    are the recorded events of a resumed session: the tree, the predictor and the refusals
    are rebuilt from their ``run_end`` events.

    The environment's declarations (docs/design.md, "Environments"): its action space
    (``env.actions``; ``None``: the scenario's actions, for a Khepera-like robot) gives the
    actions and each one's counter-action, which may be composite (thesis §3.4: its actions
    are executed in turn, and the local test compares after the last); its motion model
    (``env.motion``, a :class:`~pathrev.theory.actions.Kinematics`) is the directed
    strategy's (for a Khepera-like robot, in place of the scenario's), which otherwise learns
    each action's mean odometry change (:mod:`pathrev.explorer.motion`). Its observations are state vectors of
    one length: a read that is not one, or whose length changes, is an
    :class:`ObservationError` naming the run and the step.
    """

    def __init__(
        self,
        env,
        spec,
        *,
        seed: int,
        territorial: bool | None = None,
        tree: SequenceTree | None = None,
        record: Callable[[Event], Event] | None = None,
        observers: Iterable[Observer] = (),
        strategy=None,
        predictor=None,
        censor: bool | None = None,
        events: Iterable[Event] = (),
    ) -> None:
        from dataclasses import replace

        from pathrev.explorer import strategies
        from pathrev.explorer.motion import Learned, Nominal

        self.env = env
        self.seed = int(seed)
        self.territorial = spec.territorial if territorial is None else bool(territorial)
        declared = getattr(env, "actions", None)
        motion = getattr(env, "motion", None)
        if declared is not None:
            spec = spec.declared_by(declared, motion)
        elif isinstance(motion, Kinematics) and motion != spec.kinematics:
            # A wheeled robot of its own: its wheels, not the Khepera's, steer the strategy.
            spec = replace(spec, kinematics=motion)
        spec = replace(
            spec,
            territorial=self.territorial,
            strategy=spec.strategy if not isinstance(strategy, str) else strategy,
            predictor=spec.predictor if not isinstance(predictor, str) else predictor,
            censor=spec.censor if censor is None else bool(censor),
        )
        self.spec = spec
        self.tree = tree if tree is not None else SequenceTree()
        self.record = record or (lambda e: e)
        self.observers = list(observers)
        self.metric: Distance = spec.metric()
        if declared is None:  # a Khepera-like robot: thesis actions and wheel moves
            self.parse, self.undo = parse_move, lambda a: (counter(a),)
        else:
            space = spec.space()
            self.parse, self.undo = space.parse, space.undo
        self.actions: tuple[Action, ...] = tuple(self.parse(n) for n in spec.actions)
        if strategy is None or isinstance(strategy, str):
            model = None
            if declared is not None and not spec.continuous:
                model = Nominal(motion, self.parse) if motion is not None else Learned(
                    spec.actions
                )
            self.strategy = strategies.build(spec, motion=model)
        else:
            for method in ("choose", "changed", "hazard", "passed"):
                if not callable(getattr(strategy, method, None)):
                    raise TypeError(
                        f"strategy={strategy!r}: a strategy is a name or an object with "
                        "choose, changed, hazard and passed (pathrev.explorer.strategies.Strategy)"
                    )
            self.strategy = strategy
        self.censor = spec.censor
        self.learner = Learner(
            spec.predictor if predictor is None or isinstance(predictor, str) else predictor,
            spec.predictor_params(),
            self.seed,
            space=spec.predictor_space() if spec.continuous else None,
            parse=self.parse,
        )
        self._width: int | None = None
        self.refused: dict[int, set[str]] = {}
        self.hazards: list[int] = []
        for e in events:
            if e.get("type") == "run_end":
                self.learner.replay(e)
                for a in e.get("refused") or ():
                    self.refused.setdefault(int(e["parent"]), set()).add(a)
                if e.get("parent") is not None:  # older recordings do not say (the thesis walk)
                    self.strategy.passed(self.tree.path(int(e["parent"]))[1:])
                for node in e.get("hazards") or ():
                    self.hazards.append(int(node))
                    self.strategy.hazard(int(node))

    # -- events -------------------------------------------------------------------------------
    def emit(self, event: Event) -> Event:
        """Record one event, then show it to the observers."""
        written = self.record(event)
        for obs in self.observers:
            obs(written)
        return written

    def _read(self, r: int, where: str, k: int | None = None):
        """The state the environment reads now, checked: a state vector of the length of the
        first one (``where`` and ``k`` name the step in an error)."""
        obs = self.env.read()
        state = getattr(obs, "state", None)
        step = f"run {r}, the read {where}" + ("" if k is None else f" {k}")
        if state is None:
            raise ObservationError(
                f"{step}: read() must return an Observation (a state vector), "
                f"got {type(obs).__name__}"
            )
        n = len(state)
        if self._width is None:
            self._width = n
        elif n != self._width:
            raise ObservationError(
                f"{step}: the state has {n} components, the environment's earlier states "
                f"had {self._width}"
            )
        return state

    # -- one run --------------------------------------------------------------------------------
    def run(self, r: int, planned: Planned | None = None) -> Event:
        """Run number ``r`` of the session; returns its ``run_end`` event.

        The run returns to the chosen node along its sequence, asks the predictor about the
        first candidate action from the state it reached (a censoring explorer refuses a
        predicted-irreversible novel action and asks about the next), executes the action it
        keeps, and tests it; with no action kept (none proposed, or all refused) it tests the
        node it returned to instead (HOME: nothing to test).
        """
        planned = planned or Planned("random")
        env, tree = self.env, self.tree
        if hasattr(env, "reseed"):
            env.reseed(r)
        rng = np.random.default_rng([self.seed, r])
        env.home()
        if planned.mode == "predefined":
            full = tree.extend(planned.sequence)
            choice = Choice(full)
        else:
            choice = self.strategy.choose(tree, self.refused, rng)
        parent = choice.node
        prefix = [self.parse(n) for n in tree.sequence(parent)]
        self.emit(
            {
                "type": "run",
                "run": r,
                "mode": planned.mode,
                "name": planned.name,
                "strategy": self.strategy.name if planned.mode != "predefined" else None,
                "node": parent,
                "sequence": [a.name for a in prefix],
                "candidates": list(choice.actions),
                "home_true_pose": _pose(getattr(env, "true_pose", None)),
            }
        )
        s_home = self._read(r, "at HOME")
        forward_collisions = 0
        s_prev = s_before = s_home
        last = None
        hazards: list[int] = []  # the nodes whose last action collided on the way back
        path = tree.path(parent) if prefix else []
        self.strategy.passed(path[1:])
        for k, act in enumerate(prefix):
            if k == len(prefix) - 1:
                s_prev = self._read(r, "before forward action", k) if k > 0 else s_home
            last = env.act(act)
            forward_collisions += bool(last.collided)
            self._action(r, "forward", k, act, last)
            if last.collided:
                hazards.append(path[k + 1])
                self.hazards.append(path[k + 1])
                self.strategy.hazard(path[k + 1])
        if prefix and choice.actions:
            s_before = self._read(r, "after the sequence, before the action tried")

        # Ask the predictor; a censor refuses what it predicts irreversible.
        predictions: list[dict] = []
        refused: list[str] = []
        chosen = None
        for name in choice.actions:
            if name in tree.children(parent):
                chosen = name  # a known action: re-tested, not predicted
                break
            verdict = self.learner.predict(s_before, name)
            predictions.append(
                {"action": name, "state": [float(v) for v in s_before], "verdict": verdict}
            )
            if self.censor and verdict is False:
                refused.append(name)
                self.refused.setdefault(parent, set()).add(name)
                self.strategy.changed([parent])
                self.emit(
                    {
                        "type": "refusal",
                        "run": r,
                        "node": parent,
                        "action": name,
                        "pose": _pose(last.pose) if last is not None else [0.0, 0.0, 0.0],
                        "true_pose": _pose(last.true_pose)
                        if last is not None
                        else _pose(getattr(env, "true_pose", None)),
                    }
                )
                continue
            chosen = name
            break

        if chosen is not None:
            node = tree.child(parent, chosen)
            tested = self.parse(chosen)
            k = len(prefix)
            out = env.act(tested)
            forward_collisions += bool(out.collided)
            self._action(r, "forward", k, tested, out)
            forward = [*prefix, tested]
            s_test = s_before
        elif prefix:
            node, out, forward, s_test = parent, last, prefix, s_prev
            tested = prefix[-1]
        else:
            return self.emit(
                {
                    "type": "run_end",
                    "run": r,
                    "node": parent,
                    "parent": parent,
                    "sequence": [],
                    "observation": None,
                    "collisions": 0,
                    "forward_collisions": 0,
                    "predictions": predictions,
                    "refused": refused,
                    "hazards": hazards,
                    "drift": _pose(env.odometry()),
                }
            )
        sequence = [a.name for a in forward]
        out_tested = out
        end_pose, end_true = out.pose, out.true_pose
        s_middle = self._read(r, "after the action tested")
        first_move = out

        collisions = forward_collisions
        # The trivial reverse path (§3.4): each action's counter-action, in inverse order; a
        # composite counter's actions are executed in turn.
        reverse = [self.undo(a) for a in reversed(forward)]
        d_local = d_back = math.nan
        back_move = None
        s_after = s_middle
        k = 0
        for j, composite in enumerate(reverse):
            hit = False
            for act in composite:
                out = env.act(act)
                collisions += bool(out.collided)
                hit = hit or bool(out.collided)
                self._action(r, "reverse", k, act, out)
                if j == 0 and back_move is None:
                    back_move = out
                k += 1
            if j == 0:
                back_collided = hit
                s_after = self._read(r, "after the counter-action")
                d_local = float(self.metric(s_test, s_after))
                self._test(r, "local", d_local, self.spec.eps_local, s_test, s_after)
        s_end = self._read(r, "at the end of the reverse path") if len(reverse) > 1 else s_after
        d_back = float(self.metric(s_home, s_end))
        self._test(r, "back_path", d_back, self.spec.eps_back_path, s_home, s_end)

        local = within(d_local, self.spec.eps_local)
        observation = {
            "run": r,
            "d_local": d_local,
            "d_back_path": d_back,
            "local": local,
            "back_path": within(d_back, self.spec.eps_back_path),
            "pose": _pose(end_pose),
            "true_pose": _pose(end_true),
            "collisions": collisions,
            # Whether the tested action itself collided (a stall far from where it started
            # can pass its local test: the steered strategy marks its end point a contact).
            "contact": bool(out_tested.collided),
            # The state at the end of the sequence: where a contact's wall is (the sensor
            # that reads it nearest).
            "end_state": [float(v) for v in s_middle],
        }
        lesson = {
            "before": [float(v) for v in s_test],
            "action": tested.name,
            "middle": [float(v) for v in s_middle],
            "after": [float(v) for v in s_after],
            "moves": [_move(first_move), _move(back_move, back_collided)],
        }
        self.learner.learn(lesson)
        if chosen is not None and predictions and predictions[-1]["action"] == chosen:
            observation["predicted"] = predictions[-1]["verdict"]
        changed = tree.observe(node, observation)
        self.strategy.changed([node, parent, *changed])
        return self.emit(
            {
                "type": "run_end",
                "run": r,
                "node": node,
                "parent": parent,
                "sequence": sequence,
                "observation": observation,
                "collisions": collisions,
                "forward_collisions": forward_collisions,
                "predictions": predictions,
                "refused": refused,
                "hazards": hazards,
                "lesson": lesson,
                "drift": _pose(env.odometry()),
                "drift_true": _pose(getattr(env, "true_pose", None)),
            }
        )

    def _action(self, r: int, phase: str, k: int, act: Action, out) -> None:
        event = {
            "type": "action",
            "run": r,
            "phase": phase,
            "k": k,
            "action": act.name,
            "commanded": _wheels(out.commanded),
            "achieved": _wheels(out.achieved),
            "collided": bool(out.collided),
            "pose": _pose(out.pose),
            "true_pose": _pose(out.true_pose),
        }
        info = out.info or {}
        if info.get("rebooted"):
            # A reboot cut this step: the robot made the move again (travel known), or the
            # travel it made before the reboot is unknown (the step failed).
            event["rebooted"] = True
            event["travel_known"] = bool(info.get("travel_known", True))
        self.emit(event)

    def _test(
        self,
        r: int,
        test: str,
        d: float,
        eps: float,
        before: Sequence[float],
        after: Sequence[float],
    ) -> None:
        self.emit(
            {
                "type": "test",
                "run": r,
                "test": test,
                "d": d,
                "eps": eps,
                "holds": within(d, eps),
                "before": [float(v) for v in before],
                "after": [float(v) for v in after],
            }
        )

    # -- a session ------------------------------------------------------------------------------
    def explore(
        self, runs: Sequence[Planned], start: int = 0, progress: Callable[[], object] | None = None
    ) -> None:
        """Run the planned runs from number ``start`` on; ``progress()`` after each."""
        for r in range(start, len(runs)):
            self.run(r, runs[r])
            if progress is not None:
                progress()

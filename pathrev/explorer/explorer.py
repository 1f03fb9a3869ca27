"""The global reversibility explorer (thesis §4.6.2, Fig. 7): runs action sequences from HOME.

One run:

1. The robot is at HOME (:meth:`Environment.home`: the simulator resets it with ~1–2 mm of
   placement noise; on a port the operator places it, or the reverse path is trusted). The
   HOME state ``s_home`` is read.
2. A sequence is chosen by walking the tree from HOME: at each node, with probability
   ``p_novel`` an action not yet tried there, drawn by the action ``weights`` (the run then
   ends at that new node), otherwise a known child, drawn in proportion to its subtree's size
   (``follow = "subtree"``) or by the weights. A node with no known child takes a novel action;
   a walk that reaches ``max_depth`` re-tests the node it is on. Predefined runs test given
   sequences instead (territorial mode does not change them).
3. The sequence ``a_0 .. a_n`` is executed; the state ``s_before`` is read before ``a_n``.
4. Local test of ``a_n``: its counter-action ``-a_n`` is executed and the state compared with
   ``s_before``: ``d_local = d_rev(s_before, s_after) <= eps_local``.
5. Back-path test: the rest of the trivial reverse path ``-a_(n-1) .. -a_0`` is driven and
   the end state compared with the HOME state: ``d_back_path = d_rev(s_home, s_end) <=
   eps_back_path``.
6. The observation (distances, verdicts, the odometry pose at the end of the sequence, and
   the ground truth where the environment knows it) goes to the node; the tree updates the
   verdicts of the node and its subtree.

An action a reboot cut carries ``rebooted`` and ``travel_known`` (see
:meth:`pathrev.environments.khepera.Khepera.act`). Everything that happens is handed, as a
plain JSON-able event, to ``record`` (the event log)
and then to every observer (the Rerun sink); the tree can be rebuilt from the ``run_end``
events alone (:func:`pathrev.explorer.session.replay`).

Randomness: the choices of run ``r`` come from ``numpy.random.default_rng([seed, r])``, and
an environment that has ``reseed(run)`` (the simulator wrapped in :class:`Reseeded`) is
reseeded from ``(seed, r)`` before each run, so run ``r`` depends only on the seed, ``r`` and
the tree built by runs ``0 .. r-1``: a resumed session equals an uninterrupted one.

Territorial mode ("stay in a safe area", thesis §6): the walk never enters or extends a node
known to be irreversible (``recursive`` or ``back_path`` false). Where the thesis is silent,
decided here: when a territorial walk has nothing left to choose at a node (every action tried
there, every child irreversible) the run re-tests that node; at HOME it does nothing.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from pathrev.environments.base import Environment
from pathrev.explorer.tree import SequenceTree
from pathrev.theory.actions import Action, action, counter
from pathrev.theory.metrics import Distance, within

Event = dict
Observer = Callable[[Event], object]


def run_seed(seed: int, run: int) -> int:
    """The seed of run ``run`` of a session seeded ``seed``: independent of every other run.

    >>> run_seed(0, 1) == run_seed(0, 1) != run_seed(0, 2)
    True
    """
    return int(
        np.random.SeedSequence([int(seed), int(run)]).generate_state(1, dtype=np.uint64)[0] >> 1
    )


def simulator(world) -> Callable[[int], Environment]:
    """A maker of simulated boxes of ``world``, one per seed, for :class:`Reseeded`.

    ``make(seed)`` is ``SimBox(world, seed)``; the simulator prepares its geometry once per
    world, so a box per run costs little beside the run itself.
    """
    from pathrev.environments.simbox import SimBox

    def make(seed: int) -> Environment:
        return SimBox(world, seed=int(seed))

    return make


class Reseeded(Environment):
    """An environment made afresh for each run by ``make(run_seed(seed, run))``.

    The simulator's noise then depends on the session's seed and the run number only, not on
    how many actions came before, so a resumed session equals an uninterrupted one.
    """

    def __init__(self, make: Callable[[int], Environment], seed: int) -> None:
        self.make = make
        self.seed = int(seed)
        self.run = 0
        self.inner = make(run_seed(self.seed, 0))
        self._fresh = True

    def reseed(self, run: int) -> None:
        """Replace the environment by the one of run ``run`` (unless it is that one, unused)."""
        if self._fresh and run == self.run:
            self._fresh = False
            return
        self.inner.close()
        self.run = run
        self.inner = self.make(run_seed(self.seed, run))
        self._fresh = False

    @property
    def true_pose(self):
        return getattr(self.inner, "true_pose", None)

    def read(self):
        return self.inner.read()

    def act(self, action):
        return self.inner.act(action)

    def home(self) -> None:
        self.inner.home()

    def odometry(self):
        return self.inner.odometry()

    def close(self) -> None:
        self.inner.close()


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


def irreversible(attrs: dict) -> bool:
    """Whether a node is known irreversible: ``recursive`` or ``back_path`` is false."""
    return attrs.get("recursive") is False or attrs.get("back_path") is False


class Explorer:
    """Drives an :class:`~pathrev.environments.base.Environment` through runs from HOME.

    ``spec`` is an :class:`~pathrev.scenarios.explore.ExploreSpec`; ``record`` receives each
    event first and returns it as written (e.g. ``EventLog.append``, which numbers it);
    ``observers`` then see the written event.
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
    ) -> None:
        self.env = env
        self.spec = spec
        self.seed = int(seed)
        self.territorial = spec.territorial if territorial is None else bool(territorial)
        self.tree = tree if tree is not None else SequenceTree()
        self.record = record or (lambda e: e)
        self.observers = list(observers)
        self.metric: Distance = spec.metric()
        self.actions: tuple[Action, ...] = tuple(action(n) for n in spec.actions)
        self._sizes: list[int] = []
        self.weights: dict[str, float] = dict(zip(spec.actions, spec.action_weights(), strict=True))

    # -- events -------------------------------------------------------------------------------
    def emit(self, event: Event) -> Event:
        """Record one event, then show it to the observers."""
        written = self.record(event)
        for obs in self.observers:
            obs(written)
        return written

    # -- choosing a sequence --------------------------------------------------------------------
    def choose(self, rng: np.random.Generator) -> int:
        """Walk the tree from HOME and return the node to test (created if new)."""
        tree = self.tree
        node = tree.root
        depth = 0
        while depth < self.spec.max_depth:
            kids = tree.children(node)
            known = sorted(kids.items())
            novel = [
                a.name for a in self.actions if a.name not in kids and self.weights[a.name] > 0
            ]
            if self.territorial:
                known = [(a, c) for a, c in known if not irreversible(tree.attrs(c))]
            if novel and (not known or rng.random() < self.spec.p_novel):
                w = np.array([self.weights[a] for a in novel])
                return tree.child(node, novel[int(rng.choice(len(novel), p=w / w.sum()))])
            if not known:
                return node
            if self.spec.follow == "subtree":
                w = np.array([self._size(c) for _, c in known], dtype=float)
            else:
                w = np.array([self.weights.get(a, 0.0) for a, _ in known])
                if not w.sum() > 0:
                    w = np.ones(len(known))
            node = known[int(rng.choice(len(known), p=w / w.sum()))][1]
            depth += 1
        return node

    def _size(self, node: int) -> int:
        """The number of nodes in ``node``'s subtree (kept up to date as nodes are created)."""
        tree, sizes = self.tree, self._sizes
        have = len(sizes)
        if have < len(tree):
            if have == 0:  # a tree given to the explorer: one pass, children after parents
                sizes.extend([1] * len(tree))
                for n in range(len(tree) - 1, 0, -1):
                    sizes[tree.parent(n)] += sizes[n]
            else:
                for n in range(have, len(tree)):
                    sizes.append(1)
                    p = tree.parent(n)
                    while p is not None:
                        sizes[p] += 1
                        p = tree.parent(p)
        return sizes[node]

    # -- one run --------------------------------------------------------------------------------
    def run(self, r: int, planned: Planned | None = None) -> Event:
        """Run number ``r`` of the session; returns its ``run_end`` event."""
        planned = planned or Planned("random")
        env = self.env
        if hasattr(env, "reseed"):
            env.reseed(r)
        rng = np.random.default_rng([self.seed, r])
        env.home()
        if planned.mode == "predefined":
            node = self.tree.extend(planned.sequence)
        else:
            node = self.choose(rng)
        sequence = tuple(self.tree.sequence(node))
        start = self.emit(
            {
                "type": "run",
                "run": r,
                "mode": planned.mode,
                "name": planned.name,
                "node": node,
                "sequence": list(sequence),
                "home_true_pose": _pose(getattr(env, "true_pose", None)),
            }
        )
        del start
        s_home = env.read().state
        collisions = 0
        forward = [action(n) for n in sequence]
        if not forward:
            return self.emit(
                {
                    "type": "run_end",
                    "run": r,
                    "node": node,
                    "sequence": [],
                    "observation": None,
                    "collisions": 0,
                    "drift": _pose(env.odometry()),
                }
            )

        s_before = s_home
        end_pose = end_true = None
        for k, act in enumerate(forward):
            if k == len(forward) - 1:
                s_before = env.read().state if k > 0 else s_home
            out = env.act(act)
            collisions += bool(out.collided)
            self._action(r, "forward", k, act, out)
            end_pose, end_true = out.pose, out.true_pose

        reverse = [counter(a) for a in reversed(forward)]
        d_local = d_back = math.nan
        for k, act in enumerate(reverse):
            out = env.act(act)
            collisions += bool(out.collided)
            self._action(r, "reverse", k, act, out)
            if k == 0:
                s_after = env.read().state
                d_local = float(self.metric(s_before, s_after))
                self._test(r, "local", d_local, self.spec.eps_local, s_before, s_after)
        s_end = env.read().state if len(reverse) > 1 else s_after
        d_back = float(self.metric(s_home, s_end))
        self._test(r, "back_path", d_back, self.spec.eps_back_path, s_home, s_end)

        observation = {
            "run": r,
            "d_local": d_local,
            "d_back_path": d_back,
            "local": within(d_local, self.spec.eps_local),
            "back_path": within(d_back, self.spec.eps_back_path),
            "pose": _pose(end_pose),
            "true_pose": _pose(end_true),
            "collisions": collisions,
        }
        self.tree.observe(node, observation)
        return self.emit(
            {
                "type": "run_end",
                "run": r,
                "node": node,
                "sequence": list(sequence),
                "observation": observation,
                "collisions": collisions,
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
            "commanded": list(out.commanded),
            "achieved": list(out.achieved),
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

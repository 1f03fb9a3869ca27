"""Exact reversibility in a known, deterministic world graph (thesis §3.1).

In a fixed, known, exact, deterministic world modelled by a graph ``G`` of states (nodes) and
actions (edges, labelled by the edge attribute ``label``, ``"action"`` by default), the move
along an edge ``u -> v`` is reversible iff there is a path back from ``v`` to ``u``: iff ``u``
and ``v`` lie in the same strongly connected component. A self-loop (an action that changes
nothing) is reversible. ``G`` may be a ``DiGraph`` or, when several actions join the same two
states, a ``MultiDiGraph``.

>>> import networkx as nx
>>> G = nx.DiGraph()
>>> G.add_edge("hall", "room", action="enter")
>>> G.add_edge("room", "hall", action="leave")
>>> G.add_edge("hall", "stairs", action="fall")
>>> sorted(reversible_transitions(G))
[('hall', 'room', 'enter'), ('room', 'hall', 'leave')]
>>> sorted(irreversible_transitions(G))
[('hall', 'stairs', 'fall')]
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Hashable, Iterable

import networkx as nx

#: A transition ``(u, v, action)``: the edge ``u -> v`` and its action label.
Transition = tuple[Hashable, Hashable, object]


def _components(G: nx.DiGraph) -> dict[Hashable, int]:
    """Each node's strongly connected component, by index."""
    return {
        node: i for i, nodes in enumerate(nx.strongly_connected_components(G)) for node in nodes
    }


def reversible_transitions(G: nx.DiGraph, label: str = "action") -> set[Transition]:
    """The transitions ``(u, v, action)`` of ``G`` that can be undone (a path leads back).

    One pass over the strongly connected components, then over the edges.
    """
    scc = _components(G)
    return {(u, v, a) for u, v, a in G.edges(data=label) if scc[u] == scc[v]}


def irreversible_transitions(G: nx.DiGraph, label: str = "action") -> set[Transition]:
    """The transitions ``(u, v, action)`` of ``G`` after which ``u`` cannot be reached again."""
    scc = _components(G)
    return {(u, v, a) for u, v, a in G.edges(data=label) if scc[u] != scc[v]}


def is_reversible(G: nx.DiGraph, u: Hashable, v: Hashable) -> bool:
    """Whether a move from state ``u`` to state ``v`` can be undone: a path leads back to ``u``.

    >>> G = nx.DiGraph([(0, 1), (1, 2), (2, 1)])
    >>> is_reversible(G, 1, 2), is_reversible(G, 0, 1), is_reversible(G, 0, 0)
    (True, False, True)
    >>> is_reversible(G, 0, 9)
    Traceback (most recent call last):
    ValueError: state 9 is not in the graph
    """
    for node in (u, v):
        if node not in G:
            raise ValueError(f"state {node!r} is not in the graph")
    return nx.has_path(G, v, u)


def world_graph(
    start: Hashable,
    step: Callable[[Hashable], Iterable[tuple[object, Hashable]]],
    label: str = "action",
    max_states: int | None = None,
) -> nx.MultiDiGraph:
    """The graph of the states reachable from ``start``, explored breadth-first.

    ``step(state)`` yields ``(action, next_state)`` for each action possible in ``state``
    (one next state per action: the world is deterministic). Edges are keyed and labelled by
    their action, so two actions between the same states stay two edges. More than
    ``max_states`` reachable states is a ``ValueError`` (nothing is silently cut off).

    >>> G = world_graph(0, lambda n: [("inc", min(n + 1, 3)), ("reset", 0)])
    >>> sorted(G.nodes), sorted(v for _, v, a in irreversible_transitions(G))
    ([0, 1, 2, 3], [])
    >>> world_graph(0, lambda n: [("inc", n + 1)], max_states=10)
    Traceback (most recent call last):
    ValueError: more than 10 states reachable from 0
    """
    G = nx.MultiDiGraph()
    G.add_node(start)
    queue = deque([start])
    while queue:
        state = queue.popleft()
        for act, nxt in step(state):
            if nxt not in G:
                if max_states is not None and G.number_of_nodes() >= max_states:
                    raise ValueError(f"more than {max_states} states reachable from {start!r}")
                G.add_node(nxt)
                queue.append(nxt)
            G.add_edge(state, nxt, key=act, **{label: act})
    return G

"""Exact reversibility in a known deterministic world graph (thesis §3.1)."""

from __future__ import annotations

from collections import deque

import networkx as nx
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pathrev.theory.graphs import (
    irreversible_transitions,
    is_reversible,
    reversible_transitions,
    world_graph,
)

MOVES = {"up": (-1, 0), "down": (1, 0), "left": (0, -1), "right": (0, 1)}


def sokoban(level: str):
    """A tiny Sokoban: the start state and the step function of a level drawn in text.

    ``#`` wall, ``@`` player, ``$`` box. A state is (player, box) cells. A move into a wall,
    or pushing the box into a wall, changes nothing (a self-loop).
    """
    rows = level.strip("\n").splitlines()
    cells = {(r, c): ch for r, row in enumerate(rows) for c, ch in enumerate(row)}
    walls = {cell for cell, ch in cells.items() if ch == "#"}
    player = next(cell for cell, ch in cells.items() if ch == "@")
    box = next(cell for cell, ch in cells.items() if ch == "$")

    def step(state):
        player, box = state
        for name, (dr, dc) in MOVES.items():
            target = (player[0] + dr, player[1] + dc)
            if target in walls:
                yield name, state
            elif target == box:
                beyond = (box[0] + dr, box[1] + dc)
                yield name, state if beyond in walls else (target, beyond)
            else:
                yield name, (target, box)

    return (player, box), step, walls


def is_corner(cell, walls):
    """A cell with a wall on two orthogonal sides: a box there can never be moved."""
    r, c = cell
    vertical = (r - 1, c) in walls or (r + 1, c) in walls
    horizontal = (r, c - 1) in walls or (r, c + 1) in walls
    return vertical and horizontal


def pushes(G):
    """The transitions that move the box."""
    return {(u, v, a) for u, v, a in G.edges(data="action") if u[1] != v[1]}


def brute_force_reversible(G):
    """Reference: each edge u -> v with a plain breadth-first search from v for u."""

    def reaches(source, target):
        seen, queue = {source}, deque([source])
        while queue:
            node = queue.popleft()
            if node == target:
                return True
            for nxt in G.successors(node):
                if nxt not in seen:
                    seen.add(nxt)
                    queue.append(nxt)
        return False

    return {(u, v, a) for u, v, a in G.edges(data="action") if reaches(v, u)}


CORRIDOR = "######\n#@ $ #\n######"
ROOM = """
######
#    #
# $  #
#  @ #
######
"""


def test_corridor_every_push_is_irreversible():
    """In a 1D corridor the box can only be pushed away, never back: every push is final."""
    start, step, _walls = sokoban(CORRIDOR)
    G = world_graph(start, step)
    moved = pushes(G)
    assert moved  # the level has pushes at all
    assert moved == irreversible_transitions(G)
    assert reversible_transitions(G) == set(G.edges(data="action")) - moved


def test_corridor_push_into_the_corner_is_irreversible():
    """Pushing the box against the corridor's end cannot be undone; walking up to it can."""
    start, step, _walls = sokoban(CORRIDOR)
    G = world_graph(start, step)
    into_corner = ((1, 2), (1, 3)), "right", ((1, 3), (1, 4))
    u, a, v = into_corner
    assert G.has_edge(u, v, key=a)
    assert (u, v, a) in irreversible_transitions(G)
    assert not is_reversible(G, u, v)
    walk = ((1, 1), (1, 3)), ((1, 2), (1, 3))
    assert is_reversible(G, *walk)


def test_room_walking_is_reversible_and_corners_are_not():
    """In a small room walking can always be undone; a push into a corner never can."""
    start, step, walls = sokoban(ROOM)
    G = world_graph(start, step)
    reversible = reversible_transitions(G)
    walking = set(G.edges(data="action")) - pushes(G)
    assert walking <= reversible
    into_corners = {(u, v, a) for u, v, a in pushes(G) if is_corner(v[1], walls)}
    assert into_corners
    assert into_corners <= irreversible_transitions(G)


def test_room_some_pushes_are_reversible():
    """With room to walk around the box, a push away from the walls can be pushed back."""
    start, step, _walls = sokoban(ROOM)
    G = world_graph(start, step)
    u, v = ((2, 1), (2, 2)), ((2, 2), (2, 3))  # push the box right along the middle row
    assert G.has_edge(u, v, key="right")
    assert (u, v, "right") in reversible_transitions(G)


def test_moves_into_walls_are_reversible_self_loops():
    """An action that changes nothing is trivially reversible."""
    start, step, _walls = sokoban(CORRIDOR)
    G = world_graph(start, step)
    loops = {(u, v, a) for u, v, a in G.edges(data="action") if u == v}
    assert {a for _, _, a in loops} >= {"up", "down"}
    assert loops <= reversible_transitions(G)


@pytest.mark.parametrize("level", [CORRIDOR, ROOM], ids=["corridor", "room"])
def test_sokoban_against_brute_force(level):
    """On the Sokoban graphs, components agree with a path search for every edge."""
    start, step, _ = sokoban(level)
    G = world_graph(start, step)
    assert reversible_transitions(G) == brute_force_reversible(G)
    assert reversible_transitions(G) | irreversible_transitions(G) == set(G.edges(data="action"))


edge_lists = st.lists(st.tuples(st.integers(0, 9), st.integers(0, 9), st.sampled_from("abc")))


@given(edge_lists)
def test_random_graphs_against_brute_force(edges):
    """On random small multigraphs: reversible iff a path leads back from v to u."""
    G = nx.MultiDiGraph()
    for u, v, a in edges:
        G.add_edge(u, v, key=a, action=a)
    reversible = reversible_transitions(G)
    assert reversible == brute_force_reversible(G)
    assert irreversible_transitions(G) == set(G.edges(data="action")) - reversible
    for u, v, a in G.edges(data="action"):
        assert ((u, v, a) in reversible) == is_reversible(G, u, v) == nx.has_path(G, v, u)


def test_seeded_random_digraphs_against_has_path():
    """Many seeded random digraphs (sparse to dense, with self-loops): SCCs agree with has_path."""
    rng = np.random.default_rng(20261213)
    for _ in range(200):
        n = int(rng.integers(1, 25))
        G = nx.gnp_random_graph(n, float(rng.uniform(0.02, 0.3)), seed=rng, directed=True)
        for node in rng.choice(n, size=n // 5, replace=False):
            G.add_edge(int(node), int(node))
        nx.set_edge_attributes(G, {e: f"{e[0]}>{e[1]}" for e in G.edges}, "action")
        expected = {(u, v, a) for u, v, a in G.edges(data="action") if nx.has_path(G, v, u)}
        assert reversible_transitions(G) == expected


def test_custom_label():
    """The action label is read from the edge attribute the caller names."""
    G = nx.DiGraph()
    G.add_edge("a", "b", move="go")
    G.add_edge("b", "a", move="back")
    assert reversible_transitions(G, label="move") == {("a", "b", "go"), ("b", "a", "back")}


def test_is_reversible_names_a_missing_state():
    """Asking about a state outside the graph is a ValueError naming it."""
    G = nx.DiGraph([(1, 2)])
    with pytest.raises(ValueError, match="'x'"):
        is_reversible(G, "x", 1)


def test_world_graph_keeps_every_action():
    """Two actions between the same two states stay two labelled edges."""
    G = world_graph(0, lambda s: [("stay", s), ("wait", s)] if s == 0 else [])
    assert sorted(a for _, _, a in G.edges(data="action")) == ["stay", "wait"]


def test_world_graph_limit():
    """An unbounded world is cut off with a ValueError, never silently."""
    with pytest.raises(ValueError, match="more than 50 states"):
        world_graph(0, lambda s: [("next", s + 1)], max_states=50)
    G = world_graph(0, lambda s: [("next", min(s + 1, 49))], max_states=50)
    assert G.number_of_nodes() == 50

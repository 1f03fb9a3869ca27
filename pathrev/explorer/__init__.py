"""The explorer of action sequences from HOME (thesis §4.6.2): the sequence tree and its
verdicts (:mod:`~pathrev.explorer.tree`), queries on it (:mod:`~pathrev.explorer.queries`) and
synthetic trees for tests and benchmarks (:mod:`~pathrev.explorer.synthetic`).
"""

from __future__ import annotations

from pathrev.explorer.tree import HOME, SequenceTree, kleene_and

__all__ = ["HOME", "SequenceTree", "kleene_and"]

"""Experiments: the local 1D/2D experiment of thesis §4.6.1 and its parts.

- :mod:`.switch` — the hub between the Actor and the Environment (thesis §4.4); every message
  goes, in order, to every observer (predictors, the event log, the Rerun sink).
- :mod:`.actor` — the Actor of §4.6.1: a random action, its counter-action, an exploration move.
- :mod:`.sensors` — the logical sensors (front and rear as sums, or as means in older runs).
- :mod:`.replay` — a recorded run through (new) predictors, and the summary derived from it.
- :mod:`.local` — a whole run: recording, resume, summary.
"""

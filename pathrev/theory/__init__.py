"""Pure theory of reversibility (thesis §3): values in, values out; no I/O, no Rerun.

Modules, one family each: :mod:`.actions` (actions, counter-actions, composite actions),
:mod:`.metrics` (metrics, hemimetrics, thresholds, continuous verdicts),
:mod:`.reversibility` (the pentuple and its verdicts), :mod:`.models` (reversibility models,
refinement, the initial refined model), :mod:`.graphs` (exact reversibility in a known graph).
"""

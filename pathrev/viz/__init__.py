"""Visualisation in Rerun, kept apart from the algorithms.

Algorithms never call Rerun: they hand messages to observers, and the sinks here turn them
into entities (``/map/...`` for path maps, ``/metrics/...`` for series, ``/sensors/...``),
one ``step`` timeline, and a blueprint for the layout. :mod:`.stream` opens the recording
stream every sink writes to.
"""

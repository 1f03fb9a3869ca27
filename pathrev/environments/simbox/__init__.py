"""A simulated Khepera II in a box: the embedded default environment.

>>> from pathrev.environments.simbox import SimBox
>>> from pathrev.scenarios import load
>>> from pathrev.theory.actions import action
>>> with SimBox.from_scenario(load(None), seed=7) as box:  # the thesis' box, HOME in a corner
...     out = box.act(action("a5"))
...     reading = box.read()
>>> out.collided, out.achieved, len(reading.proximity), box.steps
(False, (200, 200), 8, 1)

- :mod:`.world` — the frozen description of a world (:class:`WorldSpec`), checked once.
- :mod:`.geometry` — polygons, segments, rays, swept discs, arcs, and the grid of walls.
- :mod:`.sensors` — the proximity sensors' cones, their culled ray cast and response.
- :mod:`.sim` — :class:`SimBox`, the simulator.
"""

from pathrev.environments.simbox.sim import SimBox
from pathrev.environments.simbox.world import (
    MotionModel,
    Movable,
    SensorModel,
    WorldError,
    WorldSpec,
)

__all__ = ["MotionModel", "Movable", "SensorModel", "SimBox", "WorldError", "WorldSpec"]

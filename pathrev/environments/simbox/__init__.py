"""A simulated Khepera II in a box: the embedded default environment.

- :mod:`.world` — the frozen description of a world (:class:`WorldSpec`).
- :mod:`.geometry` — polygons, segments, rays, arcs, and the static grid index.
- :mod:`.sensors` — the proximity sensors' cones and response.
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

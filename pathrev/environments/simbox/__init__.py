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

from collections.abc import Callable

from pathrev.environments.base import Environment
from pathrev.environments.reseeded import Reseeded
from pathrev.environments.simbox.sim import SimBox
from pathrev.environments.simbox.world import (
    MotionModel,
    Movable,
    SensorModel,
    WorldError,
    WorldSpec,
)



def simulator(world: WorldSpec) -> Callable[[int], Environment]:
    """A maker of simulated boxes of ``world``, one per seed, for
    :class:`~pathrev.environments.reseeded.Reseeded`.

    ``make(seed)`` is ``SimBox(world, seed)``; the simulator prepares its geometry once per
    world, so a box per run costs little beside the run itself.
    """

    def make(seed: int) -> Environment:
        return SimBox(world, seed=int(seed))

    return make


def session_box(world: WorldSpec, seed: int) -> Reseeded:
    """The simulator of an exploration session seeded ``seed``: a box of ``world`` made afresh
    for each run from ``(seed, run)``, so that resuming is exact.

    >>> from pathrev.scenarios import load
    >>> env = session_box(load(None).world, 0)
    >>> env.name, env.motion.wheel_base_mm
    ('simbox', 53.0)
    """
    return Reseeded(simulator(world), seed)


__all__ = [
    "MotionModel",
    "Movable",
    "SensorModel",
    "SimBox",
    "WorldError",
    "WorldSpec",
    "session_box",
    "simulator",
]

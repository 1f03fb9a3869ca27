"""The colours of the maps and the tree view (RGB, RGBA where translucent)."""

from __future__ import annotations

BLUE = (40, 110, 230)
RED = (220, 40, 40)
GREEN = (40, 170, 70)
GREY = (150, 150, 160)
PATH_REV = (120, 150, 200)
PATH_IRR = (200, 140, 140)
WALL = (210, 210, 210)
HOME = (250, 200, 40)
TERRITORY = (40, 170, 70, 70)
#: Safe end points with an action still untried (the frontier of exploration).
FRONTIER = (150, 235, 120)
#: End points where a local test failed (walls found).
WALL_FOUND = (255, 120, 30)
#: Where the predictor refused a novel action.
REFUSAL = (190, 60, 220)

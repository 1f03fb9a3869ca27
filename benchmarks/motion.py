"""How the simulator's motion noise spreads a pose: per action, and over a long move or many short.

In an empty 4 × 4 m arena, HOME in its middle with no placement noise, each of ``--trials``
seeds executes from HOME:

- one ``a5`` (200, 200) and, apart, one ``a6`` (-200, 200): the per-action spread;
- twelve ``a5`` (192 mm in 12 steps) and, apart, one (2400, 2400) move over the same 192 mm.

For each it reports the standard deviations of the true end pose: ``along`` and ``across``
the heading at HOME (mm) and ``heading`` (degrees). The motion model is the world's default
(``[world.motion]``, ``scenarios/README.md``). The last line is the JSON of every figure;
``long_over_steps`` is the heading σ of the one long move over that of the twelve steps.

Usage: ``python benchmarks/motion.py [--trials 4000]``
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys

from pathrev.environments.simbox import SimBox, WorldSpec
from pathrev.theory.actions import Action, action

WORLD = WorldSpec(
    arena=((0, 0), (4000, 0), (4000, 4000), (0, 4000)),
    home=(2000, 2000, 0),
    home_noise_mm=0.0,
    home_heading_noise_deg=0.0,
)


def spread(moves: list[Action], trials: int) -> dict:
    """The σ of the true end pose after ``moves`` from HOME, over seeds ``0 .. trials - 1``."""
    along, across, heading = [], [], []
    for seed in range(trials):
        box = SimBox(WORLD, seed=seed)
        for m in moves:
            box.act(m)
        p = box.true_pose
        along.append(p.x - WORLD.home[0])
        across.append(p.y - WORLD.home[1])
        heading.append(math.degrees(p.heading))
    return {
        "along_mm": statistics.pstdev(along),
        "across_mm": statistics.pstdev(across),
        "heading_deg": statistics.pstdev(heading),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=4000)
    args = ap.parse_args(argv)
    out = {
        "trials": args.trials,
        "a5": spread([action("a5")], args.trials),
        "a6": spread([action("a6")], args.trials),
        "steps_12x200": spread([action("a5")] * 12, args.trials),
        "move_2400": spread([Action("long", 2400, 2400)], args.trials),
    }
    out["long_over_steps"] = out["move_2400"]["heading_deg"] / out["steps_12x200"]["heading_deg"]
    for name in ("a5", "a6", "steps_12x200", "move_2400"):
        s = out[name]
        print(
            f"{name:<14} along {s['along_mm']:.3f} mm, across {s['across_mm']:.3f} mm, "
            f"heading {s['heading_deg']:.3f} deg"
        )
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())

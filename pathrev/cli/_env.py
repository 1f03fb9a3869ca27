"""Choosing the environment from the command line: the simulator, or a Khepera on a port.

``--port DEVICE --baud B`` drive a Khepera II (a real one, or a virtual one served by
``pathrev khepera-sim``) instead of the simulated box of the scenario.
"""

from __future__ import annotations

import argparse

BAUDS = (9600, 19200, 38400, 57600, 115200)


def add_environment_args(parser: argparse.ArgumentParser, *, home_modes: bool = False) -> None:
    """Add ``--port`` and ``--baud`` (and ``--home`` for the explorer)."""
    group = parser.add_argument_group("robot", "drive a Khepera II instead of the simulator")
    group.add_argument("--port", metavar="DEVICE", help="serial port of a Khepera II (real or virtual)")
    group.add_argument("--baud", type=int, choices=BAUDS, default=9600, metavar="B",
                       help="baud rate of the port: 9600 (default), 19200, 38400, 57600 or 115200")
    if home_modes:
        group.add_argument(
            "--home", choices=("prompt", "auto", "virtual"), default=None,
            help="how the robot gets back to HOME on a port: 'prompt' (default) asks the operator "
                 "to place it; 'auto' trusts the reverse path and records the drift; 'virtual' "
                 "places a virtual Khepera at HOME (unattended tests)",
        )


def open_environment(args: argparse.Namespace, scenario, seed: int):
    """The environment the arguments ask for: a Khepera on ``--port``, else the scenario's SimBox."""
    if getattr(args, "port", None):
        from pathrev.environments.khepera import open_khepera

        home = getattr(args, "home", None) or "prompt"
        return open_khepera(args.port, args.baud, home=home)
    from pathrev.environments.simbox import SimBox

    return SimBox.from_scenario(scenario, seed)

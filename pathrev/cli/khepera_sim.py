"""``pathrev khepera-sim``: serve a virtual Khepera II on a pseudo-terminal.

Prints the pseudo-terminal's path as the first line of stdout (flushed), then serves the
Khepera II serial protocol for a simulated robot in the scenario's world until SIGINT or
SIGTERM (exit 0). Point any ``--port DEVICE`` at that path, e.g.
``pathrev probe --port /dev/pts/5``.

The robot moves in real time (``--time-scale 1``, the default): speed mode turns the wheels
at the commanded speed, a position move takes the time of its speed profile. ``--time-scale
10`` runs ten times faster; ``--time-scale 0`` makes position moves instantaneous (and speed
mode still), for fast tests. What it answers, and how closely it follows a Khepera II:
``docs/khepera.md`` and :mod:`pathrev.environments.virtual`.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading

from pathrev.cli._args import seed

BAUDS = (9600, 19200, 38400, 57600, 115200)


def interval(text: str) -> tuple[int, int]:
    """A reboot interval ``MIN:MAX`` (or ``N``), in commands, 1 <= MIN <= MAX.

    >>> interval("100:2000"), interval("50")
    ((100, 2000), (50, 50))
    >>> interval("9:3")
    Traceback (most recent call last):
    argparse.ArgumentTypeError: expected MIN:MAX commands with 1 <= MIN <= MAX, got '9:3'
    """
    parts = text.split(":")
    try:
        lo, hi = (int(parts[0]), int(parts[-1])) if len(parts) in (1, 2) else (0, 0)
    except ValueError:
        lo, hi = 0, 0
    if not 1 <= lo <= hi:
        raise argparse.ArgumentTypeError(
            f"expected MIN:MAX commands with 1 <= MIN <= MAX, got {text!r}"
        )
    return lo, hi


def rate(text: str) -> float:
    """A probability in [0, 1].

    >>> rate("0.01")
    0.01
    >>> rate("2")
    Traceback (most recent call last):
    argparse.ArgumentTypeError: expected a rate between 0 and 1, got '2'
    """
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"expected a rate between 0 and 1, got {text!r}")
    return value


def time_scale(text: str) -> float:
    """A time scale: a finite number >= 0 (1 real time, 0 instantaneous moves).

    >>> time_scale("10"), time_scale("0")
    (10.0, 0.0)
    >>> time_scale("-1")
    Traceback (most recent call last):
    argparse.ArgumentTypeError: expected a time scale >= 0 (1 = real time, 0 = instantaneous), got '-1'
    """
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not (value >= 0 and value != float("inf")):
        raise argparse.ArgumentTypeError(
            f"expected a time scale >= 0 (1 = real time, 0 = instantaneous), got {text!r}"
        )
    return value


def register(subparsers) -> None:
    """Add the ``khepera-sim`` command."""
    p = subparsers.add_parser(
        "khepera-sim",
        help="serve a virtual Khepera II on a pseudo-terminal",
        description=(
            "Serve the Khepera II serial protocol for a simulated robot on a pseudo-terminal. "
            "The first line of output is the terminal's path: use it as --port DEVICE. "
            "Serves until interrupted (Ctrl-C) or terminated."
        ),
    )
    p.add_argument(
        "--scenario",
        metavar="PATH",
        help="scenario file whose [world] to simulate (default: the embedded box)",
    )
    p.add_argument(
        "--seed", type=seed, default=0, help="seed of the simulator and of the faults (default 0)"
    )
    p.add_argument(
        "--baud",
        type=int,
        choices=BAUDS,
        default=None,
        metavar="B",
        help="the robot's baud setting; clients at another rate get junk (default: answer any)",
    )
    p.add_argument(
        "--reboot-every",
        type=interval,
        default=None,
        metavar="MIN:MAX",
        help="reboot after a number of commands drawn from MIN..MAX (thesis: 100-2000 steps)",
    )
    p.add_argument(
        "--corrupt",
        type=rate,
        default=0.0,
        metavar="RATE",
        help="chance per reply byte of corruption",
    )
    p.add_argument(
        "--drop", type=rate, default=0.0, metavar="RATE", help="chance per reply of dropping it"
    )
    p.add_argument(
        "--time-scale",
        type=time_scale,
        default=1.0,
        metavar="X",
        help="robot seconds per wall-clock second: 1 real time (default), 10 ten times faster, "
        "0 instantaneous position moves (fast tests)",
    )
    p.add_argument(
        "--line-rate",
        action="store_true",
        help="take the time the bytes would take on a real line (11 bits a byte)",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Serve until SIGINT or SIGTERM; exit status 0."""
    from pathrev.environments.simbox import SimBox
    from pathrev.environments.virtual import VirtualKhepera
    from pathrev.scenarios import load

    scenario = load(args.scenario)
    backend = SimBox.from_scenario(scenario, args.seed)
    stop = threading.Event()
    previous = {s: signal.signal(s, lambda *_: stop.set()) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        with VirtualKhepera(
            backend, baud=args.baud, line_rate=args.line_rate, reboot_every=args.reboot_every,
            corrupt=args.corrupt, drop=args.drop, seed=args.seed, time_scale=args.time_scale,
        ) as vk:  # fmt: skip
            print(vk.path, flush=True)
            print(f"pathrev khepera-sim: serving {scenario.name!r} (seed {args.seed}, time scale "
                  f"{args.time_scale:g}) on {vk.path}; stop with Ctrl-C",
                  file=sys.stderr, flush=True)  # fmt: skip
            while not stop.wait(0.2):
                if vk.error is not None:
                    raise vk.error
            stats = ", ".join(f"{v} {k}" for k, v in vk.stats.items())
        print(f"pathrev khepera-sim: stopped ({stats})", file=sys.stderr, flush=True)
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    return 0

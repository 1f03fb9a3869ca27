"""How close the serial driver comes to the line's own limit: sensor polls per second.

A :class:`~pathrev.environments.virtual.VirtualKhepera` (backed by the default box's
SimBox) emulates the line rate: each exchange takes the time its bytes would take on a
real line, 11 bits a byte (start, 8 data, 2 stop) at the set baud. The driver polls the
proximity sensors (``N``) back to back through the pseudo-terminal for a while, at 38400
and at 9600 baud. The line allows ``baud / (11 * bytes)`` polls a second, where ``bytes``
is the command plus its reply (``N\\n`` and ``n,v0,...,v7\\r\\n``, as measured); the
figure is the fraction of that the driver reaches. What is lost is the driver's own
overhead (Python, the pty, the virtual robot's thread and the simulated reading).

Prints one JSON line last: ``line_rate_fraction`` (the lower of the two rates) plus the
details. Goal: >= 0.9.

    python benchmarks/serial.py [--seconds S]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

# This file shares its name with pyserial's module: keep its own folder off the import path.
_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path[:] = [p for p in sys.path if os.path.abspath(p or os.curdir) != _HERE]

from pathrev.environments.khepera import protocol
from pathrev.environments.khepera.driver import Driver, open_port
from pathrev.environments.virtual import VirtualKhepera

BAUDS = (38400, 9600)


def measure(baud: int, seconds: float) -> dict:
    """Polls per second at ``baud``, and the line's own limit, over about ``seconds``."""
    with VirtualKhepera(baud=baud, line_rate=True, seed=0) as vk:
        driver = Driver(open_port(vk.path, baud), timeout=1.0, retries=0)
        try:
            for _ in range(3):  # warm up: caches, the first exchange's set-up
                driver.command("N")
            polls, nbytes = 0, 0
            t0 = time.perf_counter()
            while time.perf_counter() - t0 < seconds:
                values = driver.command("N")
                polls += 1
                nbytes += len(protocol.encode("N")) + len(protocol.encode_reply("n", values))
            elapsed = time.perf_counter() - t0
            faults = len(driver.events)
        finally:
            driver.close()
    per_poll = nbytes / polls
    allowed = baud / (protocol.BITS_PER_BYTE * per_poll)
    achieved = polls / elapsed
    return {
        "baud": baud,
        "polls": polls,
        "seconds": round(elapsed, 3),
        "bytes_per_poll": round(per_poll, 2),
        "polls_per_s": round(achieved, 2),
        "line_allows_per_s": round(allowed, 2),
        "fraction": round(achieved / allowed, 4),
        "faults": faults,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--seconds", type=float, default=3.0, help="seconds of polling per baud rate"
    )
    args = parser.parse_args()
    details = {}
    for baud in BAUDS:
        details[str(baud)] = m = measure(baud, args.seconds)
        print(f"{baud:>6} baud: {m['polls_per_s']:7.2f} polls/s of {m['line_allows_per_s']:7.2f} "
              f"the line allows ({m['bytes_per_poll']} bytes a poll): {m['fraction']:.3f}")  # fmt: skip
    fraction = min(m["fraction"] for m in details.values())
    print(json.dumps({"line_rate_fraction": fraction, "goal": 0.9, "details": details}))


if __name__ == "__main__":
    main()

"""How closely ``pathrev khepera-sim`` keeps a Khepera II's time: a strict client's figures.

Starts ``pathrev khepera-sim`` (real time, the default box) and speaks to it with pyserial
alone, as client software written for a real robot does:

- speed mode: ``D,5,5``, wait 0.5 s, ``H``: the travel against the 5 pulses per 10 ms the
  time between the two commands' acknowledgements allows (``speed_ratio``, goal 1 +- 0.05);
- position mode: ``C,2000,2000``: how long the acknowledgement took (goal < 0.3 s), ``H`` right
  after it (short of the target), and how long until ``K`` reports both targets reached,
  against the default speed profile's 1.8 s (``move_ratio``, goal within 1 +- 0.1; the goal
  of "done within 10 s" is far above it).

Prints one JSON line last.

    python benchmarks/virtual_realtime.py
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

# benchmarks/serial.py shares its name with pyserial's module: keep this folder off the path.
_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path[:] = [p for p in sys.path if os.path.abspath(p or os.curdir) != _HERE]

import serial

from pathrev.environments.khepera import protocol


def ask(link: serial.Serial, command: bytes) -> tuple[int, ...]:
    link.write(command + b"\r")
    line = link.readline()
    if not line.startswith(command[:1].lower()):
        raise SystemExit(f"unexpected reply to {command!r}: {line!r}")
    return tuple(int(v) for v in line.strip().split(b",")[1:])


def main() -> None:
    proc = subprocess.Popen(
        [sys.executable, "-m", "pathrev", "khepera-sim", "--seed", "0"],
        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
    )  # fmt: skip
    try:
        path = proc.stdout.readline().strip()
        link = serial.Serial(path, 9600, timeout=2.0, stopbits=2)
        ask(link, b"D,5,5")
        started = time.monotonic()
        time.sleep(0.5)
        travel = ask(link, b"H")[0]
        ran = time.monotonic() - started
        ask(link, b"D,0,0")
        at = ask(link, b"H")[0]
        target = at + 2000
        sent = time.monotonic()
        ask(link, b"C,%d,%d" % (target, target))
        acked = time.monotonic() - sent
        right_after = ask(link, b"H")[0]
        while ask(link, b"K")[:1] != (1,) or ask(link, b"H")[0] != target:
            time.sleep(0.005)
        done = time.monotonic() - sent
        link.close()
    finally:
        proc.terminate()
        proc.wait(timeout=10)
    profile = protocol.profile_seconds(2000, 20, 64)
    result = {
        "speed_travel_pulses": travel,
        "speed_seconds": round(ran, 4),
        "speed_ratio": round(travel / (500 * ran), 4),
        "ack_seconds": round(acked, 5),
        "h_right_after_ack": right_after - at,
        "move_seconds": round(done, 3),
        "profile_seconds": round(profile, 3),
        "move_ratio": round(done / profile, 4),
    }
    print(f"D,5,5 for {ran:.3f} s: {travel} pulses ({result['speed_ratio']:.3f} of 500/s); "
          f"C,2000: acked in {acked * 1000:.2f} ms, H right after {right_after - at}, "
          f"done in {done:.3f} s (profile {profile:.3f} s)")  # fmt: skip
    print(json.dumps(result))


if __name__ == "__main__":
    main()

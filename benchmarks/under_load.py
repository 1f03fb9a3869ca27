"""The whole test suite, several times in a row, on a machine kept busy: is it robust under load?

Starts ``--hogs`` CPU-bound processes (default 2: each spins in a loop), then runs the test
suite ``--runs`` times one after the other (default 3), then stops the hogs it started. A
test that asserts a wall time, or that sleeps and assumes something has happened meanwhile,
fails here sooner or later; the suite's tests wait on events instead.

Arguments after ``--`` go to pytest (default: the whole suite, quiet). Prints each run's
outcome as it ends, and one JSON line last: ``runs``, ``passed`` (runs that passed),
``failed`` (runs that failed), ``hogs``, and per run its exit status, duration in seconds and
the failed tests' ids.

    python benchmarks/under_load.py [--runs N] [--hogs H] [-- PYTEST_ARGS...]

Exits 0 when every run passed, else 1.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SPIN = "while True:\n    pass\n"
#: pytest's summary line for a failed or erroring test: ``FAILED tests/x.py::test_y - ...``.
FAILED = re.compile(r"^(?:FAILED|ERROR) (\S+)", re.MULTILINE)
#: pytest's closing line: ``3 failed, 250 passed, 4 skipped in 301.2s``.
COUNTS = re.compile(r"\d+ (?:passed|failed|errors?)\b.* in [\d.]+s")


def start_hogs(n: int) -> list[subprocess.Popen]:
    """``n`` processes that each keep one core busy until stopped."""
    return [
        subprocess.Popen([sys.executable, "-c", SPIN], stdin=subprocess.DEVNULL) for _ in range(n)
    ]


def stop(procs: list[subprocess.Popen]) -> None:
    """Stop the processes this script started, each by its own id."""
    for p in procs:
        if p.poll() is None:
            os.kill(p.pid, signal.SIGTERM)
    for p in procs:
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.kill(p.pid, signal.SIGKILL)
            p.wait()


def run_suite(pytest_args: list[str]) -> dict:
    """One run of pytest: its exit status, duration and failed tests."""
    argv = [sys.executable, "-m", "pytest", "-rfE", "-p", "no:cacheprovider", *pytest_args]
    start = time.monotonic()
    proc = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, check=False)
    counted = [line for line in proc.stdout.splitlines() if COUNTS.search(line)]
    tail = counted[-1:] or proc.stdout.strip().splitlines()[-1:] or [""]
    return {
        "status": proc.returncode,
        "seconds": round(time.monotonic() - start, 1),
        "failed_tests": FAILED.findall(proc.stdout),
        "summary": tail[0],
    }


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    cut = argv.index("--") if "--" in argv else len(argv)
    ours, theirs = argv[:cut], argv[cut + 1 :]
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3, help="runs of the suite (default 3)")
    parser.add_argument("--hogs", type=int, default=2, help="CPU-bound processes (default 2)")
    args = parser.parse_args(ours)
    if args.runs < 1 or args.hogs < 0:
        parser.error("--runs must be >= 1 and --hogs >= 0")
    hogs = start_hogs(args.hogs)
    runs = []
    try:
        for k in range(args.runs):
            result = run_suite(theirs)
            runs.append(result)
            print(f"run {k + 1}/{args.runs}: exit {result['status']}, {result['seconds']} s, "
                  f"{result['summary']}", file=sys.stderr, flush=True)  # fmt: skip
    finally:
        stop(hogs)
    passed = sum(r["status"] == 0 for r in runs)
    print(json.dumps({
        "runs": len(runs), "passed": passed, "failed": len(runs) - passed, "hogs": args.hogs,
        "details": [{k: r[k] for k in ("status", "seconds", "failed_tests")} for r in runs],
    }))  # fmt: skip
    return 0 if passed == len(runs) else 1


if __name__ == "__main__":
    sys.exit(main())

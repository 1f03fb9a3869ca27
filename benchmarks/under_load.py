"""The whole test suite, several times in a row, on a machine kept busy: is it robust under load?

Starts ``--hogs`` CPU-bound processes (default 2: each spins in a loop), then runs the test
suite ``--runs`` times one after the other (default 3), then stops the hogs it started. A
test that asserts a wall time, or that sleeps and assumes something has happened meanwhile,
fails here sooner or later; the suite's tests wait on events instead.

Arguments after ``--`` go to pytest (default: the whole suite, quiet). Each run writes a
JUnit XML report (``--junitxml``, to a temporary folder), from which every failing or erroring
test is read with its failure text: the flake that fails one run in ten is named, with what it
said, not only counted. Prints each run's outcome as it ends and each failure's message, and
one JSON line last: ``runs``, ``passed_runs`` (runs that passed; also as ``passed``),
``failed`` (runs that failed), ``hogs``, ``failed_tests`` (the ids of the tests that failed in
any run, sorted, each once), ``failures`` (per failure: the run, the test's id, its message
and the end of its traceback), and ``details``: per run its exit status, duration in seconds
and the failed tests' ids.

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
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SPIN = "while True:\n    pass\n"
#: pytest's summary line for a failed or erroring test: ``FAILED tests/x.py::test_y - ...``.
FAILED = re.compile(r"^(?:FAILED|ERROR) (\S+)", re.MULTILINE)
#: pytest's closing line: ``3 failed, 250 passed, 4 skipped in 301.2s``.
COUNTS = re.compile(r"\d+ (?:passed|failed|errors?)\b.* in [\d.]+s")
#: How much of a failure's traceback is kept (its end: where it failed, and why).
TEXT_CHARS = 4000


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


def test_id(case: ET.Element) -> str:
    """A JUnit (xunit1) test case's pytest id: ``tests/x.py::test_y[p]``, a class in between."""
    file, name = case.get("file") or "", case.get("name") or ""
    classname = case.get("classname") or ""
    module = file.removesuffix(".py").replace("/", ".")
    if not file:
        return f"{classname}::{name}"
    if classname.startswith(module + "."):
        return f"{file}::{classname[len(module) + 1 :].replace('.', '::')}::{name}"
    return f"{file}::{name}"


def failures_in(report: Path) -> list[dict]:
    """Every failed or erroring test case of a JUnit XML report: its id, message and text."""
    found = []
    for case in ET.parse(report).getroot().iter("testcase"):
        for problem in (*case.findall("failure"), *case.findall("error")):
            text = (problem.text or "").strip()
            found.append({
                "test": test_id(case), "kind": problem.tag,
                "message": problem.get("message") or "", "text": text[-TEXT_CHARS:],
            })  # fmt: skip
    return found


def tally(report: Path) -> str:
    """The counts of a JUnit XML report, as pytest's closing line gives them."""
    suite = ET.parse(report).getroot()
    suite = suite if suite.tag == "testsuite" else suite.find("testsuite")
    n = {k: int(suite.get(k, 0)) for k in ("tests", "failures", "errors", "skipped")}
    passed = n["tests"] - n["failures"] - n["errors"] - n["skipped"]
    return (f"{n['failures']} failed, {passed} passed, {n['skipped']} skipped, "
            f"{n['errors']} errors in {suite.get('time')}s")  # fmt: skip


def run_suite(pytest_args: list[str]) -> dict:
    """One run of pytest: its exit status, duration, failed tests and their failure texts."""
    with tempfile.TemporaryDirectory(prefix="under-load-") as tmp:
        report = Path(tmp) / "junit.xml"
        argv = [sys.executable, "-m", "pytest", "-rfE", "-p", "no:cacheprovider",
                f"--junitxml={report}", "-o", "junit_family=xunit1", *pytest_args]  # fmt: skip
        start = time.monotonic()
        proc = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, check=False)
        seconds = round(time.monotonic() - start, 1)
        failures = failures_in(report) if report.exists() else []
        totals = tally(report) if report.exists() else None
    counted = [line for line in proc.stdout.splitlines() if COUNTS.search(line)]
    tail = counted[-1:] or ([totals] if totals else proc.stdout.strip().splitlines()[-1:]) or [""]
    failed = [f["test"] for f in failures] or FAILED.findall(proc.stdout)
    if proc.returncode != 0 and not failures:  # no report, or a failure outside any test
        output = (proc.stdout + proc.stderr).strip()
        failures = [{"test": None, "kind": "run", "message": f"pytest exited {proc.returncode}",
                     "text": output[-TEXT_CHARS:]}]  # fmt: skip
    return {
        "status": proc.returncode,
        "seconds": seconds,
        "failed_tests": failed,
        "failures": failures,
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
            for f in result["failures"]:
                message = " ".join(f["message"].split())[:300]
                print(f"  {f['kind']}: {f['test']}: {message}", file=sys.stderr, flush=True)
    finally:
        stop(hogs)
    passed = sum(r["status"] == 0 for r in runs)
    failures = [{"run": k + 1, **f} for k, r in enumerate(runs) for f in r["failures"]]
    print(json.dumps({
        "runs": len(runs), "passed_runs": passed, "passed": passed, "failed": len(runs) - passed,
        "hogs": args.hogs,
        "failed_tests": sorted({f["test"] for f in failures if f["test"] is not None}),
        "failures": failures,
        "details": [{k: r[k] for k in ("status", "seconds", "failed_tests")} for r in runs],
    }))  # fmt: skip
    return 0 if passed == len(runs) else 1


if __name__ == "__main__":
    sys.exit(main())

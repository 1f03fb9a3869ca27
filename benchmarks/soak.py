"""Fault soak: ``pathrev local`` and ``pathrev explore`` through the driver and a virtual
Khepera that reboots, garbles bytes and drops replies; counts what was injected and survived.

The virtual Khepera (in this process, on a pseudo-terminal, no line-rate emulation) serves a
simulator of the scenario's world and reboots after a number of *commands* drawn from
``--reboot-every`` (default 100..2000 commands: about every 10-190 steps, harsher than the
thesis' 100-2000 steps), replaces each reply byte with junk at ``--corrupt`` (default 1e-3)
and drops each reply at ``--drop`` (default 1%). The command runs as a user would run it
(``pathrev.cli.main``) with ``--port``; its ``events.jsonl`` is then checked: every step is
recorded once, every reboot noticed (a ``line`` event of fault ``reboot``) and recovered.

    python benchmarks/soak.py                        # local, 5000 steps
    python benchmarks/soak.py --command explore      # explore, enough runs for 5000 actions

The last line printed is the JSON of the counts.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
# Run as a script, this folder comes first on the path, and its serial.py would shadow pyserial.
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != HERE]
S1D = ROOT / "scenarios" / "local-1d.toml"


def soak(
    command: str,
    out: Path,
    *,
    steps: int = 5000,
    runs: int = 1000,
    seed: int = 1,
    reboot_every: tuple[int, int] = (100, 2000),
    corrupt: float = 1e-3,
    drop: float = 0.01,
    timeout: float = 0.05,
    retries: int | None = None,
    stall_time: float = 0.005,
) -> dict:
    """Run ``command`` (``local`` or ``explore``) against a faulty virtual Khepera into ``out``;
    returns the counts (see :func:`counts`). ``timeout``, ``retries`` (default: the
    driver's) and ``stall_time`` go to the driver."""
    from pathrev import cli, scenarios
    from pathrev.environments.simbox import SimBox
    from pathrev.environments.virtual import VirtualKhepera

    scenario = scenarios.load(S1D if command == "local" else None)
    backend = SimBox.from_scenario(scenario, seed)
    line = ["--timeout", str(timeout), "--stall-time", str(stall_time), "--out", str(out)]
    if retries is not None:
        line += ["--retries", str(retries)]
    began = time.perf_counter()
    with VirtualKhepera(
        backend, reboot_every=reboot_every, corrupt=corrupt, drop=drop, seed=seed
    ) as vk:
        if command == "local":
            args = ["local", "--scenario", str(S1D), "--steps", str(steps), "--seed", str(seed),
                    "--predictors", "IRR,REW2"]  # fmt: skip
        else:
            args = ["explore", "--no-progress", "--runs", str(runs), "--seed", str(seed),
                    "--home", "virtual"]  # fmt: skip
        status = cli.main([*args, "--port", vk.path, *line])
        injected = dict(vk.stats)
        error = vk.error
    seconds = time.perf_counter() - began
    if error is not None:
        raise error
    result = {"command": command, "status": status, "seconds": round(seconds, 1)}
    result["injected"] = injected
    result.update(counts(out))
    return result


def counts(out: Path) -> dict:
    """What ``out/events.jsonl`` shows: line faults by kind, and how steps were recorded.

    ``steps``: action events; ``duplicates`` / ``missing``: step numbers recorded twice / never
    (local: 0..N-1; explore: each run's forward and reverse positions); ``garbled_by_noise``:
    garbled replies that hold a junk byte; ``rebooted_steps``:
    steps a reboot cut, ``retried`` (the move was made again, travel known) or ``failed``
    (recorded with its travel unknown).
    """
    from pathrev.recording import read_events

    header, events = read_events(out)
    line = Counter(e["fault"] for e in events if e["type"] == "line")
    # Garbled by the line's noise: the raw reply holds a byte the protocol never sends (the
    # rest are replies that came late on a loaded machine and met the next command).
    noise = sum(
        1
        for e in events
        if e["type"] == "line" and e["fault"] == "garbled" and "\\x" in (e["raw"] or "")
    )
    actions = [e for e in events if e["type"] == "action"]
    if header["kind"] == "local":
        keys = Counter(e["step"] for e in actions)
        expected = set(range(int(header["steps"])))
        retried = sum(1 for e in actions if e["info"].get("rebooted") and e["info"]["travel_known"])
        failed = sum(
            1 for e in actions if e["info"].get("rebooted") and not e["info"]["travel_known"]
        )
        runs = None
    else:
        ends = {e["run"]: e for e in events if e["type"] == "run_end"}
        keys = Counter((e["run"], e["phase"], e["k"]) for e in actions)
        expected = {
            (r, phase, k)
            for r, end in ends.items()
            for phase in ("forward", "reverse")
            for k in range(len(end["sequence"]))
        }
        retried = sum(1 for e in actions if e.get("rebooted") and e["travel_known"])
        failed = sum(1 for e in actions if e.get("rebooted") and not e["travel_known"])
        runs = len(ends)
    return {
        "steps": len(actions),
        "runs": runs,
        "duplicates": sum(1 for n in keys.values() if n > 1),
        "missing": len(expected - set(keys)),
        "unexpected": len(set(keys) - expected),
        "rebooted_steps": {"retried": retried, "failed": failed},
        "line": dict(sorted(line.items())),
        "garbled_by_noise": noise,
    }


def main() -> None:
    import tempfile

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--command", choices=("local", "explore"), default="local")
    parser.add_argument("--steps", type=int, default=5000, help="local: actions (default 5000)")
    parser.add_argument("--runs", type=int, default=1000, help="explore: runs (default 1000: some 5000 actions with continuous actions)")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        result = soak(args.command, Path(tmp) / "soak", steps=args.steps, runs=args.runs,
                      seed=args.seed)  # fmt: skip
    print(json.dumps(result), file=sys.stdout)


if __name__ == "__main__":
    main()

"""The thesis' local-experiment findings (§5.1, §6) in the simulator, as figures.

Runs the repository's scenarios ``local-1d.toml``, ``local-2d-tuned.toml`` and
``local-2d.toml`` (the thesis' 2D thresholds verbatim) over several seeds, and the censored
runs of §6's first conclusion, then prints a table and, as its last line, one JSON object:
the figures (means over seeds) and which findings reproduce.

Figures per predictor: ``success`` (whole run, abstention = miss), ``early`` (mean of the first
five windows of 100 scored actions), ``before_jam`` (scored actions before the first jam),
``jam`` (scored actions made during a jam), ``after_3000`` (scored actions from step 3000
on, jams left out). Censoring: collisions per 1000 actions of the same
scenario and seed, uncensored and censored by each of ``CENSORS``.

    python benchmarks/findings.py            # 3 seeds, the scenarios' full lengths (~1 min)
    python benchmarks/findings.py --quick    # 1 seed, shorter runs
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

from pathrev import scenarios
from pathrev.environments.simbox import SimBox
from pathrev.experiments.local import LocalConfig, run
from pathrev.experiments.replay import jammed, success_where
from pathrev.recording import read_events

ROOT = Path(__file__).resolve().parents[1] / "scenarios"
CENSORS = ("IRR", "IRR-strong", "REW2")


def one_run(name: str, seed: int, steps: int | None, predictors=None, censor=None):
    """Run a scenario once in a temporary folder: ``(summary, header, events, seconds)``."""
    scenario = scenarios.load(ROOT / name)
    with tempfile.TemporaryDirectory() as tmp:
        started = time.perf_counter()
        with SimBox.from_scenario(scenario, seed) as env:
            summary = run(
                LocalConfig(scenario, seed=seed, steps=steps, predictors=predictors, censor=censor),
                env,
                tmp,
            )
        seconds = time.perf_counter() - started
        header, events = read_events(tmp)
    return summary, header, events, seconds


def figures(summary: dict, header: dict, events: list[dict]) -> dict:
    """Per predictor: success, early, before_jam, jam."""
    names = list(summary["predictors"])
    jams = header["scenario"]["world"].get("jams") or []
    first_jam = min((a for a, _ in jams), default=None)
    before = success_where(events, names, lambda e: first_jam is None or e["step"] < first_jam)
    during = success_where(events, names, jammed)
    late = success_where(
        events,
        names,
        lambda e: (
            3000 <= e["step"]
            and not jammed(e)
            and (first_jam is None or e["step"] < first_jam or e["step"] >= max(b for _, b in jams))
        ),
    )
    out = {}
    for n in names:
        p = summary["predictors"][n]
        w = p["windows"][:5]
        out[n] = {
            "success": p["success_rate"],
            "early": sum(w) / len(w) if w else None,
            "before_jam": before["predictors"][n],
            "jam": during["predictors"][n],
            "after_3000": late["predictors"][n],
            "abstentions": p["abstentions"],
        }
    return out


def mean_figures(runs: list[dict]) -> dict:
    names = list(runs[0])
    keys = list(runs[0][names[0]])
    return {
        n: {
            k: (
                statistics.fmean(r[n][k] for r in runs)
                if all(r[n][k] is not None for r in runs)
                else None
            )
            for k in keys
        }
        for n in names
    }


def study(name: str, seeds: range, steps: int | None) -> tuple[dict, float, int]:
    runs, seconds, actions = [], 0.0, 0
    for seed in seeds:
        summary, header, events, s = one_run(name, seed, steps)
        runs.append(figures(summary, header, events))
        seconds += s
        actions += summary["steps"]
    return mean_figures(runs), seconds, actions


def censoring(name: str, seeds: range, steps: int) -> dict:
    """Mean collisions per 1000 actions: uncensored, and censored by each of CENSORS."""
    out = {}
    for censor in (None, *CENSORS):
        values = []
        for seed in seeds:
            summary, *_ = one_run(name, seed, steps, predictors=("IRR",), censor=censor)
            values.append(summary["collisions_per_1000"])
        out[censor or "none"] = statistics.fmean(values)
    return out


def table(title: str, figs: dict) -> None:
    print(f"\n{title}", file=sys.stderr)
    print(
        f"  {'':11s} {'success':>8s} {'early':>8s} {'pre-jam':>8s} {'jam':>8s} {'>=3000':>8s} {'abst.':>6s}",
        file=sys.stderr,
    )
    fmt = lambda v: f"{v:8.3f}" if v is not None else f"{'-':>8s}"
    for n, f in figs.items():
        print(
            f"  {n:11s} {fmt(f['success'])} {fmt(f['early'])} {fmt(f['before_jam'])} {fmt(f['jam'])} {fmt(f['after_3000'])} "
            f"{f['abstentions']:6.0f}",
            file=sys.stderr,
        )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="one seed, shorter runs")
    args = parser.parse_args(argv)
    seeds = range(1 if args.quick else args.seeds)
    steps_1d = 1900 if args.quick else None  # the 1D jams end at 1800
    steps_2d = 4300 if args.quick else None  # the 2D jam ends at 4000

    one_d, s1, n1 = study("local-1d.toml", seeds, steps_1d)
    two_d, s2, n2 = study("local-2d-tuned.toml", seeds, steps_2d)
    thesis_2d, _, _ = study("local-2d.toml", range(1), steps_2d)
    censor_1d = censoring("local-1d.toml", seeds, 1200)
    censor_2d = censoring("local-2d-tuned.toml", seeds, 1500)

    table("1D (local-1d.toml)", one_d)
    table("2D, thresholds on the simulator's scale (local-2d-tuned.toml)", two_d)
    table("2D, the thesis' thresholds (local-2d.toml)", thesis_2d)
    print(
        f"\ncollisions per 1000 actions, 1D: {censor_1d}\n                            2D: {censor_2d}",
        file=sys.stderr,
    )

    f1, f2 = one_d, two_d
    checks = {
        "1d_irr_well_above_rnd": f1["IRR"]["success"] - f1["RND"]["success"] >= 0.15,
        "1d_irr_above_maj": f1["IRR"]["before_jam"] > f1["MAJ"]["before_jam"],
        "1d_irr_near_80_early": 0.7 <= f1["IRR"]["early"] <= 0.9,
        "1d_jam_irr_drops": f1["IRR"]["jam"] < f1["IRR"]["before_jam"] - 0.3,
        "1d_jam_rew_rew2_hold": min(f1["REW"]["jam"], f1["REW2"]["jam"]) >= 0.7,
        "1d_jam_irr_strong_recovers": f1["IRR-strong"]["jam"] >= 0.6,
        "1d_rew2_above_irr_above_rew": f1["REW2"]["before_jam"]
        > f1["IRR"]["before_jam"]
        > f1["REW"]["before_jam"],
        "2d_irr_well_above_rnd": f2["IRR"]["success"] - f2["RND"]["success"] >= 0.15,
        "2d_irr_above_maj": f2["IRR"]["before_jam"] > f2["MAJ"]["before_jam"],
        "2d_irr_at_least_60_after_3000": f2["IRR"]["after_3000"] >= 0.6,
        "2d_jam_irr_drops": f2["IRR"]["jam"] < f2["IRR"]["before_jam"] - 0.3,
        "2d_jam_rew_rew2_hold": min(f2["REW"]["jam"], f2["REW2"]["jam"]) >= 0.7,
        "2d_jam_irr_strong_recovers": f2["IRR-strong"]["jam"] >= 0.6,
        "2d_rl2_above_irr": f2["RL2"]["before_jam"] > f2["IRR"]["before_jam"],
        "2d_thesis_thresholds_irr_never_predicts_failure": abs(
            thesis_2d["IRR"]["success"] - thesis_2d["MAJ"]["success"]
        )
        < 0.01,
        "1d_censoring_lowers_collisions": censor_1d["IRR"] <= 0.8 * censor_1d["none"],
        "2d_censoring_lowers_collisions": censor_2d["IRR"] <= 0.8 * censor_2d["none"],
    }
    result = {
        "benchmark": "findings",
        "seeds": len(seeds),
        "1d": one_d,
        "2d_tuned": two_d,
        "2d_thesis": thesis_2d,
        "censoring_collisions_per_1000": {"1d": censor_1d, "2d_tuned": censor_2d},
        "seconds_per_1000_actions": {"1d": 1000 * s1 / n1, "2d": 1000 * s2 / n2},
        "reproduced": checks,
    }
    print(json.dumps(result, allow_nan=False))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""The thesis' local-experiment findings (§5.1, §6) in the simulator, as figures.

Runs the repository's scenarios ``local-1d.toml``, ``local-2d-tuned.toml`` and
``local-2d.toml`` (the thesis' 2D thresholds verbatim) over several seeds, and the censored
runs of §6's first conclusion, then prints a table per scenario and, as its last line, one
JSON object: the figures (means over seeds) and each finding, reproduced or not, with the
scenario it was checked on and the figures that decide it.

Figures per predictor, each a success rate (abstention = miss) and, as ``*_ba``, the balanced
accuracy beside it (a base rate scores 0.5; :mod:`pathrev.predictors.scores`): ``success``
(whole run), ``early`` (mean success rate of the first five windows of 100 steps),
``before_jam`` (scored actions before the first jam), ``jam`` (scored actions made during a
jam: all of them fail, so only the success rate is given), ``after_3000`` (scored actions from
step 3000 on, jams left out); ``recall`` is the share of the collisions before the first jam
that the predictor saw coming. Censoring: collisions per 1000 actions of the same scenario
and seed, uncensored and censored by each of ``CENSORS``.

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
from pathrev.experiments.replay import jammed, scored_actions, scores_of, success_where
from pathrev.recording import read_events

ROOT = Path(__file__).resolve().parents[1] / "scenarios"
CENSORS = ("IRR", "IRR-strong", "REW2")


def one_run(name: str, seed: int, steps: int | None, predictors=None, censor=None):
    """Run a scenario once in a temporary folder: ``(summary, header, events, seconds)``; the
    events are rescored (they carry the predictors' continuous verdicts)."""
    from pathrev.experiments.local import replay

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
    return summary, header, replay(header, events)[1], seconds


def figures(summary: dict, header: dict, events: list[dict]) -> dict:
    """Per predictor: the success rates and balanced accuracies of the module's notes."""
    names = list(summary["predictors"])
    jams = header["scenario"]["world"].get("jams") or []
    first_jam = min((a for a, _ in jams), default=None)
    last_jam = max((b for _, b in jams), default=None)

    def before(e):
        return first_jam is None or e["step"] < first_jam

    def late(e):
        return (
            3000 <= e["step"]
            and not jammed(e)
            and (first_jam is None or e["step"] < first_jam or e["step"] >= last_jam)
        )

    scored = scored_actions(events)
    parts = {
        "before_jam": [e for e in scored if before(e)],
        "after_3000": [e for e in scored if late(e)],
    }
    during = success_where(events, names, jammed)
    out = {}
    for n in names:
        p = summary["predictors"][n]
        w = p["windows"][:5]
        row = {
            "success": p["success_rate"],
            "success_ba": p["balanced_accuracy"],
            "early": sum(w) / len(w) if w else None,
        }
        for key, kept in parts.items():
            s = scores_of(kept, n) if kept else None
            row[key] = s.success_rate if s else None
            row[f"{key}_ba"] = s.balanced_accuracy if s else None
            if key == "before_jam":
                row["recall"] = s.recall if s else None
                row["brier"] = s.brier if s else None
        row["jam"] = during["predictors"][n]
        row["abstentions"] = p["abstentions"]
        out[n] = row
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


COLUMNS = (
    ("success", "success"),
    ("success_ba", "bal.acc"),
    ("early", "early"),
    ("before_jam", "pre-jam"),
    ("before_jam_ba", "bal.acc"),
    ("recall", "recall"),
    ("jam", "jam"),
    ("after_3000", ">=3000"),
    ("after_3000_ba", "bal.acc"),
)


def table(title: str, figs: dict) -> None:
    print(f"\n{title}", file=sys.stderr)
    print(
        f"  {'':11s}" + "".join(f" {label:>8s}" for _, label in COLUMNS) + f" {'abst.':>6s}",
        file=sys.stderr,
    )
    for n, f in figs.items():
        cells = "".join(f" {f[k]:8.3f}" if f[k] is not None else f" {'-':>8s}" for k, _ in COLUMNS)
        print(f"  {n:11s}{cells} {f['abstentions']:6.0f}", file=sys.stderr)


def finding(scenario: str, reproduced: bool, figures: str) -> dict:
    """One finding: whether it reproduced, on which scenario, and the figures deciding it."""
    return {"scenario": scenario, "reproduced": bool(reproduced), "figures": figures}


def _f(v) -> str:
    return "-" if v is None else f"{v:.3f}"


def findings(f1: dict, f2: dict, thesis_2d: dict, censor_1d: dict, censor_2d: dict) -> dict:
    """The thesis' findings (§5.1, §6) and this project's bar, each checked on its scenario."""
    one, two, raw = "local-1d.toml", "local-2d-tuned.toml", "local-2d.toml"
    irr1, irr2 = f1["IRR"], f2["IRR"]
    return {
        "1d_irr_well_above_rnd": finding(
            one,
            irr1["success"] - f1["RND"]["success"] >= 0.15,
            f"IRR {_f(irr1['success'])} vs RND {_f(f1['RND']['success'])} (success, whole run)",
        ),
        "1d_irr_above_maj": finding(
            one,
            irr1["before_jam"] > f1["MAJ"]["before_jam"],
            f"IRR {_f(irr1['before_jam'])} vs MAJ {_f(f1['MAJ']['before_jam'])} (success, "
            "before the first jam)",
        ),
        "1d_irr_balanced_accuracy_above_maj_by_0.15": finding(
            one,
            irr1["before_jam_ba"] >= f1["MAJ"]["before_jam_ba"] + 0.15,
            f"IRR {_f(irr1['before_jam_ba'])} vs MAJ {_f(f1['MAJ']['before_jam_ba'])} "
            "(balanced accuracy, before the first jam)",
        ),
        "1d_irr_near_80_early": finding(
            one, 0.7 <= irr1["early"] <= 0.9, f"IRR {_f(irr1['early'])} (steps 0-499)"
        ),
        "1d_jam_irr_drops": finding(
            one,
            irr1["jam"] < irr1["before_jam"] - 0.3,
            f"IRR {_f(irr1['jam'])} in the jams vs {_f(irr1['before_jam'])} before",
        ),
        "1d_jam_rew_rew2_hold": finding(
            one,
            min(f1["REW"]["jam"], f1["REW2"]["jam"]) >= 0.7,
            f"REW {_f(f1['REW']['jam'])}, REW2 {_f(f1['REW2']['jam'])} in the jams",
        ),
        "1d_jam_irr_strong_recovers": finding(
            one, f1["IRR-strong"]["jam"] >= 0.6, f"IRR-strong {_f(f1['IRR-strong']['jam'])}"
        ),
        "1d_rew2_above_irr_above_rew": finding(
            one,
            f1["REW2"]["before_jam"] > irr1["before_jam"] > f1["REW"]["before_jam"],
            f"REW2 {_f(f1['REW2']['before_jam'])}, IRR {_f(irr1['before_jam'])}, "
            f"REW {_f(f1['REW']['before_jam'])} (success, before the first jam)",
        ),
        "2d_irr_well_above_rnd": finding(
            two,
            irr2["success"] - f2["RND"]["success"] >= 0.15,
            f"IRR {_f(irr2['success'])} vs RND {_f(f2['RND']['success'])}",
        ),
        "2d_irr_above_maj": finding(
            two,
            irr2["before_jam"] > f2["MAJ"]["before_jam"],
            f"IRR {_f(irr2['before_jam'])} vs MAJ {_f(f2['MAJ']['before_jam'])} (success, "
            "before the jam)",
        ),
        "2d_irr_balanced_accuracy_above_maj_by_0.15": finding(
            two,
            irr2["before_jam_ba"] >= f2["MAJ"]["before_jam_ba"] + 0.15,
            f"IRR {_f(irr2['before_jam_ba'])} vs MAJ {_f(f2['MAJ']['before_jam_ba'])} "
            "(balanced accuracy, before the jam)",
        ),
        "2d_irr_at_least_60_after_3000": finding(
            two, irr2["after_3000"] >= 0.6, f"IRR {_f(irr2['after_3000'])}"
        ),
        "2d_jam_irr_drops": finding(
            two,
            irr2["jam"] < irr2["before_jam"] - 0.3,
            f"IRR {_f(irr2['jam'])} in the jam vs {_f(irr2['before_jam'])} before",
        ),
        "2d_jam_rew_rew2_hold": finding(
            two,
            min(f2["REW"]["jam"], f2["REW2"]["jam"]) >= 0.7,
            f"REW {_f(f2['REW']['jam'])}, REW2 {_f(f2['REW2']['jam'])} in the jam",
        ),
        "2d_jam_irr_strong_recovers": finding(
            two, f2["IRR-strong"]["jam"] >= 0.6, f"IRR-strong {_f(f2['IRR-strong']['jam'])}"
        ),
        "2d_rl2_above_irr": finding(
            two,
            f2["RL2"]["before_jam"] > irr2["before_jam"],
            f"RL2 {_f(f2['RL2']['before_jam'])} vs IRR {_f(irr2['before_jam'])}, RL2 abstaining "
            f"{f2['RL2']['abstentions']:.0f} times",
        ),
        "2d_thesis_thresholds_irr_sees_collisions": finding(
            raw,
            (thesis_2d["IRR"]["recall"] or 0.0) > 0.0,
            f"IRR recall {_f(thesis_2d['IRR']['recall'])}, balanced accuracy "
            f"{_f(thesis_2d['IRR']['before_jam_ba'])} (eps_rev = 2200)",
        ),
        "1d_censoring_lowers_collisions": finding(
            one,
            censor_1d["IRR"] <= 0.8 * censor_1d["none"],
            f"{censor_1d['none']:.0f} -> {censor_1d['IRR']:.0f} per 1000 actions",
        ),
        "2d_censoring_lowers_collisions": finding(
            two,
            censor_2d["IRR"] <= 0.8 * censor_2d["none"],
            f"{censor_2d['none']:.0f} -> {censor_2d['IRR']:.0f} per 1000 actions",
        ),
    }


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
    thesis_2d, _, _ = study("local-2d.toml", seeds, steps_2d)
    censor_1d = censoring("local-1d.toml", seeds, 1200)
    censor_2d = censoring("local-2d-tuned.toml", seeds, 1500)

    table("1D (local-1d.toml)", one_d)
    table("2D, thresholds on the simulator's scale (local-2d-tuned.toml)", two_d)
    table("2D, the thesis' thresholds (local-2d.toml)", thesis_2d)
    print(
        f"\ncollisions per 1000 actions, 1D: {censor_1d}\n                            2D: {censor_2d}",
        file=sys.stderr,
    )
    checks = findings(one_d, two_d, thesis_2d, censor_1d, censor_2d)
    print(file=sys.stderr)
    for key, c in checks.items():
        mark = "reproduced    " if c["reproduced"] else "NOT reproduced"
        print(f"  {mark} {key} ({c['scenario']}): {c['figures']}", file=sys.stderr)
    result = {
        "benchmark": "findings",
        "seeds": len(seeds),
        "scenarios": {
            "1d": "local-1d.toml",
            "2d": "local-2d-tuned.toml",
            "2d_thesis": "local-2d.toml",
        },
        "1d": one_d,
        "2d_tuned": two_d,
        "2d_thesis": thesis_2d,
        "censoring_collisions_per_1000": {"1d": censor_1d, "2d_tuned": censor_2d},
        "seconds_per_1000_actions": {"1d": 1000 * s1 / n1, "2d": 1000 * s2 / n2},
        "reproduced": {k: c["reproduced"] for k, c in checks.items()},
        "findings": checks,
    }
    print(json.dumps(result, allow_nan=False))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Fault soak: ``pathrev local`` (5000 steps) and ``pathrev explore`` (1000 runs, some 5000
actions) through the driver and a virtual Khepera that reboots every 100-2000 commands,
garbles 1 reply byte in 1000 and drops 0.2% of the replies (``benchmarks/soak.py``: 1%),
complete with every step recorded once and every reboot noticed, logged and recovered from.

The runs are those of ``benchmarks/soak.py`` (which prints the same counts); no line-rate
emulation. The reply timeout is 250 ms, not the benchmark's 50: on a loaded machine a reply the
virtual robot was late to send would otherwise count as a drop, and the checks are about the
faults injected, not about the machine's load (and each drop costs a timeout: fewer drops
keep the test short).
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

from pathrev.theory.actions import ACTIONS

ROOT = Path(__file__).resolve().parents[2]


def _soak_module():
    spec = importlib.util.spec_from_file_location("pathrev_soak", ROOT / "benchmarks" / "soak.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def soak():
    return _soak_module()


@pytest.mark.parametrize(
    "command, size",
    [("local", {"steps": 5000}), ("explore", {"runs": 1000})],
    ids=["local-5000-steps", "explore-1000-runs"],
)
def test_soak_survives_reboots_noise_and_drops(soak, tmp_path, capsys, command, size):
    """The run completes (exit 0); no step is lost, recorded twice or out of place; every
    injected reboot is a 'reboot' line event followed by a 'restored' one; every dropped reply
    is a noticed silence; garbled replies are noticed; a step a reboot cut is marked retried
    or failed; summary.json counts the same line faults."""
    out = tmp_path / "soak"
    c = soak.soak(command, out, seed=3, timeout=0.25, retries=12, drop=0.002, **size)
    capsys.readouterr()
    print(json.dumps(c))  # the counts, for -s
    injected, line = c["injected"], c["line"]
    assert c["status"] == 0
    if command == "local":
        assert c["steps"] == 5000
    else:
        assert c["runs"] == 1000 and c["steps"] >= 4000
    assert c["duplicates"] == c["missing"] == c["unexpected"] == 0
    assert injected["reboots"] >= 5 and injected["dropped"] > 0 and injected["corrupted"] > 0
    assert line["reboot"] == injected["reboots"]
    assert line["restored"] == line["reboot"]
    # The reply to the closing stop command is not recorded: it may be the one drop unseen.
    assert line["timeout"] >= injected["dropped"] - 1
    assert 0 < c["garbled_by_noise"] <= injected["corrupted"]
    cut = c["rebooted_steps"]
    assert cut["retried"] + cut["failed"] <= injected["reboots"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["line_faults"] == line


def test_counts_see_a_lost_and_a_doubled_step(soak, tmp_path):
    """The soak's checker is not blind: a recording with a step dropped and another written
    twice shows one missing and one duplicate."""
    from pathrev import cli

    out = tmp_path / "r"
    scenario = str(ROOT / "scenarios" / "local-1d.toml")
    assert cli.main(["local", "--scenario", scenario, "--steps", "30", "--predictors", "RND",
                     "--out", str(out)]) == 0  # fmt: skip
    lines = (out / "events.jsonl").read_text().splitlines()
    events = [json.loads(x) for x in lines[1:]]
    steps = [k for k, e in enumerate(events) if e["type"] == "action"]
    lose, double = steps[5], steps[9]
    kept = [e for k, e in enumerate(events) if k != lose]
    kept.insert(kept.index(events[double]), dict(events[double]))
    for i, e in enumerate(kept):
        e["i"] = i
    (out / "events.jsonl").write_text("\n".join([lines[0], *map(json.dumps, kept)]) + "\n")
    c = soak.counts(out)
    assert (c["missing"], c["duplicates"], c["steps"]) == (1, 1, 30)


@pytest.mark.parametrize("at", ["Y", "G", "N", "H"], ids=lambda c: f"reboot-at-{c}")
def test_a_reboot_whose_banner_is_garbled_is_still_noticed(at):
    """A reboot whose banner lost its 'ROM of minirobot' to line noise, even at a command
    after which the counters are set anew (HOME's Y and G), is noticed by the banner's
    second line, logged and recovered from: the profile is restored."""
    from pathrev.environments.khepera import open_khepera
    from pathrev.environments.virtual import Fault, VirtualKhepera

    with VirtualKhepera(seed=0) as vk:
        # Timings a loaded machine does not miss: a late reply is not taken for a lost one.
        k = open_khepera(vk.path, home="virtual", timeout=5.0, stall_time=0.05)
        try:
            garbled = (b"minirobot", b"min\xffrobot")
            vk.inject(Fault("reboot", on=at), Fault("corrupt", on=at, replace=garbled))
            if at in "YG":
                k.home()
            elif at == "N":
                k.read()
            else:
                k.act(ACTIONS["a1"])
            k.read()
            assert not vk.scheduled and vk.stats["corrupted"] == 1
            assert vk.stats["reboots"] == 1 and k.reboots == 1
            assert [e.kind for e in k.events].count("reboot") == 1
            assert "restored" in [e.kind for e in k.events]
            assert "timeout" not in [e.kind for e in k.events]  # the garbled line is no silence
            assert vk.settings["J"] == (20, 64, 20, 64)
        finally:
            k.close()

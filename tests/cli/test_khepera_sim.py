"""``pathrev khepera-sim``: the pty path first, the scenario's robot behind it, a clean stop."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap

import pytest
from waiting import wait_until
from backends import FAST

from pathrev.environments.khepera import open_khepera
from pathrev.environments.simbox import SimBox
from pathrev.scenarios import load
from pathrev.theory.actions import actions


@pytest.fixture
def khepera_sim():
    """Start ``pathrev khepera-sim`` with arguments; yield (process, path); stop it afterwards."""
    procs = []

    def start(*args, fast: bool = True):
        if fast and "--time-scale" not in args:  # instantaneous moves unless a test asks
            args = (*args, "--time-scale", "0")
        proc = subprocess.Popen(
            [sys.executable, "-m", "pathrev", "khepera-sim", *args],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )  # fmt: skip
        procs.append(proc)
        path = proc.stdout.readline().strip()
        return proc, path

    yield start
    for proc in procs:
        if proc.poll() is None:
            proc.kill()
        proc.wait(timeout=10)
        proc.stdout.close()
        proc.stderr.close()


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_serves_the_scenario_world_and_stops_cleanly(khepera_sim, sig):
    """The first line is a pty serving the seeded default box; a signal stops it with status 0."""
    proc, path = khepera_sim("--seed", "4")
    assert path.startswith("/dev/") and os.path.exists(path)
    direct = SimBox.from_scenario(load(None), 4)
    with open_khepera(path, home="virtual", **FAST) as k:
        for a in actions(["a6", "a5", "a1", "a7"]):
            assert k.read().proximity == direct.read().proximity
            assert k.act(a).achieved == direct.act(a).achieved
    proc.send_signal(sig)
    assert proc.wait(timeout=10) == 0
    assert "stopped" in proc.stderr.read()


def test_scenario_and_faults(khepera_sim, tmp_path):
    """--scenario picks the world; fault flags reach the virtual robot (reboots show)."""
    scenario = tmp_path / "wide.toml"
    scenario.write_text(
        textwrap.dedent("""
        [world]
        arena = [[0, 0], [2000, 0], [2000, 2000], [0, 2000]]
        home = [1000, 1000, 0]
        [world.sensors]
        noise = 0
    """)
    )
    proc, path = khepera_sim(
        "--scenario", str(scenario), "--reboot-every", "6:6", "--baud", "19200"
    )
    with open_khepera(path, 19200, home="virtual", **FAST) as k:
        assert max(k.read().proximity) < 100  # nothing near in the wide box
        outs = [k.act(a) for a in actions(["a1"] * 4)]
        assert any(o.info["rebooted"] for o in outs) and k.reboots >= 1
    proc.terminate()
    assert proc.wait(timeout=10) == 0
    assert "reboots" in proc.stderr.read()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--scenario", "no/such.toml"], "no such scenario file"),
        (["--reboot-every", "9:3"], "MIN:MAX"),
        (["--corrupt", "1.5"], "between 0 and 1"),
        (["--baud", "4800"], "invalid choice"),
        (["--time-scale", "-1"], "time scale >= 0"),
        (["--time-scale", "nan"], "time scale >= 0"),
    ],
    ids=["missing-scenario", "bad-interval", "bad-rate", "bad-baud", "bad-scale", "nan-scale"],
)
def test_bad_input_exits_2_with_one_line(args, message):
    """Bad arguments exit 2 with a message naming the value, and print no path."""
    proc = subprocess.run([sys.executable, "-m", "pathrev", "khepera-sim", *args],
                          capture_output=True, text=True, timeout=30, check=False)  # fmt: skip
    assert proc.returncode == 2
    assert proc.stdout == "" and message in proc.stderr and "Traceback" not in proc.stderr


ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
S1D = os.path.join(ROOT, "scenarios", "local-1d.toml")


@pytest.mark.parametrize(
    "command, scenario",
    [("local", S1D), ("explore", S1D), ("explore", "box-pillar")],
    ids=["local-file", "explore-file", "explore-shipped"],
)
def test_a_port_serving_another_world_is_refused(khepera_sim, tmp_path, capsys, command, scenario):
    """local/explore --port refuse a virtual robot of another world: one line, exit 2, no
    folder; the line says how to start the right one (``--scenario`` a path or a shipped name)."""
    from pathrev import cli

    _, path = khepera_sim("--seed", "1")  # the default box, not the scenario's world
    out = tmp_path / "run"
    extra = ["--steps", "6"] if command == "local" else ["--runs", "1", "--home", "virtual"]
    status = cli.main([command, "--scenario", scenario, "--port", path, "--out", str(out), *extra])
    err = capsys.readouterr().err
    assert status == 2 and "serves another world" in err
    assert err.rstrip().endswith(f"start it with: pathrev khepera-sim --scenario {scenario}")
    assert "Traceback" not in err and not out.exists()


def test_a_port_run_ends_with_the_faults_it_survived(khepera_sim, tmp_path, capsys):
    """A local run on a port prints its reboots, line faults and retries last, as recorded."""
    import json

    from pathrev import cli

    _, path = khepera_sim("--scenario", S1D, "--seed", "2", "--reboot-every", "15:30",
                          "--drop", "0.05")  # fmt: skip
    out = tmp_path / "run"
    argv = ["local", "--scenario", S1D, "--port", path, "--steps", "30", "--out", str(out),
            "--predictors", "IRR", "--timeout", "0.5", "--retries", "8", "--stall-time", "0.05"]  # fmt: skip
    assert cli.main(argv) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    faults = json.loads((out / "summary.json").read_text())["line_faults"]
    assert faults.get("reboot", 0) > 0 and faults.get("timeout", 0) > 0
    assert last.startswith(f"serial line {path}: survived {faults['reboot']} reboots, ")
    assert f"{faults['timeout']} timeout" in last and last.endswith(" retries")


def test_an_explore_port_run_ends_with_the_line_faults_summary_json_has(
    khepera_sim, tmp_path, capsys
):
    """The last line of an explore run on a port counts every recorded fault (stalls too) as
    ``summary.json``'s ``line_faults`` and the ``"line"`` events of ``events.jsonl`` do."""
    import json
    import re

    from pathrev import cli
    from pathrev.recording import read_events

    _, path = khepera_sim("--seed", "1")
    out = tmp_path / "run"
    argv = ["explore", "--no-progress", "--runs", "20", "--port", path, "--home", "virtual",
            "--out", str(out)]  # fmt: skip
    assert cli.main(argv) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    faults = json.loads((out / "summary.json").read_text())["line_faults"]
    _, events = read_events(out)
    assert sum(faults.values()) == sum(e["type"] == "line" for e in events) > 0  # stalls here
    found = re.fullmatch(rf"serial line {re.escape(path)}: survived (\d+) reboots, (\d+) line "
                         r"faults(?: \((.*)\))?, \d+ retries", last)  # fmt: skip
    assert found, last
    assert int(found.group(1)) == faults.get("reboot", 0)
    assert int(found.group(2)) == sum(n for k, n in faults.items() if k != "reboot")
    listed = dict(reversed(part.split(" ")) for part in found.group(3).split(", "))
    assert {k: int(n) for k, n in listed.items()} == {
        k: n for k, n in faults.items() if k != "reboot"
    }


@pytest.mark.parametrize(
    "argv",
    [
        ["explore", "--runs", "2", "--home", "virtual"],
        ["explore", "--runs", "2", "--home", "auto"],
        ["explore", "--runs", "2", "--retries", "3"],
        ["local", "--scenario", "local-1d", "--steps", "6", "--timeout", "0.2"],
    ],
    ids=["home-virtual", "home-auto", "retries", "local-timeout"],
)
def test_a_robot_option_without_a_port_is_refused(argv, tmp_path, monkeypatch, capsys):
    """``--home`` (and the drive's tuning) without ``--port`` would be ignored by the
    simulator: one line naming the option, exit 2, nothing recorded."""
    from pathrev import cli

    monkeypatch.chdir(tmp_path)
    assert cli.main([*argv, "--out", "run"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "add --port DEVICE" in err and argv[-2] in err
    assert list(tmp_path.iterdir()) == []


def test_real_time_by_default_for_a_strict_client(khepera_sim):
    """Started plainly, the virtual robot keeps a Khepera II's time (pyserial alone here): it
    says time scale 1, and speed mode turns the wheels (at time scale 0 they would stand).

    What time scale 1 does, on the robot's own clock: ``tests/environments/test_virtual.py``;
    how closely it keeps the wall clock: ``benchmarks/virtual_realtime.py``.
    """
    import serial

    proc, path = khepera_sim("--seed", "0", fast=False)
    assert "(seed 0, time scale 1)" in proc.stderr.readline()
    link = serial.Serial(path, 9600, timeout=10.0, stopbits=2)
    try:

        def ask(command: bytes) -> tuple[int, ...]:
            link.write(command + b"\n")
            line = link.readline()
            assert line[:1] == command[:1].lower() and line.endswith(b"\r\n"), line
            return tuple(int(v) for v in line[:-2].split(b",")[1:])

        ask(b"D,5,5")
        wait_until(lambda: ask(b"H")[0] > 0, 60, "the wheels did not turn", every=0.05)
        assert ask(b"E") == (5, 5)
        ask(b"D,0,0")
        stopped = ask(b"H")
        assert stopped[0] == stopped[1] and ask(b"E") == (0, 0)
    finally:
        link.close()

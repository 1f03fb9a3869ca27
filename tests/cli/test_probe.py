"""``pathrev probe``: a report of a working robot, or one line saying what is wrong (exit 2)."""

from __future__ import annotations

import errno

import pytest
import serial

from pathrev import cli
from pathrev.environments.virtual import Fault, VirtualKhepera


@pytest.fixture
def virtual():
    """Start VirtualKheperas on the default box; close them afterwards."""
    started = []

    def start(**options):
        vk = VirtualKhepera(**{"seed": 1, **options})
        started.append(vk)
        return vk

    yield start
    for vk in started:
        vk.close()


def probe(capsys, *args):
    status = cli.main(["probe", *args])
    out, err = capsys.readouterr()
    return status, out, err


def test_report_of_a_working_robot(virtual, capsys):
    """The report has the versions, 8 proximity and 8 ambient values, and the counters."""
    vk = virtual()
    status, out, err = probe(capsys, "--port", vk.path, "--timeout", "5")
    assert status == 0 and err == ""
    lines = out.splitlines()
    assert lines[0] == f"port {vk.path} at 9600 baud: a Khepera answers"
    assert "BIOS 5, protocol 1" in lines[1]
    assert len(lines[2].split(": ")[1].split()) == 8 and len(lines[3].split(": ")[1].split()) == 8
    assert "left 0, right 0" in lines[4]
    assert vk.stats["commands"] == 6 and vk.backend.steps == 0  # it only reads


def test_auto_finds_the_baud(virtual, capsys):
    """--baud auto tries each rate and reports the one the robot answers at."""
    vk = virtual(baud=57600)
    status, out, _ = probe(capsys, "--port", vk.path, "--baud", "auto", "--timeout", "5")
    assert status == 0 and out.startswith(f"port {vk.path} at 57600 baud")


def test_noisy_line_still_probes(virtual, capsys):
    """A few dropped replies are retried; the report counts them. (Probing resends a command
    once: a reply timeout a loaded machine does not miss.)"""
    vk = virtual(faults=[Fault("drop", after=1), Fault("drop", after=3)])  # replies 2 and 4
    status, out, _ = probe(capsys, "--port", vk.path, "--timeout", "2")
    assert status == 0 and vk.stats["dropped"] == 2
    assert "line faults while probing: 2 (a noisy line?)" in out


def one_line_error(capsys, *args) -> str:
    status, out, err = probe(capsys, *args)
    assert status == 2 and out == ""
    assert err.count("\n") == 1 and "Traceback" not in err
    return err


def test_no_such_port(capsys, tmp_path):
    """A missing device: 'no such port'."""
    assert "no such port" in one_line_error(capsys, "--port", str(tmp_path / "ttyUSB9"))


def test_port_in_use(virtual, capsys):
    """A port another session holds: 'in use'."""
    from pathrev.environments.khepera import open_port

    vk = virtual()
    held = open_port(vk.path)
    try:
        assert "is in use" in one_line_error(capsys, "--port", vk.path)
    finally:
        held.close()


def test_permission_denied(monkeypatch, capsys):
    """No permission on the device: 'permission denied'."""

    def refuse(*a, **k):
        raise serial.SerialException(errno.EACCES, "Permission denied")

    monkeypatch.setattr(serial, "Serial", refuse)
    assert "permission denied" in one_line_error(capsys, "--port", "/dev/ttyS7")


def test_no_answer(virtual, capsys):
    """A robot that never answers: 'no answer'."""
    vk = virtual(drop=1.0)
    assert "no answer from" in one_line_error(capsys, "--port", vk.path, "--timeout", "0.5")


def test_wrong_baud(virtual, capsys):
    """A robot at another baud: garbled answers, 'wrong baud'."""
    vk = virtual(baud=38400)
    err = one_line_error(capsys, "--port", vk.path, "--baud", "9600", "--timeout", "5")
    assert "wrong baud" in err and "9600" in err


def test_auto_with_no_answer_names_the_rates(virtual, capsys):
    """--baud auto on a silent robot names every rate it tried."""
    vk = virtual(drop=1.0)
    err = one_line_error(capsys, "--port", vk.path, "--baud", "auto", "--timeout", "0.25")
    assert "silent at 9600, 19200, 38400, 57600, 115200" in err


def test_unsupported_baud_is_a_usage_error(capsys):
    """A baud the Khepera II does not offer is refused before any port is touched."""
    with pytest.raises(SystemExit) as info:
        cli.main(["probe", "--port", "/dev/null", "--baud", "4800"])
    assert info.value.code == 2
    assert "unsupported baud rate '4800'" in capsys.readouterr().err


@pytest.mark.hardware
def test_a_real_robot(request, capsys):
    """A real Khepera on --port answers the probe at some baud (nothing moves)."""
    status, out, err = probe(capsys, "--port", request.config.getoption("--port"), "--baud", "auto")
    assert status == 0, err
    assert "a Khepera answers" in out

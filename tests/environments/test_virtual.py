"""The virtual Khepera: the protocol served on a pseudo-terminal, spoken to byte by byte."""

from __future__ import annotations

import time

import pytest
import serial

from pathrev.environments.base import Environment, Outcome, Pose, Reading
from pathrev.environments.khepera import protocol
from pathrev.environments.simbox import SimBox, WorldSpec
from pathrev.environments.virtual import VirtualKhepera
from pathrev.theory.actions import Action


def square(size: float = 400.0) -> SimBox:
    """A SimBox in an empty square box, HOME at the centre facing +x, no placement noise."""
    world = WorldSpec(arena=((0, 0), (size, 0), (size, size), (0, size)), home=(size / 2, size / 2, 0),
                      home_noise_mm=0.0, home_heading_noise_deg=0.0)  # fmt: skip
    return SimBox(world, seed=0)


class Recorder(Environment):
    """A backend that forwards to a square SimBox and records every call."""

    def __init__(self, reboot_on_move: int | None = None) -> None:
        self.inner = square()
        self.calls: list[tuple] = []
        self.reboot_on_move = reboot_on_move

    def read(self) -> Reading:
        self.calls.append(("read",))
        return self.inner.read()

    def act(self, action: Action) -> Outcome:
        self.calls.append(("act", action))
        out = self.inner.act(action)
        moves = sum(c[0] == "act" for c in self.calls)
        if moves == self.reboot_on_move:
            out.info["rebooted"] = True
        return out

    def home(self) -> None:
        self.calls.append(("home",))
        self.inner.home()

    def odometry(self) -> Pose:
        return self.inner.odometry()


@pytest.fixture
def serve():
    """Start VirtualKheperas and a client port on each; close them all afterwards."""
    opened = []

    def start(backend=None, client_baud=9600, **options):
        vk = VirtualKhepera(backend or Recorder(), **options)
        link = serial.Serial(vk.path, client_baud, timeout=0.5, stopbits=2)
        opened.append((vk, link))
        return vk, link

    yield start
    for vk, link in opened:
        link.close()
        vk.close()
        assert not vk._thread.is_alive()
        assert vk.error is None


def lines(link, n: int) -> list[bytes]:
    """The next ``n`` reply lines."""
    return [link.readline() for _ in range(n)]


def test_cr_lf_and_empty_lines(serve):
    """CR, LF and CR LF all end a command; empty lines get no reply."""
    _, link = serve()
    link.write(b"\r\n\r\nB\rH\nE\r\n\n")
    assert lines(link, 3) == [b"b,5,1\r\n", b"h,0,0\r\n", b"e,0,0\r\n"]
    link.timeout = 0.05
    assert link.read(10) == b""


def test_pipelined_commands_answered_in_order(serve):
    """Commands sent back to back are buffered and answered in order."""
    _, link = serve()
    link.write(b"N\nO\nH\nE\nK\n")
    got = lines(link, 5)
    assert [g[:1] for g in got] == [b"n", b"o", b"h", b"e", b"k"]
    assert protocol.parse_reply(got[4], "K") == (1, 1, 0, 1, 1, 0)


@pytest.mark.parametrize(
    ("command", "reply"),
    [(b"Q\n", protocol.UNKNOWN), (b"n\n", protocol.UNKNOWN), (b"C,1\n", protocol.BAD_ARGUMENTS),
     (b"C,a,b\n", protocol.BAD_ARGUMENTS), (b"D,500,0\n", protocol.BAD_ARGUMENTS),
     (b"L,3,1\n", protocol.BAD_ARGUMENTS)],
    ids=["unknown", "lower-case", "too-few", "not-int", "speed-range", "led-range"],
)  # fmt: skip
def test_errors_answered_and_serving_goes_on(serve, command, reply):
    """Unknown and malformed commands get an error line; the next command is served."""
    _, link = serve()
    link.write(command + b"B\n")
    assert lines(link, 2) == [reply, b"b,5,1\r\n"]


def test_position_mode_moves_the_backend_by_the_difference(serve):
    """C sets absolute targets; the backend executes target - counter; H shows the travel."""
    backend = Recorder()
    _, link = serve(backend)
    link.write(b"G,1000,2000\nC,1300,2300\nH\nK\nC,1300,2300\n")
    assert lines(link, 5) == [
        b"g\r\n",
        b"c\r\n",
        b"h,1300,2300\r\n",
        b"k,1,1,0,1,1,0\r\n",
        b"c\r\n",
    ]
    assert backend.calls == [("act", Action("C", 300, 300))]


def test_blocked_move_stays_short_of_target(serve):
    """A move into a wall leaves the counters short; K reports not reached and the error."""
    _, link = serve(Recorder())
    link.write(b"C,5000,5000\nH\nK\n")
    got = lines(link, 3)
    h = protocol.parse_reply(got[1], "H")
    k = protocol.parse_reply(got[2], "K")
    assert 0 < h[0] < 5000
    assert k == (0, 1, 5000 - h[0], 0, 1, 5000 - h[1])


def test_virtual_home_command(serve):
    """Y places the backend at HOME and zeroes the counters."""
    backend = Recorder()
    _, link = serve(backend)
    link.write(b"C,300,300\nY\nH\n")
    assert lines(link, 3) == [b"c\r\n", b"y\r\n", b"h,0,0\r\n"]
    assert backend.calls[-1] == ("home",)
    assert backend.inner.true_pose == Pose(200.0, 200.0, 0.0)


def test_reboot_prints_banner_and_zeroes(serve):
    """A scheduled reboot loses that command, prints the banner and zeroes the counters."""
    vk, link = serve(reboot_every=3)
    link.write(b"G,7,7\nH\n")
    assert lines(link, 2) == [b"g\r\n", b"h,7,7\r\n"]
    link.write(b"H\n")
    banner = lines(link, 2)
    assert protocol.is_banner(banner[0]) and banner[1] == b"Serial Communication Protocol\r\n"
    link.write(b"H\n")
    assert lines(link, 1) == [b"h,0,0\r\n"]
    assert vk.stats["reboots"] == 1


def test_silent_reboot(serve):
    """With banner=False a reboot only loses the command and zeroes the counters."""
    _, link = serve(reboot_every=2, banner=False)
    link.write(b"G,7,7\nH\n")
    link.timeout = 0.1
    assert link.readline() == b"g\r\n"
    assert link.readline() == b""
    link.write(b"H\n")
    assert link.readline() == b"h,0,0\r\n"


def test_backend_reboot_after_acknowledging_the_move(serve):
    """A backend outcome with info['rebooted'] acknowledges the move, then prints the banner."""
    _, link = serve(Recorder(reboot_on_move=1))
    link.write(b"C,100,100\n")
    got = lines(link, 3)
    assert got[0] == b"c\r\n" and protocol.is_banner(got[1])
    link.write(b"H\n")
    assert lines(link, 1) == [b"h,0,0\r\n"]


def test_reboot_intervals_within_bounds_and_seeded():
    """Reboots come after a number of commands drawn from the range, the same for a seed."""

    def schedule(seed):
        vk = VirtualKhepera(square(), reboot_every=(3, 6), seed=seed)
        try:
            draws = []
            for _ in range(20):
                before = vk.stats["commands"]
                draws.append(vk._next_reboot - before)
                vk.stats["commands"] = vk._next_reboot
                vk._reboot()
            return draws
        finally:
            vk.close()

    a, b = schedule(4), schedule(4)
    assert a == b and set(a) <= {3, 4, 5, 6} and len(set(a)) > 1
    assert schedule(5) != a


def test_drop_everything(serve):
    """With drop=1 no reply comes back, and the drops are counted."""
    vk, link = serve(drop=1.0)
    link.timeout = 0.1
    link.write(b"N\nH\n")
    assert link.read(100) == b""
    assert vk.stats["dropped"] == 2


def test_corruption_is_detectable_and_seeded(serve):
    """Corrupted bytes are ones the protocol never sends; the same seed corrupts the same way."""
    got = []
    for _ in range(2):
        _, link = serve(corrupt=0.3, seed=11)
        link.write(b"N\n")
        link.timeout = 0.2
        got.append(link.read(200))
    assert got[0] == got[1]
    assert any(b >= 0x80 for b in got[0])
    assert all(b >= 0x80 or chr(b) in "0123456789,n\r\n" for b in got[0])


def test_wrong_baud_gets_junk(serve):
    """A client at another baud than the robot's gets junk, not a reply."""
    _, link = serve(baud=38400, client_baud=9600)
    link.write(b"B\n")
    line = link.readline()
    assert line.endswith(b"\r\n") and all(b >= 0x80 for b in line[:-2])
    link.baudrate = 38400
    link.write(b"B\n")
    assert link.readline() == b"b,5,1\r\n"


@pytest.mark.parametrize("baud", [9600, 38400], ids=["9600", "38400"])
def test_line_rate_emulation_takes_the_line_time(serve, baud):
    """With line-rate emulation an exchange takes at least its bytes' time on the line."""
    _, link = serve(line_rate=True, baud=baud, client_baud=baud)
    t0 = time.monotonic()
    for _ in range(5):
        link.write(b"N\n")
        reply = link.readline()
    elapsed = time.monotonic() - t0
    assert elapsed >= 0.95 * 5 * protocol.line_seconds(2 + len(reply), baud)


def test_close_joins_and_frees():
    """close() stops the thread and is idempotent; the path stops being served."""
    vk = VirtualKhepera(square())
    assert vk._thread.is_alive()
    vk.close()
    vk.close()
    assert not vk._thread.is_alive()


@pytest.mark.parametrize(
    "options",
    [
        {"baud": 4800},
        {"corrupt": 1.5},
        {"drop": -0.1},
        {"reboot_every": (5, 2)},
        {"reboot_every": 0},
    ],
    ids=["baud", "corrupt", "drop", "reboot-order", "reboot-zero"],
)
def test_bad_options(options):
    """Bad options are a ValueError before any pty is opened."""
    with pytest.raises(ValueError):
        VirtualKhepera(square(), **options)


def test_default_backend_is_the_default_scenario_box():
    """With no backend, the virtual robot serves a SimBox of the embedded default world."""
    from pathrev.scenarios import load

    with VirtualKhepera(seed=3) as vk:
        assert isinstance(vk.backend, SimBox)
        assert vk.backend.world == load(None).world and vk.backend.seed == 3


def test_backend_bug_stops_serving_and_is_kept():
    """An exception in the backend is not disguised as a protocol error: it stops the thread."""

    class Broken(Recorder):
        def read(self):
            raise ValueError("a bug in the backend")

    vk = VirtualKhepera(Broken())
    link = serial.Serial(vk.path, 9600, timeout=0.2)
    try:
        link.write(b"N\n")
        assert link.readline() == b""
        vk._thread.join(timeout=2)
        assert not vk._thread.is_alive()
        assert isinstance(vk.error, ValueError) and "a bug" in str(vk.error)
    finally:
        link.close()
        vk.close()

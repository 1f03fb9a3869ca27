"""The virtual Khepera: the protocol served on a pseudo-terminal, spoken to byte by byte."""

from __future__ import annotations

import pytest
import serial
from backends import ManualClock, Recorder, square
from hypothesis import given, settings
from hypothesis import strategies as st
from waiting import wait_until

from pathrev.environments.base import Pose
from pathrev.environments.khepera import protocol
from pathrev.environments.simbox import SimBox
from pathrev.environments.virtual import Fault, VirtualKhepera
from pathrev.theory.actions import Action


@pytest.fixture
def serve():
    """Start VirtualKheperas and a client port on each; close them all afterwards."""
    opened = []

    def start(backend=None, client_baud=9600, **options):
        vk = VirtualKhepera(backend or Recorder(), **options)
        link = serial.Serial(vk.path, client_baud, timeout=5.0, stopbits=2)
        opened.append((vk, link))
        return vk, link

    yield start
    for vk, link in opened:
        link.close()
        vk.close()
        assert not vk.serving
        assert vk.error is None


def lines(link, n: int) -> list[bytes]:
    """The next ``n`` reply lines."""
    return [link.readline() for _ in range(n)]


def test_cr_lf_and_empty_lines(serve):
    """CR, LF and CR LF all end a command; empty lines get no reply."""
    _, link = serve()
    link.write(b"\r\n\r\nB\rH\nE\r\n\n")
    assert lines(link, 3) == [b"b,5,1\r\n", b"h,0,0\r\n", b"e,0,0\r\n"]
    link.write(b"N\n")  # replies come in order: the next one is N's, nothing came between
    assert link.readline().startswith(b"n,")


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
    vk, link = serve(reboot_every=2, banner=False)
    link.write(b"G,7,7\nH\n")
    assert link.readline() == b"g\r\n"
    wait_until(lambda: vk.stats["reboots"] == 1, 30, "the H met no reboot")
    link.write(b"H\n")
    assert link.readline() == b"h,0,0\r\n"  # the lost H was never answered: this is the next


def test_backend_reboot_after_acknowledging_the_move(serve):
    """A backend outcome with info['rebooted'] acknowledges the move, then prints the banner."""
    _, link = serve(Recorder(reboot_on_move=1))
    link.write(b"C,100,100\n")
    got = lines(link, 3)
    assert got[0] == b"c\r\n" and protocol.is_banner(got[1])
    link.write(b"H\n")
    assert lines(link, 1) == [b"h,0,0\r\n"]


def test_reboot_intervals_within_bounds_and_seeded(serve):
    """Reboots come after a number of commands drawn from the range, the same for a seed."""

    def schedule(seed):
        vk, link = serve(reboot_every=(3, 6), seed=seed)
        draws, last = [], 0
        while len(draws) < 20:
            link.write(b"H\n")
            if protocol.is_banner(link.readline()):  # this command met the reboot
                assert protocol.is_banner(link.readline())  # the banner's second line
                draws.append(vk.stats["commands"] - last)
                last = vk.stats["commands"]
        assert vk.stats["reboots"] == 20
        return draws

    a, b = schedule(4), schedule(4)
    assert a == b and set(a) <= {3, 4, 5, 6} and len(set(a)) > 1
    assert schedule(5) != a


def test_drop_everything(serve):
    """With drop=1 no reply comes back, and the drops are counted."""
    vk, link = serve(drop=1.0)
    link.write(b"N\nH\n")
    wait_until(lambda: vk.stats["dropped"] == 2, 30, "the two replies were not dropped")
    vk.drop = 0.0  # replies come in order: the next one is B's, none of the dropped came
    link.write(b"B\n")
    assert link.readline() == b"b,5,1\r\n"


def test_corruption_is_detectable_and_seeded(serve):
    """Corrupted bytes are ones the protocol never sends; the same seed corrupts the same way."""
    got = []
    for _ in range(2):
        _, link = serve(corrupt=0.3, seed=11)
        link.write(b"N\n")
        wait_until(lambda link=link: link.in_waiting, 30, "no reply came")  # written at once
        got.append(link.read(link.in_waiting))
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
    """With line-rate emulation each exchange occupies the line for its bytes' time at the
    baud (that the exchanges then take that long on the wall clock: ``benchmarks/serial.py``)."""
    vk, link = serve(line_rate=True, baud=baud, client_baud=baud)
    replies = []
    for _ in range(5):
        link.write(b"N\n")
        replies.append(link.readline())
    wanted = sum(protocol.line_seconds(2 + len(r), baud) for r in replies)
    assert vk.line_busy == pytest.approx(wanted)
    _, plain = serve(baud=baud, client_baud=baud)
    plain.write(b"N\n")
    assert plain.readline()[:1] == b"n"


def test_close_joins_and_frees():
    """close() stops the thread and is idempotent; the path stops being served."""
    vk = VirtualKhepera(square())
    assert vk.serving
    vk.close()
    vk.close()
    assert not vk.serving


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


def test_lacking_commands_are_answered_as_unknown():
    """``lacking`` makes the virtual robot answer those commands as a real one lacking them."""
    vk = VirtualKhepera(Recorder(), lacking="Y")
    link = serial.Serial(vk.path, 9600, timeout=5.0)
    try:
        link.write(b"Y\n")
        assert link.readline() == protocol.UNKNOWN
        link.write(b"N\n")
        assert link.readline().startswith(b"n,")  # every other command is served
    finally:
        link.close()
        vk.close()
    with pytest.raises(ValueError, match="lacking takes command letters"):
        VirtualKhepera(Recorder(), lacking=["y"])


def test_backend_bug_stops_serving_and_is_kept():
    """An exception in the backend is not disguised as a protocol error: it stops the thread."""

    class Broken(Recorder):
        def read(self):
            raise ValueError("a bug in the backend")

    vk = VirtualKhepera(Broken())
    link = serial.Serial(vk.path, 9600, timeout=0.5)
    try:
        link.write(b"N\n")
        wait_until(lambda: not vk.serving, 30, "the serving thread did not stop")
        assert link.read(100) == b""  # nothing was answered
        assert isinstance(vk.error, ValueError) and "a bug" in str(vk.error)
    finally:
        link.close()
        vk.close()


# -- real time: an independent strict client (pyserial only, none of pathrev's driver) -------


class Strict:
    """A strict Khepera client: one command, one reply line, checked against its pattern."""

    def __init__(self, path: str) -> None:
        self.link = serial.Serial(path, 9600, timeout=5.0, stopbits=2)

    def ask(self, command: bytes, fields: int | None = None) -> tuple[int, ...]:
        self.link.write(command + b"\r")
        line = self.link.readline()
        assert line.endswith(b"\r\n"), (command, line)
        head, *values = line[:-2].split(b",")
        assert head == command[:1].lower(), (command, line)
        if fields is not None:
            assert len(values) == fields, (command, line)
        return tuple(int(v) for v in values)

    def close(self) -> None:
        self.link.close()


@pytest.fixture
def realtime():
    """A real-time virtual Khepera in an empty square box, on a clock the test advances, and
    a strict client on it: what the robot does in time is seen on its own clock, exactly."""
    opened = []

    def start(backend=None, scale: float = 1.0):
        clock = ManualClock()
        vk = VirtualKhepera(backend or square(), time_scale=scale, clock=clock)
        client = Strict(vk.path)
        opened.append((vk, client))
        return vk, client, clock

    yield start
    for vk, client in opened:
        client.close()
        vk.close()
        assert vk.error is None


def test_speed_mode_turns_the_wheels_in_robot_time(realtime):
    """D,5,5 for 0.5 s of the robot's clock moves the counters by 250 pulses (5 per 10 ms)."""
    vk, k, clock = realtime()
    k.ask(b"D,5,5", 0)
    assert k.ask(b"H", 2) == (0, 0)  # the clock stood still
    clock.advance(0.5)
    assert vk.robot_time == 0.5
    assert k.ask(b"H", 2) == (250, 250) and k.ask(b"E", 2) == (5, 5)
    clock.advance(0.1)
    k.ask(b"D,0,0", 0)
    assert k.ask(b"H", 2) == (300, 300)
    clock.advance(0.5)
    assert k.ask(b"H", 2) == (300, 300) and k.ask(b"E", 2) == (0, 0)


def test_position_move_is_acknowledged_at_once_and_takes_its_profile_time(realtime):
    """C,2000,2000 is acked before it is done, H shows it on the way, K says when it is over:
    after the profile's time on the robot's clock, not before."""
    vk, k, clock = realtime()
    k.ask(b"C,2000,2000", 0)
    assert k.ask(b"H", 2) == (0, 0)  # acknowledged at the move's start
    took = protocol.profile_seconds(2000, *protocol.DEFAULT_PROFILE[:2])
    assert took > 1.0
    step = 0.05
    seen, speeds = [], set()
    while k.ask(b"K", 6) != (1, 1, 0, 1, 1, 0):
        status = k.ask(b"K", 6)
        h = k.ask(b"H", 2)
        # not reached, position mode, the error what the counters have left to go
        assert status == (0, 1, 2000 - h[0], 0, 1, 2000 - h[1])
        assert vk.robot_time < took + step, "the move ran past its profile time"
        seen.append(h)
        speeds.add(k.ask(b"E", 2)[0])
        clock.advance(step)
    assert vk.robot_time >= took  # over, and not before its time
    assert k.ask(b"H", 2) == (2000, 2000) and k.ask(b"E", 2) == (0, 0)
    lefts = [h[0] for h in seen]
    assert lefts == sorted(lefts) and len(set(lefts)) > 10  # forward, through many counters
    assert max(speeds) == 20  # the default profile's 20 pulses / 10 ms, cruising


def test_a_wall_stops_speed_mode(realtime):
    """Driven at a wall, the wheels stop short of the free travel; E reads 0; N sees the wall."""
    vk, k, clock = realtime(square(240.0), scale=10.0)
    before = k.ask(b"N", 8)
    k.ask(b"D,40,40", 0)

    def stopped() -> bool:
        clock.advance(0.01)
        return k.ask(b"E", 2) == (0, 0)

    wait_until(stopped, 60, "the robot never stopped")
    h = k.ask(b"H", 2)
    clock.advance(0.05)
    assert k.ask(b"H", 2) == h  # blocked: the counters stay
    # From the centre of the 240 mm box to the wall is 120 - 35 mm = 85 mm, ~1062 pulses.
    assert abs(h[0] - 1062) < 30 and h[0] == h[1]
    after = k.ask(b"N", 8)
    assert max(after[2:4]) > 500 and max(after[2:4]) > max(before[2:4]) + 300  # the wall came
    assert vk.backend.steps == 0  # speed mode counts no action
    k.ask(b"D,-40,-40", 0)  # a new speed frees the wheels
    clock.advance(0.05)
    assert k.ask(b"H", 2)[0] < h[0]


def test_blocked_position_move_stays_short_and_k_says_so(realtime):
    """A position move into a wall ends short of the target; K keeps reporting the error."""
    _, k, clock = realtime(square(240.0), scale=10.0)
    k.ask(b"C,3000,3000", 0)

    def stopped() -> bool:
        clock.advance(0.01)
        return k.ask(b"E", 2) == (0, 0) and k.ask(b"H", 2) != (0, 0)

    wait_until(stopped, 60, "the blocked move never stopped")
    h = k.ask(b"H", 2)
    assert 0 < h[0] < 3000
    clock.advance(1.0)
    assert k.ask(b"H", 2) == h
    assert k.ask(b"K", 6) == (0, 1, 3000 - h[0], 0, 1, 3000 - h[1])


def test_time_scale_zero_keeps_moves_instantaneous(serve):
    """At time scale 0 the counters reach the target before the next command; D does not move."""
    _, link = serve(time_scale=0)
    link.write(b"C,400,400\nH\nK\nD,20,20\nH\n")
    assert lines(link, 5) == [b"c\r\n", b"h,400,400\r\n", b"k,1,1,0,1,1,0\r\n", b"d\r\n",
                              b"h,400,400\r\n"]  # fmt: skip


def test_g_during_a_move_shifts_the_counters_not_the_move(realtime):
    """G sets what H shows; the move goes on by the same travel."""
    _, k, clock = realtime(scale=5.0)
    k.ask(b"C,1000,1000", 0)
    clock.advance(0.05)  # a quarter of a robot second: on the way
    on_the_way = k.ask(b"H", 2)[0]
    assert 0 < on_the_way < 1000
    k.ask(b"G,50000,50000", 0)

    def reached() -> bool:
        clock.advance(0.01)
        return k.ask(b"K", 6)[0] == 1

    wait_until(reached, 60, "the move never reached its target")
    h = k.ask(b"H", 2)
    assert h[0] == 50000 + 1000 - on_the_way and k.ask(b"K", 6)[2] == 0


# -- the other commands -------------------------------------------------------------------


@pytest.mark.parametrize(
    ("command", "reply"),
    [
        (b"I,0", b"i,500\r\n"),
        (b"I,5", b"i,0\r\n"),
        (b"R,32", b"r,255\r\n"),
        (b"W,7,32", b"w\r\n"),
        (b"T,1,B", protocol.NO_TURRET),
        (b"T,4,F", protocol.NO_TURRET),
        (b"T", protocol.NO_TURRET),
        (b"serial 9600", b"serial 9600\r\n"),
    ],
    ids=["adc-base", "adc-user", "bus-read", "bus-write", "gripper", "radio", "bare-t", "serial"],
)
def test_base_commands_without_a_turret(serve, command, reply):
    """I, R, W answer plausibly; T with no turret fitted gets KiKS's answer; serial is echoed."""
    _, link = serve()
    link.write(command + b"\n")
    assert lines(link, 1) == [reply]


def test_restart_answers_with_the_banner_and_resets(serve):
    """restart (a BIOS text command) resets the robot and prints the banner, as at power-on."""
    vk, link = serve()
    link.write(b"G,5,5\nrestart\n")
    got = lines(link, 3)
    assert got[0] == b"g\r\n" and protocol.is_banner(got[1])
    link.write(b"H\n")  # input pending at the restart is lost, as a reset loses it
    assert lines(link, 1) == [b"h,0,0\r\n"]
    assert vk.stats["restarts"] == 1 and vk.stats["reboots"] == 0


def test_serial_switches_the_robots_rate(serve):
    """serial <baud> on a robot that checks its rate: the reply at the old rate, then the new."""
    _, link = serve(baud=9600, client_baud=9600)
    link.write(b"serial 38400\n")
    assert link.readline() == b"serial 38400\r\n"
    link.baudrate = 38400
    link.write(b"B\n")
    assert link.readline() == b"b,5,1\r\n"


def test_world_query_fingerprints_the_backends_world(serve):
    """X answers the fingerprint of a SimBox's world; a backend without one: Command not found."""
    from pathrev.environments.virtual import world_fingerprint

    box = square()
    _, link = serve(box)
    link.write(b"X\n")
    assert lines(link, 1) == [b"x,%d\r\n" % world_fingerprint(box.world)]
    _, other = serve(Recorder())
    other.write(b"X\n")
    assert lines(other, 1) == [protocol.UNKNOWN]


BAD = [
    b"D,128,0", b"D,0,-128", b"C,8388607,0", b"C,0,-8388607", b"J,0,64,20,64", b"J,20,64,200,64",
    b"J,20,0,20,64", b"I,6", b"I,-1", b"R,64", b"W,256,0", b"W,1,64", b"L,0,3", b"C,1,2,3",
    b"D,1", b"G,a,b", b"serial 4800", b"serial", b"restart now", b"H,1",
]  # fmt: skip


@pytest.mark.parametrize("command", BAD, ids=[c.decode() for c in BAD])
def test_bad_input_gets_protocol_error_and_changes_nothing(serve, command):
    """Out-of-range or malformed arguments: z,Protocol error, and the robot's state stays."""
    backend = Recorder()
    vk, link = serve(backend, time_scale=1.0)
    link.write(b"G,100,200\nJ,10,32,10,32\n")
    assert lines(link, 2) == [b"g\r\n", b"j\r\n"]
    link.write(b"H\nE\nK\n")
    before = lines(link, 3)
    settings = dict(vk.settings)
    link.write(command + b"\n")
    assert lines(link, 1) == [protocol.BAD_ARGUMENTS]
    link.write(b"H\nE\nK\n")
    assert lines(link, 3) == before
    assert vk.settings == settings and vk.baud is None and backend.calls == []


def test_under_the_slip_model_the_wheels_turn_on_at_a_wall(realtime):
    """A world whose contacts slip: the body stops at the wall, the counters keep counting."""
    import dataclasses

    box = square(240.0)
    slippery = SimBox(dataclasses.replace(box.world, collision="slip"), seed=0)
    _, k, clock = realtime(slippery, scale=10.0)
    k.ask(b"D,40,40", 0)
    clock.advance(0.1)  # one robot second: 4000 pulses, far beyond the 1062 to the wall
    assert k.ask(b"H", 2) == (4000, 4000)
    assert k.ask(b"E", 2) == (40, 40)
    assert slippery.true_pose.x == pytest.approx(240.0 - 35.0, abs=0.5)


@given(st.floats(-1e6, 1e6, allow_nan=False), st.integers(-(2**23), 2**23))
def test_a_move_from_fractional_counters_shows_its_target(body, target):
    """From any counter (speed mode leaves fractions) C's whole-pulse move ends on the target."""
    from pathrev.environments.virtual import _whole, _whole_move

    assert _whole(body + _whole_move(body, target)) == target


# -- the fault schedule ---------------------------------------------------------------------


@given(st.sets(st.integers(0, 23), max_size=8))
@settings(max_examples=20, deadline=None)
def test_scheduled_drops_lose_exactly_those_replies(after):
    """Drops scheduled after n commands lose the replies to exactly those commands."""
    commands, replies = [], []
    for j in range(12):  # G,j,0 then H: each H's reply tells where in the sequence it is
        commands += [b"G,%d,0\n" % j, b"H\n"]
        replies += [b"g\r\n", b"h,%d,0\r\n" % j]
    wanted = [r for n, r in enumerate(replies) if n not in after]
    with VirtualKhepera(square(), faults=[Fault("drop", after=n) for n in after]) as vk:
        link = serial.Serial(vk.path, 9600, timeout=5.0)
        try:
            link.write(b"".join(commands))
            assert [link.readline() for _ in wanted] == wanted
            wait_until(lambda: vk.stats["dropped"] == len(after), 30, "fewer drops than scheduled")
            assert not vk.scheduled and vk.stats["commands"] == 24
        finally:
            link.close()


def test_a_fault_at_run_time_counts_from_the_next_command(serve):
    """inject() counts from the next command; on= waits for a command of that letter; a
    reboot served hits before the command, which the rebooted robot then answers."""
    vk, link = serve()
    link.write(b"G,9,9\n")
    assert lines(link, 1) == [b"g\r\n"]
    vk.inject(Fault("corrupt", on="H", after=1), Fault("reboot", on="N", served=True))
    assert len(vk.scheduled) == 2
    link.write(b"H\nH\nN\n")
    got = lines(link, 5)
    assert got[0] == b"h,9,9\r\n"  # the first H is before "after" has passed
    assert got[1] == b"\xff,9,9\r\n"  # the second: its first byte corrupted
    assert protocol.is_banner(got[2]) and protocol.is_banner(got[3])
    assert got[4].startswith(b"n,")  # served after the banner, by the rebooted robot
    link.write(b"H\n")
    assert lines(link, 1) == [b"h,0,0\r\n"]
    assert vk.stats["reboots"] == 1 and vk.stats["corrupted"] == 1 and not vk.scheduled


@pytest.mark.parametrize(
    ("fault", "message"),
    [
        ({"kind": "crash"}, "unknown fault kind 'crash'"),
        ({"kind": "drop", "after": -1}, "whole number of commands >= 0"),
        ({"kind": "drop", "after": 1.5}, "whole number of commands >= 0"),
        ({"kind": "drop", "on": ""}, "must name a command"),
        ({"kind": "drop", "served": True}, "only a reboot can be served"),
        ({"kind": "reboot", "replace": (b"a", b"b")}, "for a corrupt fault only"),
    ],
    ids=["kind", "negative", "fraction", "empty-on", "served-drop", "replace-reboot"],
)
def test_bad_faults(fault, message):
    """A fault that cannot be is a ValueError naming what is wrong; inject() takes Faults only."""
    with pytest.raises(ValueError, match=message):
        Fault(**fault)
    with VirtualKhepera(square()) as vk, pytest.raises(TypeError, match="not a Fault"):
        vk.inject("reboot")

"""The Khepera II driver and robot environment, end to end through a virtual Khepera on a pty."""

from __future__ import annotations

import errno
import math

import pytest
import serial
from hypothesis import given
from hypothesis import strategies as st
from backends import FAST, LOSSY, Recorder, square

from pathrev.environments.base import Pose
from pathrev.environments.khepera import Driver, Khepera, open_khepera, open_port
from pathrev.environments.khepera.robot import COUNTER_ORIGIN, integrate
from pathrev.environments.simbox import SimBox, WorldSpec
from pathrev.environments.virtual import Fault, VirtualKhepera
from pathrev.errors import PortError, ProtocolError, RobotRebooted
from pathrev.theory.actions import ACTIONS, Action


@pytest.fixture
def virtual():
    """Start VirtualKheperas (closed afterwards, their threads joined)."""
    started = []

    def start(backend=None, **options):
        vk = VirtualKhepera(backend if backend is not None else Recorder(), **options)
        started.append(vk)
        return vk

    yield start
    for vk in started:
        vk.close()
        assert vk.error is None


@pytest.fixture
def robot(virtual):
    """Open Kheperas on virtual ones (closed afterwards)."""
    opened = []

    def start(backend=None, vk_options=None, **options):
        vk = virtual(backend, **(vk_options or {}))
        kw = {**FAST, "home": "virtual", **options}
        k = open_khepera(vk.path, **kw)
        opened.append(k)
        return k, vk

    yield start
    for k in opened:
        k.close()


# -- ports -----------------------------------------------------------------------------
def test_no_such_port(tmp_path):
    """A missing device is a PortError 'no such port' naming it."""
    with pytest.raises(PortError, match=r"^no such port .*ttyNONE$"):
        open_port(str(tmp_path / "ttyNONE"))


def test_port_in_use(virtual):
    """A second exclusive open of the same port is 'port X is in use'."""
    vk = virtual()
    first = open_port(vk.path)
    try:
        with pytest.raises(PortError, match=f"port {vk.path} is in use"):
            open_port(vk.path)
    finally:
        first.close()
    open_port(vk.path).close()  # free again once closed


def test_permission_denied(monkeypatch):
    """A permission error opening the port is one clear line."""

    def refuse(*a, **k):
        raise serial.SerialException(
            errno.EACCES, "could not open port /dev/ttyS9: Permission denied"
        )

    monkeypatch.setattr(serial, "Serial", refuse)
    with pytest.raises(PortError, match=r"^permission denied on port /dev/ttyS9"):
        open_port("/dev/ttyS9")


def test_not_a_serial_port(tmp_path):
    """A plain file is not a serial port."""
    path = tmp_path / "plain"
    path.write_text("")
    with pytest.raises(PortError, match="not a serial port"):
        open_port(str(path))


@pytest.mark.parametrize("baud", [4800, 0, 14400, True], ids=["4800", "zero", "14400", "bool"])
def test_unsupported_baud(baud):
    """A baud the Khepera II does not offer is a PortError naming it."""
    with pytest.raises(PortError, match=f"unsupported baud rate {baud}"):
        open_port("/dev/null", baud)


def test_line_settings(virtual):
    """The port is opened 8N2, no flow control, at the asked baud."""
    link = open_port(virtual().path, 38400)
    try:
        assert (link.bytesize, link.parity, link.stopbits) == (8, "N", 2)
        assert not (link.xonxoff or link.rtscts or link.dsrdtr)
        assert link.baudrate == 38400
    finally:
        link.close()


# -- the driver ------------------------------------------------------------------------
def driver_on(vk, **kw) -> Driver:
    return Driver(open_port(vk.path), **{"timeout": FAST["timeout"], **kw})


def test_driver_commands(virtual):
    """Basic commands come back parsed."""
    d = driver_on(virtual())
    try:
        assert d.versions() == ("5", "1")
        assert d.command("G", 5, -5) == ()
        assert d.command("H") == (5, -5)
        assert len(d.command("N")) == 8 and len(d.command("O")) == 8
        d.configure("J", 10, 32, 10, 32)
        d.configure("A", 3000, 700, 90)
        d.configure("F", 2500, 10, 3000)
        assert d.settings == {"J": (10, 32, 10, 32), "A": (3000, 700, 90), "F": (2500, 10, 3000)}
        assert d.command("D", 10, -10) == () and d.command("E") == (10, -10)
        assert d.command("L", 0, 2) == ()
        assert d.events == []
    finally:
        d.close()


def test_driver_retries_dropped_replies(virtual):
    """Dropped replies are retried; each silence is a 'timeout' event; values stay right."""
    seen = []
    # Replies 2, 5 and 6 (the resend of 5) are lost: three silences, three resends.
    drops = [Fault("drop", after=n) for n in (1, 4, 5)]
    vk = virtual(faults=drops)
    d = driver_on(vk, timeout=2.0, retries=8, on_event=seen.append)
    try:
        d.command("G", 11, 22)
        for _ in range(12):
            assert d.command("H") == (11, 22)
        assert seen == d.events and [e.kind for e in seen] == ["timeout"] * 3
        assert d.resent == 3 and vk.stats["dropped"] == 3 and not vk.scheduled
    finally:
        d.close()


def test_driver_retries_randomly_dropped_replies(virtual):
    """Replies dropped at random (a seeded chance each) are retried; values stay right."""
    vk = virtual(drop=0.4, seed=3)
    d = driver_on(vk, timeout=LOSSY, retries=8)
    try:
        d.command("G", 11, 22)
        for _ in range(8):
            assert d.command("H") == (11, 22)
        assert vk.stats["dropped"] > 0 and "timeout" in {e.kind for e in d.events}
    finally:
        d.close()


def test_driver_retries_corrupted_replies(virtual):
    """Corrupted replies are noticed and retried ('garbled' events); values stay right."""
    vk = virtual(corrupt=0.02, seed=5)
    d = driver_on(vk, retries=8)
    try:
        d.command("G", 123, -456)
        for _ in range(30):
            assert d.command("H") == (123, -456)
        assert vk.stats["corrupted"] > 0
        assert {e.kind for e in d.events} <= {"garbled", "timeout"} and d.events
    finally:
        d.close()


def test_driver_gives_up_after_bounded_retries(virtual):
    """When nothing answers, the driver stops after retries+1 tries with a ProtocolError."""
    d = driver_on(virtual(drop=1.0), timeout=0.25, retries=2)  # nothing ever answers
    try:
        with pytest.raises(ProtocolError, match="no answer to N after 3 tries"):
            d.command("N")
        assert [e.kind for e in d.events] == ["timeout"] * 3
    finally:
        d.close()


def test_driver_raises_reboot_on_banner(virtual):
    """A banner in place of a reply raises RobotRebooted and is a 'reboot' event."""
    d = driver_on(virtual(reboot_every=2))
    try:
        d.command("G", 1, 1)
        with pytest.raises(RobotRebooted):
            d.command("H")
        assert d.events[-1].kind == "reboot" and b"ROM of minirobot" in d.events[-1].raw
        assert d.command("H") == (0, 0)  # the rest of the banner was consumed
    finally:
        d.close()


def test_driver_refused_command(virtual):
    """A z line (the robot does not know the command) is a ProtocolError after the retries."""
    d = driver_on(virtual(), retries=1)
    try:
        with pytest.raises(ProtocolError, match="refused"):
            d.exchange("Q")
        assert [e.kind for e in d.events] == ["refused", "refused"]
    finally:
        d.close()


# -- the robot -------------------------------------------------------------------------
def test_initialisation_parks_counters_and_sends_profile(robot):
    """Opening sets the profile and parks the counters at the origin (never zero)."""
    k, vk = robot()
    assert vk.counters == [COUNTER_ORIGIN, COUNTER_ORIGIN]
    assert vk.settings["J"] == (20, 64, 20, 64)
    assert k.versions == ("5", "1")


@pytest.mark.parametrize("name", sorted(ACTIONS), ids=sorted(ACTIONS))
def test_act_matches_the_backend(robot, name):
    """Each thesis action: the achieved travel is the backend's, and odometry integrates it."""
    backend = Recorder()
    k, _ = robot(backend)
    out = k.act(ACTIONS[name])
    assert backend.outcomes[-1].achieved == out.achieved == ACTIONS[name].wheels
    assert not out.collided and out.info["status"] == "reached"
    assert k.odometry() == out.pose == integrate(Pose(0, 0, 0), *out.achieved)
    assert out.true_pose is None


def test_collision_is_a_shortfall_above_tolerance(robot):
    """Driving into a wall stops short: collided, a stall, the error is the shortfall."""
    backend = Recorder(size=120)
    k, vk = robot(backend)
    out = k.act(Action("long", 3000, 3000))
    assert out.collided and out.info["status"] == "stall"
    assert out.achieved == backend.outcomes[-1].achieved
    assert out.error[0] == 3000 - out.achieved[0] > k.tolerance
    assert vk.targets == vk.counters  # the driver stopped the motors pushing
    assert k.act(ACTIONS["a4"]).achieved == (-300, -300)


def test_tolerance_decides_collided(robot):
    """The same small shortfall is a collision only when it exceeds the tolerance."""
    for tolerance, expected in ((1000, False), (5, True)):
        k, _ = robot(Recorder(size=120), tolerance=tolerance)
        out = k.act(Action("fwd", 400, 400))
        assert 0 < out.error[0] <= 1000 and out.collided is expected


def test_reboot_before_a_move_is_retried(robot):
    """A reboot noticed before the move started is recovered and the move retried."""
    backend = Recorder()
    k, vk = robot(backend)
    vk.inject(Fault("reboot"))  # the next command (H) meets a reboot
    out = k.act(ACTIONS["a1"])
    assert out.info["rebooted"] and out.info["travel_known"]
    assert out.achieved == (300, 300) and len(backend.outcomes) == 1
    assert vk.counters == [COUNTER_ORIGIN + 300] * 2
    assert k.reboots == 1 and "reboot" in out.info["faults"] and "restored" in out.info["faults"]


def test_reboot_after_the_move_is_reported(robot):
    """A reboot noticed after C was acknowledged is reported, with the travel unknown."""
    backend = Recorder()
    k, vk = robot(backend)
    vk.inject(Fault("reboot", after=2))  # H, C, then the K poll meets the reboot
    out = k.act(ACTIONS["a1"])
    assert out.info["rebooted"] and not out.info["travel_known"] and not out.collided
    assert backend.outcomes[-1].achieved == (300, 300)
    assert out.achieved == (0, 0)
    assert vk.counters == [COUNTER_ORIGIN] * 2  # set back to the last known
    assert k.act(ACTIONS["a2"]).achieved == (100, 100)


def test_silent_reboot_noticed_by_zero_counters(robot):
    """Without a banner, zeroed counters reveal the reboot; settings are restored."""
    k, vk = robot(vk_options={"banner": False}, timeout=1.0)  # the lost command costs one
    k.driver.configure("A", 1, 2, 3)
    vk.inject(Fault("reboot"))
    out = k.act(ACTIONS["a2"])
    assert out.info["rebooted"] and out.achieved == (100, 100)
    assert vk.settings["A"] == (1, 2, 3) and vk.settings["J"] == (20, 64, 20, 64)
    assert any(e.kind == "reboot" and "zero" in e.detail for e in k.events)


def test_backend_reboot_is_reported_not_dropped(robot):
    """A reboot the world schedules during a move shows in the outcome's info."""

    k, _ = robot(Recorder(reboot_on_move=2))
    first, second, third = (k.act(ACTIONS["a2"]) for _ in range(3))
    assert not first.info["rebooted"]
    assert second.info["rebooted"] and not second.info["travel_known"]
    assert not third.info["rebooted"] and third.achieved == (100, 100)


def test_random_faults_never_lose_a_step(robot):
    """Under reboots, drops and corruption every step returns an outcome; known travel is true."""
    backend = Recorder(size=600)
    k, vk = robot(backend, vk_options={"reboot_every": (8, 30), "drop": 0.03, "corrupt": 0.002,
                                       "seed": 2}, retries=8, timeout=LOSSY)  # fmt: skip
    names = ["a1", "a4", "a6", "a7", "a2", "a3"] * 5
    for name in names:
        before = len(backend.outcomes)
        out = k.act(ACTIONS[name])
        new = backend.outcomes[before:]
        if not out.info["rebooted"]:
            assert [o.achieved for o in new] == [out.achieved]
        elif out.info["travel_known"]:
            assert new and new[-1].achieved == out.achieved
    assert vk.stats["reboots"] > 0 and k.reboots == vk.stats["reboots"]
    assert vk.stats["dropped"] > 0 and vk.stats["corrupted"] > 0, vk.stats


def test_home_modes(robot):
    """prompt asks the operator, auto records the drift, virtual moves the robot home."""
    asked = []
    backend = Recorder()
    k, vk = robot(backend, prompt=asked.append)
    k.act(ACTIONS["a1"])
    k.home("auto")
    assert k.drift == [integrate(Pose(0, 0, 0), 300, 300)] and k.odometry() == Pose(0, 0, 0)
    assert backend.homes == 0 and k.events[-1].kind == "drift"
    k.act(ACTIONS["a1"])
    k.home("prompt")
    assert len(asked) == 1 and "HOME" in asked[0] and backend.homes == 0
    k.act(ACTIONS["a6"])
    k.home()  # the default given at opening: virtual
    assert backend.homes == 1 and backend.inner.true_pose == Pose(200, 200, 0)
    assert k.odometry() == Pose(0, 0, 0) and vk.counters == [COUNTER_ORIGIN] * 2
    with pytest.raises(ValueError, match="unknown home mode 'teleport'"):
        k.home("teleport")


def test_read_has_eight_values_and_optional_ambient(robot):
    """read() gives 8 proximity values; ambient only when asked for."""
    k, _ = robot()
    assert len(k.read().proximity) == 8 and k.read().ambient is None
    k2, _ = robot(ambient=True)
    assert k2.read().ambient == (500,) * 8


def test_no_answer_at_open_closes_the_port(virtual):
    """A robot that never answers fails the opening with one ProtocolError; the port is free."""
    vk = virtual(drop=1.0)
    with pytest.raises(ProtocolError, match="no answer to B"):
        open_khepera(vk.path, timeout=0.5, retries=0)
    open_port(vk.path).close()


def test_turn_in_place_odometry(robot):
    """A rotation changes the heading by (dr - dl) / wheel base and leaves x, y in place."""
    k, _ = robot()
    out = k.act(ACTIONS["a6"])
    assert out.pose.heading == pytest.approx(400 * 0.08 / 53.0)
    assert math.hypot(out.pose.x, out.pose.y) == pytest.approx(0, abs=1e-9)


def test_khepera_constructor_checks(virtual):
    """Bad options name the value."""
    d = driver_on(virtual())
    try:
        with pytest.raises(ValueError, match="unknown home mode 'x'"):
            Khepera(d, home_mode="x")
        with pytest.raises(ValueError, match="tolerance"):
            Khepera(d, tolerance=-1)
    finally:
        d.close()


def test_virtual_home_on_a_robot_without_it(robot):
    """home('virtual') on a robot that refuses Y says it needs a virtual Khepera."""
    k, vk = robot(vk_options={"lacking": "Y"})  # as a real Khepera: no such command
    with pytest.raises(ProtocolError, match="needs a virtual Khepera"):
        k.home("virtual")


def test_prompt_without_a_terminal(robot, monkeypatch):
    """home('prompt') with stdin closed is a UsageError, not a silent HOME."""
    import io
    import sys

    from pathrev.errors import UsageError

    k, _ = robot(home="prompt")
    monkeypatch.setattr(sys, "stdin", io.StringIO(""))
    with pytest.raises(UsageError, match="stdin is closed"):
        k.home()
    monkeypatch.setattr(sys, "stdin", io.StringIO("\n"))
    k.home()
    assert k.odometry() == Pose(0, 0, 0)


def test_lost_move_to_a_silently_rebooted_robot_is_not_resent_blindly(robot):
    """A C lost to a silent reboot is not resent until the counters show no reboot."""
    backend = Recorder()
    k, vk = robot(backend, vk_options={"banner": False}, timeout=1.0)  # the lost C costs one
    vk.inject(Fault("reboot", on="C"))  # H, then the C meets the reboot
    out = k.act(ACTIONS["a5"])
    assert out.info["rebooted"] and out.info["travel_known"] and out.achieved == (200, 200)
    assert [o.achieved for o in backend.outcomes] == [(200, 200)]  # one move, not a runaway
    assert vk.counters == [COUNTER_ORIGIN + 200] * 2


def test_runaway_target_is_stopped(robot):
    """Counters zeroed under a move (banner lost) show as a runaway: the robot is stopped."""
    backend = Recorder()
    k, vk = robot(backend, vk_options={"banner": False})
    # Counters zeroed: a reboot nobody saw, while the line was idle just before the C arrived.
    vk.inject(Fault("reboot", on="C", served=True))
    out = k.act(ACTIONS["a2"])
    assert out.info["rebooted"] and not out.info["travel_known"]
    assert any("runaway" in e.detail for e in k.events)
    assert backend.outcomes[0].collided  # the runaway ended at the wall
    assert vk.counters == vk.targets == [COUNTER_ORIGIN] * 2  # recovered to the last known
    assert k.act(ACTIONS["a3"]).achieved == (-100, -100)


@given(
    st.floats(-500, 500),
    st.floats(-500, 500),
    st.floats(-math.pi, math.pi),
    st.integers(-2000, 2000),
    st.integers(-2000, 2000),
)
def test_odometry_of_a_move_and_its_counter_cancels(x, y, heading, left, right):
    """Integrating a wheel move and then its opposite returns to the starting pose."""
    start = Pose(x, y, heading)
    back = integrate(integrate(start, left, right), -left, -right)
    assert back.x == pytest.approx(x, abs=1e-6) and back.y == pytest.approx(y, abs=1e-6)
    assert math.cos(back.heading - heading) == pytest.approx(1.0)


@given(st.integers(-3000, 3000), st.integers(-3000, 3000))
def test_odometry_agrees_with_the_simulator(left, right):
    """The driver's differential-drive integration equals the simulator's arc."""
    from pathrev.environments.robot import MM_PER_PULSE, WHEEL_BASE_MM
    from pathrev.environments.simbox import geometry

    p = integrate(Pose(10.0, -5.0, 0.3), left, right)
    x, y, h = geometry.arc(
        10.0, -5.0, 0.3, left * MM_PER_PULSE, right * MM_PER_PULSE, WHEEL_BASE_MM
    )
    assert (p.x, p.y) == (pytest.approx(x, abs=1e-9), pytest.approx(y, abs=1e-9))
    assert math.cos(p.heading - h) == pytest.approx(1.0)


def test_fault_events_are_json_ready(robot):
    """Fault events convert to plain JSON for an event log."""
    import json

    k, vk = robot(timeout=1.0)
    vk.inject(Fault("drop", on="N", after=3))
    for _ in range(6):
        k.read()
    assert [e.kind for e in k.events] == ["timeout"]
    text = json.dumps([e.as_dict() for e in k.events])
    assert json.loads(text)[-1]["kind"] == "timeout"


def test_close_stops_the_motors_once(robot):
    """close() sets the speed to zero, closes the port, and a second close is harmless."""
    k, vk = robot()
    vk.speeds = [40, 40]
    k.close()
    assert vk.speeds == [0, 0] and not k.driver.link.is_open
    k.close()
    open_port(vk.path).close()  # the port is free again


@pytest.mark.parametrize(("scale", "names"), [(1.0, "a1 a6 a4 a7 a2"), (10.0, "a1 " * 12 + "a6 a6")],
                         ids=["real-time", "ten-times"])  # fmt: skip
def test_driver_on_the_real_time_virtual_robot(scale, names):
    """Through the driver's default timing, a real-time robot gives what the simulator gives.

    At time scale 1 the five moves take about 3 s; at 10 the twelve steps forward end at the
    wall (a stall the driver sees by the counters standing still, short of the target).
    """
    world = WorldSpec(arena=((0, 0), (500, 0), (500, 350), (0, 350)), home=(250, 175, 0),
                      home_noise_mm=0.0, home_heading_noise_deg=0.0)  # fmt: skip
    direct = SimBox(world, 3)
    # The driver's default timing, but for the reply timeout and the cap on a move's time: a
    # reply or a move's end the poller was too slow to see (a loaded machine) is not what this
    # test is about.
    with (
        VirtualKhepera(SimBox(world, 3), time_scale=scale) as vk,
        open_khepera(vk.path, home="virtual", timeout=FAST["timeout"], move_timeout=60.0) as k,
    ):
        collided = []
        for name in names.split():
            want, got = direct.act(ACTIONS[name]), k.act(ACTIONS[name])
            collided.append(got.collided)
            assert got.achieved == want.achieved, name
            assert got.collided == (max(want.error) > k.tolerance), name
            assert got.info["status"] == ("stall" if got.collided else "reached")
        assert k.read().proximity == direct.read().proximity
        assert not [e for e in k.events if e.kind in ("timeout", "garbled", "move-timeout")]
    assert vk.error is None
    assert any(collided) == (scale == 10.0)  # the wall was met, and only there


def test_world_query(robot):
    """world() reads a virtual robot's world fingerprint, and None (no fault) when refused."""
    from pathrev.environments.virtual import world_fingerprint

    box = square()
    k, _ = robot(box)
    assert k.world() == world_fingerprint(box.world)
    k2, _ = robot(Recorder())  # no world to tell: Command not found, as from a real robot
    assert k2.world() is None and k2.events == []
    assert k2.act(ACTIONS["a2"]).achieved == (100, 100)  # the line is clean after it
    lossy = square()
    k3, vk3 = robot(lossy, timeout=1.0)
    vk3.inject(Fault("drop", on="X"))
    assert k3.world() == world_fingerprint(lossy.world)  # a lost reply is asked again
    assert vk3.stats["dropped"] == 1

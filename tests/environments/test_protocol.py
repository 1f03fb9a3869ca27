"""The pure Khepera II protocol: encoding commands, parsing replies, and nothing but ProtocolError."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from pathrev.environments.khepera import protocol
from pathrev.errors import ProtocolError, RobotRebooted

INT32 = st.integers(-(2**31), 2**31 - 1)
#: Lines that look almost like replies: protocol tokens and junk, in any order.
TOKENS = [b"n", b"h", b"k", b"b", b"c", b"z", b"N", b",", b"-", b"+", b"0", b"7", b"12", b"1023",
          b"99999999999", b"5.01", b"\r", b"\n", b" ", b"\xff", b"\x00", b"_", b"ROM of minirobot"]  # fmt: skip
LINES = st.one_of(
    st.binary(max_size=80),
    st.lists(st.sampled_from(TOKENS), max_size=24).map(b"".join),
)


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (("C", 100, -100), b"C,100,-100\n"),
        (("N",), b"N\n"),
        (("J", 20, 64, 20, 64), b"J,20,64,20,64\n"),
        (("Z",), b"Z\n"),
    ],
    ids=["move", "proximity", "profile", "unlisted-letter"],
)
def test_encode_examples(args, expected):
    """Commands encode as the letter, comma-separated integers and LF."""
    assert protocol.encode(*args) == expected


@pytest.mark.parametrize(
    "args",
    [("c", 1, 2), ("CC",), ("C", 1), ("C", 1, 2.0), ("C", True, 1), ("C", 2**31, 0), ("",)],
    ids=["lower-case", "two-letters", "too-few", "float", "bool", "overflow", "empty"],
)
def test_encode_rejects_bad_commands(args):
    """Bad letters, argument counts or values are a ValueError naming them."""
    with pytest.raises(ValueError):
        protocol.encode(*args)


@pytest.mark.parametrize(
    ("line", "command", "values"),
    [
        (b"n,12,8,3,0,0,17,240,233\r\n", "N", (12, 8, 3, 0, 0, 17, 240, 233)),
        (b"h,-5,1048576\r\n", "H", (-5, 1048576)),
        (b"h,1,2\n", "H", (1, 2)),
        (b"h,1,2", "H", (1, 2)),
        (b"c\r\n", "C", ()),
        (b"k,1,0,0,0,0,-30\r\n", "K", (1, 0, 0, 0, 0, -30)),
    ],
    ids=["proximity", "negative-and-large", "lf-only", "no-terminator", "no-values", "status"],
)
def test_parse_reply_examples(line, command, values):
    """Well-formed replies parse to their integers, whatever the line ending."""
    assert protocol.parse_reply(line, command) == values


@pytest.mark.parametrize(
    ("line", "command"),
    [
        (b"h,1\r\n", "H"),
        (b"h,1,2,3\r\n", "H"),
        (b"n,1,2,3,4,5,6,7,x\r\n", "N"),
        (b"e,1,2\r\n", "H"),
        (b"H,1,2\r\n", "H"),
        (b"z,Command not found\r\n", "Q"),
        (b"\r\n", "H"),
        (b"h,1, 2\r\n", "H"),
        (b"h,1,2\xff\r\n", "H"),
        (b"h,1_0,2\r\n", "H"),
        (b"hh,1,2\r\n", "H"),
    ],
    ids=["too-few", "too-many", "not-int", "other-command", "upper-case", "error-line",
         "empty", "space", "junk-byte", "underscore", "long-letter"],
)  # fmt: skip
def test_parse_reply_anomalies_raise_protocol_error_with_raw(line, command):
    """Each anomaly is a ProtocolError carrying the raw line."""
    with pytest.raises(ProtocolError) as info:
        protocol.parse_reply(line, command)
    assert info.value.raw == line


def test_banner_is_a_reboot():
    """A reset banner in place of a reply raises RobotRebooted (a ProtocolError)."""
    line = b"ROM of minirobot KHEPERA, (c) K-Team Rev. 5.01\r\n"
    assert protocol.is_banner(line)
    with pytest.raises(RobotRebooted) as info:
        protocol.parse_reply(line, "H")
    assert info.value.raw == line


@pytest.mark.parametrize(
    ("line", "versions"),
    [(b"b,5,1\r\n", ("5", "1")), (b"b,5.01,6.00\r\n", ("5.01", "6.00"))],
    ids=["integers", "dotted"],
)
def test_parse_versions(line, versions):
    """The B reply gives the two version tokens, integer or dotted."""
    assert protocol.parse_versions(line) == versions


@pytest.mark.parametrize(
    "line",
    [b"b,5\r\n", b"b,5,1,2\r\n", b"b,5,\xe9\r\n", b"b,,1\r\n"],
    ids=["one", "three", "non-ascii", "empty-field"],
)
def test_parse_versions_rejects(line):
    """A B reply with the wrong field count or odd tokens is a ProtocolError."""
    with pytest.raises(ProtocolError):
        protocol.parse_versions(line)


@given(LINES, st.sampled_from(sorted(protocol.REPLY_FIELDS)))
def test_fuzz_parse_reply_raises_only_protocol_error(line, command):
    """Arbitrary bytes either parse to the right number of ints or raise ProtocolError."""
    try:
        if command == "B":
            values = protocol.parse_versions(line)
        else:
            values = protocol.parse_reply(line, command)
    except ProtocolError as exc:
        assert exc.raw == line
    else:
        assert len(values) == protocol.REPLY_FIELDS[command]


@given(LINES.map(lambda b: b.upper()))
def test_fuzz_parse_command_raises_only_protocol_error(line):
    """Arbitrary bytes either parse as a known command or raise ProtocolError (server side)."""
    try:
        letter, args = protocol.parse_command(line)
    except ProtocolError as exc:
        assert exc.raw == line
    else:
        assert len(args) == protocol.ARGUMENTS[letter]


@given(st.sampled_from(sorted(protocol.ARGUMENTS)), st.data())
def test_command_round_trip(letter, data):
    """parse_command inverts encode for every known command."""
    args = tuple(data.draw(st.lists(INT32, min_size=protocol.ARGUMENTS[letter],
                                    max_size=protocol.ARGUMENTS[letter])))  # fmt: skip
    assert protocol.parse_command(protocol.encode(letter, *args)) == (letter, args)


@given(st.sampled_from(sorted(c for c in protocol.REPLY_FIELDS if c != "B")), st.data())
def test_reply_round_trip(letter, data):
    """parse_reply inverts encode_reply for every reply with integer values."""
    n = protocol.REPLY_FIELDS[letter]
    values = tuple(data.draw(st.lists(INT32, min_size=n, max_size=n)))
    assert protocol.parse_reply(protocol.encode_reply(letter, values), letter) == values


def test_line_seconds_counts_eleven_bits_a_byte():
    """A byte takes 11 bit times (start, 8 data, 2 stop)."""
    assert protocol.line_seconds(9600, 9600) == pytest.approx(11.0)


PROFILES = st.tuples(st.integers(1, 127), st.integers(1, 255))
DISTANCES = st.floats(0, 2e5, allow_nan=False)


@given(DISTANCES, PROFILES, st.floats(0, 200), st.floats(0, 200))
def test_profile_travel_laws(distance, profile, t1, t2):
    """Travel along the profile stays in [0, distance], only grows, and is done at its duration."""
    vmax, acc = profile
    a, b = sorted((t1, t2))
    ta, tb = (protocol.profile_travel(t, distance, vmax, acc) for t in (a, b))
    assert 0 <= ta <= tb <= distance
    end = protocol.profile_seconds(distance, vmax, acc)
    assert protocol.profile_travel(end + 1e-9, distance, vmax, acc) == pytest.approx(distance)
    assert protocol.profile_travel(end + 5, distance, vmax, acc) == distance


@given(DISTANCES, PROFILES, st.floats(0, 200), st.floats(1e-4, 0.5))
def test_profile_speed_and_acceleration_are_bounded(distance, profile, t, dt):
    """No step of the profile is faster than vmax (pulses per 10 ms); speed changes at acc."""
    vmax, acc = profile
    x0, x1, x2 = (protocol.profile_travel(t + i * dt, distance, vmax, acc) for i in range(3))
    v = vmax / protocol.TICK
    a = acc / 256 / protocol.TICK**2
    assert x1 - x0 <= v * dt * (1 + 1e-9) + 1e-6
    assert abs((x2 - x1) - (x1 - x0)) <= a * dt * dt * (1 + 1e-6) + 1e-6


def test_default_profile_durations():
    """The K-Team defaults (20, 64): 800 pulses to reach full speed in 0.8 s, then 2000 per s."""
    assert protocol.profile_seconds(1600, 20, 64) == pytest.approx(1.6)
    assert protocol.profile_seconds(3000, 20, 64) == pytest.approx(2.3)
    assert protocol.profile_travel(1.5, 3000, 20, 64) == pytest.approx(800 + 0.7 * 2000)


@pytest.mark.parametrize(
    ("line", "parsed"),
    [(b"I,3\r", ("I", (3,))), (b"R,32\n", ("R", (32,))), (b"W,7,32\n", ("W", (7, 32))),
     (b"X\n", ("X", ()))],
    ids=["adc", "bus-read", "bus-write", "world"],
)  # fmt: skip
def test_new_commands_parse(line, parsed):
    """The A/D, extension bus and world commands parse with their argument counts."""
    assert protocol.parse_command(line) == parsed
    assert protocol.parse_reply(b"i,500\r\n", "I") == (500,)
    assert protocol.parse_reply(b"x,4294967295\r\n", "X") == (4294967295,)

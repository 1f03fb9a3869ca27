"""Bad input, through the commands: broken scenario files, bad command-line values, unusable
recordings, and any reply on the serial line. Each is one clear stderr line and exit 2 (a
reply: a ProtocolError, nothing else), and nothing is created or changed on disk."""

from __future__ import annotations

import contextlib
import json
import shutil
from pathlib import Path
from unittest import mock

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pathrev import cli
from pathrev.environments.khepera import driver as driver_module
from pathrev.environments.khepera import protocol
from pathrev.environments.khepera import robot as robot_module
from pathrev.environments.khepera.driver import Driver
from pathrev.environments.khepera.robot import Khepera
from pathrev.errors import ProtocolError

ROOT = Path(__file__).resolve().parents[2]
S1D = str(ROOT / "scenarios" / "local-1d.toml")

BASE = """name = "bad-input"

[world]
arena = [[0, 0], [500, 0], [500, 350], [0, 350]]
obstacles = [[[300, 0], [305, 0], [305, 350], [300, 350]]]
home = [40, 310, 0]

[[world.movables]]
shape = "box"
center = [400, 100]
size = [60, 40]

[local]
actions = "1d"
steps = 30

[explore]
runs = 3
"""
ARENA = "arena = [[0, 0], [500, 0], [500, 350], [0, 350]]"
HOME = "home = [40, 310, 0]"

#: A defect of the scenario file: (text replaced, by what, what the message must name).
SCENARIOS = {
    "syntax-error": ("[local]", "[local", "not valid TOML"),
    "not-utf8": ("bad-input", "bad-input\udcff", "x.toml"),
    "unknown-key": (HOME, HOME + '\ncolour = "red"', "unknown key 'world.colour'"),
    "wrong-type": ("steps = 30", 'steps = "thirty"', "key 'local.steps'"),
    "wrong-type-home": (HOME, 'home = "corner"', "key 'world.home'"),
    "negative-size": ("size = [60, 40]", "size = [-60, 40]", "key 'world.movables[0].size'"),
    "open-polygon": (ARENA, "arena = [[0, 0], [500, 0]]", "key 'world.arena'"),
    "crossing-polygon": (
        ARENA,
        "arena = [[0, 0], [500, 350], [500, 0], [0, 350]]",
        "crosses itself",
    ),
    "home-inside-a-wall": (HOME, "home = [302, 175, 0]", "inside obstacles[0]"),
    "home-against-a-wall": (HOME, "home = [20, 310, 0]", "key 'world.home'"),
    "empty-local-actions": ('actions = "1d"', "actions = []", "key 'local.actions'"),
    "empty-explore-actions": ("runs = 3", "runs = 3\nactions = []", "key 'explore.actions'"),
    "no-weight-left": ("runs = 3", "runs = 3\nweights = [0, 0, 0, 0]", "key 'explore.weights'"),
    "zero-max-move": ("runs = 3", "runs = 3\nmax_move_mm = 0", "key 'explore.max_move_mm'"),
    "negative-max-move": ("runs = 3", "runs = 3\nmax_move_mm = -5", "key 'explore.max_move_mm'"),
    "max-move-beyond-the-wheels": (
        "runs = 3",
        "runs = 3\nmax_move_mm = 1e6",
        "key 'explore.max_move_mm'",
    ),
    "move-beyond-the-wheels": (
        "runs = 3",
        'runs = 3\n[[explore.predefined]]\nname = "far"\nsequence = ["(2000000,2000000)"]',
        "key 'explore.predefined[0].sequence'",
    ),
    "negative-eps-act": ("runs = 3", "runs = 3\neps_act = -1", "key 'explore.eps_act'"),
    "negative-predictor-eps-act": (
        "runs = 3", "runs = 3\npredictor_eps_act = -1", "key 'explore.predictor_eps_act'"
    ),
    "wheel-noise-with-slip": (
        "[[world.movables]]",
        "[world.motion]\nwheel_noise = 0.03\nslip = 0.1\n\n[[world.movables]]",
        "key 'world.motion.wheel_noise'",
    ),
    "wheel-moves-beyond-the-robot": (
        'actions = "1d"',
        'actions = "wheels"\nmove_range = [-3000000, 300]',
        "key 'local.move_range'",
    ),
    "negative-local-eps-act": (
        'actions = "1d"', 'actions = "wheels"\neps_act = -5', "key 'local.eps_act'"
    ),
}


def snapshot(folder: Path) -> dict[str, bytes | None]:
    return {
        str(p.relative_to(folder)): (p.read_bytes() if p.is_file() else None)
        for p in sorted(folder.rglob("*"))
    }


def one_line_exit_2(capsys, argv: list[str]) -> str:
    """Run the command; assert exit 2 with exactly one stderr line and no traceback."""
    capsys.readouterr()
    try:
        status = cli.main(argv)
    except SystemExit as exc:  # argparse's usage errors
        status = exc.code
    captured = capsys.readouterr()
    assert status == 2, captured
    assert captured.err.count("\n") == 1 and "Traceback" not in captured.err, captured.err
    return captured.err


@pytest.mark.parametrize("defect", list(SCENARIOS), ids=list(SCENARIOS))
@pytest.mark.parametrize("command", ["local", "explore"])
def test_broken_scenario_file(tmp_path, monkeypatch, capsys, command, defect):
    """A broken scenario: one line naming the file and what is wrong, exit 2, no folder."""
    old, new, says = SCENARIOS[defect]
    path = tmp_path / "x.toml"
    text = BASE.replace(old, new)
    assert text != BASE
    path.write_bytes(text.encode("utf-8", "surrogateescape"))
    monkeypatch.chdir(tmp_path)
    before = snapshot(tmp_path)
    extra = ["--no-progress"] if command == "explore" else []
    err = one_line_exit_2(capsys, [command, *extra, "--scenario", str(path), "--out", "out"])
    assert "x.toml" in err and says in err
    assert snapshot(tmp_path) == before


PLAN = 'map = "plan.png"\nmm_per_pixel = 5'
#: A defect of a floor plan: (the [world] walls, the image written beside the file, the key).
PLANS = {
    "missing-image": (PLAN, None, "key 'world.map'"),
    "not-a-png": (PLAN, b"GIF89a not an image at all", "key 'world.map'"),
    "a-jpeg": (PLAN, "JPEG", "key 'world.map'"),
    "map-and-arena": (PLAN + "\n" + ARENA, "PNG", "key 'world.map'"),
    "zero-scale": ('map = "plan.png"\nmm_per_pixel = 0', "PNG", "key 'world.mm_per_pixel'"),
    "negative-scale": ('map = "plan.png"\nmm_per_pixel = -2', "PNG", "key 'world.mm_per_pixel'"),
    "scale-without-map": (ARENA + "\nmm_per_pixel = 5", None, "key 'world.mm_per_pixel'"),
    "home-in-a-wall": (PLAN, "PNG", "key 'world.home': (10, 200) is inside a wall of the plan"),
    "home-off-the-plan": (PLAN.replace("= 5", "= 1"), "PNG", "key 'world.home'"),
}


def _plan_image(kind, path: Path) -> None:
    """A 130 x 90 pixel room (walls 5 pixels thick) as ``kind`` (``"PNG"``, ``"JPEG"``), or
    the bytes given."""
    if kind is None:
        return
    if isinstance(kind, bytes):
        path.write_bytes(kind)
        return
    from PIL import Image, ImageDraw

    image = Image.new("L", (130, 90), 0)
    ImageDraw.Draw(image).rectangle([5, 5, 124, 84], fill=255)
    image.save(path, format=kind)


@pytest.mark.parametrize("defect", list(PLANS), ids=list(PLANS))
def test_broken_floor_plan(tmp_path, monkeypatch, capsys, defect):
    """A floor plan that cannot be used: one line naming the file and the key, exit 2, nothing
    written."""
    walls, image, says = PLANS[defect]
    _plan_image(image, tmp_path / "plan.png")
    path = tmp_path / "x.toml"
    text = BASE.replace(ARENA, walls).replace(HOME, "home = [10, 200, 0]")
    partition = "obstacles = [[[300, 0], [305, 0], [305, 350], [300, 350]]]\n"
    path.write_text(text.replace(partition, ""))
    monkeypatch.chdir(tmp_path)
    before = snapshot(tmp_path)
    argv = ["explore", "--no-progress", "--scenario", str(path), "--out", "out"]
    err = one_line_exit_2(capsys, argv)
    assert "x.toml" in err and says in err, err
    assert snapshot(tmp_path) == before


#: Bad command-line values: (argv, what the message must name). "OUT" is a fresh folder.
VALUES = {
    "negative-steps": (["local", "--scenario", S1D, "--steps", "-5"], "--steps"),
    "zero-runs": (["explore", "--runs", "0"], "--runs"),
    "negative-runs": (["explore", "--runs", "-3"], "--runs"),
    "negative-seed": (["explore", "--seed", "-1"], "--seed"),
    "seed-not-a-number": (["local", "--scenario", S1D, "--seed", "x"], "--seed"),
    "unknown-home-mode": (["explore", "--home", "teleport"], "'teleport'"),
    "unknown-baud": (["local", "--scenario", S1D, "--baud", "1234"], "--baud"),
    "zero-timeout": (["explore", "--timeout", "0"], "--timeout"),
    "nan-stall-time": (["explore", "--stall-time", "nan"], "--stall-time"),
    "negative-retries": (["local", "--scenario", S1D, "--retries", "-1"], "--retries"),
    "unknown-command": (["teleport"], "'teleport'"),
    "unknown-scenario-file": (["explore", "--scenario", "no-such.toml"], "no-such.toml"),
    "unknown-predictor-in-replay": (["replay", "DIR", "--predictors", "NOPE"], "'NOPE'"),
    "unknown-replay-key": (["replay", "DIR", "--set", "loudness=3"], "loudness"),
    "eps-act-for-discrete-actions": (["replay", "DIR", "--set", "eps_act=50"], "local.eps_act"),
    "resume-with-another-scenario": (["local", "--resume", "--scenario", "BOX"], "--scenario"),
}


@pytest.fixture(scope="module")
def local_run(tmp_path_factory):
    """A short local recording (for the commands that read one)."""
    out = tmp_path_factory.mktemp("bad-input") / "run"
    assert cli.main(["local", "--scenario", S1D, "--steps", "12", "--predictors", "RND",
                     "--out", str(out)]) == 0  # fmt: skip
    return out


@pytest.mark.parametrize("case", list(VALUES), ids=list(VALUES))
def test_bad_command_line_value(tmp_path, monkeypatch, capsys, local_run, case):
    """A negative count, an unknown name: one line naming the option or value, exit 2, no
    output folder, the recording it names unchanged."""
    argv, says = VALUES[case]
    run = tmp_path / "run"
    shutil.copytree(local_run, run)
    box = str(ROOT / "scenarios" / "box.toml")
    argv = [{"DIR": str(run), "BOX": box}.get(a, a) for a in argv]
    if argv[0] in ("local", "explore") and "--out" not in argv:
        argv += ["--out", str(run if "--resume" in argv else tmp_path / "out")]
    monkeypatch.chdir(tmp_path)
    before = snapshot(tmp_path)
    err = one_line_exit_2(capsys, argv)
    assert says in err
    assert snapshot(tmp_path) == before


RECORDINGS = {
    "empty": b"",
    "foreign-json": b'{"name": "not pathrev", "rows": [1, 2, 3]}\n',
    "json-list": b"[1, 2, 3]\n",
    "wrong-version": b'{"type": "session", "version": 99, "kind": "local"}\n',
    "binary": b"\x89PNG\r\n\x1a\n\x00\x00",
}
READERS = {
    "explore-resume": ["explore", "--no-progress", "--resume", "--out"],
    "local-resume": ["local", "--resume", "--out"],
    "render": ["render"],
}


@pytest.mark.parametrize("content", list(RECORDINGS), ids=list(RECORDINGS))
@pytest.mark.parametrize("reader", list(READERS), ids=list(READERS))
def test_unusable_recording(tmp_path, capsys, reader, content):
    """An empty, foreign, wrong-version or binary events.jsonl: one line naming the file,
    exit 2, the folder as it was."""
    (tmp_path / "events.jsonl").write_bytes(RECORDINGS[content])
    before = snapshot(tmp_path)
    err = one_line_exit_2(capsys, [*READERS[reader], str(tmp_path)])
    assert str(tmp_path) in err
    assert snapshot(tmp_path) == before


TREES = {
    "empty": "",
    "foreign-json": '{"name": "not a tree"}',
    "wrong-version": json.dumps(
        {"graph": {"kind": "pathrev-tree", "version": 99}, "nodes": [], "edges": []}
    ),
    "wrong-kind": json.dumps({"graph": {"kind": "other"}, "nodes": [], "edges": []}),
}


@pytest.mark.parametrize("content", list(TREES), ids=list(TREES))
def test_unusable_tree(tmp_path, capsys, content):
    """An empty, foreign or wrong-version tree.json: one line naming it, exit 2."""
    (tmp_path / "tree.json").write_text(TREES[content])
    before = snapshot(tmp_path)
    err = one_line_exit_2(capsys, ["tree", str(tmp_path)])
    assert "tree.json" in err
    assert snapshot(tmp_path) == before


# -- the serial line -------------------------------------------------------------------
class LineClock:
    """The clock of a :class:`Line`: stands still until the line is silent or someone sleeps.

    Patched in as the driver's and the robot's ``time`` (:func:`on_line_time`), it makes a
    reply timeout mean "this much silence on the line", whatever the machine's load.
    """

    def __init__(self) -> None:
        self.now = 0.0

    def monotonic(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.now += max(0.0, seconds)


class Line:
    """A serial link that answers every command with the next of the given byte chunks.

    A read with nothing pending is 10 ms of silence on its :class:`LineClock`.
    """

    def __init__(self, replies: list[bytes]) -> None:
        self.replies = list(replies)
        self.pending = bytearray()
        self.port = "fuzz"
        self.clock = LineClock()

    @property
    def in_waiting(self) -> int:
        return len(self.pending)

    def write(self, data: bytes) -> int:
        if data.strip() and self.replies:
            self.pending += self.replies.pop(0)
        return len(data)

    def read(self, n: int = 1) -> bytes:
        if not self.pending:
            self.clock.sleep(0.01)
            return b""
        out = bytes(self.pending[:n])
        del self.pending[:n]
        return out

    def flush(self) -> None:
        pass

    def reset_input_buffer(self) -> None:
        self.pending.clear()

    def close(self) -> None:
        pass


@contextlib.contextmanager
def on_line_time(line: Line):
    """The driver and the robot timed by ``line``'s clock, not the machine's."""
    with (
        mock.patch.object(driver_module, "time", line.clock),
        mock.patch.object(robot_module, "time", line.clock),
    ):
        yield


LETTERS = sorted(protocol.REPLY_FIELDS)
# Replies built from protocol pieces and random bytes: near misses as well as junk.
PIECE = st.one_of(
    st.binary(max_size=40),
    st.sampled_from(
        [
            b"h,",
            b"k,1,0,0,1,0,0",
            b"n,1,2,3,4,5,6,7,8",
            b"b,5,1",
            b"z,Command not found",
            b"ROM of minirobot",
            b",",
            b"-",
            b"99999999999",
            b"\r",
            b"\n",
            b"\r\n",
            b"g",
            b"c",
            b"j",
            b"y",
            b"\xff",
        ]
    ),
)
REPLY = st.lists(PIECE, max_size=6).map(b"".join)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(LETTERS), st.lists(REPLY, min_size=1, max_size=4))
def test_fuzzed_replies_to_the_driver_raise_only_protocol_error(letter, replies):
    """Whatever comes back on the line, Driver.command returns the reply's values (as many
    as the protocol says) or raises ProtocolError; never another exception."""
    line = Line(replies)
    driver = Driver(line, timeout=0.5, retries=len(replies))
    args = (0,) * protocol.ARGUMENTS[letter]
    try:
        with on_line_time(line):
            values = driver.command(letter, *args) if letter != "B" else driver.versions()
    except ProtocolError:
        return
    assert len(values) == protocol.REPLY_FIELDS[letter]


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(REPLY, min_size=1, max_size=12))
def test_fuzzed_replies_to_a_starting_robot_raise_only_protocol_error(replies):
    """A robot that answers its initialisation with anything: the Khepera starts or raises
    ProtocolError (RobotRebooted among them); never another exception."""
    line = Line(replies)
    driver = Driver(line, timeout=0.5, retries=1)
    try:
        with on_line_time(line):
            Khepera(driver, home_mode="auto", stall_time=0.25, poll_interval=0.01)
    except ProtocolError:
        pass

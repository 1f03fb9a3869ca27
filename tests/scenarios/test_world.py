"""The [world] table: the shipped scenario files load, and bad worlds fail naming file and key."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import pytest

from pathrev.environments.simbox import SimBox, WorldSpec
from pathrev.errors import ScenarioError
from pathrev.scenarios import load, loads

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
WORLD_FILES = ["box", "box-partition", "triangle", "pushable"]

GOOD = """
[world]
arena = [[0, 0], [500, 0], [500, 350], [0, 350]]
home = [40, 310, 0]
"""


def test_embedded_default_equals_the_scenario_file():
    """scenarios/box.toml is the embedded default, byte for byte."""
    embedded = resources.files("pathrev.data").joinpath("box.toml").read_text(encoding="utf-8")
    assert (SCENARIOS / "box.toml").read_text(encoding="utf-8") == embedded


def test_default_is_the_box_with_home_in_a_corner():
    """The default world is a 500 x 350 mm box with HOME near its upper-left corner."""
    w = load(None).world
    assert isinstance(w, WorldSpec) and w.arena == ((0, 0), (500, 0), (500, 350), (0, 350))
    x, y, _ = w.home
    assert x < 50 and y > 300 and w.free(x, y)


@pytest.mark.parametrize("name", WORLD_FILES)
def test_scenario_files_load_and_simulate(name):
    """Each of these scenario files loads, and its simulator reads and acts."""
    scenario = load(SCENARIOS / f"{name}.toml")
    assert scenario.name == name and isinstance(scenario.world, WorldSpec)
    box = SimBox.from_scenario(scenario, seed=0)
    assert len(box.read().proximity) == 8


def test_full_world_table_round_trips():
    """Every documented key is read into the spec."""
    w = loads(
        GOOD
        + """
obstacles = [[[200, 100], [260, 100], [260, 160]]]
home_noise_mm = 2
home_heading_noise_deg = 0.5
collision = "slip"
jams = [[1300, 1600], [1700, 1800]]
reboots = [250, 900]

[world.motion]
wheel_noise = 0.05
slide_mm = 0.5
substep_mm = 2
jam_travel = 0.1

[world.sensors]
noise = 20
baselines = 40
half_angle_deg = 30
rays = 5
calibration = [[5, 1000], [60, 50]]

[[world.movables]]
shape = "circle"
center = [400, 250]
radius = 20

[[world.movables]]
shape = "box"
center = [400, 80]
size = [30, 50]
"""
    ).world
    assert w.obstacles == (((200, 100), (260, 100), (260, 160)),)
    assert (w.home_noise_mm, w.home_heading_noise_deg, w.collision) == (2, 0.5, "slip")
    assert w.jams == ((1300, 1600), (1700, 1800)) and w.reboots == (250, 900)
    assert (w.motion.wheel_noise, w.motion.slide_mm, w.motion.substep_mm, w.motion.jam_travel) == (
        0.05,
        0.5,
        2,
        0.1,
    )
    s = w.sensors
    assert (s.noise, s.baselines, s.half_angle_deg, s.rays) == (20, (40,) * 8, 30, 5)
    assert s.calibration == ((5, 1000), (60, 50)) and s.range_mm == 60
    assert [m.shape for m in w.movables] == ["circle", "box"] and w.movables[1].width == 30


@pytest.mark.parametrize(
    "extra, key, message",
    [
        ("colour = 'white'", "world.colour", "unknown key"),
        ("collision = 'bounce'", "world.collision", "unknown value 'bounce'"),
        ("jams = [[10, 5]]", "world.jams[0]", "start < end"),
        ("jams = [[1.5, 5]]", "world.jams", "whole numbers"),
        ("reboots = ['soon']", "world.reboots", "whole numbers"),
        ("home_noise_mm = -1", "world.home_noise_mm", ">= 0"),
        ("home_noise_mm = 'big'", "world.home_noise_mm", "expected a number"),
        ("obstacles = [[[10, 10], [20, 20]]]", "world.obstacles[0]", "at least 3 points"),
        ("obstacles = [[[10, 10], [20, 20], [30, 30]]]", "world.obstacles[0]", "zero area"),
        (
            "obstacles = [[[100, 100], [200, 200], [200, 100], [100, 200]]]",
            "world.obstacles[0]",
            "crosses itself",
        ),
        ("obstacles = [[[20, 290], [60, 290], [60, 330]]]", "world.home", "inside obstacles[0]"),
        (
            "obstacles = [[[400, 300], [600, 300], [600, 330]]]",
            "world.obstacles[0]",
            "outside the arena",
        ),
        ("[world.sensors]\nnoise = -3", "world.sensors.noise", ">= 0"),
        ("[world.sensors]\nbaselines = [1, 2, 3]", "world.sensors.baselines", "expected 8 numbers"),
        ("[world.sensors]\nrays = 0", "world.sensors.rays", ">= 1"),
        (
            "[world.sensors]\ncalibration = [[50, 10], [20, 500]]",
            "world.sensors.calibration",
            "increase",
        ),
        ("[world.sensors]\nloudness = 3", "world.sensors.loudness", "unknown key"),
        ("[world.motion]\nwheel_noise = -0.1", "world.motion.wheel_noise", ">= 0"),
        ("[world.motion]\nslip = -0.1", "world.motion.slip", ">= 0"),
        ("[world.motion]\nstart_stop_mm = -1", "world.motion.start_stop_mm", ">= 0"),
        ("[world.motion]\nturn_slip = 'lots'", "world.motion.turn_slip", "expected a number"),
        ("[world.motion]\nwheel_ratio = 0", "world.motion.wheel_ratio", "> 0"),
        ("[world.motion]\nwheelbase_ratio = -1", "world.motion.wheelbase_ratio", "> 0"),
        (
            "[world.motion]\nwheel_noise = 0.03\nslip = 0.1",
            "world.motion.wheel_noise",
            "cannot be combined with 'world.motion.slip'",
        ),
        ("[world.motion]\nsubstep_mm = 0", "world.motion.substep_mm", "> 0"),
        (
            "[[world.movables]]\nshape = 'circle'\ncenter = [250, 175]\nradius = -5",
            "world.movables[0].radius",
            "> 0",
        ),
        (
            "[[world.movables]]\nshape = 'box'\ncenter = [250, 175]\nsize = [10, -5]",
            "world.movables[0].size",
            "> 0",
        ),
        (
            "[[world.movables]]\nshape = 'cone'\ncenter = [250, 175]",
            "world.movables[0].shape",
            "unknown value",
        ),
        (
            "[[world.movables]]\nshape = 'circle'\ncenter = [490, 175]\nradius = 20",
            "world.movables[0]",
            "overlaps a wall",
        ),
        (
            "[[world.movables]]\nshape = 'circle'\ncenter = [60, 300]\nradius = 20",
            "world.home",
            "overlaps movables[0]",
        ),
    ],
    ids=lambda v: v if isinstance(v, str) and v.startswith("world.") else None,
)
def test_bad_world_names_file_and_key(extra, key, message):
    """A bad [world] value is a ScenarioError naming the file and the dotted key."""
    with pytest.raises(ScenarioError) as err:
        loads(GOOD + extra, "bad.toml")
    text = str(err.value)
    assert text.startswith("bad.toml: ") and f"'{key}'" in text and message in text, text


@pytest.mark.parametrize(
    "arena, home, key, message",
    [
        ("[[0, 0], [500, 0]]", "[40, 310, 0]", "world.arena", "at least 3 points"),
        ("[[0, 0], [250, 0], [500, 0]]", "[40, 310, 0]", "world.arena", "zero area"),
        ("[[0, 0], [500, 0], [500, 350], [0, 350], [0, 0]]", "[40, 310, 0]", None, None),
        (
            "[[0, 0], [500, 0], [500, 350], [0, 350]]",
            "[20, 310, 0]",
            "world.home",
            "overlaps a wall",
        ),
        (
            "[[0, 0], [500, 0], [500, 350], [0, 350]]",
            "[600, 310, 0]",
            "world.home",
            "outside the arena",
        ),
        (
            "[[0, 0], [500, 0], [500, 350], [0, 350]]",
            "[40, 310]",
            "world.home",
            "expected 3 numbers",
        ),
        ("'square'", "[40, 310, 0]", "world.arena", "list of [x, y] points"),
        ("[[0, 0], [500, 'x'], [500, 350]]", "[40, 310, 0]", "world.arena", "numbers in [x, y]"),
    ],
    ids=[
        "two-points",
        "collinear",
        "closed-explicitly",
        "home-in-wall",
        "home-outside",
        "home-short",
        "arena-string",
        "arena-text-point",
    ],
)
def test_arena_and_home(arena, home, key, message):
    """The arena must be a simple polygon with area; HOME inside it, clear of walls."""
    text = f"[world]\narena = {arena}\nhome = {home}\n"
    if key is None:
        assert len(loads(text).world.arena) == 4
        return
    with pytest.raises(ScenarioError) as err:
        loads(text, "bad.toml")
    assert str(err.value).startswith(f"bad.toml: key '{key}': ") and message in str(err.value)


def test_missing_world_and_syntax_error():
    """A file without [world], a file with a missing key, and broken TOML all fail naming the file."""
    with pytest.raises(ScenarioError, match="bad.toml: missing key 'world'"):
        loads("name = 'x'", "bad.toml")
    with pytest.raises(ScenarioError, match="bad.toml: missing key 'world.home'"):
        loads("[world]\narena = [[0, 0], [500, 0], [500, 350]]", "bad.toml")
    with pytest.raises(ScenarioError, match="bad.toml: not valid TOML"):
        loads("[world\narena = ", "bad.toml")


def test_readme_example_is_valid():
    """The [world] example in scenarios/README.md is a valid world with every key set."""
    text = (SCENARIOS / "README.md").read_text(encoding="utf-8")
    block = text.split("```toml\n", 1)[1].split("```", 1)[0]
    w = loads(block, "README.md").world
    assert w.jams == ((1300, 1600),) and w.reboots == (2500,) and len(w.movables) == 2


def test_contact_options_are_read_and_checked(tmp_path):
    """motion.wall_friction and motion.contact_slip come from the scenario; out of range is named."""
    body = "[world]\narena = [[0, 0], [300, 0], [300, 300], [0, 300]]\nhome = [150, 150, 0]\n"
    ok = tmp_path / "ok.toml"
    ok.write_text(body + "[world.motion]\nwall_friction = 0.5\ncontact_slip = 0.0\n")
    m = load(ok).world.motion
    assert (m.wall_friction, m.contact_slip) == (0.5, 0.0)
    bad = tmp_path / "bad.toml"
    bad.write_text(body + "[world.motion]\ncontact_slip = 1.5\n")
    with pytest.raises(ScenarioError, match="contact_slip"):
        load(bad)


def test_motion_travel_model_keys():
    """The travel model's keys are read; with none given, the defaults of MotionModel."""
    base = "[world]\narena = [[0, 0], [500, 0], [500, 350], [0, 350]]\nhome = [250, 175, 0]\n"
    m = loads(
        base + "[world.motion]\nslip = 0.2\nstart_stop_mm = 0.3\nturn_slip = 0.01\n"
        "wheel_ratio = 1.01\nwheelbase_ratio = 0.98\n"
    ).world.motion
    assert (m.wheel_noise, m.slip, m.start_stop_mm, m.turn_slip) == (None, 0.2, 0.3, 0.01)
    assert (m.wheel_ratio, m.wheelbase_ratio) == (1.01, 0.98)
    default = loads(base).world.motion
    assert default.wheel_noise is None and default.slip > 0 and default.start_stop_mm > 0

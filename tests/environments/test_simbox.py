"""The simulated box: motion, collisions (stop, push, slip), faults, sensors, HOME, determinism."""

from __future__ import annotations

import itertools
import math
import random
from dataclasses import replace

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from pathrev.environments.base import Pose
from pathrev.environments.robot import MM_PER_PULSE, RADIUS_MM, RESPONSE_TABLE
from pathrev.environments.simbox import (
    MotionModel,
    Movable,
    SensorModel,
    SimBox,
    WorldSpec,
    geometry,
)
from pathrev.environments.simbox.sensors import Response, SensorArray, cone, distances
from pathrev.scenarios import load
from pathrev.theory.actions import ACTIONS, ACTIONS_1D, ACTIONS_2D, Action, action

BOX = ((0, 0), (500, 0), (500, 350), (0, 350))
QUIET = {
    "home_noise_mm": 0.0,
    "home_heading_noise_deg": 0.0,
    "motion": MotionModel(wheel_noise=0.0),
    "sensors": SensorModel(noise=0.0),
}


def world(home=(250, 175, 0), **kw) -> WorldSpec:
    """A 500 x 350 box without noise, unless ``kw`` says otherwise."""
    args = {**QUIET, **kw}
    return WorldSpec(arena=args.pop("arena", BOX), home=home, **args)


def test_free_move_is_exact_without_noise():
    """A move that touches nothing reaches its command: achieved == commanded, the body moves 16 mm."""
    box = SimBox(world())
    out = box.act(action("a5"))
    assert not out.collided and out.achieved == out.commanded == (200, 200)
    assert out.true_pose.x == pytest.approx(250 + 200 * MM_PER_PULSE)
    assert out.pose.x == pytest.approx(200 * MM_PER_PULSE) and out.info["contact"] is None


def test_turn_in_place_quarter():
    """About ±510 pulses turn the robot a quarter in place (docs/khepera.md), leaving its centre still."""
    box = SimBox(world())
    out = box.act(Action("quarter", -520, 520))
    assert out.true_pose.heading == pytest.approx(math.pi / 2, abs=0.05)
    assert (out.true_pose.x, out.true_pose.y) == pytest.approx((250, 175))


@pytest.mark.parametrize("gap", [0.0, 3.0, 10.0], ids=["touching", "gap3", "gap10"])
def test_wall_stops_the_robot(gap):
    """Driving into a wall stalls the wheels: collided, achieved short of commanded, the body at the wall."""
    box = SimBox(world(home=(500 - RADIUS_MM - gap, 175, 0)))
    out = box.act(action("a1"))  # 24 mm forward
    assert out.collided and out.info["contact"] == "wall" and not out.info["rubbed"]
    made = gap / MM_PER_PULSE  # the encoders count the travel made and contact_slip of the rest
    assert out.achieved[0] < out.commanded[0] and out.achieved[0] == pytest.approx(
        made + MotionModel().contact_slip * (300 - made), abs=1
    )
    assert 500 - out.true_pose.x == pytest.approx(RADIUS_MM, abs=1e-3)
    assert out.pose.x == pytest.approx(out.achieved[0] * MM_PER_PULSE)


def test_without_contact_slip_the_encoders_count_the_travel_made():
    """contact_slip = 0: a stall's encoders report exactly the travel the body made."""
    w = world(home=(500 - RADIUS_MM - 3.0, 175, 0), motion=MotionModel(0.0, contact_slip=0.0))
    out = SimBox(w).act(action("a1"))
    assert out.collided and out.achieved[0] == pytest.approx(3.0 / MM_PER_PULSE, abs=1)


@pytest.mark.parametrize("sign", [1, -1])
@pytest.mark.parametrize("facing", [0.0, 0.7, -1.2])
def test_turn_in_place_at_a_wall_rotates(sign, facing):
    """A turn in place whose floor slip drifts the body into the wall it touches still turns:
    not collided, the encoders full, the body at the wall, the heading changed by nearly all of
    the turn (friction takes a little), never into the wall."""
    noisy = MotionModel(wheel_noise=0.05)
    turned = 0
    for seed in range(40):
        w = world(home=(500 - RADIUS_MM, 175, math.degrees(facing)), motion=noisy)
        box = SimBox(w, seed=seed)
        out = box.act(Action("turn", -200 * sign, 200 * sign))
        assert not out.collided and out.achieved == out.commanded
        assert 500 - box.true_pose.x >= RADIUS_MM - 1e-6
        want = 400 * sign * MM_PER_PULSE / 53.0
        got = geometry.wrap(box.true_pose.heading - facing)
        assert abs(got) <= abs(want) * 1.2 and got * sign > 0.5 * abs(want)
        turned += out.info["rubbed"]
    assert turned > 5  # the drift touched the wall in some of the runs


def test_rubbing_friction_grows_with_the_pressing():
    """More friction, less rotation: with wall_friction huge a pressing turn barely turns."""

    def heading(friction):
        w = world(home=(500 - RADIUS_MM, 175, 0), motion=MotionModel(0.0, wall_friction=friction))
        box = SimBox(w)
        box._move(-200 * MM_PER_PULSE + 2.0, 200 * MM_PER_PULSE + 2.0, 0.0)  # 2 mm into the wall
        assert box._rubbed
        return box.true_pose.heading

    assert heading(0.0) > heading(0.3) > heading(50.0) >= 0.0
    assert heading(0.0) == pytest.approx(400 * MM_PER_PULSE / 53.0)


def test_an_arc_that_presses_into_a_wall_is_blocked():
    """A commanded move with forward travel into the wall stalls, as before (no rubbing)."""
    box = SimBox(world(home=(500 - RADIUS_MM - 1.0, 175, 0)))
    out = box.act(Action("arc", 300, 200))
    assert out.collided and not out.info["rubbed"] and out.achieved[0] < 300


def test_backing_off_a_wall_is_free():
    """Once stopped at a wall, moving away does not collide."""
    box = SimBox(world(home=(460, 175, 0)))
    assert box.act(action("a1")).collided
    out = box.act(action("a4"))
    assert not out.collided and out.achieved == (-300, -300)


def test_oblique_contact_slides_a_little():
    """Meeting a wall at an angle, the body slides along it by at most slide_mm."""
    w = world(home=(430, 175, math.degrees(0.5)), motion=MotionModel(wheel_noise=0.0, slide_mm=1.0))
    box = SimBox(w)
    out = box.act(Action("long", 800, 800))
    assert out.collided
    hit_y = 175 + (500 - RADIUS_MM - 430) * math.tan(0.5)
    assert 0 < out.true_pose.y - hit_y <= 1.0 + 1e-6


def test_slip_keeps_encoders_full_and_odometry_diverges():
    """Slip: the encoders report the full command, the body stops at the wall, odometry overshoots."""
    box = SimBox(world(home=(455, 175, 0), collision="slip"))
    out = box.act(action("a1"))
    assert out.collided and out.achieved == out.commanded
    assert 500 - out.true_pose.x == pytest.approx(RADIUS_MM, abs=1e-3)
    assert out.pose.x == pytest.approx(24.0)
    assert out.true_pose.x - 455 < out.pose.x - 5


@pytest.mark.parametrize(
    "obj",
    [Movable("circle", 330, 175, radius=25), Movable("box", 330, 175, width=40, height=60)],
    ids=["circle", "box"],
)
def test_push_moves_the_object(obj):
    """Push: the robot drives on, the object in front slides by what the robot gained on it."""
    box = SimBox(world(home=(250, 175, 0), movables=(obj,), collision="push"))
    front = 330 - (obj.radius or obj.width / 2)
    gap = front - (250 + RADIUS_MM)
    out = box.act(Action("long", 600, 600))  # 48 mm
    assert out.collided and out.info["contact"] == "object" and out.achieved == out.commanded
    ((ox, oy),) = box.objects
    assert ox - 330 == pytest.approx(48 - gap, abs=1e-3) and oy == pytest.approx(175)
    box.home()
    assert box.objects == ((330, 175),)


@pytest.mark.parametrize(
    "obj",
    [Movable("circle", 330, 175, radius=25), Movable("box", 330, 175, width=50, height=60)],
    ids=["circle", "box"],
)
@pytest.mark.parametrize("collision", ["stop", "slip"])
def test_stop_and_slip_do_not_move_objects(obj, collision):
    """Under stop and slip a movable object is as rigid as a wall: the body stops at it, it stays."""
    box = SimBox(world(movables=(obj,), collision=collision))
    out = box.act(Action("long", 600, 600))
    assert out.collided and out.info["contact"] == "object" and box.objects == ((330, 175),)
    assert box.true_pose.x == pytest.approx(330 - 25 - RADIUS_MM, abs=1e-3)
    assert (out.achieved[0] < 600) == (collision == "stop")


def test_push_against_a_wall_stalls():
    """An object pushed against a wall stops, and so does the robot behind it."""
    obj = Movable("circle", 440, 175, radius=25)
    box = SimBox(world(home=(370, 175, 0), movables=(obj,), collision="push"))
    out = box.act(Action("long", 800, 800))  # 64 mm, the object can slide 35
    assert out.collided and out.achieved[0] < 800
    ((ox, _),) = box.objects
    assert 500 - ox == pytest.approx(25, abs=1.5)
    assert ox - box.true_pose.x == pytest.approx(25 + RADIUS_MM, abs=1.5)


def test_pushed_object_changes_the_reading():
    """§3.3.1 case 2: push and retreat, and the front sensors read less than before."""
    obj = Movable("box", 330, 175, width=20, height=120)
    box = SimBox(world(home=(270, 175, 0), movables=(obj,), collision="push"))
    before = box.read().state[0]
    box.act(action("a1"))
    box.act(action("a4"))
    after = box.read().state[0]
    assert before > after


def test_jam_period():
    """During a jam the robot does not move, encoders fall short, readings stay, collided is set."""
    box = SimBox(world(jams=((2, 5),)))
    box.act(action("a5"))
    box.act(action("a5"))
    pose, reading = box.true_pose, box.read()
    for _ in range(3):
        out = box.act(action("a5"))
        assert out.info["jammed"] and out.collided and out.info["contact"] is None
        assert abs(out.achieved[0]) <= 0.05 * 200 and out.achieved[0] < 200
        assert box.true_pose == pose and box.read() == reading
    out = box.act(action("a5"))
    assert not out.info["jammed"] and not out.collided and box.true_pose.x > pose.x


def test_reboot_zeroes_odometry():
    """At a scheduled reboot odometry restarts at zero, the move is lost, info says so."""
    box = SimBox(world(reboots=(2,)))
    box.act(action("a5"))
    box.act(action("a5"))
    assert box.odometry().x == pytest.approx(32.0)
    truth = box.true_pose
    out = box.act(action("a5"))
    assert out.info["rebooted"] and out.achieved == (0, 0) and box.true_pose == truth
    assert box.odometry() == out.pose and out.pose.x == 0.0
    out = box.act(action("a5"))
    assert not out.info["rebooted"] and out.pose.x == pytest.approx(16.0)


def test_sensors_rise_toward_a_wall():
    """The front sensors read more and more as the robot approaches a wall."""
    box = SimBox(world(home=(300, 175, 0)))
    front = [box.read().state[0]]
    while not box.act(action("a2")).collided:
        front.append(box.read().state[0])
    assert all(b >= a for a, b in itertools.pairwise(front))
    assert front[0] < 80 and front[-1] > 900


@pytest.mark.parametrize("mm, value", RESPONSE_TABLE, ids=[f"{d}mm" for d, _ in RESPONSE_TABLE])
def test_sensor_matches_response_table(mm, value):
    """A sensor facing a wall head-on reads the response table's value at that distance (noise 0)."""
    # Heading -10°: sensor 2 (10° left of the heading) looks straight at the wall x = 500.
    box = SimBox(world(home=(500 - RADIUS_MM - mm, 175, -10)))
    assert box.read().proximity[2] == round(value)


def test_far_sensor_reads_its_baseline():
    """With nothing within 100 mm each sensor reads its own baseline."""
    w = world()
    assert SimBox(w).read().proximity == tuple(round(b) for b in w.sensors.baselines)


def test_user_calibration_table():
    """A calibration table given in the world replaces the K-Team one."""
    cal = ((5, 900), (50, 100))
    w = world(
        home=(500 - RADIUS_MM - 20, 175, -10),
        sensors=SensorModel(noise=0, calibration=cal, baselines=(10,) * 8),
    )
    assert SimBox(w).read().proximity[2] == round(900 - 800 * 15 / 45)


def test_sensor_noise_has_the_configured_spread():
    """Readings scatter around the baseline with the configured σ."""
    box = SimBox(world(sensors=SensorModel(noise=20.0)))
    vals = []
    for _ in range(400):
        box.act(Action("still", 0, 0))
        vals.append(box.read().proximity[0])
    mean = sum(vals) / len(vals)
    sd = math.sqrt(sum((v - mean) ** 2 for v in vals) / len(vals))
    assert mean == pytest.approx(52, abs=4) and sd == pytest.approx(20, rel=0.2)


def test_home_placement_noise_within_two_mm():
    """HOME puts the robot within home_noise_mm of HOME, heading within its bound, never exactly."""
    w = load(None).world
    box = SimBox(w, seed=3)
    offsets, headings = [], []
    for _ in range(200):
        box.act(action("a5"))
        box.home()
        p = box.true_pose
        offsets.append(math.hypot(p.x - w.home[0], p.y - w.home[1]))
        headings.append(abs(p.heading - math.radians(w.home[2])))
        assert box.odometry().as_list() == [0.0, 0.0, 0.0]
    assert max(offsets) <= w.home_noise_mm <= 2.0 and max(offsets) > 0.5 * w.home_noise_mm
    assert max(headings) <= math.radians(w.home_heading_noise_deg) + 1e-12 and min(offsets) < max(
        offsets
    )


def test_motion_noise_makes_long_sequences_drift():
    """Forward and back again many times: the encoders say HOME, the body has drifted away."""
    w = world(motion=MotionModel(wheel_noise=0.03))
    box = SimBox(w, seed=2)
    for _ in range(60):
        for name in ("a5", "a8"):
            out = box.act(action(name))
            assert not out.collided and out.achieved == out.commanded
    assert box.odometry().distance(Pose(0.0, 0.0, 0.0)) < 1e-6
    assert box.true_pose.distance(Pose(*w.home)) > 1.0


def test_seeds_differ():
    """Different seeds give different noise."""
    w = load(None).world
    a, b = SimBox(w, seed=1), SimBox(w, seed=2)
    assert [a.act(action("a5")).true_pose for _ in range(5)] != [
        b.act(action("a5")).true_pose for _ in range(5)
    ]


def test_redriven_run_equals_the_original():
    """Noise comes from (seed, step): a fresh simulator driven by the same calls repeats the run."""
    seq = [ACTIONS[n] for n in random.Random(4).choices(ACTIONS_2D, k=200)]
    w = load(None).world
    first = SimBox(w, seed=9)
    outs = [(first.act(a), first.read()) for a in seq]
    second = SimBox(w, seed=9)
    assert [(second.act(a), second.read()) for a in seq] == outs


@pytest.mark.parametrize("name", ["box", "box-partition", "triangle", "pushable"])
def test_random_walk_never_enters_a_wall(name, scenarios_dir):
    """Whatever the actions, the body never overlaps a wall or an object (invariant)."""
    w = load(scenarios_dir / f"{name}.toml").world
    box = SimBox(w, seed=1)
    segs = w.segments()
    rng = random.Random(name)
    for _ in range(1500):
        a = ACTIONS[rng.choice(ACTIONS_1D + ACTIONS_2D)]
        box.act(a)
        p = box.true_pose
        assert min(geometry.segment_distance(s, p.x, p.y) for s in segs) >= RADIUS_MM - 1e-4
        assert geometry.inside(w.arena, p.x, p.y)
        for obj, (ox, oy) in zip(w.movables, box.objects, strict=True):
            if obj.shape == "circle":
                assert math.hypot(ox - p.x, oy - p.y) >= RADIUS_MM + obj.radius - 1e-4


@pytest.fixture
def scenarios_dir():
    from pathlib import Path

    return Path(__file__).resolve().parents[2] / "scenarios"


_segments_world = load(None).world


@settings(max_examples=200, deadline=None)
@given(
    x=st.floats(40, 460),
    y=st.floats(40, 310),
    h=st.floats(-math.pi, math.pi),
    rays=st.integers(1, 5),
    half=st.floats(0, 40),
    walls=st.lists(
        st.tuples(st.floats(0, 500), st.floats(0, 350), st.floats(0, 500), st.floats(0, 350)),
        max_size=6,
    ),
)
def test_culled_rays_equal_the_plain_loop(x, y, h, rays, half, walls):
    """The simulator's culled ray cast agrees with the plain every-ray loop within the sensors' reach."""
    extra = [
        geometry.make_segment(*w) for w in walls if math.hypot(w[2] - w[0], w[3] - w[1]) > 1e-3
    ]
    segs = geometry.polygon_segments(BOX) + [
        s for s in extra if geometry.segment_distance(s, x, y) > RADIUS_MM
    ]
    circles = [(250.0, 175.0, 20.0)]
    c = cone(half, rays)
    ref = distances(x, y, h, c, segs, circles)
    fast = SensorArray(c, reach=100.0, half_angle_deg=half).distances(x, y, h, segs, circles)
    for r, f in zip(ref, fast, strict=True):
        if r <= 100.0:
            assert f == pytest.approx(r, abs=1e-6)
        else:
            assert f > 100.0


def test_arbitrary_actions():
    """Any relative wheel move works, not only a1..a8 (a virtual Khepera sends arbitrary ones)."""
    box = SimBox(world())
    out = box.act(Action("arc", 400, 200))
    assert not out.collided and out.achieved == (400, 200)
    assert out.true_pose.heading == pytest.approx(-200 * MM_PER_PULSE / 53.0)
    moved = replace(out.true_pose, x=out.true_pose.x - 250, y=out.true_pose.y - 175)
    assert out.pose.as_list() == pytest.approx(moved.as_list())


POSTS = (
    ((150, 110), (190, 110), (190, 150), (150, 150)),
    ((310, 220), (350, 220), (350, 260), (310, 260)),
    ((360, 70), (400, 70), (400, 110), (360, 110)),
)


def _posts_world(**kw):
    return world(home=(60, 290, 0), obstacles=POSTS, **kw)


@settings(max_examples=300, deadline=None)
@given(
    x=st.floats(36, 464),
    y=st.floats(36, 314),
    h=st.floats(-math.pi, math.pi),
    pulses=st.integers(-600, 600),
    collision=st.sampled_from(["stop", "slip"]),
)
def test_swept_moves_equal_substeps(x, y, h, pulses, collision):
    """A straight move swept in closed form ends where the sub-step search with bisection ends."""
    w = _posts_world(collision=collision, motion=MotionModel(wheel_noise=0.0, slide_mm=0.0))
    if not w.free(x, y):
        return
    a, b = SimBox(w), SimBox(w)
    for box in (a, b):
        box._x, box._y, box._h = x, y, h
    d = pulses * MM_PER_PULSE
    ex, ey = x + d * math.cos(h), y + d * math.sin(h)

    def touches(r: float) -> bool:
        return any(geometry.sweep_segment(x, y, ex - x, ey - y, s, r) <= 1 for s in w.segments())

    if touches(RADIUS_MM + 1e-3) != touches(RADIUS_MM - 1e-3):
        return  # a graze within a micron: the sub-steps' samples may step over it
    fa, ca, full_a = a._move(d, d)
    fb, cb, full_b = b._move_substeps(d, d)
    assert ca == cb and full_a == full_b
    assert fa == pytest.approx(fb, abs=1e-3)
    assert math.hypot(a._x - b._x, a._y - b._y) < 1e-3


@settings(max_examples=300, deadline=None)
@given(
    x=st.floats(36, 464),
    y=st.floats(36, 314),
    h=st.floats(-math.pi, math.pi),
    rays=st.integers(1, 5),
    half=st.floats(0, 40),
)
@example(x=54.0, y=145.0, h=0.0, rays=2, half=11.0)  # a post's edge line crosses the body
@example(x=150.0, y=56.0, h=-math.pi, rays=1, half=0.0)  # a ray through a post's corner
@example(x=189.0, y=189.0, h=math.pi, rays=1, half=0.0)
def test_one_sided_culling_equals_the_plain_loop(x, y, h, rays, half):
    """Skipping the back faces of closed polygons never changes what a sensor sees."""
    w = _posts_world()
    if not w.free(x, y):
        return
    segs = w.segments()
    c = cone(half, rays)
    ref = distances(x, y, h, c, segs)
    fast = SensorArray(c, reach=100.0, half_angle_deg=half).distances(x, y, h, segs, (), True)
    for r, f in zip(ref, fast, strict=True):
        assert (f == pytest.approx(r, abs=1e-6)) if r <= 100.0 else f > 100.0


@pytest.mark.parametrize("collision", ["stop", "slip"])
def test_arbitrary_arcs_never_enter_a_wall(collision):
    """Arbitrary wheel moves among posts keep the body out of every wall (invariant)."""
    w = _posts_world(collision=collision, motion=MotionModel(wheel_noise=0.05))
    box = SimBox(w, seed=4)
    segs = w.segments()
    rng = random.Random(collision)
    collided = 0
    for _ in range(1500):
        out = box.act(Action("any", rng.randint(-400, 400), rng.randint(-400, 400)))
        collided += out.collided
        p = box.true_pose
        assert min(geometry.segment_distance(s, p.x, p.y) for s in segs) >= RADIUS_MM - 1e-4
    assert collided > 50


def test_readings_never_repeat_their_noise():
    """Successive readings at one pose, before and after HOME, draw fresh noise."""
    box = SimBox(world(home_noise_mm=0.0, sensors=SensorModel(noise=20.0)))
    box.act(Action("still", 0, 0))
    first = box.read()
    box.home()
    assert box.read() != first and box.read() != first


@settings(max_examples=300, deadline=None)
@given(x=st.floats(36, 464), y=st.floats(36, 314), h=st.floats(-math.pi, math.pi))
@example(x=225.0, y=70.0, h=1.6879367083397061e-236)  # a direction that rounds up to 2π
@example(x=150.0, y=36.0, h=0.0)  # a reading exactly half-way between two integers
def test_reading_equals_the_plain_reference(x, y, h):
    """A reading (grid, culling, response) equals every ray against every wall, mapped by hand."""
    w = _posts_world()
    if not w.free(x, y):
        return
    box = _POSTS_BOX
    box._x, box._y, box._h = x, y, h
    got = box.read().proximity
    s = w.sensors
    ref = distances(x, y, h, cone(s.half_angle_deg, s.rays), w.segments())
    resp = Response(s.calibration)
    want = tuple(
        math.floor((max(b, resp(d)) if d <= s.range_mm else b) + 0.5)  # half up
        for d, b in zip(ref, s.baselines, strict=True)
    )
    assert got == want


_POSTS_BOX = SimBox(_posts_world())


# ----------------------------------------------------------------------------- motion noise
OPEN = ((0, 0), (4000, 0), (4000, 4000), (0, 4000))


def _open_world(motion: MotionModel) -> WorldSpec:
    return world(arena=OPEN, home=(2000, 2000, 0), motion=motion)


def _ends(motion: MotionModel, moves, seeds) -> list[Pose]:
    w = _open_world(motion)
    out = []
    for seed in seeds:
        box = SimBox(w, seed=seed)
        for m in moves:
            box.act(m)
        out.append(box.true_pose)
    return out


def _sd(values) -> float:
    values = list(values)
    mean = sum(values) / len(values)
    return math.sqrt(sum((v - mean) ** 2 for v in values) / len(values))


@pytest.mark.parametrize("name", ["a5", "a6", "a7", "a8"])
def test_travel_model_keeps_the_per_action_spread_of_200_pulse_actions(name):
    """The default travel model gives the thesis' 200-pulse actions the spread of the older
    per-action model (σ = 3 % of a wheel's travel): seed by seed the same draws, end poses
    within a hundredth of a millimetre, and so the same σ of x, y and heading within 1 %."""
    seeds = range(400)
    new = _ends(MotionModel(), [action(name)], seeds)
    old = _ends(MotionModel(wheel_noise=0.03), [action(name)], seeds)
    for a, b in zip(new, old, strict=True):
        assert (a.x, a.y, a.heading) == pytest.approx((b.x, b.y, b.heading), abs=0.01)
    for part in ("x", "y", "heading"):
        s_new = _sd(getattr(p, part) for p in new)
        s_old = _sd(getattr(p, part) for p in old)
        assert s_new == pytest.approx(s_old, rel=0.01)


def test_travel_model_heading_spread_of_a_200_pulse_step():
    """The heading σ of one a5 is what the model says: each wheel's σ is
    √(slip² · 16 + 2 start_stop²) ≈ 0.48 mm, so the heading's √2 · 0.48 / 53 rad, 0.73°
    (a little less: the draws are clipped at ±3σ). 2000 seeds: the estimate's own σ is ~1.6 %."""
    m = MotionModel()
    wheel = math.sqrt(m.slip**2 * 16 + 2 * m.start_stop_mm**2)
    expected = math.sqrt(2) * wheel / 53.0
    ends = _ends(m, [action("a5")], range(2000))
    assert _sd(p.heading for p in ends) == pytest.approx(expected, rel=0.05)


def test_one_long_move_drifts_as_much_as_many_short_ones():
    """The error follows the travel: one 2400-pulse move over 192 mm ends with about the heading
    σ of twelve 200-pulse steps (within 15 %, 1000 seeds), where the per-action model gave it
    √12 ≈ 3.5 times as much."""
    seeds = range(1000)
    steps = _sd(p.heading for p in _ends(MotionModel(), [action("a5")] * 12, seeds))
    long = _sd(p.heading for p in _ends(MotionModel(), [Action("long", 2400, 2400)], seeds))
    assert long / steps == pytest.approx(1.0, abs=0.15)
    old = MotionModel(wheel_noise=0.03)
    old_steps = _sd(p.heading for p in _ends(old, [action("a5")] * 12, seeds))
    old_long = _sd(p.heading for p in _ends(old, [Action("long", 2400, 2400)], seeds))
    assert old_long / old_steps > 2.5


def test_turn_slip_adds_heading_noise_per_radian():
    """``turn_slip`` adds a random walk of the heading per radian turned: a turn in place
    spreads more, a straight move not at all."""
    seeds = range(300)
    quiet = MotionModel(slip=0.0, start_stop_mm=0.0)
    skid = MotionModel(slip=0.0, start_stop_mm=0.0, turn_slip=0.05)
    assert _sd(p.heading for p in _ends(quiet, [action("a6")], seeds)) < 1e-9
    spread = _sd(p.heading for p in _ends(skid, [action("a6")], seeds))
    assert spread == pytest.approx(0.05 * math.sqrt(400 * MM_PER_PULSE / 53), rel=0.15)
    assert _sd(p.heading for p in _ends(skid, [action("a5")], seeds)) < 1e-9


def test_systematic_errors_bend_and_scale_without_randomness():
    """UMBmark's systematic errors: unequal wheel diameters curve a straight move, a wrong
    wheelbase scales every turn; the encoders (odometry) still report the nominal move."""
    quiet = {"slip": 0.0, "start_stop_mm": 0.0}
    ratio = 1.01
    box = SimBox(_open_world(MotionModel(wheel_ratio=ratio, **quiet)))
    out = box.act(Action("long", 2400, 2400))
    dl, dr = 192 * 2 / (1 + ratio), 192 * 2 * ratio / (1 + ratio)
    assert out.true_pose.heading == pytest.approx((dr - dl) / 53.0)
    assert out.pose.heading == pytest.approx(0.0, abs=1e-12)
    box = SimBox(_open_world(MotionModel(wheelbase_ratio=1.05, **quiet)))
    out = box.act(action("a6"))
    assert out.true_pose.heading == pytest.approx(32 / 53.0 / 1.05)
    assert out.pose.heading == pytest.approx(32 / 53.0)

"""Every PyBullet skill: it succeeds where the scene allows it and fails with the right reason
where it cannot. One house for the session (`pybullet_robot`), reset before each test."""

from __future__ import annotations

import math

import pytest

from btcbr.core.robot import REASONS, SKILLS, Robot, State
from btcbr.sim.pb import p


@pytest.fixture
def robot(pybullet_robot):
    pybullet_robot.reset(seed=0, faults="")
    return pybullet_robot


def run(robot, skill, max_ticks=5000, **params):
    """The tiny driver loop: start, advance while RUNNING, return the final status."""
    h = robot.start(skill, **params)
    for _ in range(max_ticks):
        if robot.poll(h).state is not State.RUNNING:
            break
        robot.advance()
    status = robot.poll(h)
    assert status.state is not State.RUNNING, f"{skill} still running"
    if status.state is State.FAILURE:
        assert status.reason in REASONS
        assert status.reason in SKILLS[skill].reasons or status.reason == "bad_parameter", (
            skill, status.reason)
    else:
        missing = set(SKILLS[skill].result) - set(status.result)
        assert not missing, (skill, missing)
    return status


def ok(robot, skill, **params):
    status = run(robot, skill, **params)
    assert status.state is State.SUCCESS, (skill, status.reason, status.detail)
    return status.result


def fails(robot, skill, reason, **params):
    status = run(robot, skill, **params)
    assert status.state is State.FAILURE, (skill, status.result)
    assert status.reason == reason, (skill, status.reason, status.detail)
    return status


def go(robot, target):
    plan = ok(robot, "plan_path", target=target)
    ok(robot, "follow_path", path=plan["path"])
    return plan


def true_pos(robot, name):
    return p.getBasePositionAndOrientation(robot.scene.objects[name],
                                           physicsClientId=robot.client)[0]


def fetch_coke(robot):
    """Find the coke by camera, go to it and pick it up."""
    ok(robot, "locate_kb", target="coke")
    far = ok(robot, "look", target="coke", field="far")
    assert far["found"] == "coke_can"
    go(robot, "coke")
    near = ok(robot, "look", target="coke", field="near")
    plan = ok(robot, "arm_plan", object="coke", grasp=ok(robot, "grasp_type",
                                                          object="coke")["grasp"])
    assert len(plan["joints"]) == 7
    ok(robot, "preshape", object="coke", grasp="cylinder")
    assert ok(robot, "grasp", object="coke", grasp="cylinder")["held"] == "coke_can"
    return near


# -- the fetch episode ------------------------------------------------------------------------

def test_fetch_episode_by_camera_and_handover(robot):
    near = fetch_coke(robot)
    truth = true_pos(robot, "coke_can")  # now in the hand; compare the earlier estimate below
    assert robot.held == "coke_can"
    assert ok(robot, "verify_grasp")["held"] == "coke_can"
    assert truth[2] > 0.6
    go(robot, "user")
    out = ok(robot, "handover", person="user", manner="politely")
    assert out["given"] == "coke_can" and "please" in out["announcement"]
    assert robot.held is None and robot.said[-1] == out["announcement"]
    user = robot.people_at["user"]
    can = true_pos(robot, "coke_can")
    assert math.dist(can[:2], user) < 0.4 and can[2] > 0.8
    assert near["pose"] != (2.3, 6.8, 0.81)  # a camera estimate, not the world file


def test_far_look_goes_to_the_doorway_of_the_room_it_should_be_in(robot):
    fails(robot, "look", "not_visible", target="book", field="near")
    ok(robot, "locate_kb", target="book")
    out = ok(robot, "look", target="book", field="far")
    assert out["viewpoint"] == "living_room" and out["found"] == "book"
    assert robot.world.room_at(*robot.pose[:2]) == "living_room"
    assert math.dist(out["pose"][:2], true_pos(robot, "book")[:2]) < 0.05


def test_camera_estimates_are_close_but_not_the_truth(robot):
    far = ok(robot, "look", target="coke_can", field="far")
    true = true_pos(robot, "coke_can")
    assert far["pixels"] >= 4 and 2.5 < far["distance"] < 4.5
    assert math.dist(far["pose"][:2], true[:2]) < 0.05
    assert "kitchen_table" in far["visible"]
    go(robot, "coke")
    near = ok(robot, "look", target="coke", field="near")
    assert math.dist(near["pose"][:2], true[:2]) < 0.01
    assert near["pixels"] > far["pixels"]
    assert robot.belief["coke_can"]["how"] == "vision_near"


def test_handover_manners_differ(robot):
    outs = {}
    for manner in ("normally", "politely"):
        robot.reset(seed=0)
        fetch_coke(robot)
        go(robot, "user")
        t0 = robot.time
        outs[manner] = ok(robot, "handover", person="user", manner=manner)
        outs[manner]["took"] = robot.time - t0
        outs[manner]["gap"] = math.dist(robot.pose[:2], robot.people_at["user"])
    n, q = outs["normally"], outs["politely"]
    assert q["approach_distance"] > n["approach_distance"] and q["speed"] < n["speed"]
    assert q["gap"] > n["gap"] and q["took"] > n["took"]
    assert n["announcement"] != q["announcement"]


# -- failures of the fetch skills -----------------------------------------------------------------

def test_plan_path_needs_a_known_location_and_a_real_name(robot):
    fails(robot, "plan_path", "unknown_location", target="coke")
    fails(robot, "arm_plan", "unknown_location", object="coke")
    fails(robot, "plan_path", "unknown_target", target="garage")


def test_look_fails_for_what_is_not_in_view(robot):
    fails(robot, "look", "not_visible", target="bed", field="far")  # behind a closed door
    fails(robot, "look", "not_visible", target="glass", field="far")  # no such thing
    fails(robot, "look", "not_visible", target="coke", field="near")  # 3.4 m away


def test_out_of_reach_and_nothing_in_reach(robot):
    ok(robot, "locate_kb", target="coke")
    fails(robot, "arm_plan", "out_of_reach", object="coke")  # from the dock
    go(robot, "coke")
    ok(robot, "look", target="coke", field="near")
    # someone moves the can after it was seen: the fingers close on air
    body = robot.scene.objects["coke_can"]
    pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=robot.client)
    p.resetBasePositionAndOrientation(body, (pos[0] + 0.15, pos[1], pos[2]), orn,
                                      physicsClientId=robot.client)
    fails(robot, "grasp", "nothing_in_reach", object="coke")
    assert robot.held is None
    fails(robot, "verify_grasp", "not_holding")
    fails(robot, "handover", "not_holding", person="user")


def test_preshape_watches_the_object(robot):
    ok(robot, "locate_kb", target="coke")
    go(robot, "coke")
    ok(robot, "look", target="coke", field="near")
    body = robot.scene.objects["coke_can"]
    p.resetBasePositionAndOrientation(body, (0.5, 0.5, 0.06), (0, 0, 0, 1),
                                      physicsClientId=robot.client)  # gone from the table
    fails(robot, "preshape", "not_visible", object="coke", grasp="cylinder")


def test_holding_and_person_absent(robot):
    fetch_coke(robot)
    fails(robot, "grasp", "holding", object="cup")
    fails(robot, "preshape", "holding", object="coke")
    fails(robot, "handover", "person_absent", person="user")  # 4 m away


# -- doors ---------------------------------------------------------------------------------------

def test_closed_door_blocks_plans_and_paths(robot):
    st = fails(robot, "plan_path", "no_path", target="bed")
    assert st.result["door"] == "bedroom_door" and "bedroom_door" in st.detail
    go(robot, "bedroom_door")
    assert ok(robot, "inspect", kind="door", target="bedroom_door")["value"] == "closed"
    ok(robot, "open_door", door="bedroom_door")
    assert ok(robot, "inspect", kind="door", target="bedroom_door")["value"] == "open"
    plan = ok(robot, "plan_path", target="bed")
    ok(robot, "close_door", door="bedroom_door")
    assert robot.snapshot().doors[2].open is False
    fails(robot, "follow_path", "door_closed", path=plan["path"])
    fails(robot, "open_door", "unknown_target", door="fridge")


def test_open_door_from_afar_is_out_of_reach(robot):
    fails(robot, "open_door", "out_of_reach", door="living_room_door")


def test_obstacle_on_the_path_blocks_it(robot):
    ok(robot, "locate_kb", target="coke")
    plan = ok(robot, "plan_path", target="coke")
    mid = plan["path"][1] if len(plan["path"]) > 2 else (
        (plan["path"][0][0] + plan["path"][-1][0]) / 2,
        (plan["path"][0][1] + plan["path"][-1][1]) / 2)
    p.resetBasePositionAndOrientation(robot.scene.objects["box"], (mid[0], mid[1], 0.2),
                                      (0, 0, 0, 1), physicsClientId=robot.client)
    st = fails(robot, "follow_path", "path_blocked", path=plan["path"])
    assert "box" in st.detail


# -- hand and arm --------------------------------------------------------------------------------

def test_place_release_and_throw(robot):
    fetch_coke(robot)
    fails(robot, "place", "out_of_reach", target="counter")
    out = ok(robot, "place", target="kitchen_table")
    assert abs(out["pose"][2] - 0.81) < 0.01 and robot.held is None
    fails(robot, "place", "not_holding", target="kitchen_table")
    fails(robot, "release", "not_holding")
    fails(robot, "throw", "not_holding", target="wastebasket")
    ok(robot, "look", target="coke", field="near")
    ok(robot, "grasp", object="coke")
    ok(robot, "release")
    assert robot.held is None and true_pos(robot, "coke_can")[2] < 0.85


def test_throw_lands_in_the_bin_or_misses(robot):
    fetch_coke(robot)
    go(robot, "wastebasket")
    assert ok(robot, "throw", target="wastebasket")["landed"] is True
    x0, y0, x1, y1 = robot.furniture("wastebasket").rect
    x, y, z = true_pos(robot, "coke_can")
    assert x0 < x < x1 and y0 < y < y1 and z < 0.4
    robot.reset(seed=0)
    fetch_coke(robot)
    robot.set_base(2.75, 5.2, math.pi)  # the open kitchen door stands between robot and bin
    st = fails(robot, "throw", "missed", target="wastebasket")
    assert "outside wastebasket" in st.detail
    robot.reset(seed=0)
    fetch_coke(robot)
    robot.set_base(5.0, 5.2, math.pi)
    fails(robot, "throw", "out_of_reach", target="wastebasket")


def test_move_arm_poses(robot):
    for pose in ("ready", "carry", "present", "stow"):
        assert ok(robot, "move_arm", pose=pose) == {"pose": pose}
    assert run(robot, "move_arm", pose="wave").reason == "bad_parameter"


def test_grasp_type_from_shape(robot):
    assert ok(robot, "grasp_type", object="coke")["grasp"] == "cylinder"
    assert ok(robot, "grasp_type", object="book")["grasp"] == "box"
    fails(robot, "grasp_type", "unknown_target", object="glass")


def test_book_is_grasped_across_its_thin_side(robot):
    ok(robot, "locate_kb", target="book")
    go(robot, "book")
    ok(robot, "look", target="book", field="near")
    out = ok(robot, "grasp", object="book", grasp="box")
    assert out["held"] == "book" and out["width"] < 0.05


# -- push, pull, vacuum, guide ------------------------------------------------------------------

def test_push_and_pull_move_the_box(robot):
    fails(robot, "push", "out_of_reach", object="box")
    ok(robot, "locate_kb", target="box")
    go(robot, "box")
    start = true_pos(robot, "box")
    moved = ok(robot, "push", object="box", distance=0.3)["moved"]
    assert 0.2 < moved < 0.4
    assert math.dist(true_pos(robot, "box")[:2], start[:2]) > 0.2
    assert 0.2 < ok(robot, "pull", object="box", distance=0.3)["moved"] < 0.4
    fails(robot, "push", "blocked", object="box", distance=1.5)  # into the wall
    fails(robot, "push", "unknown_target", object="piano")


def test_vacuum_covers_the_room(robot):
    assert ok(robot, "inspect", kind="floor", target="kitchen")["value"] == 0.0
    cov = ok(robot, "vacuum", room="kitchen")["coverage"]
    assert 0.5 < cov <= 1.0
    assert ok(robot, "inspect", kind="floor", target="kitchen")["value"] == cov
    fails(robot, "vacuum", "unknown_target", room="garage")


def test_guide_leads_the_guest(robot):
    fails(robot, "guide", "person_absent", person="guest", target="kitchen")
    go(robot, "guest")
    ok(robot, "guide", person="guest", target="kitchen")
    gx, gy = robot.people_at["guest"]
    assert robot.world.room_at(gx, gy) in ("kitchen", "hallway")
    assert math.dist((gx, gy), robot.pose[:2]) < 1.3
    assert robot.world.room_at(*robot.pose[:2]) == "kitchen"
    fails(robot, "guide", "door_closed", person="guest", target="bed")


# -- base motions -------------------------------------------------------------------------------

def test_simple_base_motions(robot):
    x0, y0, _ = robot.pose
    out = ok(robot, "turn", degrees=90)
    assert abs(out["pose"][2] - 180.0) < 0.1 or abs(out["pose"][2] + 180.0) < 0.1
    ok(robot, "face", target="kitchen_table")
    assert abs(math.degrees(robot.pose[2]) - 90) < 15
    ok(robot, "drive", direction="forward", distance=0.4)
    assert math.dist(robot.pose[:2], (x0, y0)) == pytest.approx(0.4, abs=0.01)
    ok(robot, "drive", direction="backward", distance=0.4)
    fails(robot, "drive", "path_blocked", direction="backward", distance=1.0)  # bedroom wall
    t0 = robot.time
    ok(robot, "wait", seconds=1.5)
    assert robot.time - t0 == pytest.approx(1.5, abs=0.11)
    fails(robot, "face", "unknown_target", target="moon")


def test_go_toward_between_along(robot):
    ok(robot, "go_toward", target="kitchen_table")
    assert robot.world.room_at(*robot.pose[:2]) == "kitchen"
    ok(robot, "go_between", a="fridge", b="kitchen_table")
    ok(robot, "go_along", target="counter")
    assert abs(robot.pose[1] - (8.4 - 0.45)) < 0.1
    fails(robot, "go_toward", "unknown_target", target="garage")
    fails(robot, "go_between", "unknown_target", a="fridge", b="garage")
    fails(robot, "go_along", "unknown_target", target="nowhere")
    robot.set_base(2.5, 7.9, -math.pi / 2)  # right behind the kitchen table
    fails(robot, "go_toward", "path_blocked", target="dock")


def test_stop_cancels_driving_and_dock_charges(robot):
    ok(robot, "locate_kb", target="coke")
    plan = ok(robot, "plan_path", target="coke")
    h = robot.start("follow_path", path=plan["path"])
    for _ in range(10):
        robot.advance()
    ok(robot, "stop")
    assert robot.poll(h).state is State.FAILURE
    here = tuple(robot.pose)
    robot.advance()
    assert tuple(robot.pose) == here
    robot.battery = 0.5
    out = ok(robot, "dock")
    assert out["battery"] > 0.5 and robot.docked()


def test_inspect_checks(robot):
    fetch_coke(robot)
    assert ok(robot, "inspect", kind="liquid", target="coke")["value"] == pytest.approx(0.9)
    assert ok(robot, "inspect", kind="stability", target="coke")["value"] is True
    robot.reset(seed=0)
    fails(robot, "inspect", "not_visible", kind="liquid", target="empty_can")
    fails(robot, "inspect", "unknown_target", kind="door", target="sofa")
    ok(robot, "turn", degrees=180)  # facing the bedroom door, half a metre away
    fails(robot, "inspect", "path_blocked", kind="obstacle")
    ok(robot, "turn", degrees=180)
    assert ok(robot, "inspect", kind="obstacle")["clear"] is True
    assert run(robot, "inspect", kind="smell", target="tea").reason == "bad_parameter"


def test_listen_hears_the_doorbell(robot):
    out = ok(robot, "listen", sound="doorbell")
    assert out["event"] == "doorbell" and robot.time >= 5.0
    assert -180 <= out["direction"] <= 180
    fails(robot, "listen", "not_heard", sound="knock", timeout=2)


def test_bad_parameters_and_unknown_skills(robot):
    assert run(robot, "drive", direction="up").reason == "bad_parameter"
    assert run(robot, "follow_path", path="nonsense").reason == "bad_parameter"
    h = robot.start("fly")
    assert robot.poll(h).reason == "bad_parameter"
    h = robot.start("turn", spin=3)
    assert robot.poll(h).reason == "bad_parameter"


# -- time, reset, determinism, the map ----------------------------------------------------------

def test_tick_is_a_tenth_of_a_second(robot):
    assert isinstance(robot, Robot)
    assert robot.time == 0.0
    for _ in range(10):
        robot.advance()
    assert robot.time == pytest.approx(1.0)


def test_reset_restores_the_house(robot):
    start = true_pos(robot, "coke_can")
    fetch_coke(robot)
    robot.reset()
    assert robot.held is None and robot.time == 0.0 and robot.belief == {}
    assert true_pos(robot, "coke_can") == start
    assert tuple(robot.pose) == robot.world.start


def _episode_poses(robot):
    fetch_coke(robot)
    go(robot, "kitchen_table")
    ok(robot, "place", target="kitchen_table")
    return {n: p.getBasePositionAndOrientation(b, physicsClientId=robot.client)
            for n, b in robot.scene.objects.items()}, tuple(robot.pose)


def test_same_seed_gives_bit_identical_poses(robot):
    from btcbr.sim import PyBulletRobot

    robot.reset(seed=7)
    first = _episode_poses(robot)
    robot.reset(seed=7)
    assert _episode_poses(robot) == first
    with PyBulletRobot(seed=7) as fresh:
        assert _episode_poses(fresh) == first


def test_snapshot_is_plain_map_data(robot):
    snap = robot.snapshot()
    assert {r.name for r in snap.rooms} == {"kitchen", "living_room", "bedroom", "hallway"}
    assert {d.name: d.open for d in snap.doors} == {
        "kitchen_door": True, "living_room_door": True, "bedroom_door": False}
    names = {f.name for f in snap.furniture}
    assert {"kitchen_table", "counter", "fridge", "sofa", "shelf", "coffee_table", "bed", "desk",
            "wastebasket", "dock"} <= names
    assert {o.name for o in snap.objects} == {"coke_can", "cup", "tea", "book", "empty_can",
                                              "box"}
    assert {q.name for q in snap.people} == {"user", "guest"}
    assert snap.walls and snap.path == ()
    ok(robot, "locate_kb", target="coke")
    ok(robot, "plan_path", target="coke")
    snap = robot.snapshot()
    assert len(snap.path) >= 2 and snap.robot.held is None
    assert snap.believed == (("coke_can", 2.3, 6.8, "kb"),)
    assert snap.robot.x == pytest.approx(2.5) and snap.robot.yaw_deg == pytest.approx(90.0)


def test_detection_is_by_camera_an_occluded_can_is_not_seen(robot):
    ok(robot, "locate_kb", target="coke")
    # the guest stands in front of the table: the can is hidden from the dock and the doorway
    robot.move_person("guest", 2.36, 6.2)
    fails(robot, "look", "not_visible", target="coke", field="far")
    assert robot.belief["coke_can"]["how"] == "kb"  # the camera did not overwrite it


def test_stowed_arm_keeps_the_far_view_clear(robot):
    from btcbr.sim import camera

    frame = robot.capture(camera.FIELDS["far"])
    assert not (frame.seg == robot.scene.arm).any()
    assert "kitchen_table" in robot.visible_names(frame)


@pytest.mark.parametrize("junk", ["", "nonsense", "-1", None, 3])
def test_junk_parameters_never_raise(robot, junk):
    """Whatever a leaf passes, a skill ends in SUCCESS or a FAILURE with a known reason."""
    for name, spec in SKILLS.items():
        status = run(robot, name, max_ticks=400, **{k: junk for k in spec.params})
        assert status.state in (State.SUCCESS, State.FAILURE), name


def test_the_knowledge_base_holds_where_the_robot_left_its_things(pybullet_robot):
    """The world file's places until the robot sees or moves a thing; then where it left it
    (on the desk, in the wastebasket, in the user's hand). What it never saw stays put."""
    robot = pybullet_robot
    robot.reset(seed=1)
    assert robot.knowledge() is robot.world.knowledge()  # (nothing seen yet: the file's own)
    desk = next(f for f in robot.world.furniture if f.name == "desk")
    book = next(o for o in robot.world.objects if o.name == "book")
    robot.beliefs.remember("book", (*desk.center, desk.top + book.size[2] / 2), "placed")
    known = robot.knowledge()
    assert (known["book"]["on"], known["book"]["room"]) == ("desk", desk.room)
    assert known["cup"] == robot.world.knowledge()["cup"]
    robot.house.given["cup"] = "user"
    assert robot.knowledge()["cup"]["held_by"] == "user"
    robot.reset(seed=1)
    assert robot.knowledge() is robot.world.knowledge()

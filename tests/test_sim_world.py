"""World files: the default house, a second house, and bad files that say what to fix."""

from __future__ import annotations

import math

import pytest

from btcbr.core.errors import WorldError
from btcbr.core.robot import State
from btcbr.sim import WORLDS_DIR, PyBulletRobot, load_world

HOME_NAMES = {
    "room": {"kitchen", "living_room", "bedroom", "hallway"},
    "door": {"kitchen_door", "bedroom_door", "living_room_door"},
    "furniture": {"kitchen_table", "counter", "fridge", "sofa", "shelf", "coffee_table", "bed",
                  "desk", "wastebasket", "dock"},
    "object": {"coke_can", "cup", "tea", "book", "empty_can", "box"},
    "person": {"user", "guest"},
}


def test_home_has_the_brief_names():
    w = load_world()
    names = w.names()
    for kind, expected in HOME_NAMES.items():
        assert {n for n, k in names.items() if k == kind} == expected
    doors = {d.name: d.open for d in w.doors}
    assert doors == {"kitchen_door": True, "bedroom_door": False, "living_room_door": True}
    coke = next(o for o in w.objects if o.name == "coke_can")
    assert (coke.type, coke.container, coke.state, coke.shape, coke.on) == (
        "coke", "can", "liquid", "cylinder", "kitchen_table")
    assert not any(o.type == "coke" and o.container == "glass" for o in w.objects)
    assert math.dist(w.start[:2], next(f for f in w.furniture if f.name == "dock").center) < 1e-9
    assert {r.name: r.name for r in w.rooms}["hallway"]
    assert w.sounds and w.sounds[0].kind == "doorbell"


def test_walls_are_cut_at_doors():
    w = load_world()
    for d in w.doors:
        x, y = d.at
        for wall in w.walls:
            x0, y0, x1, y1 = wall.rect
            assert not (x0 < x < x1 and y0 < y < y1), (d.name, wall)


def test_second_house_fetch(tmp_path):
    flat = WORLDS_DIR / "flat.toml"
    w = load_world(flat)
    assert w.name == "flat" and {r.name for r in w.rooms} == {"living_room", "kitchen",
                                                              "hallway"}
    with PyBulletRobot(world_path=flat, seed=0) as robot:
        def ok(skill, **kw):
            st = robot.run(skill, **kw)
            assert st.state is State.SUCCESS, (skill, st.reason, st.detail)
            return st.result
        assert ok("look", target="coke", field="far")["found"] == "coke_can"
        ok("follow_path", path=ok("plan_path", target="coke")["path"])
        ok("look", target="coke", field="near")
        ok("grasp", object="coke")
        ok("follow_path", path=ok("plan_path", target="user")["path"])
        assert ok("handover", person="user")["given"] == "coke_can"
        st = robot.run("plan_path", target="hallway")
        assert st.reason == "no_path" and st.result["door"] == "hall_door"
        assert robot.snapshot().world == "flat"


@pytest.mark.parametrize("text, says", [
    ("name = 'x'", "no rooms"),
    ("[[room]]\nname = 'a'\nrect = [0, 0, 1]", "not 4 numbers"),
    ("[[room]]\nname = 'a'\nrect = [0, 0, 0, 1]", "is empty"),
    ("[[room]]\nname = 'A Room'\nrect = [0, 0, 1, 1]", "lower_snake_case"),
    ("[[room]]\nname = 'a'\nrect = [0, 0, 4, 4]\n[[room]]\nname = 'a'\nrect = [4, 0, 8, 4]",
     "used twice"),
    ("[[room]]\nname = 'a'\nrect = [0, 0, 4, 4]\n[robot]\nstart = [9, 9, 0]",
     "outside every room"),
    ("[[room]]\nname = 'a'\nrect = [0, 0, 4, 4]\n[robot]\nstart = 'b'", "not a name"),
    ("[[room]]\nname = 'a'\nrect = [0, 0, 4, 4]\n[[door]]\nname = 'd'\nat = [2, 2]",
     "not on any room's edge"),
    ("[[room]]\nname = 'a'\nrect = [0, 0, 4, 4]\n[robot]\nstart = [1, 1, 0]\n"
     "[[object]]\nname = 'o'\nshape = 'cone'\nsize = [1, 1, 1]\nat = [1, 1]", "shape 'cone'"),
    ("[[room]]\nname = 'a'\nrect = [0, 0, 4, 4]\n[robot]\nstart = [1, 1, 0]\n"
     "[[object]]\nname = 'o'\nsize = [1, 1, 1]\nat = [1, 1]\non = 'table'", "not a piece"),
    ("[[room]]\nname = 'a'\nrect = [0, 0, 4, 4]\n[robot]\nstart = [1, 1, 0]\n"
     "[[sound]]\nkind = 'siren'\ntime = 1", "kind 'siren'"),
    ("[[room]\nname = 'a'", "not valid TOML"),
    ("[[room]]\nname = 'a'\nrect = [0, 0, 4, 4]\n[[room]]\nname = 'b'\nrect = [4, 0, 8, 4]\n"
     "[robot]\nstart = [4, 1, 0]", "is inside a wall"),  # on the line between two rooms
    ("[[room]]\nname = 'a'\nrect = [0, 0, 4, 4]\n[robot]\nstart = [1, 1, 0]\n[[furniture]]\n"
     "name = 't'\nkind = 'table'\ncenter = [3, 3]\nsize = [0.6, 0.6, 0.7]\n[[object]]\n"
     "name = 'o'\nsize = [0.1, 0.1, 0.1]\nat = [1, 1]\non = 't'",
     "not over 't' [2.7, 2.7, 3.3, 3.3]"),
])
def test_bad_world_files_say_what_to_fix(tmp_path, text, says):
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(WorldError) as err:
        load_world(path)
    message = str(err.value)
    assert says in message and str(path) in message and "\n" not in message
    assert " — " in message  # says what to do


def test_missing_world_file(tmp_path):
    with pytest.raises(WorldError, match="no such world file"):
        PyBulletRobot(world_path=tmp_path / "nope.toml")


def test_forbidden_floor_is_kept_off(tmp_path):
    world = tmp_path / "hall.toml"
    world.write_text("""
name = "hall"
[robot]
start = [0.5, 1.5, 0.0]
[[room]]
name = "hall"
rect = [0.0, 0.0, 6.0, 3.0]
[[furniture]]
name = "table"
center = [5.5, 1.5]
size = [0.6, 0.6, 0.75]
[[forbidden]]
name = "rug"
rect = [2.5, 0.9, 3.5, 2.0]
""", encoding="utf-8")
    with PyBulletRobot(world_path=world) as robot:
        st = robot.run("plan_path", target="table")
        assert st.state is State.SUCCESS
        path = st.result["path"]
        for (ax, ay), (bx, by) in zip(path, path[1:], strict=False):
            for k in range(21):
                x, y = ax + (bx - ax) * k / 20, ay + (by - ay) * k / 20
                assert not (2.5 - 0.3 < x < 3.5 + 0.3 and 0.9 - 0.3 < y < 2.0 + 0.3), (x, y)
        assert robot.run("follow_path", path=path).state is State.SUCCESS


def test_names_is_one_read_only_table_per_world():
    world = load_world(WORLDS_DIR / "home.toml")
    names = world.names()
    assert names is world.names() and names["coke_can"] == "object"
    with pytest.raises(TypeError):
        names["coke_can"] = "person"  # type: ignore[index]


def test_knowledge_is_one_read_only_table_of_the_house():
    world = load_world(WORLDS_DIR / "home.toml")
    first = world.knowledge()
    assert first == load_world(WORLDS_DIR / "home.toml").knowledge()
    assert first["coke_can"]["kind"] == "object" and first["kitchen"]["kind"] == "room"
    with pytest.raises(TypeError):
        first["coke_can"]["room"] = "garden"  # type: ignore[index]  # nobody changes the house
    with pytest.raises(TypeError):
        del first["kitchen"]  # type: ignore[attr-defined]
    assert world.knowledge() is first
    copy = {name: dict(info) for name, info in first.items()}  # a caller's own, to change
    copy["coke_can"]["room"] = "garden"
    assert world.knowledge()["coke_can"]["room"] == "kitchen"


def test_room_at_is_the_smallest_room_holding_the_point():
    """On a grid over the house and along every room's edges: the smallest room whose rect
    holds the point (`Room.contains`), the first of equal ones, "" outside."""
    w = load_world()
    x0, y0, x1, y1 = w.bounds
    points = [(x0 - 1 + i * (x1 - x0 + 2) / 40, y0 - 1 + j * (y1 - y0 + 2) / 40)
              for i in range(41) for j in range(41)]
    points += [(r.rect[a], r.rect[b]) for r in w.rooms for a in (0, 2) for b in (1, 3)]
    on_an_edge = 0
    for x, y in points:
        inside = [r for r in w.rooms if r.contains(x, y)]
        on_an_edge += len(inside) > 1
        area = [(r.rect[2] - r.rect[0]) * (r.rect[3] - r.rect[1]) for r in inside]
        expected = inside[area.index(min(area))].name if inside else ""
        assert w.room_at(x, y) == expected
    assert on_an_edge and any(w.room_at(x, y) == "" for x, y in points)


def test_a_door_not_told_where_to_swing_swings_into_the_room_not_the_corridor(tmp_path):
    """A kitchen below a 1.6 m corridor: its door, open, stood a metre into the corridor
    (the +y side) and cut the house in two. Told, it swings where it is told."""
    rooms = """
[robot]
start = [1.0, 0.8, 0.0]
[[room]]
name = "corridor"
rect = [0.0, 0.0, 8.0, 1.6]
[[room]]
name = "kitchen"
rect = [0.0, -4.0, 5.0, 0.0]
[[room]]
name = "den"
rect = [0.0, 1.6, 5.0, 5.6]
"""
    doors = """
[[door]]
name = "kitchen_door"
at = [2.5, 0.0]
[[door]]
name = "den_door"
at = [2.5, 1.6]
"""
    world = tmp_path / "wing.toml"
    world.write_text('name = "wing"\n' + rooms + doors, encoding="utf-8")
    swing = {d.name: d.swing_sign for d in load_world(world).doors}
    assert swing == {"kitchen_door": -1, "den_door": 1}  # into the kitchen, into the den
    world.write_text('name = "wing"\n' + rooms + doors.replace(
        'at = [2.5, 0.0]', 'at = [2.5, 0.0]\nswing_into = "corridor"'), encoding="utf-8")
    assert {d.name: d.swing_sign for d in load_world(world).doors}["kitchen_door"] == 1

"""Command understanding end to end in PyBullet, judged by the world after the run.

Each row is one phrasing (typos, inflections, indirect requests, places a house lacks, doors,
ties) served by the real manager in one of three houses: the two shipped ones and
tests/data/cottage.toml, whose rooms (snug, scullery, boot room, conservatory) no shipped word
names. A row asserts the goal from the world state — what the user holds, a door's state, a
room's vacuum coverage, where the guest is, whether the box moved — never the exit code; a
command no case covers (or one the robot must refuse) asserts that nothing was executed.
One scene per house for the module, reset before every row; a fresh seeded case base per row.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import pytest

from btcbr.casebase import CaseBase
from btcbr.cognition import load_profiles
from btcbr.dialogue import Channel
from btcbr.manager import Manager
from btcbr.sim import PyBulletRobot
from btcbr.trace import Trace

WORLDS = Path(__file__).resolve().parent.parent / "btcbr" / "sim" / "worlds"
HOUSES = {"home": WORLDS / "home.toml", "flat": WORLDS / "flat.toml",
          "cottage": Path(__file__).parent / "data" / "cottage.toml",
          "bungalow": Path(__file__).parent / "data" / "bungalow.toml",
          "loft": Path(__file__).parent / "data" / "loft.toml",
          "annex": Path(__file__).parent / "data" / "annex.toml",
          "cabin": Path(__file__).parent / "data" / "cabin.toml",
          "flatshare": Path(__file__).parent / "data" / "flatshare.toml",
          "townhouse": Path(__file__).parent / "data" / "townhouse.toml",
          "villa": Path(__file__).parent / "data" / "villa.toml",
          "apartment": Path(__file__).parent / "data" / "apartment.toml",
          "studio": Path(__file__).parent / "data" / "studio.toml"}
COVERED = 0.5  # coverage from which a room counts as vacuumed (the bed fills half the bedroom)


@pytest.fixture(scope="module")
def houses():
    built: dict[str, PyBulletRobot] = {}

    def get(name: str) -> PyBulletRobot:
        if name not in built:
            built[name] = PyBulletRobot(HOUSES[name], seed=1)
        return built[name]

    yield get
    for robot in built.values():
        robot.close()


@pytest.fixture(scope="module")
def profiles():
    return load_profiles()


@pytest.fixture
def serve(houses, profiles, seeded, tmp_path):
    """serve(house, command, *answers, user=...) -> (robot, trace records, outcome)."""
    shutil.copy(seeded, tmp_path / "cases.db")
    casebase = CaseBase.open(tmp_path / "cases.db")

    def run(house, command, *answers, user="young-adult"):
        robot = houses(house)
        robot.reset(seed=1)
        trace = Trace()
        outcome = Manager(casebase, robot, profiles).run(
            command, user=user, dialogue=Channel(answers), trace=trace)
        return robot, trace.records, outcome

    yield run
    casebase.close()


# -- goals, read from the world -------------------------------------------------------------
def thing(robot, name):
    """The world's object or piece of furniture called `name`."""
    return next(t for t in (*robot.world.objects, *robot.world.furniture) if t.name == name)


def handed(kind: str, container: str = ""):
    def check(robot, records):
        held = {thing(robot, o).type: o for o, who in robot.given.items() if who == "user"}
        assert kind in held, f"the user holds {sorted(held) or 'nothing'}, not {kind}"
        if container:
            assert thing(robot, held[kind]).container == container
    return check


def handed_to(kind: str, person: str, name: str = ""):
    def check(robot, records):
        held = {o: thing(robot, o).type for o, who in robot.given.items() if who == person}
        assert kind in held.values(), f"{person} holds {sorted(held) or 'nothing'}, not {kind}"
        assert not name or name in held, f"{person} holds {sorted(held)}, not {name}"
    return check


def put_on(obj: str, furniture: str):
    def check(robot, records):
        state = robot.world_state()
        assert state.on.get(obj) == furniture, f"{obj} is on {state.on.get(obj) or 'nothing'}"
        assert obj not in state.in_hand and state.held != obj
    return check


def thrown(obj: str, into: str):
    def check(robot, records):
        (x, y, z), _ = robot.body_pose(robot.scene.objects[obj])
        f = thing(robot, into)
        x0, y0, x1, y1 = f.rect
        assert x0 <= x <= x1 and y0 <= y <= y1 and z < f.top, f"{obj} is at {x, y, z}"
    return check


def door(name: str, is_open: bool):
    def check(robot, records):
        assert (robot.door_open[name] >= 0.5) is is_open, f"{name}: {robot.door_open[name]}"
    return check


def vacuumed(room: str):
    def check(robot, records):
        assert robot.coverage.get(room, 0.0) >= COVERED, robot.coverage
    return check


def guided(person: str, room: str):
    def check(robot, records):
        assert robot.world.room_at(*robot.people_at[person]) == room
    return check


def arrived(room: str = "", near: str = ""):
    def check(robot, records):
        state = robot.world_state()
        if room:
            assert state.base_room == room, f"the robot is in the {state.base_room}"
        if near:
            gap = math.dist(state.base, state.positions[near][:2])
            assert gap <= 1.5, f"the robot is {gap:.2f} m from {near}"
    return check


def both(*checks):
    def check(robot, records):
        for each in checks:
            each(robot, records)
    check.__qualname__ = checks[0].__qualname__
    return check


def moved(obj: str):
    def check(robot, records):
        (x, y, _), _ = robot.body_pose(robot.scene.objects[obj])
        (x0, y0, _), _ = robot._initial[obj]
        assert math.dist((x, y), (x0, y0)) > 0.1, f"{obj} did not move"
    return check


def heard(sound: str):
    def check(robot, records):
        first = min(s.time for s in robot.world.sounds if s.kind == sound)
        assert robot.time >= first
        assert any(r["name"] == "DetectSound" and r["status"] == "SUCCESS"
                   for r in records if r["kind"] == "action")
    return check


def nothing_done(robot, records):
    """No atomic action ran: the robot is where it started and the house as it was."""
    assert not [r for r in records if r["kind"] == "action"]
    assert robot.given == {} and robot.held is None
    assert robot.door_open == {d.name: 1.0 if d.open else 0.0 for d in robot.world.doors}


ROWS = [
    # bungalow: the issue's pantry and laundry room, and a study
    ("bungalow", "open the pantry door", (), "young-adult", door("pantry_door", True)),
    ("bungalow", "vacuum the laundry room", (), "young-adult", vacuumed("laundry_room")),
    ("bungalow", "show the guest to the study", (), "young-adult", guided("guest", "study")),
    # home: typos and inflections
    ("home", "could you bnirg me a can of coke", (), "young-adult", handed("coke", "can")),
    ("home", "vaccuum the bedroom", (), "young-adult", vacuumed("bedroom")),
    ("home", "opne the bedroom door", (), "young-adult", door("bedroom_door", True)),
    ("home", "clsoe the kitchen door", (), "young-adult", door("kitchen_door", False)),
    ("home", "guidde the guest to the living room", (), "young-adult",
     guided("guest", "living_room")),
    ("home", "pushing the box", (), "young-adult", moved("box")),
    ("home", "tossed the empty can in the bin", (), "young-adult",
     thrown("empty_can", "wastebasket")),
    # home: the verb dominates, doors, other words
    ("home", "throw the coke can in the trash", (), "young-adult",
     thrown("coke_can", "wastebasket")),
    ("home", "shut the living room door", (), "young-adult", door("living_room_door", False)),
    ("home", "close the door", ("the kitchen door",), "young-adult", door("kitchen_door", False)),
    ("home", "lead the guest into the kitchen", (), "young-adult", guided("guest", "kitchen")),
    ("home", "drag the box", (), "young-adult", moved("box")),
    ("home", "wait until i call you", (), "young-adult", heard("call")),
    ("home", "fetch the book for me", (), "young-adult", handed("book")),
    # home: indirect requests (a guess: confirmed), the profile fills the drink
    ("home", "I'm thirsty", ("yes", "yes"), "young-adult", handed("coke", "can")),
    ("home", "i could really do with something to drink", ("yes", "yes"), "elder",
     handed("tea")),
    ("home", "there are crumbs all over the kitchen floor", ("yes",), "young-adult",
     vacuumed("kitchen")),
    ("home", "I'd like the book, please", ("yes",), "young-adult", handed("book")),
    ("home", "bring me a drink", ("yes",), "young-adult", handed("coke")),
    # home: places it lacks, things nobody knows, tasks no case covers
    ("home", "close the pantry door", ("yes",), "young-adult", door("kitchen_door", False)),
    ("home", "vacuum the laundry room", ("none of them",), "young-adult", nothing_done),
    ("home", "vacuum the pantry", ("no",), "young-adult", nothing_done),
    ("home", "bring me the stapler", (), "young-adult", nothing_done),
    ("home", "open the window", (), "young-adult", nothing_done),
    ("home", "iron my shirts", (), "young-adult", nothing_done),
    ("home", "I'm thirsty", ("no",), "young-adult", nothing_done),
    # flat: another layout, fewer things
    ("flat", "open the hall door", (), "young-adult", door("hall_door", True)),
    ("flat", "throw the coke can away", (), "young-adult", thrown("coke_can", "wastebasket")),
    ("flat", "fetch a coke for me", ("yes",), "young-adult", handed("coke")),
    ("flat", "I am so thirsty", ("yes", "yes"), "young-adult", handed("coke")),
    ("flat", "vacuum the bedroom", ("the living room",), "young-adult",
     vacuumed("living_room")),
    ("flat", "open the kitchen door", (), "young-adult", nothing_done),
    ("flat", "push the box", (), "young-adult", nothing_done),
    ("flat", "wait till somebody knocks", (), "young-adult", heard("knock")),
    # cottage: rooms the shipped vocabulary has never seen
    ("cottage", "vacuum the snug", (), "young-adult", vacuumed("snug")),
    ("cottage", "vacuum the kitchen", ("the scullery",), "young-adult", vacuumed("scullery")),
    ("cottage", "open the conservatory door", (), "young-adult",
     door("conservatory_door", True)),
    ("cottage", "close the snug door", (), "young-adult", door("snug_door", False)),
    ("cottage", "escort the guest to the conservatory", (), "young-adult",
     guided("guest", "conservatory")),
    ("cottage", "toss the empty can in the bin", (), "young-adult", thrown("empty_can", "bin")),
    ("cottage", "bring me the book", (), "young-adult", handed("book")),
    ("cottage", "put the book on the worktop", (), "young-adult", put_on("book", "worktop")),
    ("cottage", "take the cup to the guest", (), "young-adult", handed_to("cup", "guest")),
    ("cottage", "pull the box", (), "young-adult", moved("box")),
    ("cottage", "I'm parched", ("yes", "yes"), "young-adult", handed("coke")),
    ("cottage", "the boot room floor is muddy", ("no",), "young-adult", nothing_done),
    ("cottage", "vacuum the laundry room", ("none of them",), "young-adult", nothing_done),
    # loft: water in a bottle its only drink, things far in on their furniture, no guest
    ("loft", "bring me the water", (), "young-adult", handed("water", "bottle")),
    ("loft", "bring me something to drink", (), "young-adult", handed("water", "bottle")),
    ("loft", "fetch the remote", (), "young-adult", handed("remote")),
    ("loft", "take me to the washroom", (), "young-adult", guided("user", "washroom")),
    ("loft", "clean up the can", (), "young-adult", thrown("old_can", "wastebasket")),
    ("home", "clean up the book", (), "young-adult", nothing_done),  # asked; nobody answered
    ("loft", "push the couch", (), "young-adult", nothing_done),  # furniture does not slide
    ("loft", "I'm hungry", ("yes",), "young-adult", handed("apple")),  # the house's food
    # annex: a nurse nobody's word list names, a pantry door shut, drinks in cartons
    ("annex", "take the nurse to the den", (), "young-adult", guided("nurse", "den")),
    ("annex", "bring me a drink", ("the juice",), "young-adult", handed("juice", "carton")),
    ("annex", "bring me the carton", ("juice",), "young-adult", handed("juice", "carton")),
    ("home", "don't vacuum the bedroom", (), "young-adult", nothing_done),
    ("home", "throw away the box", (), "young-adult", nothing_done),  # 2 kg: too heavy, said
    ("home", "is the guest in the kitchen?", (), "young-adult", nothing_done),  # answered
    ("home", "throw this away", ("yes",), "young-adult",  # the rubbish it knows of, asked
     thrown("empty_can", "wastebasket")),
    ("home", "take this to the guest", ("the cup",), "young-adult",  # which thing, asked
     handed_to("cup", "guest")),
    ("cabin", "is the bathroom door open?", ("no",), "young-adult", nothing_done),
    ("cabin", "is the porch door closed?", ("yes",), "young-adult",  # offered, accepted
     door("porch_door", False)),
    # cabin: a bin no word list names beside a counter, a room called lounge, tea in a mug
    ("cabin", "throw away the wrapper", (), "young-adult", thrown("wrapper", "recycling_bin")),
    ("cabin", "bring me the mug", (), "young-adult", handed("tea", "mug")),
    ("cabin", "vacuum the lounge", (), "young-adult", vacuumed("lounge")),
    ("cabin", "put the wrapper in the recycling bin", (), "young-adult",
     thrown("wrapper", "recycling_bin")),
    ("cabin", "take the wrapper to the trash", (), "young-adult",  # the house's bin, unasked
     thrown("wrapper", "recycling_bin")),
    ("cabin", "come here", (), "young-adult", arrived(near="user")),
    ("cabin", "bring me the newspaper from the bedroom", (), "young-adult",
     handed_to("newspaper", "user", name="old_newspaper")),  # (of two, the one named there)
    ("cabin", "go to the porch", (), "young-adult", arrived(room="porch")),
    ("cabin", "bring me the old newspaper", (), "young-adult",  # compared by its type (near a
     handed_to("newspaper", "user", name="old_newspaper")),  # book), not by its name: no tie
    ("home", "go to the kitchen", (), "young-adult", arrived(room="kitchen")),
    ("loft", "go back to the nook", (), "young-adult", arrived(room="nook")),
    # flatshare: a tall bottle on a 0.9 m worktop, the user (called alex) behind a coffee table
    ("flatshare", "bring me a lemonade", (), "young-adult", handed_to("lemonade", "alex")),
    ("flatshare", "bring me the remote", (), "young-adult", handed_to("remote", "alex")),
    ("flatshare", "come here", (), "young-adult", arrived(near="alex")),  # (the user is alex)
    ("flatshare", "take me to the wc", (), "young-adult", guided("alex", "wc")),
    ("flatshare", "take dad to the hall", ("yes",), "young-adult", guided("dad", "hall")),
    ("flatshare", "take the coffee to dad", ("yes",), "young-adult",  # in his room, the door
     both(handed_to("coffee", "dad"), arrived(room="box_room"))),  # opened: not through a wall
    # townhouse: pills on a nightstand behind a shut door (the case looks at its counter), a
    # laundry basket open at the top beside a trash can
    ("townhouse", "bring grandma her pills", (), "young-adult", handed_to("medicine", "grandma")),
    ("townhouse", "put the toy car in the laundry basket", (), "young-adult",
     thrown("toy_car", "laundry_basket")),
    ("townhouse", "throw the banana peel in the trash can", (), "young-adult",
     thrown("banana_peel", "trash_can")),
    ("townhouse", "put the slipper in the laundry basket", (), "young-adult",  # low on the
     thrown("slipper", "laundry_basket")),  # floor: the base comes nearer, the hand lower
    ("townhouse", "throw away the sock", (), "young-adult", nothing_done),  # too low: said
    ("townhouse", "bring me some water", (), "young-adult",  # mid-table: the base closes
     handed("water", "glass")),  # in on the table's side before the arm reaches
    # villa: every door swings where the house file does not say (not into the corridor)
    ("villa", "bring me the atlas", (), "young-adult", handed("book")),
    ("villa", "take the guest to the lounge", (), "young-adult", guided("guest", "lounge")),
    ("villa", "open the door", (), "young-adult", door("guest_room_door", True)),  # the shut one
    ("villa", "throw away the crisp packet", (), "young-adult",
     thrown("crisp_packet", "waste_bin")),
    ("townhouse", "guide grandma to the bathroom", (), "young-adult",  # a small room: the
     guided("grandma", "bathroom")),  # robot makes way past its door, she walks in
    # apartment: its names are compounds ('the desk' is the office_desk)
    ("apartment", "put the newspaper on the desk", (), "young-adult",
     put_on("newspaper", "office_desk")),
    ("apartment", "put the towel in the hamper", (), "young-adult",
     thrown("towel", "laundry_hamper")),
    ("apartment", "take mia to the bedroom", (), "young-adult", guided("mia", "master_bedroom")),
    ("apartment", "take the teddy to the kids room", (), "young-adult",  # it lies there
     nothing_done),
    ("apartment", "take the ball to mia", (), "young-adult", nothing_done),  # in the toy box:
    # refused at once (the hand does not reach into it; it looked, asked and gave up)
    ("flat", "put the book on the counter", (), "young-adult",  # a book on its end, put
     put_on("book", "counter")),  # by the front edge, tipped off it (and PlaceObject said done)
    # studio: one room for everything, and no dock to go back to after vacuuming
    ("studio", "vacuum the studio", (), "young-adult", vacuumed("studio")),
    ("studio", "throw away the wrapper", (), "young-adult", thrown("wrapper", "bin")),
    ("studio", "take the book to alex", (), "young-adult", handed_to("book", "alex")),
]


@pytest.mark.parametrize("house, command, answers, user, goal", ROWS,
                         ids=[f"{r[0]}: {r[1]}" for r in ROWS])
def test_the_goal_holds_in_the_world(serve, house, command, answers, user, goal):
    robot, records, outcome = serve(house, command, *answers, user=user)
    goal(robot, records)


def test_the_table_covers_every_goal_kind_in_three_houses():
    goals = {r[4].__qualname__.split(".")[0] for r in ROWS}
    assert {"handed", "thrown", "door", "vacuumed", "guided", "moved", "heard",
            "nothing_done", "arrived"} <= goals
    assert {r[0] for r in ROWS} == set(HOUSES) and len(ROWS) >= 40


# -- the issue's examples ------------------------------------------------------------------
def kinds(records, kind):
    return [r for r in records if r["kind"] == kind]


def test_issue_the_coke_can_is_thrown_with_the_throw_case(serve):
    robot, records, _ = serve("home", "throw the coke can in the trash")
    assert kinds(records, "retrieve")[0]["case"] == "throw-can"
    thrown("coke_can", "wastebasket")(robot, records)
    assert "coke_can" not in robot.given


def test_vacuuming_the_flats_kitchen_sweeps_the_floor_its_coverage_reports(serve):
    """The coverage is the share of the floor the base can reach: met here, and the swept
    area is real - more than half of the kitchen's floor not under furniture."""
    robot, records, outcome = serve("flat", "vacuum the kitchen")
    assert outcome.status == "SUCCESS"
    vacuumed("kitchen")(robot, records)
    x0, y0, x1, y1 = next(r.rect for r in robot.world.rooms if r.name == "kitchen")
    under = sum((f.rect[2] - f.rect[0]) * (f.rect[3] - f.rect[1]) for f in robot.world.furniture
                if not f.floor and robot.world.room_at(*f.center) == "kitchen")
    swept = len(robot.covered["kitchen"]) * 0.05 ** 2
    assert swept > COVERED * ((x1 - x0) * (y1 - y0) - under), (swept, robot.coverage)


def test_issue_a_drink_is_the_users_drink_and_the_next_coke_too(serve):
    robot, records, _ = serve("home", "bring me a drink", "yes")
    handed("coke")(robot, records)
    assert "book" not in robot.given
    assert not kinds(records, "retrieve")[0]["case"].startswith("bring-book")
    robot, records, _ = serve("home", "Bring me a coke", "yes")  # what the first run retained
    handed("coke")(robot, records)


def test_issue_a_room_this_house_lacks_is_asked_about_not_substituted(serve):
    robot, records, _ = serve("home", "vacuum the laundry room")  # nobody answers
    asks = kinds(records, "ask")
    assert asks and asks[0]["question"].startswith("There is no laundry room here")
    nothing_done(robot, records)
    robot, records, _ = serve("home", "open the pantry door")
    assert kinds(records, "ask")[0]["question"] == ("There is no pantry here: did you mean "
                                                     "the kitchen?")
    nothing_done(robot, records)


@pytest.mark.parametrize("command, answers, goal", [
    ("I could do with something to drink", ("yes", "yes"), handed("coke")),
    ("there are crumbs all over the kitchen floor", ("yes",), vacuumed("kitchen")),
    ("bnirg me a coke", ("yes",), handed("coke")),
])
def test_issue_needs_and_swapped_letters_are_understood(serve, command, answers, goal):
    robot, records, _ = serve("home", command, *answers)
    goal(robot, records)
    if answers[0] == "yes" and command[0] in "It":  # a need read as a task: a recorded guess
        assert kinds(records, "ask")[0]["question"].startswith("Shall I ")
        assert any(r["rule"] == "NeedToTask" and r["reason"] for r in kinds(records, "adapt"))


def test_a_drink_for_someone_the_robot_cannot_stand_near_is_handed_over_when_they_step_closer(
        serve):
    """Grandpa stands between the bed and the nightstand: the base cannot come near enough, so
    the robot asks him to step closer, then hands the water over (politely: the profile the
    robot knows is the user's, not his)."""
    robot, records, _ = serve("loft", "bring grandpa a drink")
    held = {o: who for o, who in robot.given.items()}
    assert held == {"water_bottle": "grandpa"}
    handover = next(r for r in kinds(records, "action") if r["name"] == "HandOver")
    assert handover["status"] == "SUCCESS" and handover["value"] == "politely"
    assert "Could you come a little closer" in robot.said[-2]
    assert math.dist(robot.people_at["grandpa"], (8.5, 2.6)) > 0.1  # he stepped over


def test_being_taken_somewhere_greets_the_user_not_the_guest(serve):
    robot, records, _ = serve("home", "take me to the kitchen")
    guided("user", "kitchen")(robot, records)
    assert not any("guest" in s.lower() for s in robot.said), robot.said


@pytest.mark.parametrize("house, command", [("loft", "go to the charger"),
                                            ("annex", "go back to your base"),
                                            ("home", "go charge")])
def test_sent_back_to_its_dock_by_the_name_the_house_gives_it(houses, profiles, seeded,
                                                              tmp_path, house, command):
    """From the middle of the house (not its start on the dock) back onto it: the dock task, by
    whatever the house calls the dock."""
    shutil.copy(seeded, tmp_path / "cases.db")
    robot = houses(house)
    robot.reset(seed=1)
    dock = next(f for f in robot.world.furniture if f.kind == "dock")
    away = next(r for r in robot.world.rooms if robot.world.room_at(*dock.center) != r.name)
    x0, y0, x1, y1 = away.rect
    grid = robot.planner.grid()
    robot.set_base(*grid.center(*grid.nearest_free((x0 + x1) / 2, (y0 + y1) / 2, 2.0)), 0.0)
    assert not robot.docked()
    with CaseBase.open(tmp_path / "cases.db") as casebase:
        outcome = Manager(casebase, robot, profiles).run(command, user="young-adult",
                                                         dialogue=Channel([]), trace=Trace())
    assert robot.docked(), outcome.reason


def test_someone_in_the_only_doorway_is_asked_to_let_the_robot_pass(houses, profiles, seeded,
                                                                     tmp_path):
    """Grandma stands in the kitchenette's doorway: the way to the soda is hers. The robot
    asks her to let it by, she steps aside, and the soda is brought (it gave up, asking where
    the soda was, when it only planned again)."""
    shutil.copy(seeded, tmp_path / "cases.db")
    robot = houses("townhouse")
    robot.reset(seed=1)
    robot.house.move_person("grandma", 1.5, 2.15, robot.body.xy)  # in front of the door
    with CaseBase.open(tmp_path / "cases.db") as casebase:
        trace = Trace()
        Manager(casebase, robot, profiles).run("bring me the soda", user="young-adult",
                                               dialogue=Channel(()), trace=trace)
    handed("soda")(robot, trace.records)
    assert "Excuse me, grandma, may I pass?" in robot.said
    assert math.dist(robot.people_at["grandma"], (1.5, 2.15)) > 0.3

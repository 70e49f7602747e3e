"""Understanding a command, without a simulator: the house's vocabulary, typos and inflections,
the verb dominating retrieval, and the request rules that settle what a command leaves open."""

from __future__ import annotations

from dataclasses import replace

import pytest

from btcbr.casebase import CaseBase, parse
from btcbr.casebase.vocabulary import load_vocabulary
from btcbr.cognition import CognitiveEngine, Facts, load_profiles, ops
from btcbr.cognition.interaction_model import CAN_DO
from btcbr.sim.world import load_world

WORLDS = ("home", "flat")


def knowledge_of(world) -> dict[str, dict]:
    """The knowledge base a robot in `world` reports (the same keys PyBulletRobot gives)."""
    kb: dict[str, dict] = {}
    for r in world.rooms:
        kb[r.name] = {"kind": "room", "type": "room", "room": r.name}
    for d in world.doors:
        kb[d.name] = {"kind": "door", "type": "door", "rooms": d.rooms, "room": d.rooms[0]}
    for f in world.furniture:
        kb[f.name] = {"kind": "furniture", "type": f.kind, "room": f.room,
                      "container": "bin" if f.open_top else ""}
    for o in world.objects:
        kb[o.name] = {"kind": "object", "type": o.type, "room": o.room, "shape": o.shape,
                      "state": o.state, "container": o.container, "trash": o.trash,
                      "pushable": o.pushable, "on": o.on, "home": o.on}
    for pe in world.people:
        kb[pe.name] = {"kind": "person", "type": "person", "room": pe.room}
    return kb


@pytest.fixture(scope="module")
def kb():
    from pathlib import Path

    here = Path(__file__).parent
    return {"home": knowledge_of(load_world(None)),
            "flat": knowledge_of(load_world(here.parent / "btcbr/sim/worlds/flat.toml")),
            "cottage": knowledge_of(load_world(here / "data" / "cottage.toml")),
            "loft": knowledge_of(load_world(here / "data" / "loft.toml")),
            "annex": knowledge_of(load_world(here / "data" / "annex.toml")),
            "cabin": knowledge_of(load_world(here / "data" / "cabin.toml")),
            "townhouse": knowledge_of(load_world(here / "data" / "townhouse.toml")),
            "villa": knowledge_of(load_world(here / "data" / "villa.toml")),
            "apartment": knowledge_of(load_world(here / "data" / "apartment.toml")),
            "studio": knowledge_of(load_world(here / "data" / "studio.toml")),
            "flatshare": knowledge_of(load_world(here / "data" / "flatshare.toml"))}


def in_house(kb, house):
    return load_vocabulary().for_house(kb[house])


# -- typos and inflections -------------------------------------------------------------------
@pytest.mark.parametrize("text, category", [
    ("bnirg me a coke", "bring"), ("brnig me a coke", "bring"), ("rbing the book", "bring"),
    ("vaccuum the bedroom", "vacuum"), ("vacum the kitchen", "vacuum"),
    ("thow the can away", "throw"), ("throow the can", "throw"), ("clsoe the door", "close"),
    ("opne the door", "open"), ("guidde the guest to the kitchen", "guide"),
    ("pussh the box", "push"), ("pulll the box", "pull"), ("wiat for a call", "wait"),
    ("bringing me a coke", "bring"), ("tossed the can", "throw"), ("vacuumed the hall", "vacuum"),
    ("closed the door", "close"), ("opening the door", "open"), ("pulled the box", "pull"),
    ("pushes the box", "push"), ("guided the guest to the kitchen", "guide"),
    ("waiting for a call", "wait"), ("carried the book", "bring"), ("threw the can", "throw"),
])
def test_typos_and_inflections_of_verbs_are_understood(text, category):
    assert parse(text).category == category


@pytest.mark.parametrize("text, obj", [
    ("bring me a ckoe", "coke"), ("bring me the boook", "book"), ("bring me the bookk", "book"),
    ("push the boxes", "box"), ("bring me a coffe", "coffee"),
])
def test_typos_of_objects_are_understood(text, obj):
    assert parse(text).object == obj


@pytest.mark.parametrize("text", ["I am being silly", "take a pill", "my toes hurt",
                                  "I think so", "guess what", "ring the bell"])
def test_ordinary_words_are_not_turned_into_verbs(text):
    assert parse(text).category == ""


# -- the house's vocabulary -------------------------------------------------------------------
def test_rooms_nobody_shipped_are_words_of_the_house(kb):
    vocab = in_house(kb, "cottage")
    q = parse("vacuum the snug", vocab)
    assert (q.category, q.location, q.unknown, q.absent) == ("vacuum", "snug", (), ())
    q = parse("take the guest to the boot room", vocab)
    assert (q.category, q.object, q.location) == ("guide", "guest", "boot_room")
    q = parse("open the conservatory door", vocab)
    assert (q.object, q.absent) == ("conservatory_door", ())
    q = parse("put the mug on the worktop", vocab)  # where the mug goes
    assert (q.category, q.destination) == ("bring", "worktop") and "worktop" not in q.unknown
    assert parse("vacuum the snug").unknown == ("snug",)  # the shipped words alone do not know it


def test_a_place_the_house_lacks_is_absent_not_dropped(kb):
    q = parse("vacuum the kitchen", in_house(kb, "cottage"))
    assert q.location == "kitchen" and q.absent == ("kitchen",)
    q = parse("open the pantry door", in_house(kb, "home"))
    assert q.absent == ("pantry",) and q.object == "door"
    q = parse("open the music room door", in_house(kb, "home"))
    assert q.absent == ("music_room",) and q.unknown == ()
    assert parse("vacuum the bedroom", in_house(kb, "flat")).absent == ("bedroom",)
    assert parse("vacuum the bedroom", in_house(kb, "home")).absent == ()
    assert parse("vacuum the kitchen").absent == ()  # no house known: nothing to check


def test_a_house_name_beats_a_shipped_alias():
    vocab = load_vocabulary().for_house({"hall": {"kind": "room"}, "bin": {"kind": "furniture"}})
    assert parse("vacuum the hall", vocab).location == "hall"  # not the hallway
    assert parse("vacuum the hall").location == "hallway"


def test_a_house_name_beats_a_shipped_phrase_and_its_container_a_shipped_alias(kb):
    cabin = in_house(kb, "cabin")  # a room called lounge, tea in a mug
    assert parse("vacuum the lounge", cabin).location == "lounge"  # not the living room
    assert parse("vacuum the lounge").location == "living_room"
    assert parse("bring me the mug", cabin).object == "mug"  # not a cup: the house has mugs
    assert parse("bring me the mug").object == "cup"
    assert parse("bring me a mug of tea", cabin).container == "mug"


@pytest.mark.parametrize("text", ["take the cup to the guest", "bring the guest a cup",
                                  "take the cup to guest"])
def test_a_thing_taken_to_someone_is_brought_when_its_word_names_a_container(kb, text):
    q = parse(text, in_house(kb, "cottage"))  # (its cup is a mug: 'cup' only a container word)
    assert (q.category, q.object, q.user) == ("bring", "cup", "guest")


def test_only_what_serves_alike_stands_in_for_what_a_house_lacks():
    vocab = load_vocabulary()
    assert vocab.serves_alike("wastebasket", "bin")
    assert not vocab.serves_alike("wastebasket", "counter")  # near each other, no stand-in
    assert vocab.is_related("wastebasket", "counter")  # (still close for retrieval)


@pytest.mark.parametrize("text, feature, name", [
    ("put the newspaper on the desk", "destination", "office_desk"),
    ("bring me the book from the bedroom", "location", "master_bedroom"),
    ("vacuum the bedroom", "location", "master_bedroom"),
    ("put the apple on the island", "destination", "kitchen_island"),
    ("put the towel in the hamper", "destination", "laundry_hamper"),
    ("put the remote on the stand", "destination", "tv_stand"),
    ("take mia to the bedroom", "location", "master_bedroom"),
    ("put the book on the table", "destination", "table"),  # two tables: a kind, chosen later
    ("vacuum the room", "location", ""),  # great_room, kids_room: 'the room' is no name
])
def test_the_last_word_of_one_compound_house_name_is_that_name(kb, text, feature, name):
    """'the desk' is the office_desk of a house with no other desk; 'the bedroom' its
    master_bedroom. A shipped word the house does not have gave 'Sorry, there is no desk
    here.' or a question listing every room."""
    query = parse(text, in_house(kb, "apartment"))
    assert getattr(query, feature) == name, query
    assert parse("put the book on the desk", in_house(kb, "home")).destination == "desk"


def test_whose_thing_it_is_names_no_receiver(kb):
    """'put mia's teddy in the toy box': mia owns the teddy; the toy box is where it goes (it
    was read as where the teddy lay, and the teddy brought to the user)."""
    query = parse("put mia's teddy in the toy box", in_house(kb, "apartment"))
    assert (query.object, query.destination, query.location) == ("teddy", "toy_box", "")
    query = parse("bring the guest's book to the kitchen", in_house(kb, "home"))
    assert (query.object, query.destination) == ("book", "kitchen")
    assert parse("it's late, bring me the book", in_house(kb, "home")).object == "book"


@pytest.mark.parametrize("house, drinks", [
    ("apartment", "the juice or the tea"),  # the juice is cold, in its bottle
    ("townhouse", "the soda or the water"),
])
def test_a_cold_drink_is_a_drink(engine, kb, house, drinks):
    """'bring me a drink' offered only what is liquid or hot: the house's juice and soda were
    not drinks ('tea is the only drink here')."""
    _, asks, _, _ = interpret(engine, kb, house, "bring me a drink")
    assert asks and asks[0].text == f"Which drink would you like: {drinks}?"


@pytest.mark.parametrize("text, drink", [
    ("get me something cold to drink", "juice"), ("bring me a hot drink", "tea")])
def test_a_hot_or_cold_drink_is_one_of_that_kind(engine, kb, text, drink):
    got, asks, _, _ = interpret(engine, kb, "apartment", text)
    assert got == {"object": drink} and not asks


def test_a_child_is_offered_no_hot_drink(engine, kb):
    """'Which drink would you like: the juice or the tea?' to a child, who may not have tea."""
    got, asks, _, _ = interpret(engine, kb, "apartment", "bring me a drink", "child")
    assert got == {"object": "juice"} and not asks


def test_what_the_robot_will_do_names_whom_it_is_for(engine, kb):
    """'take the teddy and the ball to mia' said 'I will bring you a teddy now'."""
    _, _, _, records = interpret(engine, kb, "apartment", "take the teddy and the ball to mia")
    said = [r.change.text for r in records if isinstance(r.change, ops.Say)]
    assert said == ["I can do one task at a time: I will bring mia a teddy now. Ask me again "
                    "for the ball."]


def test_something_is_no_unknown_thing(engine, kb):
    """'bring me something' said 'Sorry, I do not know any something in this house.'"""
    for text in ("bring me something", "bring me anything"):
        _, _, stops, records = interpret(engine, kb, "apartment", text)
        assert not stops and not records


def test_a_thing_at_hand_is_asked_for_not_taken_to_be_the_favourite_drink(engine, kb):
    """'take this to the guest' took the user's coke to the guest: 'this' is a thing the robot
    cannot see, so the tie between the cases' things is asked; 'bring me something' still gets
    the favourite."""
    tie = (("object", ("book", "coke", "cup", "tea")),)
    for text in ("take this to mia", "bring it to mia", "give that to mia"):
        settled, _, stops, _ = interpret(engine, kb, "apartment", text, ties=tie)
        assert "object" not in settled and not stops, text
    settled, _, _, _ = interpret(engine, kb, "apartment", "bring me something", ties=tie)
    assert settled == {"object": "coke"}


def test_a_thing_at_hand_to_throw_away_is_one_of_the_rubbish_the_robot_knows(engine, kb):
    """'throw this away' threw the case's can away unasked: the robot cannot see what the user
    has in mind, so it names the rubbish it knows of and asks; knowing of none, it says so."""
    for house in ("home", "apartment", "townhouse", "studio"):
        rubbish = sorted(n for n, i in kb[house].items() if i.get("trash"))
        for text in ("throw this away", "toss it"):
            _, asks, stops, _ = interpret(engine, kb, house, text)
            assert len(asks) == 1 and not stops, (house, text)
            assert set(asks[0].values) - {""} <= set(rubbish) and asks[0].values[0], house
        settled, asks, _, _ = interpret(engine, kb, house, "throw this away",
                                        at_hand=rubbish[0])
        assert settled == {"object": rubbish[0]} and not asks
    clean = {**kb, "clean": {n: {k: v for k, v in i.items() if k != "trash"}
                             for n, i in kb["apartment"].items()}}
    _, asks, stops, records = interpret(engine, clean, "clean", "throw this away")
    assert not asks and stops
    assert "tell me what to throw away" in [r.change for r in records
                                            if isinstance(r.change, ops.Say)][0].text


def test_here_is_the_room_the_user_is_in(engine, kb):
    """'vacuum here' asked which of the cases' rooms; 'vacuum this room' did not know 'room'."""
    for house in ("home", "cottage", "townhouse"):
        room = kb[house]["user"]["room"]
        for text in ("vacuum here", "vacuum this room", "clean this room"):
            settled, asks, stops, _ = interpret(engine, kb, house, text)
            assert settled == {"location": room} and not asks and not stops, (house, text)


@pytest.mark.parametrize("text, said", [
    ("is the guest in the kitchen?", "No, the guest is in the hallway."),
    ("is the guest in the hallway?", "Yes, the guest is in the hallway."),
    ("is the book on the shelf?", "Yes, the book is on the shelf in the living room."),
    ("is the book in the kitchen?", "No. The book is on the shelf in the living room."),
    ("what is on the shelf?", "On the shelf: the book."),
    ("what is in the living room?", "In the living room: the book, the box and the empty can."),
    ("what's in the kitchen?", "In the kitchen: the coke can, the cup and the tea."),
    ("is the stapler in the kitchen?", "Sorry, I do not know any stapler in this house."),
    ("where is the stapler?", "Sorry, I do not know any stapler in this house."),
])
def test_a_question_about_where_things_are_is_answered(engine, kb, text, said):
    """They asked to be taught ('I do not know how to "is the guest in the kitchen?"')."""
    _, asks, _, records = interpret(engine, kb, "home", text)
    assert [r.change.text for r in records if isinstance(r.change, ops.Say)] == [said]
    assert not asks and any(isinstance(r.change, ops.NothingToDo) for r in records)


def test_a_door_task_naming_nothing_is_about_a_door(engine, kb):
    """'open it', 'close that' took the case's bedroom door ('already closed' with others
    open): as 'open the door', the doors as they stand decide, or the user says which."""
    for house in ("home", "villa", "cabin"):
        for vague, plain in (("open it", "open the door"), ("close that", "close the door"),
                             ("close", "close the door")):
            got = interpret(engine, kb, house, vague)
            want = interpret(engine, kb, house, plain)
            assert (got[0], got[1], got[2]) == (want[0], want[1], want[2]), (house, vague)
            assert got[0] or got[1] or got[2], (house, vague)  # (settled, asked or refused)


def test_a_thing_at_hand_is_the_one_the_user_holds(engine, kb):
    """'bring me the remote', then 'put it on the tv stand': it is the remote (it asked which
    of the cases' things, or took the user's drink)."""
    holding = {**kb, "held": {**kb["home"], "book": {**kb["home"]["book"], "held_by": "user"}}}
    for text in ("put it on the kitchen table", "take this to the guest", "throw this away"):
        settled, asks, _, _ = interpret(engine, holding, "held", text)
        assert settled.get("object") == "book" and not asks, text
    both = {**holding, "held": {**holding["held"],
                                "cup": {**kb["home"]["cup"], "held_by": "user"}}}
    settled, _, _, _ = interpret(engine, both, "held", "put it on the kitchen table")
    assert "object" not in settled  # two in hand: which is asked


def test_a_compound_house_name_states_no_need(engine, kb):
    """'take this to the tv stand' brought the remote ('tv': the user wants to watch it)."""
    for text in ("take this to the tv stand", "put it on the tv stand"):
        settled, _, _, _ = interpret(engine, kb, "apartment", text)
        assert "object" not in settled, text
    settled, _, _, _ = interpret(engine, kb, "apartment", "I want to watch tv")
    assert settled.get("object") == "remote"


def test_a_thing_put_away_goes_back_where_the_house_keeps_it(engine, kb):
    """'put the remote away' offered to bring it to the user, 'tidy up the remote' to throw it
    away: it goes back on the furniture the house file keeps it on. Rubbish is thrown away."""
    for text, home in (("put the remote away", "coffee_table"), ("put the teddy back", "bunk_bed"),
                       ("tidy up the remote", "coffee_table"), ("put away the newspaper",
                                                                 "armchair")):
        settled, asks, _, _ = interpret(engine, kb, "apartment", text)
        assert settled == {"category": "bring", "destination": home} and not asks, text
    for text in ("tidy up the empty bottle", "throw the remote away",
                 "put the remote back on the tv stand"):
        settled, _, _, _ = interpret(engine, kb, "apartment", text)
        assert settled.get("destination") in (None, "tv_stand"), text
    holding = {**kb, "held": {**kb["apartment"],
                              "remote": {**kb["apartment"]["remote"], "held_by": "user"}}}
    settled, _, _, _ = interpret(engine, holding, "held", "put it away")
    assert settled == {"object": "remote", "category": "bring", "destination": "coffee_table"}


def test_a_typo_of_a_house_word_is_understood(kb):
    q = parse("vacuum the sculery", in_house(kb, "cottage"))
    assert q.location == "scullery"


# -- the verb dominates retrieval ------------------------------------------------------------
@pytest.fixture(scope="module")
def cb(tmp_path_factory):
    base = CaseBase.open(tmp_path_factory.mktemp("understanding") / "cases.db")
    yield base
    base.close()


@pytest.mark.parametrize("text, category", [
    ("throw the coke can in the trash", "throw"), ("throw the book away", "throw"),
    ("toss the cup", "throw"), ("close the kitchen door", "close"), ("push the book", "push"),
])
def test_a_case_of_another_category_is_never_reused(cb, text, category):
    query = parse(text)
    matches, best, _ = cb.choose(query)
    assert best is not None and best.case.category == category, text
    others = [m for m in matches if m.case.category != category]
    assert not any(cb.similar_enough(m, query) for m in others)


def test_the_coke_can_is_thrown_not_brought(cb):
    query = parse("throw the coke can in the trash")
    matches, best, _ = cb.choose(query)
    assert matches[0].case.id == "bring-glass-of-coke"  # nearer by distance ...
    assert best.case.id == "throw-can"  # ... but the verb decides


def test_equally_near_cases_are_a_tie_not_an_alphabetical_pick(cb):
    _, best, tie = cb.choose(parse("bring me something"))
    assert best is not None and tie is not None and tie[0] == "object"
    assert {"book", "coke", "cup", "tea"} <= set(tie[1])
    _, _, tie = cb.choose(parse("vacuum"))
    assert tie == ("location", ("bedroom", "living_room"))
    assert cb.choose(parse("vacuum the bedroom"))[2] is None


# -- the request rules -------------------------------------------------------------------------
@pytest.fixture(scope="module")
def engine():
    return CognitiveEngine()


def interpret(engine, kb, house, text, user="young-adult", ties=(), **decided):
    profile = load_profiles()[user]
    query = parse(text, in_house(kb, house))
    facts = Facts(profile={"id": user, **profile}, knowledge=kb[house], query=query,
                  decided=decided, ties=ties)
    records = engine.interpret(query, facts)
    settled = {r.change.name: r.change.value for r in records
               if isinstance(r.change, ops.SetQuery)}
    asks = [r.change for r in records if isinstance(r.change, ops.Ask)]
    stops = [r.change for r in records if isinstance(r.change, ops.Stop)]
    return settled, asks, stops, records


@pytest.mark.parametrize("text, user, settled", [
    ("I'm thirsty", "young-adult", {"category": "bring", "object": "coke"}),
    ("I could do with something to drink", "elder", {"category": "bring", "object": "tea"}),
    ("there are crumbs all over the kitchen floor", "young-adult",
     {"category": "vacuum", "object": "floor", "location": "kitchen"}),
    ("the bedroom floor is dirty", "young-adult",
     {"category": "vacuum", "object": "floor", "location": "bedroom"}),
    ("the floor is filthy", "young-adult",  # no room named: the room the user is in
     {"category": "vacuum", "object": "floor", "location": "living_room"}),
    ("I'd like a cup of tea", "young-adult", {"category": "bring"}),
])
def test_an_indirect_request_is_a_task_to_confirm(engine, kb, text, user, settled):
    got, asks, stops, records = interpret(engine, kb, "home", text, user)
    assert got == settled and not stops
    assert asks and asks[0].topic == "confirm" and asks[0].text.startswith("Shall I ")
    assert all(r.reason and r.rule for r in records)
    got, asks, stops, _ = interpret(engine, kb, "home", text, user, confirm="")
    assert stops and not asks  # "no": the robot does nothing
    _, asks, stops, _ = interpret(engine, kb, "home", text, user, confirm="yes")
    assert not asks and not stops


@pytest.mark.parametrize("house, text, guess", [
    ("apartment", "take me to the kitchen", "the great room"),  # a kitchen_island, a counter
    ("apartment", "vacuum the living room", "the great room"),  # the sofa, the coffee table
    ("cabin", "vacuum the living room", "the lounge"),
    ("annex", "vacuum the living room", ""),  # one shelf makes no living room: which?
    ("apartment", "vacuum the dining room", ""),
])
def test_a_room_the_house_lacks_may_be_the_one_furnished_as_it(engine, kb, house, text, guess):
    """An open-plan great room is the kitchen and the living room: the robot asks whether it
    is meant (it listed every room), and lists them when the furniture says nothing."""
    got, asks, _, _ = interpret(engine, kb, house, text)
    assert "location" not in got and len(asks) == 1
    if guess:
        assert asks[0].text.endswith(f"did you mean {guess}?"), asks[0].text
    else:
        assert "Which do you mean" in asks[0].text, asks[0].text


def test_a_door_asked_about_that_is_as_asked_is_answered_not_offered(engine, kb):
    """'is the kids room door closed?' where it is: yes (it offered to close it); asked about
    the other state, the offer stands."""
    from btcbr.core.robot import WorldState
    from btcbr.manager import as_it_stands

    doors = {"kids_room_door": "closed", "bathroom_door": "open"}
    house = {**kb, "apartment": dict(as_it_stands(kb["apartment"], WorldState(doors=doors)))}
    for text, said in (("is the kids room door closed?", "Yes, the kids room door is closed."),
                       ("is the bathroom door open", "Yes, the bathroom door is open.")):
        _, asks, _, records = interpret(engine, house, "apartment", text)
        assert [r.change.text for r in records if isinstance(r.change, ops.Say)] == [said]
        assert any(isinstance(r.change, ops.NothingToDo) for r in records)
    _, asks, _, records = interpret(engine, house, "apartment", "is the kids room door open?")
    assert asks and asks[-1].text == "Shall I open the kids room door?"
    assert not any(isinstance(r.change, ops.NothingToDo) for r in records)


@pytest.mark.parametrize("house, text, category", [
    ("apartment", "find mia", "go"), ("apartment", "look for mia", "go"),
    ("home", "search for the guest", "go"),
    ("apartment", "look for the remote", "bring"),  # a thing: offered to be brought
])
def test_someone_looked_for_is_gone_to(engine, kb, house, text, category):
    """'find mia' asked to be taught: a person is found where they are."""
    got, asks, stops, _ = interpret(engine, kb, house, text)
    assert got.get("category") == category and not stops
    assert bool(asks) == (category == "bring")  # (bringing it is a guess to confirm)


@pytest.mark.parametrize("house, text, thing", [
    ("apartment", "I want to watch tv", "remote"), ("apartment", "turn on the telly", "remote"),
    ("cabin", "I'm bored", "newspaper"),  # no book there: its newspaper
])
def test_a_need_is_met_by_what_the_house_has_of_its_kinds(engine, kb, house, text, thing):
    got, asks, stops, _ = interpret(engine, kb, house, text)
    assert got == {"category": "bring", "object": thing} and not stops
    assert asks and asks[0].topic == "confirm"


def test_a_tie_between_rooms_the_house_lacks_asks_among_its_rooms(engine, kb):
    """'vacuum' in the studio asked 'the bedroom or the living room?' (the cases' rooms)."""
    _, asks, _, _ = interpret(engine, kb, "studio", "vacuum",
                              ties=(("location", ("bedroom", "living_room")),))
    assert asks[0].text == "Which room do you mean: the bathroom, the entry or the studio?"
    _, asks, _, _ = interpret(engine, kb, "home", "vacuum",
                              ties=(("location", ("bedroom", "living_room")),))
    assert asks[0].text == "Which room do you mean: the bedroom or the living room?"


@pytest.mark.parametrize("user", ["young-adult", "elder"])  # (the elder prefers a glass)
def test_a_tie_in_containers_for_a_thing_in_none_asks_nothing(engine, kb, user):
    """'bring grandma the keys' with a learnt can case beside the glass one: 'Which one do you
    mean: the can or the glass?', or, from a profile's glass, the keys 'in a glass', handed
    over and failed."""
    got, asks, stops, _ = interpret(engine, kb, "townhouse", "bring grandma the keys", user,
                                    ties=(("container", ("can", "glass")),))
    assert "container" not in got and not asks and not stops
    got, asks, _, _ = interpret(engine, kb, "townhouse", "bring me the soda", "young-adult",
                                ties=(("container", ("can", "glass")),))
    assert got == {"container": "can"} and not asks  # (the house's soda is in a can)


def test_where_a_thing_is_says_who_has_it(engine, kb):
    """A thing handed over is in that person's hand (the house file put it on the table)."""
    from btcbr.cognition.profiles import as_known

    for holder, said in (("alex", "You have the tv remote."), ("dad", "Dad has the tv remote.")):
        handed = {**kb["flatshare"]["tv_remote"], "on": "", "held_by": holder}
        house = {"flatshare": as_known({"id": "alex", "name": "Alex"},
                                       {**kb["flatshare"], "tv_remote": handed})}
        _, _, _, records = interpret(engine, house, "flatshare", "where is the tv remote?")
        assert [r.change.text for r in records if isinstance(r.change, ops.Say)] == [said]


def test_a_tie_in_where_a_thing_is_fetched_is_broken_by_where_it_is(engine, kb):
    """Learnt cases fetching the cup in the kitchen and in the living room tied: 'Which room do
    you mean?' for 'put the cup on the desk' (the cup is where it is: no question)."""
    got, asks, _, _ = interpret(engine, kb, "home", "put the cup on the desk",
                                ties=(("location", ("kitchen", "living_room")),))
    assert got.get("location") == "kitchen" and not asks  # (the house file: on the counter)
    got, asks, _, _ = interpret(engine, kb, "home", "put the cup on the desk",
                                ties=(("location", ("bedroom", "living_room")),))
    assert "location" not in got and not asks


def test_moving_a_thing_that_slides_is_pushing_it(engine, kb):
    """'move the box' offered to bring the 2 kg box (then refused it: too heavy)."""
    got, asks, stops, _ = interpret(engine, kb, "studio", "move the box")
    assert got == {"category": "push"} and not asks and not stops
    got, asks, _, _ = interpret(engine, kb, "studio", "move the book")  # it does not slide
    assert got == {"category": "bring"} and asks


def test_a_place_the_house_lacks_gets_a_question_never_a_substitute(engine, kb):
    got, asks, _, _ = interpret(engine, kb, "home", "vacuum the pantry")
    assert asks[0].text == "There is no pantry here: did you mean the kitchen?"
    assert "location" not in got
    got, asks, _, _ = interpret(engine, kb, "home", "vacuum the pantry", **{"absent:pantry":
                                                                             "kitchen"})
    assert got == {"location": "kitchen"} and not asks
    _, _, stops, _ = interpret(engine, kb, "home", "vacuum the pantry", **{"absent:pantry": ""})
    assert stops and "no pantry" in stops[0].reason
    _, asks, _, _ = interpret(engine, kb, "cottage", "vacuum the kitchen")
    assert asks[0].kind == "choice" and "scullery" in asks[0].values


def test_unknown_things_are_refused_and_doors_resolved(engine, kb):
    _, _, stops, _ = interpret(engine, kb, "home", "bring me the stapler")
    assert stops and "stapler" in stops[0].reason
    got, _, _, _ = interpret(engine, kb, "home", "open the kitchen door")
    assert got["object"] == "kitchen_door"
    _, asks, _, _ = interpret(engine, kb, "home", "close the door")
    assert asks[0].topic == "door" and len(asks[0].values) == 3
    got, _, _, _ = interpret(engine, kb, "flat", "close the door")
    assert got["object"] == "hall_door"  # the only door
    _, _, stops, _ = interpret(engine, kb, "flat", "open the kitchen door")
    assert stops and "no door to the kitchen" in stops[0].reason
    _, _, stops, _ = interpret(engine, kb, "home", "open the fridge")
    assert stops and "fridge is not one" in stops[0].reason  # doors only, never a substitute
    assert interpret(engine, kb, "home", "shut the bedroom")[0]["object"] == "bedroom_door"
    _, asks, _, _ = interpret(engine, kb, "home", "take the guest to the sunroom")
    assert asks[0].text.startswith("I do not know the sunroom. Which room")


def test_a_house_thing_before_of_holds_what_follows(kb):
    """The cottage's mug is one of its objects: 'a mug of coke' still asks for coke, in a mug
    (it once brought the empty mug and called the goal met)."""
    q = parse("bring me a mug of coke", in_house(kb, "cottage"))
    assert (q.object, q.container, q.unknown) == ("coke", "mug", ())
    assert parse("bring me a mug", in_house(kb, "cottage")).object == "mug"
    assert (parse("bring me a mug of coke").object, parse("bring me a mug of coke").container) \
        == ("coke", "cup")  # no house: the shipped alias, a cup


@pytest.mark.parametrize("text, said", [
    ("vacuum the bedroom and the kitchen",
     "I can do one task at a time: I will vacuum the bedroom now. Ask me again for the kitchen."),
    ("bring me a coke and a book",
     "I can do one task at a time: I will bring you a coke now. Ask me again for the book."),
])
def test_a_second_place_or_thing_is_said_to_wait_not_dropped_in_silence(engine, kb, text, said):
    """The second room of 'vacuum the bedroom and the kitchen' was left out without a word,
    and the run said done."""
    _, asks, stops, records = interpret(engine, kb, "home", text)
    says = [r.change.text for r in records if r.rule == "OneAtATime"]
    assert says == [said] and not stops and not asks


def test_one_place_or_an_unknown_word_is_no_second_task(engine, kb):
    for text in ("vacuum the bedroom", "bring me a coke please now", "bring me the stapler"):
        _, _, _, records = interpret(engine, kb, "home", text)
        assert "OneAtATime" not in [r.rule for r in records]


def test_a_tie_between_containers_the_house_lacks_is_broken_by_the_house(engine, kb):
    """Equally near cases bring coke in a cup and in a glass; this house has coke in a can only:
    the robot asks no 'cup or glass?' that no answer could make true, it takes the can."""
    tie = (("container", ("cup", "glass")),)
    got, asks, stops, records = interpret(engine, kb, "home", "bring me a coke", ties=tie)
    assert got == {"container": "can"} and not asks and not stops
    assert "only a can of coke is in this house" in records[0].reason
    got, asks, _, _ = interpret(engine, kb, "home", "bring me a coke",
                                ties=(("container", ("can", "glass")),))
    assert got == {"container": "can"} and not asks  # one of the tied is here: as before


def test_cleaning_up_a_thing_throws_it_away_and_only_rubbish_without_asking(engine, kb):
    got, asks, _, records = interpret(engine, kb, "home", "clean up the can")
    assert got == {"category": "throw"} and not asks  # a can of this house is rubbish
    assert "ClearAwayAThing" in [r.rule for r in records]
    assert interpret(engine, kb, "home", "clean the kitchen")[0] == {}  # a room: vacuumed
    _, asks, _, _ = interpret(engine, kb, "home", "clean up the book")
    assert asks and asks[0].text == "The book is not rubbish. Shall I throw it away?"
    _, asks, stops, _ = interpret(engine, kb, "home", "clean up the book", **{"throw:book": ""})
    assert stops and not asks and "does not want the book thrown away" in stops[0].reason
    _, asks, stops, _ = interpret(engine, kb, "home", "clean up the book",
                                  **{"throw:book": "yes"})
    assert not asks and not stops
    for said in ("throw away the can", "throw the book away", "throw the coke can in the trash",
                 "put the book in the bin"):
        _, asks, stops, _ = interpret(engine, kb, "home", said)
        assert not asks and not stops, said  # rubbish, or said to be thrown away: as said


def test_only_what_moves_is_pushed_or_pulled(engine, kb):
    for text, what in (("push the sofa", "the sofa"), ("pull the bed", "the bed"),
                       ("push the guest", "guest"), ("push the book", "the book")):
        _, asks, stops, records = interpret(engine, kb, "home", text)
        assert stops and not asks, text
        assert records[0].change.text.startswith(f"Sorry, I cannot {text.split()[0]} {what}.")
    for text in ("push the box", "pull the box"):
        assert not interpret(engine, kb, "home", text)[2], text


def test_a_drink_the_profile_does_not_settle_is_asked_for_by_the_houses_drinks(engine, kb):
    """A favourite this house lacks, or none: the user says which of the house's drinks (the
    cases' 'cup or glass?' would ask about what nobody cares about)."""
    for profile in ({"id": "teen", "age": 15, "preferred_drink": "juice"}, {"id": "x"}):
        query = parse("bring me a drink", in_house(kb, "home"))
        facts = Facts(profile=profile, knowledge=kb["home"], query=query,
                      ties=(("container", ("cup", "glass")),))
        asks = [r.change for r in engine.interpret(query, facts) if isinstance(r.change, ops.Ask)]
        assert asks[0].text == "Which drink would you like: the coke or the tea?", profile
        records = engine.interpret(query, replace(facts, decided={"drink": "tea"}))
        assert ("object", "tea") in [(r.change.name, r.change.value) for r in records
                                     if isinstance(r.change, ops.SetQuery)]


def test_the_house_name_of_its_dock_is_the_dock_task(engine, kb):
    got, asks, stops, records = interpret(engine, kb, "loft", "go to the charger")
    assert got == {"category": "dock", "location": ""} and not asks and not stops
    assert records[0].rule == "GoToTheDock"
    assert interpret(engine, kb, "loft", "go to the nook")[0] == {}  # a room: no dock task
    assert interpret(engine, kb, "loft", "go to the couch")[0] == {}  # other furniture: none


def test_a_drink_in_a_house_with_none_is_refused_not_asked_about(engine, kb):
    kb = {**kb, "dry": {n: i for n, i in kb["home"].items()
                        if i.get("state") not in ("liquid", "hot")}}
    _, asks, stops, records = interpret(engine, kb, "dry", "bring me a drink",
                                        ties=(("container", ("cup", "glass")),))
    assert stops and "nothing to drink" in stops[0].reason
    assert records[0].change.text == "Sorry, I know of nothing to drink in this house."


def test_a_receiver_nobody_here_is_called_is_refused_not_replaced_by_the_user(engine, kb):
    """'bring Bob a coke' handed the coke to the user, and the goal (the user's hand) held."""
    for text in ("bring bob a coke", "bring a coke to bob", "give grandma the cup"):
        _, asks, stops, records = interpret(engine, kb, "home", text)
        assert stops and not asks, text
        assert records[0].change.text.startswith("Sorry, I do not know who or where"), text
    for text in ("bring alex a coke",  # the user's own name (young-adult is Alex)
                 "bring along the book", "bring me a coke", "bring the guest a coke"):
        assert not interpret(engine, kb, "home", text)[2], text


# -- a thing named by what holds it ---------------------------------------------------------
@pytest.mark.parametrize("house, text, settled", [
    ("cabin", "bring me the mug", {"container": "mug", "object": "tea"}),
    ("loft", "bring me the bottle", {"container": "bottle", "object": "water"}),
    ("loft", "fetch the bottle for me", {"container": "bottle", "object": "water"}),
])
def test_a_thing_named_by_its_container_is_what_it_holds(engine, kb, house, text, settled):
    got, asks, stops, _ = interpret(engine, kb, house, text)
    assert got == settled and not asks and not stops


def test_a_container_holding_several_kinds_asks_which(engine, kb):
    got, asks, stops, _ = interpret(engine, kb, "annex", "bring me the carton")
    assert got == {"container": "carton"} and not stops
    assert asks[0].text == "Which carton do you mean: the juice or the milk?"
    assert asks[0].values == ("juice", "milk")
    got, asks, _, _ = interpret(engine, kb, "annex", "bring me the carton",
                                **{asks[0].topic: "milk"})
    assert got == {"container": "carton", "object": "milk"} and not asks


def test_a_thing_the_house_has_is_not_read_as_a_container(engine, kb):
    got, _, _, records = interpret(engine, kb, "home", "bring me the can")  # an empty can
    assert "ThingByItsContainer" not in {r.rule for r in records}
    got, _, _, records = interpret(engine, kb, "cabin", "bring me a mug of tea")
    assert "ThingByItsContainer" not in {r.rule for r in records}


# -- commands that ask for nothing, questions, two tasks at once -----------------------------
@pytest.mark.parametrize("text, said", [
    ("don't vacuum the bedroom", "All right, I will not do that."),
    ("please do not bring me a coke", "All right, I will not do that."),
    ("you don't need to close the kitchen door", "All right, I will not do that."),
    ("never throw the can away", "All right, I will not do that."),
    ("I'm not thirsty", "All right."),
    ("never mind", "All right."), ("cancel that", "All right."),
    ("thank you", "You're welcome!"), ("thanks a lot, robot", "You're welcome!"),
    ("hello", "Hello! What can I do for you?"), ("good morning", "Hello! What can I do for you?"),
])
def test_a_command_that_asks_for_nothing_is_done_by_doing_nothing(engine, kb, text, said):
    got, asks, stops, records = interpret(engine, kb, "home", text)
    done = [r.change for r in records if isinstance(r.change, ops.NothingToDo)]
    says = [r.change.text for r in records if isinstance(r.change, ops.Say)]
    assert done and says == [said] and not asks and not stops and got == {}


@pytest.mark.parametrize("text", ["don't forget to bring me a coke", "bring me a coke",
                                  "never mind the tea, bring me a coke", "no, bring me a coke",
                                  "why don't you bring me a coke", "the floor is not clean"])
def test_a_command_that_asks_for_something_is_not_nothing(engine, kb, text):
    records = interpret(engine, kb, "home", text)[3]
    assert not [r for r in records if isinstance(r.change, ops.NothingToDo)]


@pytest.mark.parametrize("text, offer", [
    ("find my book", "Shall I bring you a book?"),  # (a guess: the user looks for it)
    ("is the kitchen door open?", "Shall I open the kitchen door?"),
    ("is the bedroom door closed", "Shall I close the bedroom door?"),
    ("has the bedroom been vacuumed?", "Shall I vacuum the bedroom?"),
])
def test_a_question_naming_a_task_is_an_offer_not_an_order(engine, kb, text, offer):
    got, asks, _, _ = interpret(engine, kb, "home", text)
    assert [a.text for a in asks] == [offer]
    assert interpret(engine, kb, "home", text, confirm="")[2]  # "no": stopped, nothing done
    assert not interpret(engine, kb, "home", "will you open the kitchen door")[1]


def test_the_second_task_of_a_command_is_left_for_another_and_said_so(engine, kb):
    got, asks, stops, records = interpret(engine, kb, "home",
                                          "bring me a coke and then vacuum the bedroom")
    says = [r.change.text for r in records if isinstance(r.change, ops.Say)]
    assert says == ["I can do one task at a time: I will bring you a coke now. Ask me again to "
                    "vacuum the bedroom."]
    assert not stops and not asks
    says = [r.change.text for r in interpret(engine, kb, "home", "vacuum the bedroom and then "
                                             "bring me my book")[3]
            if isinstance(r.change, ops.Say)]
    assert says[0].endswith("Ask me again to bring you your book.")


def test_going_nowhere_asks_where_and_coming_goes_to_the_user(engine, kb):
    got, asks, _, _ = interpret(engine, kb, "cabin", "go away")
    assert asks[0].text == "Where shall I go: the bathroom, the bedroom, the lounge or the porch?"
    assert interpret(engine, kb, "cabin", "go away", where_to_go="porch")[0] == {
        "location": "porch"}
    assert interpret(engine, kb, "cabin", "come here")[1] == []
    assert interpret(engine, kb, "cabin", "go to the charging pad")[0] == {
        "category": "dock", "location": ""}  # the house's dock: docking


@pytest.mark.parametrize("house, text, settled, said", [
    ("home", "get me something to read", {"object": "book"}, []),
    ("loft", "get me something to eat", {"object": "apple"}, []),  # the house's food
    ("home", "I am hungry", {}, ["Sorry, I know of no food in this house."]),
    ("home", "my room is dirty", {"category": "vacuum", "object": "floor",
                                  "location": "living_room"}, []),  # ('room': no second place)
])
def test_a_need_says_what_is_wanted_and_what_the_house_lacks_is_said(engine, kb, house, text,
                                                                    settled, said):
    got, asks, stops, records = interpret(engine, kb, house, text)
    assert got == settled
    assert [r.change.text for r in records if isinstance(r.change, ops.Say)] == said
    assert bool(stops) == bool(said)


@pytest.mark.parametrize("text", ["vacuum everywhere", "vacuum the whole house",
                                  "clean the entire flat"])
def test_the_whole_house_is_done_a_room_at_a_time(engine, kb, text):
    asks = interpret(engine, kb, "home", text)[1]
    assert asks[0].text.startswith("I can do one room at a time. Which room first: ")


@pytest.mark.parametrize("text, offer", [
    ("vacuum the bedroom tomorrow", "vacuum the bedroom"),
    ("bring me a coke in ten minutes", "bring you a coke"),
])
def test_a_task_for_later_is_done_now_only_when_the_user_wants_it(engine, kb, text, offer):
    asks = interpret(engine, kb, "home", text)[1]
    assert [a.text for a in asks] == [f"I cannot keep a task for later. Shall I {offer} now?"]
    assert interpret(engine, kb, "home", text, now="")[2]  # "no": nothing is done
    assert not interpret(engine, kb, "home", "bring me a coke at 5 pm")[1]  # (a time of day)


def test_two_places_the_house_lacks_settle_the_first_and_never_break(engine, kb):
    """Both answered: the first is the task's place (a rule that changed the request twice in
    one firing broke the matcher)."""
    got, asks, stops, _ = interpret(engine, kb, "loft", "pull the kitchen door in the bedroom",
                                    **{"absent:kitchen": "studio", "absent:bedroom": "nook"})
    assert got == {"location": "studio"} and not stops


def test_a_house_name_is_not_split_by_a_phrase_that_says_nothing(kb):
    """'in the trash' says nothing (throwing implies the bin), but 'in the trash can' names the
    townhouse's trash_can: not 'trash' dropped and 'can' read as a container."""
    vocab = in_house(kb, "townhouse")
    for text in ("throw the banana peel in the trash can", "put the peel in the trash can"):
        q = parse(text, vocab)
        assert (q.category, q.location, q.container) == ("throw", "trash_can", ""), text
    assert parse("throw the can in the trash", in_house(kb, "home")).location == ""


def test_what_is_put_into_a_named_container_goes_into_that_one_unasked(engine, kb):
    """'put the toy car in the laundry basket': dropped into the basket (open at the top, as a
    bin is), not thrown into the house's bin, and no 'not rubbish' question: the user said
    where it goes. Without a place the question stays ('clean up the toy car')."""
    for text in ("put the toy car in the laundry basket", "throw the toy car in the laundry basket",
                 "put the keys into the laundry basket",
                 "drop the toy car into the laundry basket"):
        got, asks, stops, _ = interpret(engine, kb, "townhouse", text)
        q = parse(text, in_house(kb, "townhouse"))
        final = {"category": q.category, "location": q.location, "destination": q.destination,
                 **got}
        assert final == {"category": "throw", "location": "", "destination": "laundry_basket"}, \
            (text, final)
        assert not asks and not stops, text
    _, asks, _, _ = interpret(engine, kb, "townhouse", "clean up the toy car")
    assert asks and asks[0].text == "The toy car is not rubbish. Shall I throw it away?"


@pytest.mark.parametrize("house, text, bin_", [
    ("townhouse", "could you please take the banana peel to the trash", "trash_can"),
    ("cabin", "take the wrapper to the trash", "recycling_bin"),
    ("cabin", "put the wrapper in the garbage", "recycling_bin"),
])
def test_the_trash_is_the_houses_bin_whatever_it_is_called(engine, kb, house, text, bin_):
    """A bin word the house has no furniture for stands for the house's bin, unasked (the
    cabin's bin is a recycling_bin, no shipped word): not 'Sorry, there is no wastebasket'."""
    got, asks, stops, _ = interpret(engine, kb, house, text)
    assert got.get("destination") == bin_ and got.get("category", "throw") == "throw", got
    assert not asks and not stops


@pytest.mark.parametrize("text, said", [
    ("where is grandma?", "Grandma is in the living room."),
    ("where are my keys?", "The keys are on the hall shelf in the entrance."),
    ("where's the soda", "The soda is on the counter in the kitchenette."),
    ("where is the bathroom", "The bathroom is off the kitchenette."),
    ("where am I", "You are in the living room."),
    ("where is the pizza", "Sorry, I do not know any pizza in this house."),
    ("what can you do?", CAN_DO),
    ("help", CAN_DO),
])
def test_a_question_the_robot_can_answer_is_answered_and_nothing_done(engine, kb, text, said):
    """Not 'I do not know how to "where is grandma?". Please show me ...'."""
    _, asks, stops, records = interpret(engine, kb, "townhouse", text)
    says = [str(r.change) for r in records if isinstance(r.change, ops.Say)]
    assert says == [f'say "{said}"'] and not asks and not stops
    assert any(isinstance(r.change, ops.NothingToDo) for r in records)


def test_furniture_is_not_vacuumed_its_rooms_floor_is_offered(engine, kb):
    """'clean the dining table' drove the vacuum case into the table."""
    _, asks, _, _ = interpret(engine, kb, "townhouse", "clean the dining table")
    assert [a.text for a in asks] == ["I can only vacuum the floor, not the dining table. Shall "
                                      "I vacuum the living room?"]
    got, asks, stops, _ = interpret(engine, kb, "townhouse", "clean the dining table",
                                    **{"vacuum:dining_table": "living_room"})
    assert got == {"location": "living_room"} and not asks and not stops
    _, asks, stops, _ = interpret(engine, kb, "townhouse", "clean the dining table",
                                  **{"vacuum:dining_table": ""})
    assert stops and not asks
    assert interpret(engine, kb, "townhouse", "vacuum the study")[1] == []


def test_a_second_task_on_the_same_place_is_left_for_the_next_command(engine, kb):
    """'and then vacuum it': "it" is the study, and vacuuming is a task of its own (only a
    carried thing's "it" keeps one task: 'take the keys and put them on the desk')."""
    _, _, _, records = interpret(engine, kb, "townhouse", "take me to the study and then "
                                 "vacuum it")
    assert [str(r.change) for r in records if isinstance(r.change, ops.Say)] == [
        'say "I can do one task at a time: I will take you to the study now. Ask me again to '
        'vacuum it."']
    q = parse("take the keys and put them on the desk", in_house(kb, "townhouse"))
    assert (q.category, q.object, q.destination, q.then) == ("bring", "keys", "desk", "")


def test_the_door_to_open_is_the_one_that_is_shut(engine, kb):
    """'open the door' in the villa (four doors, the guest room's alone shut): that one; 'close
    the door' asks among the open ones; all already so: said, nothing done. (The manager gives
    the models each door as it stands: `open`.)"""
    doors = {n: i for n, i in kb["villa"].items() if i.get("kind") == "door"}
    kb = {**kb, "villa": {**kb["villa"], **{n: {**i, "open": n != "guest_room_door"}
                                            for n, i in doors.items()}}}
    got, asks, _, _ = interpret(engine, kb, "villa", "open the door")
    assert got["object"] == "guest_room_door" and not asks
    _, asks, _, _ = interpret(engine, kb, "villa", "close the door")
    assert asks and asks[0].choices == ("kitchen door", "library door", "lounge door")
    everything_open = {**kb["villa"], "guest_room_door": {**kb["villa"]["guest_room_door"],
                                                          "open": True}}
    _, asks, _, records = interpret(engine, {**kb, "villa": everything_open}, "villa",
                                    "open the door")
    assert not asks and any(isinstance(r.change, ops.NothingToDo) for r in records)


def test_someone_who_is_out_is_said_to_be_out_not_looked_for(engine, kb):
    """A person the house file has away (present = false): 'Sorry, grandpa is not here.'"""
    away = {**kb["townhouse"], "grandpa": {"kind": "person", "type": "person",
                                           "room": "study", "present": False}}
    for text in ("bring the keys to grandpa", "take grandpa to the study"):
        _, asks, stops, records = interpret(engine, {**kb, "townhouse": away}, "townhouse",
                                            text)
        assert stops and stops[0].reason == "grandpa is not in the house", text
        assert 'say "Sorry, grandpa is not here."' in [str(r.change) for r in records]
    assert not interpret(engine, kb, "townhouse", "take grandma to the study")[2]


@pytest.mark.parametrize("text, thing", [
    ("bring me the door", "door"), ("take the table to the kitchen", "table"),
    ("throw away the sofa", "sofa"), ("put the bed in the kitchen", "bed")])
def test_furniture_and_doors_are_not_carried(engine, kb, text, thing):
    """Not a case run until 'door is not in the knowledge base', nor 'I will  now'."""
    _, asks, stops, records = interpret(engine, kb, "home", text)
    assert stops and not asks, text
    assert [str(r.change) for r in records if isinstance(r.change, ops.Say)] == [
        f'say "Sorry, I cannot carry the {thing}."']


@pytest.mark.parametrize("text", ["open the kitchen door", "go to the sofa",
                                  "bring me a coke from the kitchen table",
                                  "bring the book to the sofa"])
def test_what_only_names_furniture_or_a_door_is_carried_out_as_said(engine, kb, text):
    assert not interpret(engine, kb, "home", text)[2], text


@pytest.mark.parametrize("text, said", [
    ("bring me two cokes", "bring you a coke"), ("bring me all the books", "bring you a book"),
    ("throw away both cans", "throw the can")])
def test_the_hand_carries_one_thing_and_the_robot_says_so(engine, kb, text, said):
    _, asks, stops, records = interpret(engine, kb, "home", text)
    assert [str(r.change) for r in records if isinstance(r.change, ops.Say)] == [
        f'say "I can carry one thing at a time: I will {said} now. Ask me again for the next '
        f'one."'] and not stops
    assert not [r for r in interpret(engine, kb, "home", "bring me the coke, all right?")[3]
                if isinstance(r.change, ops.Say)]

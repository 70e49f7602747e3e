"""Task Model (Table 3): generates and modifies the task procedure.

At plan time it fits the retrieved case to the query (other object, other place, the grasp
action the object's shape needs); at run time it sets parameters from what the robot found
(the grasp type) and applies what the user decided (a can instead of a glass: ambiguity
resolved; a refusal: stop).
"""

from __future__ import annotations

from dataclasses import replace

from experta import AS, MATCH, NOT, TEST, P, Rule

from btcbr.casebase.vocabulary import load_vocabulary
from btcbr.cognition import ops
from btcbr.cognition.facts import CaseFeatures, Changed, Phase, Result, StepFact, Understood, Wanted
from btcbr.cognition.rulebase import (
    DOOR_TASKS,
    GRASP_ACTIONS,
    HANDLING,
    NOTHING,
    RuleBase,
    article,
    grasp_action,
    served,
    spoken,
)
from btcbr.rtdl.model import AtomicAction, Case, SubTask

M = "task"
FETCHED = ("bring", "throw")  # the categories that go and get a thing where it is
SERVED_IN = ("bring", "fetch")  # categories whose CONTAINER is what the object comes in
SOUNDS = ("doorbell", "knock", "call")  # what DetectSound can listen for
_DELIVERIES = ("Handover_object", "Place_object")  # how a carried thing reaches its end
_NUDGED = ("push", "pull")  # categories that move a thing by a distance, not to a place


def _parts(case: Case) -> list[SubTask]:
    """A case's sub-tasks and the alternatives of its recovery edges."""
    edges = (*case.recoveries, *(r for st in case.subtasks for r in st.recoveries))
    return [*case.subtasks, *(r.alternative for r in edges if r.alternative is not None)]


def _is_grasp(name: str) -> bool:
    return name in GRASP_ACTIONS


class TaskModel(RuleBase):
    # -- plan time: fit the case to the query -------------------------------------------------
    @Rule(Phase(name="plan"), AS.case << CaseFeatures(object=MATCH.old),
          Wanted(object=MATCH.new, known=True),
          TEST(lambda old, new: bool(old) and bool(new) and old != new and old != "door"),
          salience=30)
    def retarget_to_query_object(self, case, old, new):
        reason = (f"the user asked for {article(new.replace('_', ' '))}, the closest case "
                  f"handles {article(old.replace('_', ' '))}: the case is retargeted")
        self.adapt(M, "RetargetToQueryObject", ops.RetargetObject(old, new), reason)
        self.adapt(M, "RetargetToQueryObject", ops.SetFeature("object", new), reason)
        things = self.things_of(new)
        info = things[0][1] if things else {}
        query = self.facts_in.query
        state = str(info.get("state", ""))
        container = (query.container if query and query.container else
                     str(info.get("container", "")))
        changes = {"object": new}
        if state != case["object_state"]:
            self.adapt(M, "RetargetToQueryObject", ops.SetFeature("object_state", state),
                       f"the world knows {new.replace('_', ' ')} as "
                       f"{state or 'having no particular state'}")
            changes["object_state"] = state
        if container != case["container"]:
            how = f"in {article(container)}" if container else "as it is, in no container"
            self.adapt(M, "RetargetToQueryObject", ops.SetFeature("container", container),
                       f"{new.replace('_', ' ')} comes {how}")
            self.declare(Changed(name="container", old=case["container"], new=container))
            changes["container"] = container
        self.declare(Changed(name="object", old=old, new=new))
        self.modify(case, shape=self.shape_of(new, container), **changes)

    @Rule(Phase(name="plan"),
          AS.case << CaseFeatures(category=P(lambda c: c in SERVED_IN), container=MATCH.old,
                                  object=MATCH.obj),
          Wanted(container=MATCH.new), TEST(lambda old, new: bool(new) and old != new),
          salience=28)
    def container_from_query(self, case, old, new, obj):
        self.adapt(M, "ContainerFromQuery", ops.SetFeature("container", new),
                   f"the user asked for {served(obj, new)}, the case serves "
                   f"{served(obj, old) if old else 'it as it is'}")
        self.declare(Changed(name="container", old=old, new=new))
        self.modify(case, container=new, shape=self.shape_of(obj, new) or case["shape"])

    @Rule(Phase(name="plan"), AS.case << CaseFeatures(location=MATCH.old),
          Wanted(location=MATCH.new), TEST(lambda old, new: bool(new) and old != new),
          salience=25)
    def retarget_to_query_location(self, case, old, new):
        reason = f"the user named the {new.replace('_', ' ')}: the case's {old or 'place'} " \
                 f"is replaced"
        if old:
            self.adapt(M, "RetargetToQueryLocation", ops.RetargetObject(old, new), reason)
        self.adapt(M, "RetargetToQueryLocation", ops.SetFeature("location", new), reason)
        self.modify(case, location=new)

    @Rule(Phase(name="plan"),
          CaseFeatures(category=P(lambda c: c in FETCHED), object=MATCH.obj & P(bool)),
          Wanted(location=MATCH.place & P(bool)), salience=22)
    def the_one_in_the_named_place(self, obj, place):
        """'bring me the newspaper from the bedroom' where the house has two: the one there,
        by its name (the other was brought, and the goal - a newspaper in hand - held)."""
        things = [n for n, _ in self.objects_of(obj)]
        if len(things) < 2 or any(r.rule == "TheOneInTheNamedPlace" for r in self.records):
            return  # (once: the case's feature stays the kind, which the other rules read)
        there = [n for n in things if self.facts_in.room_of(n) == self.facts_in.room_of(place)
                 or self.facts_in.knowledge[n].get("on") == place]
        if not there or obj in there:
            return
        name = there[0]
        reason = (f"the house has {len(things)} {spoken(obj)}s and the user named the "
                  f"{spoken(place)}: the {spoken(name)} is there")
        self.adapt(M, "TheOneInTheNamedPlace", ops.RetargetObject(obj, name), reason)
        self.adapt(M, "TheOneInTheNamedPlace", ops.SetFeature("object", name), reason)

    @Rule(Phase(name="plan"), AS.case << CaseFeatures(category="go", location=MATCH.loc),
          Wanted(location=""), salience=25)
    def go_to_the_person(self, case, loc):
        """'come here': the robot goes to the person the command names, not to a room."""
        query = self.facts_in.query
        person = query.user if query else ""
        if self.facts_in.knowledge.get(person, NOTHING).get("kind") != "person":
            return
        reason = f"the command names {person}, not a place: the robot goes to them"
        if loc:
            self.adapt(M, "GoToThePerson", ops.RetargetObject(loc, person), reason)
            self.adapt(M, "GoToThePerson", ops.SetFeature("location", ""), reason)
            self.modify(case, location="")

    @Rule(Phase(name="plan"), AS.case << CaseFeatures(category=MATCH.cat, location=MATCH.loc),
          salience=24)
    def fit_doors_to_house(self, case, cat, loc):
        """The case's doors are the doors of the house it ran in: 'open the kitchen door' with
        open-bedroom-door opens the kitchen door; vacuuming the laundry room goes through the
        laundry room's door, or, when no door leads into it (or the door the case opens leads
        into another room), skips the door steps."""
        knowledge = self.facts_in.knowledge
        if not knowledge or self.case is None:
            return
        query = self.facts_in.query
        names = {n for st in self.case.subtasks for n in (st.target, st.object)}
        named = sorted(n for n in names
                       if n.endswith("_door") or knowledge.get(n, NOTHING).get("kind") == "door")
        if not named:
            return
        room = self.facts_in.room_of(loc) or loc
        into = self.doors_into(room) if room else []
        for door in named:
            if cat in DOOR_TASKS and query and knowledge.get(query.object, {}).get(
                    "kind") == "door":
                wanted = query.object
            elif door in into:
                continue
            else:
                wanted = into[0] if len(into) == 1 else ""
            if wanted and wanted != door:
                self.adapt(M, "FitDoorsToHouse", ops.RetargetObject(door, wanted),
                           f"the door to the {room.replace('_', ' ')} here is the "
                           f"{wanted.replace('_', ' ')}, not the {door.replace('_', ' ')}")
            elif not wanted and cat not in DOOR_TASKS:  # (a door of this house into another
                # room: a learnt case of the juice in the pantry, the juice now in the den)
                for st in self.case.subtasks:
                    if door in (st.target, st.object):
                        self.adapt(M, "FitDoorsToHouse", ops.RemoveSubTask(st.id),
                                   f"no single door leads into the {room.replace('_', ' ')} "
                                   f"here: the steps for the {door.replace('_', ' ')} go")

    @Rule(Phase(name="plan"), CaseFeatures(category="wait"),
          Wanted(object=MATCH.sound & P(lambda s: s in SOUNDS)),
          StepFact(name="DetectSound", id=MATCH.step, value=MATCH.value),
          TEST(lambda sound, value: sound != value), salience=20)
    def listen_for_named_sound(self, sound, step, value):
        self.adapt(M, "ListenForNamedSound", ops.SetParameter(step, sound, "DetectSound"),
                   f"the user waits for the {sound}, not for {value or 'any sound'}")

    @Rule(Phase(name="plan"), CaseFeatures(category="throw"), salience=25)
    def throw_into_the_named(self):
        """'put the toy car in the laundry basket': the case throws into its own bin (the
        wastebasket); the thing goes into the container the command names, and the walk
        before goes there."""
        query = self.facts_in.query
        if not query or not query.destination or self.case is None:
            return
        bins = sorted({st.target for st in self.adapted().subtasks
                       if st.name == "Throw_object" and st.target
                       and st.target != query.destination})
        for old in bins:
            self.adapt(M, "ThrowIntoTheNamed", ops.RetargetObject(old, query.destination),
                       f"the command puts it into the {spoken(query.destination)}, not the "
                       f"{spoken(old)}")

    @Rule(Phase(name="plan"), CaseFeatures(category=MATCH.cat), salience=24)
    def fit_furniture_to_house(self, cat):
        """A case names furniture this house lacks (throw-can's wastebasket in a house with a
        'bin'): for the place a thing is thrown into, the house's bin (the one that serves
        alike when it has several); else the furniture that serves alike."""
        knowledge = self.facts_in.knowledge
        if not knowledge or self.case is None:
            return
        vocabulary = load_vocabulary()
        moved = {r.change.old for r in self.records if isinstance(r.change, ops.RetargetObject)}
        missing = [name for name in sorted({st.target for st in self.case.subtasks if st.target})
                   if name not in knowledge and name not in moved
                   and "furniture" in vocabulary.slot_of(name)]
        if not missing:
            return
        furniture = sorted(n for n, i in knowledge.items() if i.get("kind") == "furniture")
        bins = [n for n in furniture if knowledge[n].get("container") == "bin"]
        for name in missing:
            thrown = any(st.target == name and st.name == "Throw_object"
                         for st in self.case.subtasks)
            new = (self.house_bin(name) or self.like(name, bins) if thrown and bins
                   else self.like(name, furniture))
            if new:
                self.adapt(M, "FitFurnitureToHouse", ops.RetargetObject(name, new),
                           f"this house has no {name.replace('_', ' ')}: the "
                           f"{new.replace('_', ' ')} serves alike")
                continue
            docking = [st for st in self.case.subtasks if st.target == name]
            if cat != "dock" and all(st.name == "Dock" for st in docking) and \
                    not self.has_a(name):
                for st in docking:  # (vacuum-bedroom's way back: it failed after the floor)
                    self.adapt(M, "FitFurnitureToHouse", ops.RemoveSubTask(st.id),
                               f"this house has no {spoken(name)}: the robot stays where the "
                               f"task ends")

    @Rule(Phase(name="plan"), AS.case << CaseFeatures(category=P(lambda c: c in FETCHED),
                                                      object=MATCH.obj, location=MATCH.loc),
          Wanted(location=""), salience=20)
    def relocate_to_object_room(self, case, obj, loc):
        """The case fetches its thing in another room than the house has it: it goes there
        (and is learnt there: 'throw-wrapper-living-room' in a house with no living room)."""
        things = [t for t in self.things_of(obj) if t[1].get("kind", "object") == "object"]
        room = str(things[0][1].get("room", "")) if things else ""
        if not room or room == loc:
            return
        reason = (f"the world knows the {obj.replace('_', ' ')} in the "
                  f"{room.replace('_', ' ')}, not the {loc.replace('_', ' ') or 'case place'}")
        if loc:
            self.adapt(M, "RelocateToObjectRoom", ops.RetargetObject(loc, room), reason)
        self.adapt(M, "RelocateToObjectRoom", ops.SetFeature("location", room), reason)
        self.modify(case, location=room)

    @Rule(Phase(name="plan"), CaseFeatures(category=P(lambda c: c in FETCHED), object=MATCH.obj),
          salience=18)
    def look_where_it_stands(self, obj):
        """A case looks for its thing at the furniture it stood on when the case was made
        (bring-cup's alternative drives to the counter); here the thing stands elsewhere (the
        pills on the bedroom's nightstand): the search goes there, or to the thing itself when
        it lies on the floor. Only the furniture a Find_object (a step or an alternative) looks
        at for the case's own thing is moved, and only when the house has one such thing or
        all of them stand on the same furniture."""
        knowledge = self.facts_in.knowledge
        if not knowledge or self.case is None:
            return
        def furniture(name: str) -> bool:  # (of this house, or a word for some)
            return bool(name) and (knowledge.get(name, {}).get("kind") == "furniture"
                                   or "furniture" in load_vocabulary().slot_of(name))

        spots = {str(info.get("on") or info.get("held_by") or name)  # (in someone's hand: at
                 for name, info in self.objects_of(obj)}  # them, not on the floor)
        if len(spots) != 1 or not any(furniture(st.target) for st in _parts(self.case)
                                      if st.name == "Find_object"):
            return  # (the usual case: its search is in a room)
        (spot,) = spots
        at = {st.target for st in _parts(self.adapted()) if st.name == "Find_object"
              and st.object == obj and st.target != spot and furniture(st.target)}
        for old in sorted(at):
            held = knowledge.get(spot, {}).get("kind") == "person"
            self.adapt(M, "LookWhereItStands", ops.RetargetObject(old, spot),
                       f"the world has the {spoken(obj)} "
                       + (f"in {spoken(spot)}'s hand" if held else f"on the {spoken(spot)}"
                          if spot != obj else "on the floor")
                       + f", not on the {spoken(old)}")

    @Rule(Phase(name="plan"), CaseFeatures(category=P(lambda c: c in _NUDGED), object=MATCH.obj),
          salience=19)
    def too_far_to_push(self, obj):
        """'Push the box to the kitchen': a push or pull moves a thing a short way, by a
        distance; taking it to another place is not what the case can do. Say so now."""
        query = self.facts_in.query
        if not query or not query.destination:
            return
        thing, place = obj.replace("_", " "), query.destination.replace("_", " ")
        reason = f"a push or pull moves the {thing} a short way, not to the {place}"
        self.adapt(M, "TooFarToPush", ops.Say(
            f"Sorry, I can only move the {thing} a short way, not to the {place}."), reason)
        self.adapt(M, "TooFarToPush", ops.Stop(reason), reason)

    @Rule(Phase(name="plan"), AS.case << CaseFeatures(category=P(lambda c: c in SERVED_IN),
                                                      object=MATCH.obj), salience=19)
    def fit_delivery_to_request(self, case, obj):
        """Where the thing goes is the command's. 'Bring the coke to the kitchen', 'put the book
        on the desk': to a place, not into a hand. The case's last delivery (its last
        Handover_object or Place_object) becomes putting it down on the place's furniture (a
        room: its table, else another surface of it), and the last walk before it goes there.
        'Bring me the book' with a case that put it down: the delivery becomes a hand-over to
        the user, and the walk goes to them."""
        query = self.facts_in.query
        if not query or self.case is None:
            return
        subtasks = self.case.subtasks
        ends = [i for i, st in enumerate(subtasks) if st.name in _DELIVERIES]
        if not ends:
            return
        given = subtasks[ends[-1]]
        walks = [st for st in subtasks[:ends[-1]] if st.name == "Move_to_location"]
        thing = obj.replace("_", " ")
        if query.destination:
            to = self.surface_for(query.destination, obj)
            place = query.destination.replace("_", " ")
            if not to:  # nowhere to put it: say so now, rather than carry it there for nothing
                reason = f"there is nothing in the {place} to put the {thing} down on"
                self.adapt(M, "FitDeliveryToRequest", ops.Say(
                    f"Sorry, there is nothing in the {place} I can put the {thing} on."), reason)
                self.adapt(M, "FitDeliveryToRequest", ops.Stop(reason), reason)
                return
            if given.name == "Place_object" and given.target == to:
                return
            reason = (f"the user wants the {thing} brought to the {place}, not handed over: it "
                      f"is put down on the {to.replace('_', ' ')}")
            delivery = SubTask(id=given.id, name="Place_object", target=to, object=obj, actions=(
                AtomicAction(f"{given.id}.1", "FaceToward"),
                AtomicAction(f"{given.id}.2", "PlaceObject", to)))
        else:
            named = self.facts_in.knowledge.get(query.user, NOTHING).get("kind") == "person"
            to = query.user if named else self.case.context.user or "user"
            if given.name == "Place_object":
                reason = (f"the user wants the {thing} handed over, and the case put it down on "
                          f"the {given.target.replace('_', ' ')}: it is handed to {to}")
            elif named and to != given.target:  # "bring the coke to the guest"
                reason = (f"the command names {to} to receive the {thing}, the case hands it "
                          f"to {given.target}: it is handed to {to}")
            elif to != given.target and self.facts_in.knowledge.get(
                    given.target, NOTHING).get("kind") == "person":  # "bring me the coffee"
                # with a case learnt taking it to alex: it went to alex again
                reason = (f"the {thing} is for the user, the case hands it to {given.target}: "
                          f"it is handed to {to}")
            else:
                return
            delivery = SubTask(id=given.id, name="Handover_object", target=to, object=obj,
                               actions=(AtomicAction(f"{given.id}.1", "ConsultUserProfile", to),
                                        AtomicAction(f"{given.id}.2", "HandOver")))
        if walks:
            walk = walks[-1]
            self.adapt(M, "FitDeliveryToRequest", ops.SubstituteSubTask(walk.id, replace(
                walk, target=to, object=obj, actions=tuple(
                    replace(a, value=to) if a.value and a.value == walk.target else a
                    for a in walk.actions))), reason)
        self.adapt(M, "FitDeliveryToRequest", ops.SubstituteSubTask(given.id, delivery), reason)

    @Rule(Phase(name="plan"), Wanted(object=MATCH.obj, known=False,
                                     category=P(lambda c: c in HANDLING)), salience=40)
    def unknown_object(self, obj):
        reason = f"the house has no {obj.replace('_', ' ')} that I know of"
        self.adapt(M, "UnknownObject", ops.Say(f"Sorry, I do not know any "
                                                f"{obj.replace('_', ' ')} in this house."), reason)
        self.adapt(M, "UnknownObject", ops.Stop(reason), reason)

    @Rule(Phase(name="plan"), CaseFeatures(shape=MATCH.shape, object=MATCH.obj),
          StepFact(name=MATCH.name & P(_is_grasp), id=MATCH.step, value=MATCH.value),
          TEST(lambda name, shape: bool(shape) and grasp_action(shape) != name), salience=10)
    def grasp_action_for_shape(self, shape, obj, name, step, value):
        new = grasp_action(shape)
        self.adapt(M, "GraspActionForShape", ops.SubstituteAction(step, new, value, name),
                   f"the {obj.replace('_', ' ')} is {shape}-shaped: {new} instead of {name}")

    @Rule(Phase(name="plan"), CaseFeatures(shape=MATCH.shape, object=MATCH.obj),
          StepFact(name="PreshapeGripper", id=MATCH.step, value=MATCH.value & P(bool)),
          TEST(lambda shape, value: value != shape
               and shape in ("cylinder", "box", "sphere", "pinch")), salience=10)
    def preshape_for_shape(self, shape, obj, step, value):
        self.adapt(M, "PreshapeForShape", ops.SetParameter(step, shape, "PreshapeGripper"),
                   f"the {obj.replace('_', ' ')} is {shape}-shaped: preshape for a {shape} grasp")

    # -- run time: parameters from perception --------------------------------------------------
    @Rule(Phase(name="result"),
          Result(action="CalculateGraspType", status="SUCCESS", grasp=MATCH.grasp,
                 subtask=MATCH.sub),
          StepFact(name="PreshapeGripper", subtask=MATCH.sub, id=MATCH.step),
          CaseFeatures(object=MATCH.obj), TEST(lambda grasp: bool(grasp)))
    def set_grasp_type(self, grasp, step, obj):
        self.adapt(M, "SetGraspType", ops.SetParameter(step, grasp, "PreshapeGripper"),
                   f"the {obj.replace('_', ' ')} needs a {grasp} grasp: "
                   f"the gripper is preshaped for it")

    @Rule(Phase(name="result"),
          Result(action="CalculateGraspType", status="SUCCESS", grasp=MATCH.grasp,
                 subtask=MATCH.sub),
          StepFact(name=MATCH.name & P(_is_grasp), subtask=MATCH.sub, id=MATCH.step,
                   value=MATCH.value),
          TEST(lambda name, grasp: bool(grasp) and grasp_action(grasp) != name))
    def grasp_action_for_type(self, grasp, name, step, value):
        new = grasp_action(grasp)
        self.adapt(M, "GraspActionForType", ops.SubstituteAction(step, new, value, name),
                   f"a {grasp} grasp is done by {new}, not {name}")

    # -- run time: what the user decided -------------------------------------------------------
    @Rule(Phase(name="answer"),
          Understood(topic="container", kind=P(lambda k: k in ("yes", "choice")),
                     value=MATCH.new),
          AS.case << CaseFeatures(container=MATCH.old, object=MATCH.obj),
          TEST(lambda new, old: bool(new) and new != old), salience=20)
    def accept_alternative_container(self, case, new, old, obj):
        self.adapt(M, "AcceptAlternative", ops.SetFeature("container", new),
                   f"the user accepts {served(obj, new)}: ambiguity resolved")
        self.declare(Changed(name="container", old=old, new=new))
        self.modify(case, container=new, shape=self.shape_of(obj, new) or case["shape"])

    @Rule(Phase(name="answer"), Changed(name="container", new=MATCH.new),
          CaseFeatures(object=MATCH.obj, shape=MATCH.shape),
          StepFact(name=MATCH.name & P(_is_grasp), id=MATCH.step, value=MATCH.value),
          salience=10)
    def grasp_for_new_container(self, new, obj, shape, name, step, value):
        wanted = grasp_action(shape) if shape else name
        if wanted == name:
            self.adapt(M, "GraspForContainer", ops.Note(f"{name} stays"),
                       f"{served(obj, new)} is {shape or 'graspable'}-shaped: "
                       f"{name} still fits")
        else:
            self.adapt(M, "GraspForContainer", ops.SubstituteAction(step, wanted, value, name),
                       f"{served(obj, new)} is {shape}-shaped: {wanted} instead of {name}")

    @Rule(Phase(name="answer"), Understood(topic="container", kind="no"),
          CaseFeatures(object=MATCH.obj, container=MATCH.old), salience=20)
    def refuse_alternative_container(self, obj, old):
        self.adapt(M, "RefuseAlternative", ops.Stop(
            f"the user wants {served(obj, old)} only, and there is none"),
            f"the user refused the alternative, and there is no {old} of {obj} to bring")

    @Rule(Phase(name="answer"), Understood(topic="where", kind="choice", value=MATCH.place),
          AS.case << CaseFeatures(location=MATCH.old, object=MATCH.obj),
          TEST(lambda place, old: bool(place) and place != old), salience=20)
    def look_where_told(self, case, place, old, obj):
        reason = f"the user says the {obj.replace('_', ' ')} is in the {place.replace('_', ' ')}"
        if old:
            self.adapt(M, "LookWhereTold", ops.RetargetObject(old, place), reason)
        self.adapt(M, "LookWhereTold", ops.SetFeature("location", place), reason)
        self.modify(case, location=place)

    @Rule(Phase(name="answer"), Understood(topic="where", kind="no"),
          CaseFeatures(object=MATCH.obj), NOT(Understood(kind="choice")), salience=20)
    def nowhere_known(self, obj):
        reason = f"nobody knows where the {obj.replace('_', ' ')} is"
        self.adapt(M, "NowhereKnown", ops.Stop(reason), reason)

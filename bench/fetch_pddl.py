"""The fetch task as a classical planning problem (PDDL), for `bench/plan.py`'s baseline.

The domain works at the granularity of the glass-of-coke case's atomic actions (look far, plan a
path, navigate, look near, grasp type, introspect, arm plan, preshape, grasp, consult the profile,
hand over), over the house's real topology: rooms joined by doors (closed ones must be opened),
furniture and people as places inside rooms, objects on furniture. The problem is generated
from the robot's world knowledge, and can be grown (the house copied k times, hallways chained)
to see how each side's cost grows.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

DOMAIN = """
(define (domain fetch)
  (:requirements :strips :typing)
  (:types place item person door)
  (:predicates (at ?p - place) (inside ?p - place ?r - place) (on ?o - item ?p - place)
    (in-room ?o - item ?r - place) (joins ?a - place ?b - place ?d - door) (open ?d - door)
    (seen-far ?o - item) (seen-near ?o - item) (path-to ?p - place) (grasp-known ?o - item)
    (capable ?o - item) (arm-planned ?o - item) (preshaped ?o - item) (holding ?o - item)
    (hand-empty) (person-at ?u - person ?p - place) (profile-known ?u - person)
    (has ?u - person ?o - item))
  (:action look-far :parameters (?o - item ?r - place)
    :precondition (and (at ?r) (in-room ?o ?r)) :effect (seen-far ?o))
  (:action plan-path-in :parameters (?r - place ?p - place)
    :precondition (and (at ?r) (inside ?p ?r)) :effect (path-to ?p))
  (:action plan-path-out :parameters (?p - place ?r - place)
    :precondition (and (at ?p) (inside ?p ?r)) :effect (path-to ?r))
  (:action plan-path-door :parameters (?a - place ?b - place ?d - door)
    :precondition (and (at ?a) (joins ?a ?b ?d) (open ?d)) :effect (path-to ?b))
  (:action navigate-in :parameters (?r - place ?p - place)
    :precondition (and (at ?r) (inside ?p ?r) (path-to ?p))
    :effect (and (at ?p) (not (at ?r)) (not (path-to ?p))))
  (:action navigate-out :parameters (?p - place ?r - place)
    :precondition (and (at ?p) (inside ?p ?r) (path-to ?r))
    :effect (and (at ?r) (not (at ?p)) (not (path-to ?r))))
  (:action navigate-door :parameters (?a - place ?b - place ?d - door)
    :precondition (and (at ?a) (joins ?a ?b ?d) (open ?d) (path-to ?b))
    :effect (and (at ?b) (not (at ?a)) (not (path-to ?b))))
  (:action open-door :parameters (?a - place ?b - place ?d - door)
    :precondition (and (at ?a) (joins ?a ?b ?d)) :effect (open ?d))
  (:action look-near :parameters (?o - item ?p - place)
    :precondition (and (at ?p) (on ?o ?p) (seen-far ?o)) :effect (seen-near ?o))
  (:action calculate-grasp-type :parameters (?o - item)
    :precondition (seen-near ?o) :effect (grasp-known ?o))
  (:action introspect-capabilities :parameters (?o - item)
    :precondition (grasp-known ?o) :effect (capable ?o))
  (:action invoke-arm-motion-planner :parameters (?o - item ?p - place)
    :precondition (and (at ?p) (on ?o ?p) (capable ?o)) :effect (arm-planned ?o))
  (:action preshape-gripper :parameters (?o - item)
    :precondition (and (arm-planned ?o) (hand-empty)) :effect (preshaped ?o))
  (:action grasp :parameters (?o - item ?p - place)
    :precondition (and (preshaped ?o) (at ?p) (on ?o ?p) (hand-empty))
    :effect (and (holding ?o) (not (hand-empty)) (not (on ?o ?p))))
  (:action consult-user-profile :parameters (?u - person ?p - place)
    :precondition (and (at ?p) (person-at ?u ?p)) :effect (profile-known ?u))
  (:action hand-over :parameters (?o - item ?u - person ?p - place)
    :precondition (and (holding ?o) (at ?p) (person-at ?u ?p) (profile-known ?u))
    :effect (and (has ?u ?o) (hand-empty) (not (holding ?o)))))
"""


def grow(knowledge: Mapping[str, Mapping[str, Any]], copies: int
         ) -> dict[str, dict[str, Any]]:
    """The house copied `copies` times: names get a suffix `_2`, `_3` …; the copies' hallways
    are chained by an open door each. Copy 1 keeps the original names."""
    grown: dict[str, dict[str, Any]] = {}
    for k in range(1, copies + 1):
        suffix = "" if k == 1 else f"_{k}"

        def name(n: str, suffix: str = suffix) -> str:
            return n + suffix

        for n, info in knowledge.items():
            item = dict(info)
            if "room" in item and item["room"]:
                item["room"] = name(item["room"])
            if item.get("on"):
                item["on"] = name(item["on"])
            if item.get("rooms"):
                item["rooms"] = tuple(name(r) for r in item["rooms"])
            grown[name(n)] = item
        if k > 1:
            prev = "" if k == 2 else f"_{k - 1}"
            grown[f"hall_link{suffix}"] = {"kind": "door", "type": "door", "open": True,
                                           "rooms": (f"hallway{prev}", f"hallway{suffix}"),
                                           "room": f"hallway{prev}"}
    return grown


def problem(knowledge: Mapping[str, Mapping[str, Any]], start: str, item: str, person: str,
            open_doors: set[str]) -> str:
    """The PDDL problem: from `start`, bring `item` to `person`."""
    rooms = [n for n, i in knowledge.items() if i["kind"] == "room"]
    furniture = [n for n, i in knowledge.items() if i["kind"] == "furniture"]
    people = [n for n, i in knowledge.items() if i["kind"] == "person"]
    spots = [f"spot_{p}" for p in people]
    items = [n for n, i in knowledge.items() if i["kind"] == "object"]
    doors = [n for n, i in knowledge.items() if i["kind"] == "door"]
    init = ["(hand-empty)", f"(at {start})"]
    for f in furniture:
        init.append(f"(inside {f} {knowledge[f]['room']})")
    for p, s in zip(people, spots, strict=True):
        init += [f"(inside {s} {knowledge[p]['room']})", f"(person-at {p} {s})"]
    for o in items:
        info = knowledge[o]
        init.append(f"(in-room {o} {info['room']})")
        if info.get("on") in knowledge and knowledge[info["on"]]["kind"] == "furniture":
            init.append(f"(on {o} {info['on']})")
    for d in doors:
        a, b = knowledge[d]["rooms"][:2]
        init += [f"(joins {a} {b} {d})", f"(joins {b} {a} {d})"]
        if d in open_doors or knowledge[d].get("open"):
            init.append(f"(open {d})")
    objects = (" ".join(rooms + furniture + spots) + " - place\n    "
               + " ".join(items) + " - item\n    " + " ".join(people) + " - person\n    "
               + " ".join(doors) + " - door")
    return (f"(define (problem fetch-{item})\n  (:domain fetch)\n  (:objects\n    {objects})\n"
            f"  (:init\n    {' '.join(init)})\n  (:goal (has {person} {item})))\n")

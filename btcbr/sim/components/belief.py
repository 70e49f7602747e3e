"""`Belief`: what the robot knows — the knowledge base's names and places, and where it
believes each object is now (what `look`, `locate_kb` or its own hand told it).

Skills toward an object use the belief, never the true pose: a stale belief makes a grasp
close on nothing, as on a real robot.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from btcbr.sim.components.body import Body
from btcbr.sim.components.house import House
from btcbr.sim.world import Door, Furniture, Obj, Person, Room


class Belief:
    """`objects`: object name -> {pose (x, y, z), how it was learned, time, yaw}."""

    def __init__(self, house: House, body: Body) -> None:
        self.house = house
        self.body = body
        self.world = house.world
        self.objects: dict[str, dict[str, Any]] = {}
        self._known: tuple[tuple, Mapping[str, Mapping[str, Any]]] | None = None

    # -- names --------------------------------------------------------------------------------
    def resolve(self, name: Any, kinds: tuple[str, ...] | None = None) -> tuple[str, str] | None:
        """A world name, or an object type ("coke" -> coke_can), -> (kind, name)."""
        if not isinstance(name, str) or not name:
            return None
        name = name.strip()
        names = self.world.names()
        if name in names and (kinds is None or names[name] in kinds):
            return names[name], name
        if kinds is None or "object" in kinds:
            matches = [o.name for o in self.world.objects if o.type == name]
            if matches:
                believed = [m for m in matches if m in self.objects]
                return "object", (believed or matches)[0]
        return None

    def obj(self, name: str) -> Obj:
        return next(o for o in self.world.objects if o.name == name)

    def person(self, name: str) -> Person:
        return next(q for q in self.world.people if q.name == name)

    def furniture(self, name: str) -> Furniture:
        return next(f for f in self.world.furniture if f.name == name)

    def door(self, name: str) -> Door:
        return next(d for d in self.world.doors if d.name == name)

    def room(self, name: str) -> Room:
        return next(r for r in self.world.rooms if r.name == name)

    # -- places -------------------------------------------------------------------------------
    def true_xyz(self, name: str) -> tuple[float, float, float]:
        return self.house.body_pose(self.house.scene.objects[name])[0]

    def remember(self, name: str, pose: tuple[float, ...], how: str, yaw: float = 0.0) -> None:
        self.objects[name] = {"pose": tuple(round(v, 4) for v in pose), "how": how,
                              "time": self.house.time, "yaw": yaw}

    def forget(self, name: str) -> None:
        self.objects.pop(name, None)

    def believed_xy(self, kind: str, name: str) -> tuple[float, float] | None:
        """Where the robot thinks a thing is: objects from belief, the rest from the map."""
        if kind == "object":
            if name == self.body.held:
                return (self.body.pose[0], self.body.pose[1])
            b = self.objects.get(name)
            return None if b is None else (b["pose"][0], b["pose"][1])
        if kind == "person":
            return self.house.people_at[name]
        if kind == "furniture":
            return self.furniture(name).center
        if kind == "door":
            return self.door(name).at
        return self.room(name).center

    def kb_pose(self, kind: str, name: str) -> tuple[float, float, float]:
        """The knowledge base's location: where the world file puts it."""
        if kind == "object":
            o = self.obj(name)
            return (o.at[0], o.at[1], o.z)
        if kind == "person":
            pe = self.person(name)
            return (pe.at[0], pe.at[1], pe.height / 2)
        if kind == "furniture":
            f = self.furniture(name)
            return (f.center[0], f.center[1], f.top)
        if kind == "door":
            d = self.door(name)
            return (d.at[0], d.at[1], 1.0)
        r = self.room(name)
        return (r.center[0], r.center[1], 0.0)

    def xy(self, kind: str, name: str) -> tuple[float, float]:
        """The believed place, else the knowledge base's."""
        xy = self.believed_xy(kind, name)
        if xy is not None:
            return xy
        x, y, _ = self.kb_pose(kind, name)
        return (x, y)

    def knowledge(self) -> Mapping[str, Mapping[str, Any]]:
        """The Robot protocol's knowledge base: every name -> kind, type, room and more: the
        world file's (`World.knowledge()`: what any robot in this house knows), with what this
        robot has since seen or done to its things: one it saw, put down or threw is in the
        room and on (or in) what it rests on where it was left, one it handed over in that
        person's hand (`held_by`). (A book put on the desk was looked for on the shelf by the
        next command, a can thrown away fetched from the table.) A thing moved by someone
        else is where the robot last knew it: it has to look."""
        given = self.house.given
        if not self.objects and not given:
            return self.world.knowledge()
        key = (tuple((n, b["pose"]) for n, b in self.objects.items()), tuple(given.items()))
        if self._known is None or self._known[0] != key:
            self._known = (key, self._knowing(given))
        return self._known[1]

    def _knowing(self, given: Mapping[str, str]) -> Mapping[str, Mapping[str, Any]]:
        known = dict(self.world.knowledge())
        for name, b in self.objects.items():
            how, where = self.world.support(self.obj(name), b["pose"])
            known[name] = {**known[name], "room": self.world.room_at(*b["pose"][:2]),
                           "on": where if how else "", "held_by": ""}
        for name, person in given.items():
            known[name] = {**known[name], "room": known[person].get("room", ""), "on": "",
                           "held_by": person}
        return known

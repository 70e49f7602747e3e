"""`FakeRobot`: a kinematic, deterministic stand-in for the Robot protocol, for unit tests.

It keeps just enough state for the leaves' semantics to matter — a 2-D pose, what the gripper
holds, which objects have been located, door states, vacuumed rooms, the battery — and moves
in straight lines between known positions. The product and the end-to-end tests use
`btcbr.sim.PyBulletRobot`; this is for fast tests of the leaves, the compiler and the manager.

World: the same TOML house as PyBullet (`btcbr.sim.world.load_world`, `home.toml` by default),
flattened to 2-D: rooms are their rectangles, doors and openings the passages between them,
furniture stands at its centre, objects and people where the file puts them. `knowledge()`
returns what `World.knowledge()` says for PyBullet plus the live state (positions, door states);
pass `world={name: {...}}` to add or replace entries.

Semantics (what makes a skill fail without scripting):
- `plan_path` to an object fails `unknown_location` until `look` or `locate_kb` found it; paths
  run start -> the passages between the rooms on the way -> a standing pose 0.6 m from the
  target (a room's centre for a room);
- `follow_path` / `guide` stop `door_closed` in front of a closed door on the way; a path that
  does not start at the robot is `no_path`;
- grasping needs the object within reach (`Capabilities.reach_m` + 0.15 m) and an empty gripper;
  `handover` / `place` / `release` / `throw` need something held;
- `look` sees objects in the robot's room, or in a room joined to it by an open door or an
  opening (far field, up to 8 m), or within 1.5 m (near field); `listen` hears only the
  `sounds` given.

Scripted outcomes: `failures={"look": ["not_visible", None]}` — each start of that skill takes
the next entry (a reason fails that call, None lets it run normally); when the queue is empty the
skill behaves normally. Every skill takes at least MIN_TICKS ticks; precondition failures show
after one tick, scripted ones after the skill's usual duration (and change nothing). `calls`
logs every start as (skill, params), `cancelled` every cancel as (handle, skill). Running skills
live in `btcbr.core.jobs.Jobs`, the runner PyBullet's robot uses too.
"""

from __future__ import annotations

import itertools
import math
from collections import deque
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field, replace
from functools import cache
from pathlib import Path
from typing import Any

from btcbr.core.jobs import Jobs, SkillGen
from btcbr.core.robot import (
    REASONS,
    SKILLS,
    TICK_SECONDS,
    Capabilities,
    SkillStatus,
    State,
    WorldState,
)
from btcbr.sim.world import World, load_world

STAND_OFF = 0.6  # m: where the robot stands in front of a target
DEFAULT_SPEED = 0.5  # m/s
TURN_RATE = 90.0  # deg/s
SKILL_TICKS = 3  # ticks a non-motion skill takes
MIN_TICKS = 2  # the quickest skill still spans a tick boundary (so it can be preempted)
FAR_FIELD = 8.0  # m
NEAR_FIELD = 1.5  # m
HAND_OFF = 1.5  # m: people, surfaces, doors and things to push within this distance
THROW_RANGE = 2.0  # m

Pos = tuple[float, float]


def house(world: World) -> dict[str, dict[str, Any]]:
    """The fake's table of a loaded house: `World.knowledge()` plus 2-D positions and state."""
    table = {name: dict(info) for name, info in world.knowledge().items()}
    for r in world.rooms:
        table[r.name].update(bounds=r.rect, pos=r.center)
    for d in world.doors:
        table[d.name].update(pos=d.at, state="open" if d.open else "closed")
    for f in world.furniture:
        table[f.name].update(pos=f.center, height=f.top, receptacle=f.open_top)
    for o in world.objects:
        table[o.name].update(pos=o.at, on=o.on or "floor", fill=o.fill)
    for pe in world.people:
        table[pe.name].update(pos=pe.at)
    return table


def passages(world: World) -> list[tuple[str, str, Pos, str | None]]:
    """(room, room, point, door name or None for an opening) for every way between two rooms."""
    out: list[tuple[str, str, Pos, str | None]] = []
    for d in world.doors:
        out.append((d.rooms[0], d.rooms[1], d.at, d.name))
    for o in world.openings:
        rooms = [r.name for r in world.rooms if r.contains(*o.at)]
        if len(rooms) == 2:
            out.append((rooms[0], rooms[1], o.at, None))
    return out


@cache
def _loaded(path: str | None) -> World:
    return load_world(path)


#: The default house (home.toml) as the fake's table: what tests look positions up in.
HOUSE: dict[str, dict[str, Any]] = house(_loaded(None))


def near(name: str, dx: float = 0.0, dy: float = 0.0) -> Pos:
    """A point of the default house: where `name` is, moved by (dx, dy) metres."""
    x, y = HOUSE[name]["pos"]
    return (round(x + dx, 6), round(y + dy, 6))


@dataclass
class _Job:
    """One started skill: how long it runs, how it moves the robot, what it does at the end."""

    skill: str
    ticks: int = SKILL_TICKS
    waypoints: deque[Pos] = field(default_factory=deque)
    speed: float = DEFAULT_SPEED
    doors: bool = False  # stop in front of closed doors on the way
    companion: str | None = None  # a person who moves with the robot (guide)
    effect: Callable[[], dict[str, Any]] | None = None  # applied on success -> result
    failure: tuple[str, str] | None = None  # (reason, detail) to report at the end
    status: SkillStatus = field(default_factory=SkillStatus.running)


def _dist(a: Pos, b: Pos) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])


def _toward(a: Pos, b: Pos, stop_short: float) -> Pos:
    """The point `stop_short` metres before b on the line from a."""
    d = _dist(a, b)
    if d <= stop_short or d == 0.0:
        return a
    t = (d - stop_short) / d
    return (round(a[0] + (b[0] - a[0]) * t, 6), round(a[1] + (b[1] - a[1]) * t, 6))


class FakeRobot:
    """A kinematic Robot (see the module docstring). Deterministic: no randomness at all."""

    def __init__(self, world: Mapping[str, Mapping[str, Any]] | None = None, *,
                 house_path: str | Path | None = None,
                 failures: Mapping[str, Iterable[str | None]] | None = None,
                 capabilities: Capabilities | None = None,
                 sounds: Mapping[str, str] | None = None, start: str | Pos | None = None,
                 located: Iterable[str] = ()) -> None:
        loaded = _loaded(None if house_path is None else str(house_path))
        self.world: dict[str, dict[str, Any]] = house(loaded)
        for name, info in (world or {}).items():
            self.world[name] = {**self.world.get(name, {}), **info}
        self.passages = passages(loaded)
        self.failures = {k: deque(v) for k, v in (failures or {}).items()}
        self.caps = capabilities or Capabilities()
        self.sounds = dict(sounds or {})
        self.calls: list[tuple[str, dict[str, Any]]] = []
        self.cancelled: list[tuple[int, str]] = []  # (handle, skill) of every cancelled skill
        if start is None:  # where the world file starts the robot, facing as it says
            x, y, yaw = loaded.start
            self.pose: tuple[float, float, float] = (x, y, round(math.degrees(yaw), 3))
        else:
            x, y = self.world[start]["pos"] if isinstance(start, str) else start
            self.pose = (float(x), float(y), 0.0)
        self.held: str | None = None
        self.located: set[str] = set(located)
        self.battery = self.caps.battery
        self.vacuumed: set[str] = set()
        self.heard: list[str] = []
        self._time = 0.0
        self.jobs = Jobs()
        self._live: dict[int, _Job] = {}  # handle -> the fake's own record of the skill

    # -- the Robot protocol -----------------------------------------------------------------
    def start(self, skill: str, **params: Any) -> int:
        self.calls.append((skill, dict(params)))
        if skill not in SKILLS:
            job = _Job(skill, ticks=1, failure=("bad_parameter", f"no skill named {skill}"))
        else:
            try:
                job = getattr(self, f"_{skill}")(**params)
            except TypeError as exc:
                job = _Job(skill, ticks=1, failure=("bad_parameter", str(exc)))
            except _Refused as exc:
                job = _Job(skill, ticks=1, failure=(exc.reason, exc.detail))
            queue = self.failures.get(skill)
            scripted = queue.popleft() if queue else None
            if scripted is not None and job.failure is None:
                assert scripted in REASONS, scripted
                ticks = max(job.ticks, 1) if not job.waypoints else SKILL_TICKS
                job = _Job(skill, ticks=ticks, failure=(scripted, f"{REASONS[scripted]} "
                                                                  "(scripted)"))
        handle = self.jobs.start(skill, lambda: self._life(job), {})
        self._live[handle] = job
        return handle

    def _life(self, job: _Job) -> SkillGen:
        """A skill as the runner sees it: one step per tick until it has an outcome."""
        while True:
            yield
            self._step(job)
            if job.status.state is not State.RUNNING:
                return job.status

    def poll(self, handle: int) -> SkillStatus:
        return self.jobs.poll(handle)

    def cancel(self, handle: int) -> None:
        if self.jobs.poll(handle).state is State.RUNNING:
            self.jobs.cancel(handle)
            self.cancelled.append((handle, self._live[handle].skill))
            self._live[handle].waypoints.clear()

    def capabilities(self) -> Capabilities:
        return replace(self.caps, battery=self.battery)

    def knowledge(self) -> Mapping[str, Mapping[str, Any]]:
        return {name: dict(info) for name, info in self.world.items()}

    def world_state(self) -> WorldState:
        things = {n: i for n, i in self.world.items() if i["kind"] in ("object", "person")}
        kinds = {n: i["kind"] for n, i in self.world.items()}
        return WorldState(
            held=self.held,
            in_hand={n: i["on"] for n, i in things.items() if kinds.get(i.get("on")) == "person"},
            inside={n: i["on"] for n, i in things.items()
                    if self.world.get(i.get("on", ""), {}).get("receptacle")},
            on={n: i["on"] for n, i in things.items() if kinds.get(i.get("on")) == "furniture"
                and not self.world[i["on"]].get("receptacle")},
            doors={n: i["state"] for n, i in self.world.items() if i["kind"] == "door"},
            coverage={room: 1.0 for room in sorted(self.vacuumed)},
            rooms={n: self.room_of(tuple(i["pos"])) for n, i in things.items()},
            positions={n: (*i["pos"], 0.0) for n, i in things.items()},
            heard=tuple(self.heard), base=self.position, base_room=self.room_of(self.position))

    def advance(self) -> None:
        self._time = round(self._time + TICK_SECONDS, 9)
        self.jobs.step()

    @property
    def time(self) -> float:
        return self._time

    # -- queries for tests ------------------------------------------------------------------
    @property
    def position(self) -> Pos:
        return (self.pose[0], self.pose[1])

    def room_of(self, pos: Pos) -> str:
        """The room containing `pos`; the smallest one on a shared edge (as `World.room_at`)."""
        inside = []
        for name, info in self.world.items():
            if info.get("kind") == "room":
                x0, y0, x1, y1 = info["bounds"]
                if x0 <= pos[0] <= x1 and y0 <= pos[1] <= y1:
                    inside.append(((x1 - x0) * (y1 - y0), name))
        return min(inside)[1] if inside else ""

    def pos(self, name: str) -> Pos:
        if name == self.held:
            return self.position
        return tuple(self.world[name]["pos"])  # type: ignore[return-value]

    # -- stepping ---------------------------------------------------------------------------
    def _step(self, job: _Job) -> None:
        if job.waypoints and job.failure is None:
            self._move(job)
            if job.waypoints:
                return
        elif job.ticks > 1:
            job.ticks -= 1
            return
        if job.failure is not None:
            job.status = SkillStatus.failure(*job.failure)
            return
        result = job.effect() if job.effect is not None else {}
        job.status = SkillStatus.success(**result)

    def _move(self, job: _Job) -> None:
        budget = job.speed * TICK_SECONDS
        while budget > 1e-9 and job.waypoints:
            target = job.waypoints[0]
            door = self._door_at(target) if job.doors else None
            if door is not None and self.world[door].get("state") != "open":
                if _dist(self.position, target) <= STAND_OFF + 1e-6:
                    job.waypoints.clear()
                    job.failure = ("door_closed", f"{door} is closed")
                    return
                target = _toward(self.position, target, STAND_OFF)
            d = _dist(self.position, target)
            if d <= budget:
                self._set_position(target, facing=target)
                budget -= d
                if target == job.waypoints[0]:
                    job.waypoints.popleft()
            else:
                t = budget / d
                here = self.position
                step = (here[0] + (target[0] - here[0]) * t, here[1] + (target[1] - here[1]) * t)
                self._set_position(step, facing=target)
                budget = 0.0
        if job.companion is not None:
            self.world[job.companion]["pos"] = self.position

    def _set_position(self, pos: Pos, facing: Pos) -> None:
        """Move to `pos`, heading toward `facing` (the heading stays if already there)."""
        here, heading = self.position, self.pose[2]
        if _dist(here, facing) > 1e-9:
            heading = math.degrees(math.atan2(facing[1] - here[1], facing[0] - here[0]))
        self.pose = (round(pos[0], 6), round(pos[1], 6), round(heading, 3))

    def _door_at(self, pos: Pos) -> str | None:
        for name, info in self.world.items():
            if info.get("kind") == "door" and _dist(tuple(info["pos"]), pos) < 1e-6:
                return name
        return None

    # -- helpers ----------------------------------------------------------------------------
    def _known(self, name: str, *kinds: str) -> dict[str, Any]:
        info = self.world.get(name)
        if info is None or (kinds and info.get("kind") not in kinds):
            what = " or ".join(kinds) if kinds else "name"
            raise _Refused("unknown_target", f"no {what} '{name}' in this world")
        return info

    def _find(self, target: str) -> str | None:
        """A world name for a name or a type (objects and people first)."""
        if target in self.world:
            return target
        for name, info in self.world.items():
            if info.get("type") == target and info.get("kind") in ("object", "person"):
                return name
        return None

    def _standing(self, target: str, start: Pos) -> Pos:
        info = self.world[target]
        if info["kind"] == "room":
            return tuple(info["pos"])  # type: ignore[return-value]
        return _toward(start, self.pos(target), STAND_OFF)

    def _rooms_path(self, start: str) -> dict[str, list[tuple[Pos, str | None]]]:
        """Breadth-first from `start`: room -> the passages (point, door) to walk through."""
        ways: dict[str, list[tuple[Pos, str | None]]] = {start: []}
        todo = deque([start])
        while todo:
            room = todo.popleft()
            for a, b, point, door in self.passages:
                for here, there in ((a, b), (b, a)):
                    if here == room and there not in ways:
                        ways[there] = [*ways[room], (point, door)]
                        todo.append(there)
        return ways

    def _route(self, target: str) -> list[Pos]:
        """start -> the passages between the rooms on the way -> standing pose."""
        here = self.position
        points = [here]
        ways = self._rooms_path(self.room_of(here))
        for point, door in ways.get(self._room_of_name(target), []):
            if door != target:
                points.append(point)
        points.append(self._standing(target, points[-1]))
        return [(round(x, 6), round(y, 6)) for x, y in points]

    def _room_of_name(self, name: str) -> str:
        """Where the robot goes to reach `name`: a door from the side nearer the robot."""
        info = self.world[name]
        if info["kind"] == "room":
            return name
        if info["kind"] == "door":
            ways = self._rooms_path(self.room_of(self.position))
            sides = [r for r in info["rooms"] if r in ways]
            return min(sides, key=lambda r: len(ways[r])) if sides else info["room"]
        return self.room_of(self.pos(name))

    def _joined(self, a: str, b: str) -> bool:
        """Rooms a and b are one open door or opening apart."""
        return any({a, b} == {x, y} and (door is None or self.world[door]["state"] == "open")
                   for x, y, _, door in self.passages)

    def _within(self, name: str, limit: float, reason: str) -> None:
        d = _dist(self.position, self.pos(name))
        if d > limit + 1e-6:
            raise _Refused(reason, f"{name} is {d:.2f} m away (at most {limit:.2f} m)")

    def _motion(self, skill: str, points: list[Pos], speed: float = DEFAULT_SPEED,
                doors: bool = False, **kwargs: Any) -> _Job:
        waypoints = deque(points)
        while waypoints and _dist(waypoints[0], self.position) < 1e-9:
            waypoints.popleft()
        effect = kwargs.pop("effect", None) or (lambda: {"pose": self.pose})
        if not waypoints:
            return _Job(skill, ticks=MIN_TICKS, effect=effect, **kwargs)
        return _Job(skill, waypoints=waypoints, speed=speed, doors=doors, effect=effect,
                    **kwargs)

    def _reach(self) -> float:
        return self.caps.reach_m + 0.15

    # -- skills (names as in SKILLS, with a leading underscore) ------------------------------
    def _plan_path(self, target: str) -> _Job:
        self._known(target)
        if self.world[target]["kind"] == "object" and target not in self.located:
            raise _Refused("unknown_location", f"where {target} is now is not known: find it")
        path = self._route(target)
        length = sum(_dist(a, b) for a, b in itertools.pairwise(path))
        return _Job("plan_path", ticks=2, effect=lambda: {
            "path": list(path), "length": round(length, 6), "goal": path[-1]})

    def _follow_path(self, path: list[Any], speed: float = DEFAULT_SPEED) -> _Job:
        points = [(float(p[0]), float(p[1])) for p in path]
        if not points:
            raise _Refused("no_path", "the path is empty")
        if _dist(points[0], self.position) > 0.75:
            raise _Refused("no_path", "the path does not start where the robot is: plan again")
        if speed <= 0:
            raise _Refused("bad_parameter", f"speed {speed} is not positive")
        return self._motion("follow_path", points, speed=speed, doors=True)

    def _go_toward(self, target: str) -> _Job:
        self._known(target)
        return self._motion("go_toward", [self._standing(target, self.position)])

    def _go_between(self, a: str, b: str) -> _Job:
        self._known(a)
        self._known(b)
        pa, pb = self.pos(a), self.pos(b)
        return self._motion("go_between", [((pa[0] + pb[0]) / 2, (pa[1] + pb[1]) / 2)])

    def _drive(self, direction: str, distance: float) -> _Job:
        angles = {"forward": 0.0, "left": 90.0, "backward": 180.0, "right": -90.0}
        if direction not in angles or distance <= 0:
            raise _Refused("bad_parameter", f"cannot drive {direction} by {distance}")
        heading = self.pose[2]
        a = math.radians(heading + angles[direction])
        goal = (self.pose[0] + distance * math.cos(a), self.pose[1] + distance * math.sin(a))
        job = self._motion("drive", [goal])
        job.effect = self._keep_heading(heading, job.effect)
        return job

    def _keep_heading(self, heading: float, then: Callable[[], dict[str, Any]] | None
                      ) -> Callable[[], dict[str, Any]]:
        def effect() -> dict[str, Any]:
            self.pose = (self.pose[0], self.pose[1], heading)
            return then() if then else {"pose": self.pose}
        return effect

    def _turn(self, degrees: float) -> _Job:
        ticks = max(MIN_TICKS, math.ceil(abs(degrees) / (TURN_RATE * TICK_SECONDS)))

        def effect() -> dict[str, Any]:
            heading = (self.pose[2] + degrees + 180.0) % 360.0 - 180.0
            self.pose = (self.pose[0], self.pose[1], round(heading, 3))
            return {"pose": self.pose}
        return _Job("turn", ticks=ticks, effect=effect)

    def _face(self, target: str) -> _Job:
        self._known(target)
        there = self.pos(target)
        heading = math.degrees(math.atan2(there[1] - self.pose[1], there[0] - self.pose[0]))
        job = self._turn(((heading - self.pose[2] + 180.0) % 360.0) - 180.0)
        job.skill = "face"
        return job

    def _stop(self) -> _Job:
        for job in self._live.values():
            if job.waypoints and job.status.state is State.RUNNING:
                job.waypoints.clear()
                job.failure = ("timeout", "stopped")
        return _Job("stop", ticks=MIN_TICKS, effect=lambda: {"pose": self.pose})

    def _wait(self, seconds: float) -> _Job:
        if seconds < 0:
            raise _Refused("bad_parameter", f"cannot wait {seconds} s")
        return _Job("wait", ticks=max(MIN_TICKS, math.ceil(seconds / TICK_SECONDS - 1e-9)))

    def _go_along(self, target: str) -> _Job:
        info = self._known(target, "furniture", "room", "door")
        if info["kind"] == "room":
            x0, y0, x1, y1 = info["bounds"]
            return self._motion("go_along", [(x0 + 0.5, y0 + 0.5), (x1 - 0.5, y0 + 0.5)])
        x, y = self.pos(target)
        near = _toward(self.position, (x, y), STAND_OFF)
        side = (near[0] - x, near[1] - y)
        far = (x - side[1], y + side[0])
        return self._motion("go_along", [near, (round(far[0], 6), round(far[1], 6))])

    def _dock(self) -> _Job:
        def effect() -> dict[str, Any]:
            self.battery = 1.0
            return {"battery": self.battery}
        return self._motion("dock", self._route("dock")[:-1] + [self.pos("dock")],
                            doors=True, effect=effect)

    def _guide(self, person: str, target: str) -> _Job:
        self._known(person, "person")
        self._known(target)
        if _dist(self.position, self.pos(person)) > 2.0:
            raise _Refused("person_absent", f"{person} is not near the robot to follow it")
        return self._motion("guide", self._route(target), speed=0.3, doors=True,
                            companion=person)

    def _vacuum(self, room: str) -> _Job:
        info = self._known(room, "room")
        x0, y0, x1, y1 = info["bounds"]
        lanes, y, points = [], y0 + 0.4, []
        while y <= y1 - 0.4 + 1e-9:
            lanes.append(y)
            y += 0.8
        for i, lane in enumerate(lanes):
            xs = (x0 + 0.4, x1 - 0.4) if i % 2 == 0 else (x1 - 0.4, x0 + 0.4)
            points += [(xs[0], lane), (xs[1], lane)]
        if self.room_of(self.position) != room:
            points = self._route(room)[1:-1] + points

        def effect() -> dict[str, Any]:
            self.vacuumed.add(room)
            return {"coverage": 1.0}
        return self._motion("vacuum", points, doors=True, effect=effect)

    def _object(self, name: str) -> str:
        found = self._find(name)
        if found is None or self.world[found]["kind"] != "object":
            raise _Refused("unknown_target", f"no object '{name}' in this world")
        return found

    def _arm_plan(self, object: str, grasp: str = "pinch") -> _Job:
        obj = self._object(object)
        if obj not in self.located and obj != self.held:
            raise _Refused("unknown_location", f"where {obj} is now is not known: find it")
        self._within(obj, self._reach(), "out_of_reach")
        x, y = self.pos(obj)
        z = self.world.get(self.world[obj].get("on", ""), {}).get("height", 0.0) + 0.06
        joints = [round(0.1 * i + 0.01 * len(obj), 4) for i in range(7)]
        return _Job("arm_plan", effect=lambda: {"joints": joints,
                                                "grasp_pose": (x, y, z), "grasp": grasp})

    def _move_arm(self, pose: str) -> _Job:
        if pose not in ("stow", "ready", "carry", "present"):
            raise _Refused("bad_parameter", f"no arm pose '{pose}'")
        return _Job("move_arm")

    def _grasp_type(self, object: str) -> _Job:
        info = self.world[self._object(object)]
        grasp = {"cylinder": "cylinder", "box": "box", "sphere": "sphere"}.get(
            info.get("shape", ""), "pinch")
        return _Job("grasp_type", ticks=MIN_TICKS, effect=lambda: {"grasp": grasp})

    def _grasp_check(self, object: str, grasp: str, missing: str) -> str:
        if grasp not in ("cylinder", "box", "sphere", "pinch"):
            raise _Refused("bad_parameter", f"no grasp type '{grasp}'")
        if self.held is not None:
            raise _Refused("holding", f"already holding {self.held}")
        obj = self._object(object)
        if obj not in self.located:
            raise _Refused(missing, f"{obj} has not been seen")
        self._within(obj, self._reach(), "out_of_reach")
        return obj

    def _preshape(self, grasp: str, object: str) -> _Job:
        self._grasp_check(object, grasp, "not_visible")
        width = {"cylinder": 0.08, "box": 0.08, "sphere": 0.08, "pinch": 0.04}[grasp]
        return _Job("preshape", effect=lambda: {"width": width})

    def _grasp(self, object: str, grasp: str = "pinch") -> _Job:
        obj = self._grasp_check(object, grasp, "nothing_in_reach")

        def effect() -> dict[str, Any]:
            self.held = obj
            return {"held": obj}
        return _Job("grasp", effect=effect)

    def _verify_grasp(self) -> _Job:
        if self.held is None:
            raise _Refused("not_holding")
        held = self.held
        return _Job("verify_grasp", ticks=MIN_TICKS, effect=lambda: {"held": held})

    def _holding(self) -> str:
        if self.held is None:
            raise _Refused("not_holding")
        return self.held

    def _put(self, obj: str, pos: Pos, on: str) -> None:
        self.held = None
        self.world[obj]["pos"] = (round(pos[0], 6), round(pos[1], 6))
        self.world[obj]["on"] = on
        self.world[obj]["room"] = self.room_of(pos)

    def _handover(self, person: str, manner: str = "normally") -> _Job:
        if manner not in ("normally", "politely"):
            raise _Refused("bad_parameter", f"no hand-over manner '{manner}'")
        obj = self._holding()
        if person not in self.world or self.world[person]["kind"] != "person":
            raise _Refused("person_absent", f"no person '{person}' here")
        self._within(person, HAND_OFF, "out_of_reach")

        def effect() -> dict[str, Any]:
            self._put(obj, self.pos(person), person)
            return {"manner": manner}
        return _Job("handover", ticks=SKILL_TICKS * (2 if manner == "politely" else 1),
                    effect=effect)

    def _place(self, target: str) -> _Job:
        obj = self._holding()
        self._known(target, "furniture")
        self._within(target, HAND_OFF, "out_of_reach")

        def effect() -> dict[str, Any]:
            self._put(obj, self.pos(target), target)
            return {"pose": self.pos(obj)}
        return _Job("place", effect=effect)

    def _release(self) -> _Job:
        obj = self._holding()

        def effect() -> dict[str, Any]:
            self._put(obj, self.position, "floor")
            return {}
        return _Job("release", ticks=MIN_TICKS, effect=effect)

    def _throw(self, target: str) -> _Job:
        obj = self._holding()
        info = self._known(target, "furniture")
        self._within(target, THROW_RANGE, "out_of_reach")
        if not info.get("receptacle"):
            raise _Refused("bad_parameter", f"{target} is not a container to throw into")

        def effect() -> dict[str, Any]:
            self._put(obj, self.pos(target), target)
            return {"landed": True}
        return _Job("throw", effect=effect)

    def _door(self, skill: str, door: str, state: str) -> _Job:
        self._known(door, "door")
        self._within(door, HAND_OFF, "out_of_reach")

        def effect() -> dict[str, Any]:
            self.world[door]["state"] = state
            return {}
        return _Job(skill, ticks=SKILL_TICKS * 2, effect=effect)

    def _open_door(self, door: str) -> _Job:
        return self._door("open_door", door, "open")

    def _close_door(self, door: str) -> _Job:
        return self._door("close_door", door, "closed")

    def _shove(self, skill: str, object: str, distance: float, sign: float) -> _Job:
        obj = self._object(object)
        if distance <= 0:
            raise _Refused("bad_parameter", f"cannot move {obj} by {distance} m")
        self._within(obj, HAND_OFF, "out_of_reach")
        if not self.world[obj].get("pushable"):
            raise _Refused("blocked", f"{obj} will not slide")
        here, there = self.position, self.pos(obj)
        d = _dist(here, there) or 1.0
        new = (there[0] + sign * distance * (there[0] - here[0]) / d,
               there[1] + sign * distance * (there[1] - here[1]) / d)

        def effect() -> dict[str, Any]:
            self.world[obj]["pos"] = (round(new[0], 6), round(new[1], 6))
            return {"moved": distance}
        return _Job(skill, ticks=max(SKILL_TICKS, math.ceil(distance / 0.2 / TICK_SECONDS)),
                    effect=effect)

    def _push(self, object: str, distance: float) -> _Job:
        return self._shove("push", object, distance, +1.0)

    def _pull(self, object: str, distance: float) -> _Job:
        return self._shove("pull", object, distance, -1.0)

    def visible(self, field: str) -> list[str]:
        """Objects and people the head camera sees from here, nearest first."""
        here, mine = self.position, self.room_of(self.position)
        seen = []
        for name, info in self.world.items():
            if info.get("kind") not in ("object", "person") or name == self.held:
                continue
            there = self.pos(name)
            d = _dist(here, there)
            theirs = self.room_of(there)
            if field == "near":
                ok = d <= NEAR_FIELD
            else:
                ok = d <= FAR_FIELD and (theirs == mine or self._joined(mine, theirs))
            if ok:
                seen.append((round(d, 6), name))
        return [name for _, name in sorted(seen)]

    def _look(self, target: str, field: str = "far", where: str = "") -> _Job:
        if field not in ("far", "near"):
            raise _Refused("bad_parameter", f"no field '{field}'")
        visible = self.visible(field)
        matches = [n for n in visible if n == target or self.world[n].get("type") == target]
        if not matches:
            raise _Refused("not_visible", f"no {target} in the {field} field from here")
        found = matches[0]
        info = self.world[found]

        def effect() -> dict[str, Any]:
            self.located.add(found)
            x, y = self.pos(found)
            z = self.world.get(info.get("on", ""), {}).get("height", 0.0)
            return {"found": found, "type": info.get("type", ""),
                    "container": info.get("container", ""), "state": info.get("state", ""),
                    "pose": (x, y, z), "visible": visible}
        return _Job("look", ticks=2, effect=effect)

    def _locate_kb(self, target: str) -> _Job:
        found = self._find(target)
        if found is None:
            raise _Refused("unknown_target", f"the knowledge base has no '{target}'")

        def effect() -> dict[str, Any]:
            self.located.add(found)
            return {"found": found, "pose": self.pos(found),
                    "room": self._room_of_name(found)}
        return _Job("locate_kb", ticks=MIN_TICKS, effect=effect)

    def _inspect(self, kind: str, target: str = "") -> _Job:
        if kind == "obstacle":
            return _Job("inspect", ticks=2, effect=lambda: {"value": "clear"})
        if kind == "floor":
            self._known(target, "room")
            return _Job("inspect", ticks=2, effect=lambda: {
                "value": 1.0 if target in self.vacuumed else 0.0})
        if kind == "door":
            self._known(target, "door")
            return _Job("inspect", ticks=2, effect=lambda: {"value": self.world[target]["state"]})
        if kind in ("liquid", "stability"):
            obj = self._object(target)
            if obj != self.held and obj not in self.visible("near"):
                raise _Refused("not_visible", f"{obj} is not in the near field")
            info = self.world[obj]
            value = info.get("fill", 0.0) if kind == "liquid" else "stable"
            return _Job("inspect", ticks=2, effect=lambda: {"value": value})
        raise _Refused("bad_parameter", f"no inspection '{kind}'")

    def _listen(self, sound: str = "any") -> _Job:
        if sound == "voice":  # the user speaking the command, beside the robot
            return _Job("listen", ticks=1, effect=lambda: {"event": "voice", "direction": 0.0})
        heard = [s for s in sorted(self.sounds) if sound in ("any", s)]
        if not heard:
            return _Job("listen", ticks=10, failure=("not_heard", f"no {sound} was heard"))
        event = heard[0]

        def effect() -> dict[str, Any]:
            self.heard.append(event)
            return {"event": event, "direction": self.sounds[event]}
        return _Job("listen", ticks=5, effect=effect)


class _Refused(Exception):
    """A skill's precondition does not hold: the call fails after one tick with this reason."""

    def __init__(self, reason: str, detail: str = "") -> None:
        super().__init__(reason)
        assert reason in REASONS, reason
        self.reason = reason
        self.detail = detail or REASONS[reason]

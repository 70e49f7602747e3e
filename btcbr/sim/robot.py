"""`PyBulletRobot`: the `Robot` protocol in a PyBullet house (DIRECT mode, headless).

Clock: `advance()` moves the world on by one tick, `TICK_SECONDS` = 0.1 s = 24 physics steps
of 1/240 s. Skills are generators (see `btcbr.sim.skills`): `start` runs a skill up to its first
motion (checks and planning cost no simulated time), each `advance` resumes every running skill
once, then steps physics. Physics is stepped only while something dynamic can move (an object in
motion, the arm or base near an object, a push, a release); a resting house is skipped, which
changes nothing because resting bodies stay where they are.

The scene is built once per robot; `reset()` re-poses the robot, doors and people and puts fresh
copies of the loose objects where they rested (same body ids), so tests and the dashboard reuse
one robot and a run after a reset is bit-identical to one on a new robot. See btcbr.sim.faults.
"""

from __future__ import annotations

import math
import random
from collections.abc import Callable, Generator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from btcbr.core.robot import SKILLS, TICK_SECONDS, Capabilities, SkillStatus, State
from btcbr.sim import arm as panda
from btcbr.sim import camera
from btcbr.sim.faults import FaultInjector
from btcbr.sim.pb import p
from btcbr.sim.quiet import quiet
from btcbr.sim.scene import ARM_MOUNT, BASE_SIZE, CAMERA_MOUNT, build, door_pose, make_object
from btcbr.sim.skills import BadParam, Skills
from btcbr.sim.skills.base import wrap_angle
from btcbr.sim.snapshot import DoorView, Footprint, RobotView, RoomView, WorldSnapshot
from btcbr.sim.world import World, load_world

PHYSICS_STEPS_PER_TICK = 24  # 24 x 1/240 s = TICK_SECONDS
SETTLE_SECONDS = 0.5  # physics run at build time so every object rests before the state is saved

SkillGen = Generator[None, None, SkillStatus]


@dataclass
class _Task:
    skill: str
    gen: SkillGen | None
    status: SkillStatus


class PyBulletRobot(Skills):
    """A mobile manipulator in a house: kinematic base + fixed-base Panda + head camera."""

    def __init__(self, world_path: str | Path | None = None, seed: int = 0,
                 faults: str = "") -> None:
        self.world: World = load_world(world_path)
        self.faults = FaultInjector(faults, seed)
        with quiet():
            self.client = p.connect(p.DIRECT)
        self.scene = build(self.world, self.client)
        self.stats = {"physics_steps": 0, "camera_images": 0, "camera_seconds": 0.0,
                      "ticks": 0}
        self.frame_listeners: list[Callable[[camera.Frame], None]] = []  # see btcbr.sim.frames
        self._init_state(seed)
        self._place_robot()
        for _ in range(int(SETTLE_SECONDS * 240)):
            p.stepSimulation(physicsClientId=self.client)
        self._initial = {name: self.body_pose(body) for name, body in self.scene.objects.items()}
        self._closed = False
        self.reset(seed)  # a fresh robot starts exactly as a reset one does

    # -- state --------------------------------------------------------------------------------
    def _init_state(self, seed: int) -> None:
        w = self.world
        self.seed = seed
        self.rng = random.Random(seed)
        self.faults.reset(seed)
        self._time = 0.0
        self.pose = list(w.start)  # x, y, yaw (radians)
        self.battery = w.battery
        self.held: str | None = None
        self._held_rel: tuple[tuple[float, ...], tuple[float, ...]] | None = None
        self._held_cid: int | None = None
        self.given: dict[str, str] = {}  # object -> person who took it
        self.door_open = {d.name: (1.0 if d.open else 0.0) for d in w.doors}
        self.people_at = {pe.name: pe.at for pe in w.people}
        self.belief: dict[str, dict[str, Any]] = {}
        self.path: list[tuple[float, float]] = []
        self.plan_goal: tuple[float, float, float] | None = None
        self.arm_plans: dict[str, dict[str, Any]] = {}
        self.arm_pose = "stow"
        self.covered: dict[str, set[tuple[int, int]]] = {}
        self.coverage: dict[str, float] = {}
        self.said: list[str] = []
        self.heard: list[str] = []  # sounds the robot heard, oldest first
        self._settle = 0
        self._tasks: dict[int, _Task] = {}
        self._next_handle = 1

    def _place_robot(self) -> None:
        panda.set_joints(self.client, self.scene.arm, panda.POSES["stow"])
        panda.set_fingers(self.client, self.scene.arm, 0.02)
        self.set_base(*self.pose)
        panda.motors_off(self.client, self.scene.arm)

    def reset(self, seed: int | None = None, faults: str | None = None) -> None:
        """Back to the initial state (same scene, same body ids); a new seed / fault spec if
        given (else the current ones)."""
        if faults is not None:
            self.faults = FaultInjector(faults, self.seed if seed is None else seed)
        if self._held_cid is not None:
            p.removeConstraint(self._held_cid, physicsClientId=self.client)
        for task in self._tasks.values():
            if task.gen is not None:
                task.gen.close()
        self.forget_push()
        self._respawn()
        self._init_state(self.seed if seed is None else seed)
        for door in self.world.doors:
            self.pose_door(door.name, self.door_open[door.name])
        for person in self.world.people:
            self.move_person(person.name, *person.at)
        self._place_robot()
        self.grid().roadmap()  # the loaded house's, for its path plans (once: grids are kept)

    def _respawn(self) -> None:
        """Put the loose objects back where they rested after the build settle.

        Only they are recreated (static bodies and the robot are re-posed): Bullet keeps contact
        caches, pair filters and mass changes across `restoreState`, which made runs after a
        reset differ in the last bits from runs on a fresh robot. New bodies have no history.
        Removing in reverse order gives the same body ids back."""
        c = self.client
        for body in sorted(self.scene.objects.values(), reverse=True):
            self.hand_collides(body, True)  # pair filters outlive the body: undo ours first
            self.scene.names.pop(body, None)
            p.removeBody(body, physicsClientId=c)
        for o in self.world.objects:
            body = make_object(c, o)
            pos, orn = self._initial[o.name]
            p.resetBasePositionAndOrientation(body, pos, orn, physicsClientId=c)
            self.scene.objects[o.name] = body
            self.scene.names[body] = o.name

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            with quiet():
                p.disconnect(physicsClientId=self.client)

    def __enter__(self) -> PyBulletRobot:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- the Robot protocol -------------------------------------------------------------------
    @property
    def time(self) -> float:
        return self._time

    def capabilities(self) -> Capabilities:
        return Capabilities(battery=round(self.battery, 3))

    def knowledge(self) -> Mapping[str, Mapping[str, Any]]:
        w = self.world
        kb: dict[str, dict[str, Any]] = {}
        for r in w.rooms:
            kb[r.name] = {"kind": "room", "type": "room", "room": r.name, "rect": r.rect}
        for d in w.doors:
            kb[d.name] = {"kind": "door", "type": "door", "rooms": d.rooms, "room": d.rooms[0]}
        for f in w.furniture:
            kb[f.name] = {"kind": "furniture", "type": f.kind, "room": f.room,
                          "size": f.size, "container": "bin" if f.open_top else ""}
        for o in w.objects:
            kb[o.name] = {"kind": "object", "type": o.type, "room": o.room, "shape": o.shape,
                          "state": o.state, "container": o.container, "on": o.on,
                          "size": o.size, "trash": o.trash, "pushable": o.pushable,
                          "mass": o.mass}
        for pe in w.people:
            kb[pe.name] = {"kind": "person", "type": "person", "room": pe.room}
        return kb

    def start(self, skill: str, **params: Any) -> int:
        handle = self._next_handle
        self._next_handle += 1
        if skill not in SKILLS:
            status = SkillStatus.failure("bad_parameter", f"no skill '{skill}'")
            self._tasks[handle] = _Task(skill, None, status)
            return handle
        try:
            gen = getattr(self, f"skill_{skill}")(**params)
        except TypeError as exc:
            status = SkillStatus.failure("bad_parameter", f"{skill}: {exc}")
            self._tasks[handle] = _Task(skill, None, status)
            return handle
        task = _Task(skill, gen, SkillStatus.running())
        self._tasks[handle] = task
        self._resume(task)
        return handle

    def poll(self, handle: int) -> SkillStatus:
        task = self._tasks.get(handle)
        if task is None:
            return SkillStatus.failure("bad_parameter", f"no skill with handle {handle}")
        return task.status

    def cancel(self, handle: int) -> None:
        task = self._tasks.get(handle)
        if task is None or task.status.state is not State.RUNNING:
            return
        if task.gen is not None:
            task.gen.close()
            task.gen = None
        task.status = SkillStatus.failure("timeout", f"{task.skill} was cancelled")

    def cancel_all(self, skills: tuple[str, ...] | None = None, keep: int | None = None) -> None:
        for h, task in self._tasks.items():
            if h != keep and (skills is None or task.skill in skills):
                self.cancel(h)

    def running(self) -> tuple[str, ...]:
        return tuple(t.skill for t in self._tasks.values() if t.status.state is State.RUNNING)

    def advance(self) -> None:
        """One tick: every running skill makes one step, then physics runs if it must."""
        for task in list(self._tasks.values()):
            if task.status.state is State.RUNNING:
                self._resume(task)
        self.sync_held()
        self._physics()
        self.on_tick()
        self._time = round(self._time + TICK_SECONDS, 9)
        self.stats["ticks"] += 1

    def _resume(self, task: _Task) -> None:
        assert task.gen is not None
        try:
            next(task.gen)
        except StopIteration as stop:
            task.status = stop.value if isinstance(stop.value, SkillStatus) else (
                SkillStatus.success())
            task.gen = None
        except BadParam as exc:
            task.status = SkillStatus.failure("bad_parameter", f"{task.skill}: {exc}")
            task.gen = None

    def run(self, skill: str, max_seconds: float = 600.0, **params: Any) -> SkillStatus:
        """Start a skill and advance until it ends (for scripts and tests)."""
        h = self.start(skill, **params)
        deadline = self._time + max_seconds
        while self.poll(h).state is State.RUNNING:
            if self._time >= deadline:
                self.cancel(h)
                return SkillStatus.failure("timeout", f"{skill} ran over {max_seconds} s")
            self.advance()
        return self.poll(h)

    # -- physics ------------------------------------------------------------------------------
    def disturb(self, ticks: int = 10) -> None:
        """Something may set dynamic bodies moving: step physics for at least `ticks` ticks."""
        self._settle = max(self._settle, ticks)

    def _moving(self) -> bool:
        for name, body in self.scene.objects.items():
            if name == self.held or name in self.given:
                continue
            v, w = p.getBaseVelocity(body, physicsClientId=self.client)
            if v[0] * v[0] + v[1] * v[1] + v[2] * v[2] > 1e-4 or (
                    w[0] * w[0] + w[1] * w[1] + w[2] * w[2] > 1e-2):
                return True
        return False

    #: step physics every tick even when nothing can move (a baseline for bench/sim.py)
    always_step = False

    def _physics(self) -> None:
        if not self.always_step and self._settle <= 0 and not self._moving():
            return
        self._settle = max(0, self._settle - 1)
        q = panda.freeze(self.client, self.scene.arm)
        for _ in range(PHYSICS_STEPS_PER_TICK):
            panda.impose(self.client, self.scene.arm, q)
            self.sync_held()
            self.before_step()
            p.stepSimulation(physicsClientId=self.client)
        panda.impose(self.client, self.scene.arm, q)
        self.stats["physics_steps"] += PHYSICS_STEPS_PER_TICK
        self.sync_held()

    # -- posing -------------------------------------------------------------------------------
    def set_base(self, x: float, y: float, yaw: float) -> None:
        """Teleport the base (and the arm on it), carry the held object along."""
        self.pose = [x, y, wrap_angle(yaw)]
        q = p.getQuaternionFromEuler((0, 0, yaw))
        c = self.client
        p.resetBasePositionAndOrientation(self.scene.base, (x, y, BASE_SIZE[2] / 2 + 0.005), q,
                                          physicsClientId=c)
        ax, ay = self.to_world(ARM_MOUNT[0], ARM_MOUNT[1])
        p.resetBasePositionAndOrientation(self.scene.arm, (ax, ay, ARM_MOUNT[2]), q,
                                          physicsClientId=c)
        self.sync_held()

    def to_world(self, fx: float, fy: float) -> tuple[float, float]:
        """A point in the base frame (x forward, y left) -> world xy."""
        x, y, yaw = self.pose
        return (x + math.cos(yaw) * fx - math.sin(yaw) * fy,
                y + math.sin(yaw) * fx + math.cos(yaw) * fy)

    @property
    def eye(self) -> tuple[float, float, float]:
        ex, ey = self.to_world(CAMERA_MOUNT[0], CAMERA_MOUNT[1])
        return (ex, ey, CAMERA_MOUNT[2])

    @property
    def arm_base(self) -> tuple[float, float, float]:
        ax, ay = self.to_world(ARM_MOUNT[0], ARM_MOUNT[1])
        return (ax, ay, ARM_MOUNT[2])

    def sync_held(self) -> None:
        """Re-pose the held object rigidly with the hand (the fixed constraint agrees), and the
        objects people hold in their hands. Masses never change: a mass toggled to 0 and back
        leaves Bullet in a different state and would break bit-identical resets."""
        for obj, person in self.given.items():
            self.put_in_hand(obj, person)
        if self.held is None or self._held_rel is None:
            return
        pos, orn = panda.ee_pose(self.client, self.scene.arm)
        rp, ro = self._held_rel
        wp, wo = p.multiplyTransforms(pos, orn, rp, ro)
        body = self.scene.objects[self.held]
        p.resetBasePositionAndOrientation(body, wp, wo, physicsClientId=self.client)
        p.resetBaseVelocity(body, (0, 0, 0), (0, 0, 0), physicsClientId=self.client)

    def pose_door(self, name: str, fraction: float) -> None:
        door = next(d for d in self.world.doors if d.name == name)
        self.door_open[name] = fraction
        pos, orn = door_pose(door, fraction)
        p.resetBasePositionAndOrientation(self.scene.doors[name], pos, orn,
                                          physicsClientId=self.client)

    def move_person(self, name: str, x: float, y: float) -> None:
        person = next(pe for pe in self.world.people if pe.name == name)
        self.people_at[name] = (x, y)
        z = person.height / 2 if person.present else -10.0
        p.resetBasePositionAndOrientation(self.scene.people[name], (x, y, z), (0, 0, 0, 1),
                                          physicsClientId=self.client)
        for obj, holder in self.given.items():
            if holder == name:
                self.put_in_hand(obj, name)

    def put_in_hand(self, obj: str, person: str) -> None:
        """An object a person took stays in their hand (static), facing the robot."""
        pe = next(q for q in self.world.people if q.name == person)
        px, py = self.people_at[person]
        x, y, _ = self.pose
        d = math.hypot(x - px, y - py) or 1.0
        hx, hy = px + (x - px) / d * (pe.radius + 0.05), py + (y - py) / d * (pe.radius + 0.05)
        body = self.scene.objects[obj]
        p.resetBasePositionAndOrientation(body, (hx, hy, 1.0), (0, 0, 0, 1),
                                          physicsClientId=self.client)
        p.resetBaseVelocity(body, (0, 0, 0), (0, 0, 0), physicsClientId=self.client)

    def body_pose(self, body: int) -> tuple[tuple[float, float, float], tuple[float, ...]]:
        pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=self.client)
        return tuple(pos), tuple(orn)  # type: ignore[return-value]

    # -- the dashboard's map ------------------------------------------------------------------
    def snapshot(self) -> WorldSnapshot:
        w = self.world
        doors = []
        for d in w.doors:
            hx, hy = d.at
            half = d.width / 2
            gap = (((hx - half, hy), (hx + half, hy)) if d.axis == "x"
                   else ((hx, hy - half), (hx, hy + half)))
            (cx, cy, _), orn = self.body_pose(self.scene.doors[d.name])
            yaw = p.getEulerFromQuaternion(orn)[2]
            hw = (d.width - 0.02) / 2
            panel = ((cx - math.cos(yaw) * hw, cy - math.sin(yaw) * hw),
                     (cx + math.cos(yaw) * hw, cy + math.sin(yaw) * hw))
            doors.append(DoorView(d.name, gap, panel, self.door_open[d.name] >= 0.5))
        furniture = tuple(Footprint(f.name, "furniture", f.center[0], f.center[1], f.rect,
                                    z=f.top, room=f.room, detail=f.kind) for f in w.furniture)
        objects = []
        for o in w.objects:
            (x, y, z), _ = self.body_pose(self.scene.objects[o.name])
            sx, sy, _ = o.size
            objects.append(Footprint(o.name, "object", x, y,
                                     (x - sx / 2, y - sy / 2, x + sx / 2, y + sy / 2),
                                     radius=sx / 2 if o.shape != "box" else 0.0, z=z,
                                     room=w.room_at(x, y), detail=o.type))
        people = []
        for pe in w.people:
            x, y = self.people_at[pe.name]
            r = pe.radius
            people.append(Footprint(pe.name, "person", x, y, (x - r, y - r, x + r, y + r),
                                    radius=r, room=w.room_at(x, y), detail="person"))
        x, y, yaw = self.pose
        robot = RobotView(x, y, math.degrees(yaw), self.held, self.arm_pose,
                          round(self.battery, 3), self.running())
        return WorldSnapshot(
            w.name, self._time, w.bounds, tuple(RoomView(r.name, r.rect) for r in w.rooms),
            tuple(wall.rect for wall in w.walls), tuple(doors), furniture, tuple(objects),
            tuple(people), robot, tuple(self.path), tuple(self.said),
            tuple((n, b["pose"][0], b["pose"][1], b["how"]) for n, b in self.belief.items()))


__all__ = ["PyBulletRobot"]

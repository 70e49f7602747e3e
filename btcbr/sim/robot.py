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
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from btcbr.core.jobs import Jobs, Skill
from btcbr.core.robot import SKILLS, TICK_SECONDS, Capabilities, SkillStatus, State, WorldState
from btcbr.sim import arm as panda
from btcbr.sim import camera
from btcbr.sim.components.arm import HIGHEST_GRASP, LOWEST_GRASP, Arm
from btcbr.sim.components.base import Base
from btcbr.sim.components.belief import Belief
from btcbr.sim.components.body import Body
from btcbr.sim.components.house import House, Pose
from btcbr.sim.components.perception import Perception
from btcbr.sim.components.planner import Path as PlannedPath
from btcbr.sim.components.planner import Planner
from btcbr.sim.faults import FaultInjector
from btcbr.sim.pb import p
from btcbr.sim.quiet import quiet
from btcbr.sim.scene import build, make_object
from btcbr.sim.skills import SKILL_SETS, Parts
from btcbr.sim.snapshot import DoorView, Footprint, RobotView, RoomView, WorldSnapshot
from btcbr.sim.world import Furniture, World, load_world

PHYSICS_STEPS_PER_TICK = 24  # 24 x 1/240 s = TICK_SECONDS
SETTLE_SECONDS = 0.5  # physics run at build time so every object rests before the state is saved


class PyBulletRobot:
    """A mobile manipulator in a house: kinematic base + fixed-base Panda + head camera.

    It composes its parts (`btcbr.sim.components`: house, body, belief, planner, base, arm,
    perception, jobs), rebuilt on every reset, and the skill sets written against them; the
    Robot protocol's methods delegate to them."""

    def __init__(self, world_path: str | Path | None = None, seed: int = 0,
                 faults: str = "") -> None:
        self.world: World = load_world(world_path)
        self.faults = FaultInjector(faults, seed)
        with quiet():
            self.client: int = p.connect(p.DIRECT)
        self.scene = build(self.world, self.client)
        self.stats: dict[str, float] = {"physics_steps": 0, "camera_images": 0,
                                        "camera_seconds": 0.0, "ticks": 0}
        self.frame_listeners: list[Callable[[camera.Frame], None]] = []  # btcbr.sim.frames
        self._compose(seed)
        self._place_robot()
        for _ in range(int(SETTLE_SECONDS * 240)):
            p.stepSimulation(physicsClientId=self.client)
        self._initial = {name: self.house.body_pose(body)
                         for name, body in self.scene.objects.items()}
        self._closed = False
        self.reset(seed)  # a fresh robot starts exactly as a reset one does

    # -- the parts ----------------------------------------------------------------------------
    def _compose(self, seed: int) -> None:
        """Fresh parts in their initial state, and the skill table over them."""
        self.seed = seed
        self.rng = random.Random(seed)
        self.faults.reset(seed)
        self.house = House(self.scene, self.stats)
        self.body = Body(self.house)
        self.beliefs = Belief(self.house, self.body)
        self.planner = Planner(self.house, self.body, self.beliefs)
        self.base = Base(self.house, self.body)
        self.arm = Arm(self.house, self.body, self.beliefs)
        self.perception = Perception(self.house, self.body, self.beliefs, self.frame_listeners)
        self.jobs = Jobs()
        parts = Parts(self.house, self.body, self.beliefs, self.planner, self.base, self.arm,
                      self.perception, self.jobs, self.faults, self.rng)
        sets = [make(parts) for make in SKILL_SETS]
        self._skills: dict[str, Skill] = {
            name: getattr(s, f"skill_{name}") for name in SKILLS for s in sets
            if hasattr(s, f"skill_{name}")}

    def _place_robot(self) -> None:
        panda.set_joints(self.client, self.scene.arm, panda.POSES["stow"])
        panda.set_fingers(self.client, self.scene.arm, 0.02)
        self.body.set_base(*self.body.pose)
        panda.motors_off(self.client, self.scene.arm)

    def reset(self, seed: int | None = None, faults: str | None = None) -> None:
        """Back to the initial state (same scene, same body ids); a new seed / fault spec if
        given (else the current ones)."""
        if faults is not None:
            self.faults = FaultInjector(faults, self.seed if seed is None else seed)
        self.body.forget_held()
        self.jobs.close()
        self.base.unpin()
        self._respawn()
        self._compose(self.seed if seed is None else seed)
        for door in self.world.doors:
            self.house.pose_door(door.name, self.house.door_open[door.name])
        for person in self.world.people:
            self.house.move_person(person.name, *person.at, facing=self.body.xy)
        self._place_robot()
        self.planner.grid().roadmap()  # the loaded house's, for its path plans (grids are kept)

    def _respawn(self) -> None:
        """Put the loose objects back where they rested after the build settle.

        Only they are recreated (static bodies and the robot are re-posed): Bullet keeps contact
        caches, pair filters and mass changes across `restoreState`, which made runs after a
        reset differ in the last bits from runs on a fresh robot. New bodies have no history.
        Removing in reverse order gives the same body ids back."""
        c = self.client
        for body in sorted(self.scene.objects.values(), reverse=True):
            self.body.hand_collides(body, True)  # pair filters outlive the body: undo ours first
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
        return self.house.time

    def capabilities(self) -> Capabilities:
        return Capabilities(battery=round(self.body.battery, 3), lowest_top_m=LOWEST_GRASP + 0.01,
                            highest_m=HIGHEST_GRASP)

    def knowledge(self) -> Mapping[str, Mapping[str, Any]]:
        return self.beliefs.knowledge()

    def world_state(self) -> WorldState:
        return self.perception.world_state()

    def start(self, skill: str, **params: Any) -> int:
        return self.jobs.start(skill, self._skills.get(skill), params)

    def poll(self, handle: int) -> SkillStatus:
        return self.jobs.poll(handle)

    def cancel(self, handle: int) -> None:
        self.jobs.cancel(handle)

    def running(self) -> tuple[str, ...]:
        return self.jobs.running()

    def advance(self) -> None:
        """One tick: every running skill makes one step, then physics runs if it must."""
        self.jobs.step()
        self.body.sync_held()
        self._physics()
        self.base.charge()
        self.house.time = round(self.house.time + TICK_SECONDS, 9)
        self.stats["ticks"] += 1

    def run(self, skill: str, max_seconds: float = 600.0, **params: Any) -> SkillStatus:
        """Start a skill and advance until it ends (for scripts and tests)."""
        h = self.start(skill, **params)
        deadline = self.time + max_seconds
        while self.poll(h).state is State.RUNNING:
            if self.time >= deadline:
                self.cancel(h)
                return SkillStatus.failure("timeout", f"{skill} ran over {max_seconds} s")
            self.advance()
        return self.poll(h)

    # -- physics ------------------------------------------------------------------------------
    #: step physics every tick even when nothing can move (a baseline for bench/sim.py)
    always_step = False

    def _physics(self) -> None:
        if not self.always_step and not self.house.must_step(self.body.held):
            return
        self.house.stepped()
        q = panda.freeze(self.client, self.scene.arm)
        for _ in range(PHYSICS_STEPS_PER_TICK):
            panda.impose(self.client, self.scene.arm, q)
            self.body.sync_held()
            self.base.before_step()
            p.stepSimulation(physicsClientId=self.client)
        panda.impose(self.client, self.scene.arm, q)
        self.stats["physics_steps"] += PHYSICS_STEPS_PER_TICK
        self.body.sync_held()

    # -- the state, for tests, tools and the dashboard ----------------------------------------
    @property
    def pose(self) -> list[float]:
        return self.body.pose

    @property
    def held(self) -> str | None:
        return self.body.held

    @property
    def battery(self) -> float:
        return self.body.battery

    @battery.setter
    def battery(self, level: float) -> None:
        self.body.battery = level

    @property
    def said(self) -> list[str]:
        return self.body.said

    @property
    def belief(self) -> dict[str, dict[str, Any]]:
        return self.beliefs.objects

    @property
    def given(self) -> dict[str, str]:
        return self.house.given

    @property
    def people_at(self) -> dict[str, tuple[float, float]]:
        return self.house.people_at

    @property
    def door_open(self) -> dict[str, float]:
        return self.house.door_open

    @property
    def coverage(self) -> dict[str, float]:
        return self.house.coverage

    @property
    def covered(self) -> dict[str, set[tuple[int, int]]]:
        return self.house.covered

    @property
    def path(self) -> PlannedPath:
        return self.planner.path

    @property
    def eye(self) -> tuple[float, float, float]:
        return self.body.eye

    def set_base(self, x: float, y: float, yaw: float) -> None:
        self.body.set_base(x, y, yaw)

    def body_pose(self, body: int) -> Pose:
        return self.house.body_pose(body)

    def pose_door(self, name: str, fraction: float) -> None:
        self.house.pose_door(name, fraction)

    def move_person(self, name: str, x: float, y: float) -> None:
        self.house.move_person(name, x, y, self.body.xy)

    def furniture(self, name: str) -> Furniture:
        return self.beliefs.furniture(name)

    def resolve(self, name: Any, kinds: tuple[str, ...] | None = None) -> tuple[str, str] | None:
        return self.beliefs.resolve(name, kinds)

    def believed_xy(self, kind: str, name: str) -> tuple[float, float] | None:
        return self.beliefs.believed_xy(kind, name)

    def true_xyz(self, name: str) -> tuple[float, float, float]:
        return self.beliefs.true_xyz(name)

    def plan(self, kind: str, name: str, xy: tuple[float, float],
             ignore: tuple[str, ...] = ()) -> tuple[PlannedPath | None, str]:
        return self.planner.plan(kind, name, xy, ignore)

    def docked(self) -> bool:
        return self.base.docked()

    def capture(self, field: camera.Field) -> camera.Frame:
        return self.perception.capture(field)

    def visible_names(self, frame: camera.Frame) -> list[str]:
        return self.perception.visible_names(frame)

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
        robot = RobotView(x, y, math.degrees(yaw), self.held, self.body.arm_pose,
                          round(self.battery, 3), self.running())
        return WorldSnapshot(
            w.name, self.time, w.bounds, tuple(RoomView(r.name, r.rect) for r in w.rooms),
            tuple(wall.rect for wall in w.walls), tuple(doors), furniture, tuple(objects),
            tuple(people), robot, tuple(self.path), tuple(self.said),
            tuple((n, b["pose"][0], b["pose"][1], b["how"]) for n, b in self.belief.items()))


__all__ = ["PyBulletRobot"]

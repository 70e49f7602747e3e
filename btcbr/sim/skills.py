"""Every skill of `btcbr.nodes.robot.SKILLS`, as a generator the robot resumes once per tick.

A skill's code up to its first `yield` runs inside `start` (checks, planning: no simulated
time); each later `yield` is one tick of motion. It returns a `SkillStatus`. The robot state it
uses (pose, belief, held object, doors, people) lives on `PyBulletRobot`; this mixin only acts.

Perception-based: `look` detects with the head camera; `plan_path`/`arm_plan` toward an object use
the robot's belief (what `look`/`locate_kb` recorded), never the true pose.
"""

from __future__ import annotations

import math
import time
from collections.abc import Generator
from dataclasses import replace
from typing import Any

import numpy as np

from btcbr.nodes.robot import TICK_SECONDS, SkillStatus, State
from btcbr.sim import arm as panda
from btcbr.sim import camera
from btcbr.sim.grid import Grid, path_length, rect_distance
from btcbr.sim.pb import p
from btcbr.sim.scene import BASE_SIZE, EE_LINK, FINGERS

Gen = Generator[None, None, SkillStatus]
DT = TICK_SECONDS
INFLATION = 0.33  # base half-diagonal + a little: a free cell is a safe centre
CLEARANCE = 0.02  # the base must keep this far from anything static
TURN_RATE = 1.5  # rad/s
DEFAULT_SPEED = 0.5  # m/s
ROBOT_RADIUS = math.hypot(BASE_SIZE[0], BASE_SIZE[1]) / 2
REACH = 0.65  # from the arm's base, horizontally
MANNERS = {  # handover: approach distance (m, centre to person), base speed, arm speed, words
    "normally": (0.65, 0.3, 1.2, "Here you are: your {thing}."),
    "politely": (0.9, 0.15, 0.6,
                 "Excuse me, {person}. I have brought your {thing}; please take it whenever "
                 "you are ready."),
}
PREGRASP_RISE = 0.1  # the pre-grasp pose is this far above the grasp pose
GRASP_DEPTH = {"cylinder": 0.03, "box": 0.04, "sphere": 0.02, "pinch": 0.015}


class BadParam(Exception):
    """A skill parameter that cannot be used (becomes reason bad_parameter)."""


def _num(value: Any, name: str, default: float | None = None) -> float:
    if value is None or value == "":
        if default is None:
            raise BadParam(f"missing {name}")
        return default
    try:
        return float(value)
    except (TypeError, ValueError):
        raise BadParam(f"{name} = {value!r} is not a number") from None


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


class Skills:
    """The skill generators; mixed into `PyBulletRobot`."""

    # these are provided by PyBulletRobot
    world: Any
    scene: Any
    client: int
    faults: Any
    rng: Any
    pose: list[float]
    held: str | None
    belief: dict[str, dict[str, Any]]
    stats: dict[str, Any]

    # == names and places =======================================================================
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
                believed = [m for m in matches if m in self.belief]
                return "object", (believed or matches)[0]
        return None

    def obj(self, name: str) -> Any:
        return next(o for o in self.world.objects if o.name == name)

    def person(self, name: str) -> Any:
        return next(q for q in self.world.people if q.name == name)

    def furniture(self, name: str) -> Any:
        return next(f for f in self.world.furniture if f.name == name)

    def door(self, name: str) -> Any:
        return next(d for d in self.world.doors if d.name == name)

    def room(self, name: str) -> Any:
        return next(r for r in self.world.rooms if r.name == name)

    def true_xyz(self, name: str) -> tuple[float, float, float]:
        return self.body_pose(self.scene.objects[name])[0]  # type: ignore[attr-defined]

    def remember(self, name: str, pose: tuple[float, float, float], how: str,
                 yaw: float = 0.0) -> None:
        self.belief[name] = {"pose": tuple(round(v, 4) for v in pose), "how": how,
                             "time": self.time, "yaw": yaw}  # type: ignore[attr-defined]

    def believed_xy(self, kind: str, name: str) -> tuple[float, float] | None:
        """Where the robot thinks a thing is: objects from belief, the rest from the map."""
        if kind == "object":
            if name == self.held:
                return (self.pose[0], self.pose[1])
            b = self.belief.get(name)
            return None if b is None else (b["pose"][0], b["pose"][1])
        if kind == "person":
            return self.people_at[name]  # type: ignore[attr-defined]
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

    # == the occupancy grid ======================================================================
    def obstacles(self, ignore: tuple[str, ...] = ()) -> list[tuple[float, float, float, float]]:
        """Footprints the base must avoid now: walls, doors, furniture, people, floor objects."""
        c = self.client
        rects = [wall.rect for wall in self.world.walls]
        for body in self.scene.doors.values():
            lo, hi = p.getAABB(body, physicsClientId=c)
            rects.append((lo[0], lo[1], hi[0], hi[1]))
        for f in self.world.furniture:
            if not f.floor and f.name not in ignore:
                rects.append(f.rect)
        for pe in self.world.people:
            if pe.present and pe.name not in ignore:
                x, y = self.people_at[pe.name]  # type: ignore[attr-defined]
                rects.append((x - pe.radius, y - pe.radius, x + pe.radius, y + pe.radius))
        for name, body in self.scene.objects.items():
            if name == self.held or name in self.given or name in ignore:  # type: ignore
                continue
            lo, hi = p.getAABB(body, physicsClientId=c)
            if lo[2] < 0.1:
                rects.append((lo[0], lo[1], hi[0], hi[1]))
        rects.extend(f.rect for f in self.world.forbidden)
        return rects

    def grid(self, ignore: tuple[str, ...] = (), open_doors: bool = False) -> Grid:
        obstacles = self.obstacles(ignore)
        if open_doors:
            closed = {self.scene.doors[n] for n, f in self.door_open.items()  # type: ignore
                      if f < 0.5}
            keep = []
            for body in closed:
                lo, hi = p.getAABB(body, physicsClientId=self.client)
                keep.append((lo[0], lo[1], hi[0], hi[1]))
            obstacles = [r for r in obstacles if r not in keep]
        return Grid.build(self.world.bounds, [r.rect for r in self.world.rooms], obstacles,
                          INFLATION)

    def goal_region(self, g: Grid, kind: str, name: str,
                    xy: tuple[float, float]) -> tuple[np.ndarray, tuple[float, float], float]:
        """Cells where the robot may stand to act on the target, the point to aim at, slack."""
        xs, ys = g.centres()
        free = ~g.blocked
        if kind == "object":
            o = self.obj(name)
            d = np.hypot(xs - xy[0], ys - xy[1])
            lo, hi = (0.42, 0.62) if o.on else (o.size[0] / 2 + 0.3, o.size[0] / 2 + 0.6)
            ring = free & (d >= lo) & (d <= hi)
            if o.on and ring.any():  # as close as the furniture lets the base come
                ring &= d <= d[ring].min() + 0.06
            return ring, xy, hi
        if kind == "person":
            d = np.hypot(xs - xy[0], ys - xy[1])
            return free & (d >= 0.75) & (d <= 1.25), xy, 1.25
        if kind == "furniture":
            f = self.furniture(name)
            if f.floor:
                d = np.hypot(xs - xy[0], ys - xy[1])
                return free & (d <= 0.08), xy, 0.08
            d = rect_distance(xs, ys, f.rect)
            reach = max(f.size[0], f.size[1]) / 2
            return free & (d >= 0.3) & (d <= 0.55), xy, 0.55 + reach
        if kind == "door":
            door = self.door(name)
            d = np.hypot(xs - xy[0], ys - xy[1])
            here = self.world.room_at(self.pose[0], self.pose[1])
            side = np.ones_like(free)
            if here in door.rooms:
                normal = ys - xy[1] if door.axis == "x" else xs - xy[0]
                r = self.room(here)
                sign = 1 if (r.center[1] > xy[1] if door.axis == "x" else r.center[0] > xy[0]) \
                    else -1
                side = normal * sign > 0
            return free & side & (d >= 0.6) & (d <= 1.0), xy, 1.0
        r = self.room(name)
        x0, y0, x1, y1 = r.rect
        inside = free & (xs > x0) & (xs < x1) & (ys > y0) & (ys < y1)
        if not inside.any():
            return inside, xy, 0.0
        d = np.hypot(xs - xy[0], ys - xy[1])
        best = d[inside].min()
        return inside & (d <= best + 0.3), xy, best + 0.3

    def plan(self, kind: str, name: str, xy: tuple[float, float],
             ignore: tuple[str, ...] = ()) -> tuple[list[tuple[float, float]] | None, str]:
        """A* to the target's standing region: (path, blocking closed door or "")."""
        start = (self.pose[0], self.pose[1])
        for open_doors in (False, True):
            g = self.grid(ignore, open_doors)
            goals, aim, slack = self.goal_region(g, kind, name, xy)
            if not goals.any():
                continue
            raw = g.astar(start, goals, aim, slack)
            if raw is not None:
                if open_doors:
                    doors = self.doors_crossed(g.smooth(raw)) or self.doors_crossed(raw)
                    return None, doors[0] if doors else "a closed door"
                return g.smooth(raw), ""
        return None, ""

    def open_heading(self, at: tuple[float, float], prefer: float) -> float:
        """The heading with the most free floor ahead (up to 2.5 m), nearest `prefer` on ties."""
        g = self.grid()
        best = (-1.0, 0.0, prefer)
        for k in range(16):
            yaw = prefer + k * math.pi / 8
            free = 0.0
            while free < 2.5 and g.free(at[0] + math.cos(yaw) * (free + 0.1),
                                        at[1] + math.sin(yaw) * (free + 0.1)):
                free += 0.1
            score = (round(free, 1), -abs(_wrap(yaw - prefer)), yaw)
            if score > best:
                best = score
        return _wrap(best[2])

    def doors_crossed(self, path: list[tuple[float, float]]) -> list[str]:
        """Closed doors whose panels a path crosses (the panel grown by the robot's radius)."""
        out = []
        for name, frac in self.door_open.items():  # type: ignore[attr-defined]
            if frac >= 0.5:
                continue
            lo, hi = p.getAABB(self.scene.doors[name], physicsClientId=self.client)
            r = (lo[0] - 0.2, lo[1] - 0.2, hi[0] + 0.2, hi[1] + 0.2)
            for a, b in zip(path, path[1:], strict=False):
                n = max(2, int(math.dist(a, b) / 0.05))
                if any(r[0] <= a[0] + (b[0] - a[0]) * k / n <= r[2]
                       and r[1] <= a[1] + (b[1] - a[1]) * k / n <= r[3] for k in range(n + 1)):
                    out.append(name)
                    break
        return out

    # == base motion =============================================================================
    def clearance(self, ignore: tuple[int, ...] = ()) -> tuple[str, float] | None:
        """The nearest thing closer than CLEARANCE to the base, or None if clear."""
        c = self.client
        lo, hi = p.getAABB(self.scene.base, physicsClientId=c)
        m = CLEARANCE + 0.01
        hits = p.getOverlappingObjects((lo[0] - m, lo[1] - m, 0.0), (hi[0] + m, hi[1] + m, hi[2]),
                                       physicsClientId=c) or []
        skip = {self.scene.base, self.scene.arm, self.scene.floor, *ignore}
        if self.held is not None:
            skip.add(self.scene.objects[self.held])
        for body in {b for b, _ in hits} - skip:
            if body in self.scene.furniture.values() and self.scene.names[body] in {
                    f.name for f in self.world.furniture if f.floor}:
                continue
            pts = p.getClosestPoints(self.scene.base, body, CLEARANCE, physicsClientId=c)
            if pts:
                return self.scene.names.get(body, "a wall"), min(q[8] for q in pts)
        return None

    def turn_to(self, yaw: float, rate: float = TURN_RATE) -> Generator[None, None, None]:
        while True:
            diff = _wrap(yaw - self.pose[2])
            if abs(diff) < 1e-3:
                return
            step = max(-rate * DT, min(rate * DT, diff))
            self.set_base(self.pose[0], self.pose[1], self.pose[2] + step)  # type: ignore
            self.drain(0.0002)
            yield

    def drive_to(self, x: float, y: float, speed: float, ignore: tuple[int, ...] = (),
                 sideways: bool = False) -> Generator[None, None, str | None]:
        """Straight to (x, y) keeping the heading; returns the name of what blocked, if any."""
        while True:
            cx, cy, yaw = self.pose
            d = math.hypot(x - cx, y - cy)
            if d < 1e-4:
                return None
            step = min(d, speed * DT)
            nx, ny = cx + (x - cx) / d * step, cy + (y - cy) / d * step
            self.set_base(nx, ny, yaw)  # type: ignore[attr-defined]
            hit = self.clearance(ignore)
            if hit is not None:
                self.set_base(cx, cy, yaw)  # type: ignore[attr-defined]
                return hit[0]
            self.drain(0.001 * step)
            self.near_dynamic()
            yield

    def near_dynamic(self) -> None:
        """Moving close to a loose object: let physics run so contacts are real."""
        x, y, _ = self.pose
        for name, body in self.scene.objects.items():
            if name == self.held:
                continue
            (ox, oy, oz), _ = self.body_pose(body)  # type: ignore[attr-defined]
            if oz < 0.5 and math.hypot(ox - x, oy - y) < ROBOT_RADIUS + 0.4:
                self.disturb(3)  # type: ignore[attr-defined]
                return

    def follow(self, path: list[tuple[float, float]], speed: float,
               ignore: tuple[int, ...] = (), on_step: Any = None
               ) -> Generator[None, None, tuple[str, str] | None]:
        """Drive a path (turn, then straight, per leg); returns (reason, detail) on failure."""
        for k, (wx, wy) in enumerate(path):
            x, y, _ = self.pose
            if math.hypot(wx - x, wy - y) < 0.02:
                continue
            doors = self.doors_crossed([(x, y), *path[k:]])
            if doors:
                return "door_closed", f"{doors[0]} is closed"
            yield from self.turn_to(math.atan2(wy - y, wx - x))
            blocker = None
            gen = self.drive_to(wx, wy, speed, ignore)
            while True:
                try:
                    next(gen)
                except StopIteration as stop:
                    blocker = stop.value
                    break
                if on_step is not None:
                    on_step()
                yield
            if blocker is not None:
                return "path_blocked", f"{blocker} is in the way at ({self.pose[0]:.2f}, " \
                                       f"{self.pose[1]:.2f})"
        return None

    def drain(self, amount: float) -> None:
        self.battery = max(0.0, self.battery - amount)  # type: ignore[attr-defined]

    def pose_result(self) -> tuple[float, float, float]:
        x, y, yaw = self.pose
        return (round(x, 4), round(y, 4), round(math.degrees(yaw), 2))

    # == arm motion ==============================================================================
    def move_joints(self, goal: tuple[float, ...], speed: float = panda.JOINT_SPEED
                    ) -> Generator[None, None, None]:
        c, a = self.client, self.scene.arm
        for q in panda.motion(panda.joints(c, a), goal, DT, speed):
            panda.set_joints(c, a, q)
            self.sync_held()  # type: ignore[attr-defined]
            if self.hand_near_objects():
                self.disturb(4)  # type: ignore[attr-defined]
            self.drain(0.0002)
            yield

    def move_fingers(self, width: float) -> Generator[None, None, None]:
        c, a = self.client, self.scene.arm
        start = panda.fingers(c, a)
        n = max(1, math.ceil(abs(width - start) / 0.01))
        for k in range(1, n + 1):
            panda.set_fingers(c, a, start + (width - start) * k / n)
            yield

    def hand_near_objects(self) -> bool:
        pos, _ = panda.ee_pose(self.client, self.scene.arm)
        for name, body in self.scene.objects.items():
            if name == self.held:
                continue
            (ox, oy, oz), _ = self.body_pose(body)  # type: ignore[attr-defined]
            if math.dist(pos, (ox, oy, oz)) < 0.4:
                return True
        return False

    def grasp_pose(self, name: str, grasp: str) -> tuple[tuple[float, float, float], float]:
        """Top-down grasp target (link 11) from the believed pose; and the hand's yaw."""
        o = self.obj(name)
        b = self.belief[name]
        x, y, zc = b["pose"]
        top = zc + o.size[2] / 2
        depth = min(GRASP_DEPTH.get(grasp, 0.03), o.size[2] / 2)
        yaw = self.pose[2]
        if o.shape == "box":
            # close across the thin side: fingers travel along the hand's y axis
            thin_is_y = o.size[1] <= o.size[0]
            yaw = b.get("yaw", 0.0) + (math.pi / 2 if thin_is_y else 0.0) - math.pi / 2
        return (x, y, top - depth), yaw

    def arm_reach(self, pos: tuple[float, float, float]) -> float:
        ax, ay, _ = self.arm_base
        return math.hypot(pos[0] - ax, pos[1] - ay)

    # == perception ==============================================================================
    def capture(self, field: camera.Field) -> camera.Frame:
        t = time.perf_counter()
        frame = camera.capture(self.client, self.eye, self.pose[2], field)  # type: ignore
        self.stats["camera_seconds"] += time.perf_counter() - t
        self.stats["camera_images"] += 1
        return frame

    def visible_names(self, frame: camera.Frame) -> list[str]:
        ids, counts = np.unique(frame.seg, return_counts=True)
        out = []
        for body, n in zip(ids.tolist(), counts.tolist(), strict=True):
            name = self.scene.names.get(body)
            if name is not None and n >= frame.field.min_pixels:
                out.append(name)
        return sorted(out)

    def detect(self, frame: camera.Frame, name: str, kind: str) -> camera.Detection | None:
        if kind == "object":
            o = self.obj(name)
            radius = o.size[0] / 2 if o.shape != "box" else min(o.size[:2]) / 2
            return camera.detect(frame, self.scene.objects[name], radius, cap=True)
        if kind == "person":
            return camera.detect(frame, self.scene.people[name], self.person(name).radius,
                                 cap=False)
        body = {**self.scene.furniture, **self.scene.doors}.get(name)
        return None if body is None else camera.detect(frame, body, 0.0, cap=False)

    def belief_from(self, det: camera.Detection, name: str, kind: str) -> tuple[float, ...]:
        x, y, top = det.position
        if kind == "object":
            o = self.obj(name)
            return (x, y, top - o.size[2] / 2)
        if kind == "person":
            return (x, y, self.person(name).height / 2)
        return (x, y, top)

    def box_yaw(self, frame: camera.Frame, name: str) -> float:
        """The long axis of a box's top face in the image (PCA of its cap points)."""
        mask = frame.seg == self.scene.objects[name]
        pts = frame.points[mask]
        top = pts[:, 2].max()
        cap = pts[pts[:, 2] > top - 0.006][:, :2]
        if len(cap) < 5:
            return 0.0
        cov = np.cov((cap - cap.mean(axis=0)).T)
        w, v = np.linalg.eigh(cov)
        major = v[:, int(np.argmax(w))]
        o = self.obj(name)
        yaw = math.atan2(major[1], major[0])
        return yaw if o.size[0] >= o.size[1] else yaw - math.pi / 2

    # ============================================================================================
    # the skills
    # ============================================================================================
    def skill_plan_path(self, target: str = "") -> Gen:
        r = self.resolve(target)
        if r is None:
            return SkillStatus.failure("unknown_target", f"'{target}' is not in this world")
        kind, name = r
        xy = self.believed_xy(kind, name)
        if xy is None:
            return SkillStatus.failure("unknown_location",
                                       f"where {name} is is not known: look for it first")
        if self.faults.fires("navigation"):
            return SkillStatus.failure("no_path", self.faults.detail("navigation"))
        t = time.perf_counter()
        path, door = self.plan(kind, name, xy)
        self.stats.setdefault("plan_seconds", 0.0)
        self.stats["plan_seconds"] += time.perf_counter() - t
        if path is None:
            if door:
                return SkillStatus(State.FAILURE, "no_path",
                                   f"the way to {name} is shut by {door} (closed)",
                                   {"door": door})
            return SkillStatus.failure("no_path", f"no collision-free path to {name}")
        end = path[-1]
        travel = math.atan2(end[1] - path[-2][1], end[0] - path[-2][0]) if len(path) > 1 \
            else self.pose[2]
        if kind == "room":
            yaw = self.open_heading(end, travel)  # arrive looking into the room, not at a wall
        else:
            yaw = math.atan2(xy[1] - end[1], xy[0] - end[0]) if math.dist(end, xy) > 0.1 \
                else travel
        path = [(round(a, 4), round(b, 4)) for a, b in path]
        self.path = path  # type: ignore[attr-defined]
        self.plan_goal = (path[-1][0], path[-1][1], yaw)  # type: ignore[attr-defined]
        return SkillStatus.success(path=path, length=round(path_length(path), 3),
                                   goal=(path[-1][0], path[-1][1], round(math.degrees(yaw), 2)),
                                   target=name)
        yield  # a generator, though it never moves

    def skill_follow_path(self, path: Any = None, speed: Any = None) -> Gen:
        if path is None or path == "":
            path = self.path  # type: ignore[attr-defined]
        try:
            pts = [(float(a), float(b)) for a, b in path]
        except (TypeError, ValueError):
            raise BadParam(f"path {path!r} is not a list of (x, y)") from None
        if not pts:
            return SkillStatus.failure("no_path", "the path is empty: plan one first")
        v = max(0.05, min(1.0, _num(speed, "speed", DEFAULT_SPEED)))
        fault_at = None
        if self.faults.fires("path_blocked"):
            fault_at = self.time + min(1.0, path_length(pts) / v / 2)  # type: ignore
        yield
        gen = self.follow(pts, v)
        while True:
            try:
                next(gen)
            except StopIteration as stop:
                failed = stop.value
                break
            if fault_at is not None and self.time >= fault_at:  # type: ignore[attr-defined]
                return SkillStatus.failure("path_blocked", self.faults.detail("path_blocked"))
            yield
        if failed is not None:
            return SkillStatus.failure(*failed)
        goal = self.plan_goal  # type: ignore[attr-defined]
        if goal is not None and math.dist(goal[:2], pts[-1]) < 1e-3:
            yield from self.turn_to(goal[2])
        return SkillStatus.success(pose=self.pose_result())

    def _standoff_point(self, kind: str, name: str, xy: tuple[float, float]) -> float:
        if kind == "object":
            return 0.6
        if kind == "person":
            return 0.9
        if kind == "furniture":
            f = self.furniture(name)
            return 0.0 if f.floor else max(f.size[0], f.size[1]) / 2 + 0.45
        if kind == "door":
            return 0.7
        return 0.0

    def skill_go_toward(self, target: str = "", speed: Any = None) -> Gen:
        r = self.resolve(target)
        if r is None:
            return SkillStatus.failure("unknown_target", f"'{target}' is not in this world")
        kind, name = r
        xy = self.believed_xy(kind, name) or self.kb_pose(kind, name)[:2]
        v = max(0.05, min(1.0, _num(speed, "speed", DEFAULT_SPEED)))
        x, y, _ = self.pose
        d = math.hypot(xy[0] - x, xy[1] - y)
        stand = self._standoff_point(kind, name, xy)
        yield
        yield from self.turn_to(math.atan2(xy[1] - y, xy[0] - x))
        if d > stand:
            k = (d - stand) / d
            blocker = yield from self.drive_to(x + (xy[0] - x) * k, y + (xy[1] - y) * k, v)
            if blocker is not None:
                return SkillStatus.failure("path_blocked", f"{blocker} is in the way")
        return SkillStatus.success(pose=self.pose_result())

    def skill_go_between(self, a: str = "", b: str = "") -> Gen:
        if b == "" and isinstance(a, str) and "|" in a:
            a, b = a.split("|", 1)
        ra, rb = self.resolve(a), self.resolve(b)
        if ra is None or rb is None:
            return SkillStatus.failure("unknown_target",
                                       f"'{a if ra is None else b}' is not in this world")
        pa = self.believed_xy(*ra) or self.kb_pose(*ra)[:2]
        pb = self.believed_xy(*rb) or self.kb_pose(*rb)[:2]
        mid = ((pa[0] + pb[0]) / 2, (pa[1] + pb[1]) / 2)
        g = self.grid()
        xs, ys = g.centres()
        d = np.hypot(xs - mid[0], ys - mid[1])
        free = ~g.blocked
        if not (free & (d <= 0.6)).any():
            return SkillStatus.failure("path_blocked", f"the middle of {ra[1]} and {rb[1]} is "
                                       "taken")
        best = d[free].min()
        raw = g.astar((self.pose[0], self.pose[1]), free & (d <= best + 0.05), mid, best + 0.05)
        if raw is None:
            return SkillStatus.failure("path_blocked", "no way to the midpoint")
        path = g.smooth(raw)
        self.path = path  # type: ignore[attr-defined]
        yield
        failed = yield from self.follow(path, DEFAULT_SPEED)
        if failed is not None:
            return SkillStatus.failure("path_blocked", failed[1])
        return SkillStatus.success(pose=self.pose_result())

    def skill_go_along(self, target: str = "") -> Gen:
        r = self.resolve(target, ("furniture", "room"))
        if r is None:
            return SkillStatus.failure("unknown_target", f"'{target}' is not furniture or a room")
        kind, name = r
        if kind == "furniture":
            x0, y0, x1, y1 = self.furniture(name).rect
            off = 0.45
            sides = [((x0, y0 - off), (x1, y0 - off)), ((x0, y1 + off), (x1, y1 + off)),
                     ((x0 - off, y0), (x0 - off, y1)), ((x1 + off, y0), (x1 + off, y1))]
        else:
            x0, y0, x1, y1 = self.room(name).rect
            off = 0.5
            sides = [((x0 + off, y0 + off), (x1 - off, y0 + off)),
                     ((x0 + off, y1 - off), (x1 - off, y1 - off)),
                     ((x0 + off, y0 + off), (x0 + off, y1 - off)),
                     ((x1 - off, y0 + off), (x1 - off, y1 - off))]
        g = self.grid()
        here = (self.pose[0], self.pose[1])
        best = None
        for s, e in sides:
            length = math.dist(s, e)
            if length < 0.1:
                continue
            for a, b in ((s, e), (e, s)):
                n = max(2, int(length / 0.05))
                pts = [(a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n)
                       for k in range(n + 1)]
                best_run: list[tuple[float, float]] = []
                cur: list[tuple[float, float]] = []
                for q in pts:  # the longest stretch of free points along this side
                    cur = [*cur, q] if g.free(*q) else []
                    if len(cur) > len(best_run):
                        best_run = cur
                if len(best_run) < 4:
                    continue
                seg = (best_run[0], best_run[-1])
                score = math.dist(*seg) * 10 - math.dist(here, seg[0])
                if best is None or score > best[0]:
                    best = (score, seg)
        if best is None:
            return SkillStatus.failure("path_blocked", f"there is no free lane along {name}")
        a, b = best[1]
        ai, aj = g.cell(*a)
        goals = np.zeros_like(g.blocked)
        goals[ai, aj] = True
        raw = g.astar(here, goals, a, 0.0)
        if raw is None:
            return SkillStatus.failure("path_blocked", f"no way to the side of {name}")
        path = [*g.smooth(raw), b]
        self.path = path  # type: ignore[attr-defined]
        yield
        failed = yield from self.follow(path, DEFAULT_SPEED * 0.6)
        if failed is not None:
            return SkillStatus.failure("path_blocked", failed[1])
        return SkillStatus.success(pose=self.pose_result(), along=name,
                                   length=round(math.dist(a, b), 3))

    def skill_drive(self, direction: str = "forward", distance: Any = None) -> Gen:
        dist = _num(distance, "distance", 0.5)
        if dist <= 0:
            raise BadParam(f"distance {dist} must be positive")
        angle = {"forward": 0.0, "backward": math.pi, "left": math.pi / 2,
                 "right": -math.pi / 2}.get(direction)
        if angle is None:
            raise BadParam(f"direction '{direction}' is not forward|backward|left|right")
        x, y, yaw = self.pose
        tx, ty = x + math.cos(yaw + angle) * dist, y + math.sin(yaw + angle) * dist
        yield
        blocker = yield from self.drive_to(tx, ty, DEFAULT_SPEED * 0.6)
        if blocker is not None:
            return SkillStatus.failure("path_blocked", f"{blocker} is in the way")
        return SkillStatus.success(pose=self.pose_result())

    def skill_turn(self, degrees: Any = None) -> Gen:
        deg = _num(degrees, "degrees", 90.0)
        goal = self.pose[2] + math.radians(deg)
        yield
        remaining = math.radians(deg)
        while abs(remaining) > 1e-3:
            step = max(-TURN_RATE * DT, min(TURN_RATE * DT, remaining))
            self.set_base(self.pose[0], self.pose[1], self.pose[2] + step)  # type: ignore
            remaining -= step
            yield
        self.set_base(self.pose[0], self.pose[1], goal)  # type: ignore[attr-defined]
        return SkillStatus.success(pose=self.pose_result())

    def skill_face(self, target: str = "") -> Gen:
        r = self.resolve(target)
        if r is None:
            return SkillStatus.failure("unknown_target", f"'{target}' is not in this world")
        xy = self.believed_xy(*r) or self.kb_pose(*r)[:2]
        yield
        yield from self.turn_to(math.atan2(xy[1] - self.pose[1], xy[0] - self.pose[0]))
        return SkillStatus.success(pose=self.pose_result())

    def skill_stop(self) -> Gen:
        self.cancel_all(("follow_path", "go_toward", "go_between", "go_along", "drive", "turn",
                         "face", "dock", "guide", "vacuum"))  # type: ignore[attr-defined]
        return SkillStatus.success(pose=self.pose_result())
        yield

    def skill_wait(self, seconds: Any = None) -> Gen:
        s = _num(seconds, "seconds", 1.0)
        if s < 0:
            raise BadParam(f"seconds {s} is negative")
        end = self.time + s  # type: ignore[attr-defined]
        while self.time + 1e-9 < end:  # type: ignore[attr-defined]
            yield
        return SkillStatus.success(waited=s)

    def skill_dock(self) -> Gen:
        docks = [f for f in self.world.furniture if f.kind == "dock"]
        if not docks:
            return SkillStatus.failure("no_path", "this house has no dock")
        dock = docks[0]
        path, door = self.plan("furniture", dock.name, dock.center)
        if path is None:
            why = f" ({door} is closed)" if door else ""
            return SkillStatus.failure("no_path", f"no way to the dock{why}")
        self.path = path  # type: ignore[attr-defined]
        yield
        failed = yield from self.follow(path, DEFAULT_SPEED)
        if failed is not None:
            return SkillStatus.failure("no_path", failed[1])
        yield from self.turn_to(self.world.start[2])
        for _ in range(20):  # two seconds of charging, then it keeps charging while docked
            yield
        return SkillStatus.success(battery=round(self.battery, 3),  # type: ignore
                                   pose=self.pose_result())

    def on_tick(self) -> None:
        """End of every tick: the dock charges the battery (10 % per second)."""
        if self.battery < 1.0 and self.docked():  # type: ignore[has-type]
            self.battery = min(1.0, self.battery + 0.01)  # type: ignore[has-type]

    def docked(self) -> bool:
        return any(f.kind == "dock" and math.dist(f.center, self.pose[:2]) < 0.15
                   for f in self.world.furniture)

    def skill_guide(self, person: str = "", target: str = "") -> Gen:
        rp = self.resolve(person, ("person",))
        rt = self.resolve(target)
        if rp is None or rt is None:
            return SkillStatus.failure("unknown_target", f"'{person if rp is None else target}' "
                                       "is not in this world")
        who = rp[1]
        pe = self.person(who)
        px, py = self.people_at[who]  # type: ignore[attr-defined]
        if not pe.present or math.dist((px, py), self.pose[:2]) > 2.0:
            return SkillStatus.failure("person_absent", f"{who} is not beside the robot "
                                       f"({math.dist((px, py), self.pose[:2]):.1f} m away)")
        xy = self.believed_xy(*rt) or self.kb_pose(*rt)[:2]
        path, door = self.plan(rt[0], rt[1], xy, ignore=(who,))
        if path is None:
            if door:
                return SkillStatus.failure("door_closed", f"{door} is closed")
            return SkillStatus.failure("no_path", f"no way to {rt[1]}")
        self.path = path  # type: ignore[attr-defined]
        trail: list[tuple[float, float]] = [(px, py), (self.pose[0], self.pose[1])]
        body = self.scene.people[who]

        def follow_me() -> None:
            trail.append((self.pose[0], self.pose[1]))
            back, k = 0.9, len(trail) - 1
            while k > 0 and back > 0:
                seg = math.dist(trail[k], trail[k - 1])
                if seg >= back:
                    t = back / seg
                    x = trail[k][0] + (trail[k - 1][0] - trail[k][0]) * t
                    y = trail[k][1] + (trail[k - 1][1] - trail[k][1]) * t
                    self.move_person(who, x, y)  # type: ignore[attr-defined]
                    return
                back -= seg
                k -= 1

        yield
        failed = yield from self.follow(path, 0.35, ignore=(body,), on_step=follow_me)
        if failed is not None:
            return SkillStatus.failure(*failed)
        return SkillStatus.success(pose=self.pose_result(),
                                   person=(round(self.people_at[who][0], 3),  # type: ignore
                                           round(self.people_at[who][1], 3)))  # type: ignore

    def skill_vacuum(self, room: str = "") -> Gen:
        r = self.resolve(room, ("room",))
        if r is None:
            return SkillStatus.failure("unknown_target", f"'{room}' is not a room")
        name = r[1]
        rm = self.room(name)
        g = self.grid()
        x0, y0, x1, y1 = rm.rect
        floor = Grid.build(self.world.bounds, [rm.rect], self.obstacles(), 0.0)
        xs, ys = floor.centres()
        in_room = (xs > x0) & (xs < x1) & (ys > y0) & (ys < y1) & ~floor.blocked
        total = int(in_room.sum())
        lanes = []
        y = y0 + INFLATION + 0.05
        flip = False
        while y < y1 - INFLATION:
            pts = [(x, y) for x in np.arange(x0 + 0.1, x1 - 0.1, 0.05)]
            runs, cur = [], []
            for q in pts:
                if g.free(*q):
                    cur.append(q)
                elif cur:
                    runs.append(cur)
                    cur = []
            if cur:
                runs.append(cur)
            lane = [(run[0], run[-1]) for run in runs if len(run) >= 3]
            if flip:
                lane = [(b, a) for a, b in reversed(lane)]
            lanes.extend(lane)
            flip = not flip
            y += 0.4
        if not lanes:
            return SkillStatus.failure("path_blocked", f"no free floor in {name}")
        covered = self.covered.setdefault(name, set())  # type: ignore[attr-defined]
        radius = BASE_SIZE[0] / 2

        def sweep() -> None:
            cx, cy, _ = self.pose
            i0, j0 = floor.cell(cx - radius, cy - radius)
            i1, j1 = floor.cell(cx + radius, cy + radius)
            for i in range(max(0, i0), min(floor.blocked.shape[0], i1 + 1)):
                for j in range(max(0, j0), min(floor.blocked.shape[1], j1 + 1)):
                    if in_room[i, j]:
                        covered.add((i, j))

        yield
        for a, b in lanes:
            here = (self.pose[0], self.pose[1])
            if math.dist(here, a) > 0.05:
                gi = np.zeros_like(g.blocked)
                ci = g.cell(*a)
                gi[ci] = True
                raw = g.astar(here, gi, a, 0.0)
                if raw is None:
                    continue  # an unreachable lane: coverage will say so
                failed = yield from self.follow([*g.smooth(raw)[1:], a], DEFAULT_SPEED,
                                                on_step=sweep)
                if failed is not None:
                    return SkillStatus.failure("path_blocked", failed[1])
            failed = yield from self.follow([b], DEFAULT_SPEED, on_step=sweep)
            if failed is not None:
                return SkillStatus.failure("path_blocked", failed[1])
        frac = len(covered) / total if total else 0.0
        self.coverage[name] = round(frac, 4)  # type: ignore[attr-defined]
        return SkillStatus.success(coverage=round(frac, 4), room=name)

    # -- arm and hand ----------------------------------------------------------------------------
    def skill_grasp_type(self, object: str = "") -> Gen:  # noqa: A002
        r = self.resolve(object, ("object",))
        if r is None:
            return SkillStatus.failure("unknown_target", f"'{object}' is not an object here")
        o = self.obj(r[1])
        if o.shape == "cylinder":
            g = "cylinder" if o.size[0] >= 0.03 else "pinch"
        elif o.shape == "sphere":
            g = "sphere"
        else:
            g = "box" if min(o.size[:2]) >= 0.015 else "pinch"
        width = round(min(o.size[0], o.size[1]) if o.shape == "box" else o.size[0], 4)
        return SkillStatus.success(grasp=g, width=width, object=o.name,
                                   fits=width < 2 * panda.FINGER_OPEN - 0.005)
        yield

    def _arm_plan(self, name: str, grasp: str) -> tuple[dict[str, Any] | None, str]:
        pos, yaw = self.grasp_pose(name, grasp)
        if self.arm_reach(pos) > REACH:
            return None, f"{name} is {self.arm_reach(pos):.2f} m from the arm (reach {REACH} m)"
        orn = panda.top_down(yaw)
        q, err = panda.ik(self.client, self.scene.arm, pos, orn)
        pre = (pos[0], pos[1], pos[2] + PREGRASP_RISE)
        qp, errp = panda.ik(self.client, self.scene.arm, pre, orn)
        if err > 0.01 or errp > 0.02:
            return None, f"no arm solution for {name} (IK error {max(err, errp) * 100:.1f} cm)"
        return {"object": name, "grasp": grasp, "joints": q, "pregrasp": qp,
                "base": tuple(self.pose), "belief": self.belief[name]["pose"],
                "grasp_pose": tuple(round(v, 4) for v in pos), "yaw": yaw,
                "error": err}, ""

    def skill_arm_plan(self, object: str = "", grasp: str = "") -> Gen:  # noqa: A002
        r = self.resolve(object, ("object",))
        if r is None or r[1] not in self.belief:
            return SkillStatus.failure("unknown_location", f"where '{object}' is is not known")
        name = r[1]
        grasp = grasp or self._default_grasp(name)
        if self.faults.fires("arm_plan"):
            return SkillStatus.failure("out_of_reach", self.faults.detail("arm_plan"))
        plan, why = self._arm_plan(name, grasp)
        if plan is None:
            return SkillStatus.failure("out_of_reach", why)
        self.arm_plans[name] = plan  # type: ignore[attr-defined]
        return SkillStatus.success(joints=[round(v, 5) for v in plan["joints"]],
                                   grasp_pose=plan["grasp_pose"], grasp=grasp,
                                   pregrasp_joints=[round(v, 5) for v in plan["pregrasp"]],
                                   ik_error=round(plan["error"], 5))
        yield

    def valid_plan(self, name: str, grasp: str) -> dict[str, Any] | None:
        """The last arm plan for `name`, if made from here for the same grasp and belief."""
        plan = self.arm_plans.get(name)  # type: ignore[attr-defined]
        if plan is None or plan["grasp"] != grasp or name not in self.belief:
            return None
        if plan["belief"] != self.belief[name]["pose"] or math.dist(plan["base"][:2],
                                                                   self.pose[:2]) > 1e-4 \
                or abs(_wrap(plan["base"][2] - self.pose[2])) > 1e-4:
            return None
        return plan

    def _default_grasp(self, name: str) -> str:
        o = self.obj(name)
        return {"cylinder": "cylinder", "sphere": "sphere"}.get(o.shape, "box")

    def _finger_width_for(self, name: str, grasp: str) -> float:
        o = self.obj(name)
        need = min(o.size[:2]) if o.shape == "box" else o.size[0]
        return min(panda.FINGER_OPEN, need / 2 + 0.012)

    def skill_move_arm(self, pose: str = "stow") -> Gen:
        goal = panda.POSES.get(pose)
        if goal is None:
            raise BadParam(f"arm pose '{pose}' is not one of {', '.join(panda.POSES)}")
        yield
        yield from self.move_joints(goal)
        self.arm_pose = pose  # type: ignore[attr-defined]
        return SkillStatus.success(pose=pose)

    def skill_preshape(self, grasp: str = "", object: str = "") -> Gen:  # noqa: A002
        if self.held is not None:
            return SkillStatus.failure("holding", f"already holding {self.held}")
        r = self.resolve(object, ("object",))
        if r is None or r[1] not in self.belief:
            return SkillStatus.failure("not_visible", f"'{object}' has not been seen")
        name = r[1]
        grasp = grasp or self._default_grasp(name)
        plan = self.valid_plan(name, grasp)
        if plan is None:
            plan, why = self._arm_plan(name, grasp)
            if plan is None:
                return SkillStatus.failure("out_of_reach", why)
            self.arm_plans[name] = plan  # type: ignore[attr-defined]
        if self.faults.fires("preshape"):
            return SkillStatus.failure("not_visible", self.faults.detail("preshape"))
        # watch the object while the hand comes in: it must be in the head camera's view
        frame = self.capture(camera.FIELDS["near"])
        if self.detect(frame, name, "object") is None:
            return SkillStatus.failure("not_visible", f"{name} is not in view of the camera")
        yield
        width = self._finger_width_for(name, grasp)
        yield from self.move_fingers(width)
        yield from self.move_joints(plan["pregrasp"])
        self.arm_pose = "pregrasp"  # type: ignore[attr-defined]
        return SkillStatus.success(width=round(2 * width, 4), object=name, grasp=grasp)

    def touching(self, link: int, body: int, within: float = 0.002) -> bool:
        return bool(p.getClosestPoints(self.scene.arm, body, within, linkIndexA=link,
                                       physicsClientId=self.client))

    def skill_grasp(self, object: str = "", grasp: str = "") -> Gen:  # noqa: A002
        if self.held is not None:
            return SkillStatus.failure("holding", f"already holding {self.held}")
        r = self.resolve(object, ("object",))
        if r is None:
            return SkillStatus.failure("nothing_in_reach", f"'{object}' is not an object here")
        name = r[1]
        if name not in self.belief:
            return SkillStatus.failure("nothing_in_reach", f"{name} has not been located")
        grasp = grasp or self._default_grasp(name)
        plan = self.valid_plan(name, grasp)
        if plan is None:
            plan, why = self._arm_plan(name, grasp)
            if plan is None:
                return SkillStatus.failure("out_of_reach", why)
            self.arm_plans[name] = plan  # type: ignore[attr-defined]
        body = self.scene.objects[name]
        c, a = self.client, self.scene.arm
        yield
        if panda.fingers(c, a) < self._finger_width_for(name, grasp) - 1e-3:
            yield from self.move_fingers(self._finger_width_for(name, grasp))
        yield from self.move_joints(plan["pregrasp"])
        yield from self.move_joints(plan["joints"], speed=0.6)
        self.disturb(5)  # type: ignore[attr-defined]
        # close until both fingers touch the object
        w = panda.fingers(c, a)
        both = False
        while w > 0.0005 and not both:
            for _ in range(10):
                w = max(0.0, w - 0.001)
                panda.set_fingers(c, a, w)
                both = self.touching(FINGERS[0], body) and self.touching(FINGERS[1], body)
                if both or w <= 0.0:
                    break
            yield
        if not both:
            yield from self.move_joints(plan["pregrasp"])
            yield from self.move_fingers(panda.FINGER_OPEN)
            return SkillStatus.failure("nothing_in_reach",
                                       f"the fingers closed on nothing where {name} was believed"
                                       f" to be {self.belief[name]['pose']}")
        self.attach(name)
        yield from self.move_joints(plan["pregrasp"], speed=0.8)
        if self.faults.fires("grasp"):
            self.detach()
            self.disturb(20)  # type: ignore[attr-defined]
            for _ in range(10):
                yield
            self.remember(name, self.true_xyz(name), "dropped")
            return SkillStatus.failure("slipped", self.faults.detail("grasp"))
        yield from self.move_joints(panda.POSES["carry"], speed=0.8)
        self.arm_pose = "carry"  # type: ignore[attr-defined]
        return SkillStatus.success(held=name, grasp=grasp, width=round(2 * w, 4))

    def attach(self, name: str) -> None:
        """Both fingers touch: a fixed constraint hand-object; the object rides kinematically."""
        c, a = self.client, self.scene.arm
        body = self.scene.objects[name]
        pos, orn = panda.ee_pose(c, a)
        op, oo = self.body_pose(body)  # type: ignore[attr-defined]
        inv_p, inv_o = p.invertTransform(pos, orn)
        rp, ro = p.multiplyTransforms(inv_p, inv_o, op, oo)
        self._held_rel = (tuple(rp), tuple(ro))  # type: ignore[attr-defined]
        self.hand_collides(body, False)  # held: it rides with the hand, re-posed every step
        self._held_cid = p.createConstraint(  # type: ignore[attr-defined]
            a, EE_LINK, body, -1, p.JOINT_FIXED, (0, 0, 0), rp, (0, 0, 0), ro, (0, 0, 0, 1),
            physicsClientId=c)
        self.held = name
        self.belief.pop(name, None)

    def detach(self) -> str:
        """Let go: the constraint goes, the object gets its mass back and falls under physics."""
        name = self.held
        assert name is not None
        c = self.client
        if self._held_cid is not None:  # type: ignore[attr-defined]
            p.removeConstraint(self._held_cid, physicsClientId=c)  # type: ignore
        self._held_cid = None  # type: ignore[attr-defined]
        self._held_rel = None  # type: ignore[attr-defined]
        body = self.scene.objects[name]
        p.resetBaseVelocity(body, (0, 0, 0), (0, 0, 0), physicsClientId=c)
        self.hand_collides(body, True)
        self.held = None
        self.disturb(15)  # type: ignore[attr-defined]
        return name

    def hand_collides(self, body: int, enable: bool) -> None:
        for link in range(-1, p.getNumJoints(self.scene.arm, physicsClientId=self.client)):
            p.setCollisionFilterPair(self.scene.arm, body, link, -1, int(enable),
                                     physicsClientId=self.client)

    def settle(self, max_ticks: int = 30) -> Generator[None, None, None]:
        for _ in range(max_ticks):
            self.disturb(2)  # type: ignore[attr-defined]
            yield
            if not self._moving():  # type: ignore[attr-defined]
                return

    def skill_verify_grasp(self) -> Gen:
        if self.held is None:
            return SkillStatus.failure("not_holding", "the hand is empty")
        body = self.scene.objects[self.held]
        ok = self.touching(FINGERS[0], body, 0.004) and self.touching(FINGERS[1], body, 0.004)
        if not ok:
            name = self.detach()
            return SkillStatus.failure("slipped", f"{name} is no longer between the fingers")
        return SkillStatus.success(held=self.held)
        yield

    def skill_handover(self, person: str = "", manner: str = "") -> Gen:
        if self.held is None:
            return SkillStatus.failure("not_holding", "nothing to hand over")
        manner = manner or "normally"
        if manner not in MANNERS:
            raise BadParam(f"manner '{manner}' is not normally|politely")
        r = self.resolve(person, ("person",))
        if r is None:
            return SkillStatus.failure("person_absent", f"'{person}' is not a person here")
        who = r[1]
        pe = self.person(who)
        px, py = self.people_at[who]  # type: ignore[attr-defined]
        dist = math.dist((px, py), self.pose[:2])
        if not pe.present or dist > 2.5:
            return SkillStatus.failure("person_absent", f"{who} is not near the robot "
                                       f"({dist:.1f} m away): go to them first")
        if self.faults.fires("handover"):
            return SkillStatus.failure("person_absent", self.faults.detail("handover"))
        stand, speed, arm_speed, words = MANNERS[manner]
        thing = self.obj(self.held).type
        yield
        yield from self.turn_to(math.atan2(py - self.pose[1], px - self.pose[0]),
                                TURN_RATE * speed / 0.3)
        if dist > stand + 0.05:
            # approach to the manner's distance along a planned path, at the manner's speed
            g = self.grid(ignore=(who,))
            xs, ys = g.centres()
            d = np.hypot(xs - px, ys - py)
            ring = ~g.blocked & (d >= stand - 0.05) & (d <= stand + 0.08)
            raw = g.astar((self.pose[0], self.pose[1]), ring, (px, py), stand + 0.08) \
                if ring.any() else None
            if raw is not None:
                yield from self.follow(g.smooth(raw), speed)
            else:
                x, y, _ = self.pose
                k = (dist - stand) / dist
                yield from self.drive_to(x + (px - x) * k, y + (py - y) * k, speed)
            yield from self.turn_to(math.atan2(py - self.pose[1], px - self.pose[0]))
        # present: the hand a little in front of the person, at chest height
        ax, ay, _ = self.arm_base
        d = math.dist((px, py), (ax, ay))
        reach = d - pe.radius - 0.12
        if reach > REACH:
            return SkillStatus.failure("out_of_reach", f"{who} is {d:.2f} m from the hand")
        target = (ax + (px - ax) / d * reach, ay + (py - ay) / d * reach, 1.05)
        _, grip = panda.ee_pose(self.client, self.scene.arm)
        q, err = panda.ik(self.client, self.scene.arm, target, grip)
        if err > 0.03:
            return SkillStatus.failure("out_of_reach", f"cannot present to {who} (IK error "
                                       f"{err * 100:.1f} cm)")
        yield from self.move_joints(q, arm_speed)
        self.arm_pose = "present"  # type: ignore[attr-defined]
        said = words.format(thing=thing, person=who)
        self.said.append(said)  # type: ignore[attr-defined]
        for _ in range(10 if manner == "normally" else 15):  # the person reaches and takes it
            yield
        name = self.detach()
        self.given[name] = who  # type: ignore[attr-defined]
        self.put_in_hand(name, who)  # type: ignore[attr-defined]
        yield from self.move_fingers(panda.FINGER_OPEN)
        yield from self.move_joints(panda.POSES["stow"], arm_speed)
        self.arm_pose = "stow"  # type: ignore[attr-defined]
        return SkillStatus.success(given=name, person=who, manner=manner, announcement=said,
                                   approach_distance=stand, speed=speed,
                                   pose=self.pose_result())

    def _surface_spot(self, f: Any, size: tuple[float, float, float]) -> tuple[float, float] | None:
        """A free spot on a surface nearest the arm, clear of the objects already there."""
        ax, ay, _ = self.arm_base
        x0, y0, x1, y1 = f.rect
        m = max(size[0], size[1]) / 2 + 0.04
        if x1 - x0 < 2 * m or y1 - y0 < 2 * m:
            return None
        best = None
        others = [self.body_pose(b)[0] for n, b in self.scene.objects.items()  # type: ignore
                  if n != self.held]
        for sx in np.linspace(x0 + m, x1 - m, 9):
            for sy in np.linspace(y0 + m, y1 - m, 9):
                if any(math.hypot(sx - o[0], sy - o[1]) < 0.1 and abs(o[2] - f.top) < 0.3
                       for o in others):
                    continue
                d = math.hypot(sx - ax, sy - ay)
                if best is None or d < best[0]:
                    best = (d, (float(sx), float(sy)))
        return None if best is None else best[1]

    def skill_place(self, target: str = "") -> Gen:
        if self.held is None:
            return SkillStatus.failure("not_holding", "nothing to place")
        r = self.resolve(target, ("furniture",))
        if r is None:
            raise BadParam(f"'{target}' is not a piece of furniture to place on")
        f = self.furniture(r[1])
        o = self.obj(self.held)
        spot = self._surface_spot(f, o.size)
        if spot is None:
            return SkillStatus.failure("out_of_reach", f"no free spot on {f.name}")
        base_z = 0.03 if f.open_top else f.top
        center = (spot[0], spot[1], base_z + o.size[2] / 2 + 0.005)
        if self.arm_reach(center) > REACH:
            return SkillStatus.failure("out_of_reach", f"{f.name} is {self.arm_reach(center):.2f}"
                                       " m from the arm: go closer")
        # the hand goal that puts the object's centre there (same grip as now)
        rp, _ = self._held_rel  # type: ignore[attr-defined]
        _, orn = panda.ee_pose(self.client, self.scene.arm)  # keep the grip as it is
        offset = p.multiplyTransforms((0, 0, 0), orn, rp, (0, 0, 0, 1))[0]
        hand = (center[0] - offset[0], center[1] - offset[1], center[2] - offset[2])
        q, err = panda.ik(self.client, self.scene.arm, hand, orn)
        qa, erra = panda.ik(self.client, self.scene.arm, (hand[0], hand[1], hand[2] + 0.1), orn)
        if err > 0.015 or erra > 0.02:
            return SkillStatus.failure("out_of_reach", f"no arm solution over {f.name}")
        yield
        yield from self.move_joints(qa, 0.8)
        yield from self.move_joints(q, 0.5)
        name = self.detach()
        yield from self.move_fingers(panda.FINGER_OPEN)
        yield from self.settle(20)
        yield from self.move_joints(qa, 0.8)
        yield from self.move_joints(panda.POSES["stow"])
        self.arm_pose = "stow"  # type: ignore[attr-defined]
        pos = self.true_xyz(name)
        self.remember(name, pos, "placed")
        return SkillStatus.success(pose=tuple(round(v, 4) for v in pos), object=name,
                                   on=f.name)

    def skill_release(self) -> Gen:
        if self.held is None:
            return SkillStatus.failure("not_holding", "the hand is empty")
        name = self.detach()
        yield
        yield from self.move_fingers(panda.FINGER_OPEN)
        yield from self.settle(30)
        pos = self.true_xyz(name)
        self.remember(name, pos, "released")
        return SkillStatus.success(released=name, pose=tuple(round(v, 4) for v in pos))

    def skill_throw(self, target: str = "") -> Gen:
        if self.held is None:
            return SkillStatus.failure("not_holding", "nothing to throw")
        r = self.resolve(target, ("furniture",))
        if r is None:
            raise BadParam(f"'{target}' is not a container")
        f = self.furniture(r[1])
        ax, ay, _ = self.arm_base
        dist = math.dist((ax, ay), f.center)
        if dist > 2.5:
            return SkillStatus.failure("out_of_reach", f"{f.name} is {dist:.1f} m away (at most "
                                       "2.5 m)")
        injected = self.faults.fires("throw")
        name = self.held
        body = self.scene.objects[name]
        yield
        yield from self.turn_to(math.atan2(f.center[1] - self.pose[1], f.center[0] - self.pose[0]))
        ax, ay, _ = self.arm_base
        dist = math.dist((ax, ay), f.center)
        if dist <= 0.7 and not injected:
            # over the bin: hold the object above its mouth and let go
            over = (f.center[0], f.center[1], f.top + 0.2)
            _, grip = panda.ee_pose(self.client, self.scene.arm)
            q, err = panda.ik(self.client, self.scene.arm, over, grip)
            if err > 0.03:
                return SkillStatus.failure("out_of_reach", f"cannot reach over {f.name}")
            yield from self.move_joints(q)
            self.detach()
        else:
            yield from self.move_joints(panda.POSES["ready"])
            self.detach()
            panda.set_fingers(self.client, self.scene.arm, panda.FINGER_OPEN)  # let go at once
            self.hand_collides(body, False)  # a clean release: the hand does not swat it
            start, _ = self.body_pose(body)  # type: ignore[attr-defined]
            aim_x, aim_y = f.center
            if injected:
                aim_x += 0.6 * math.cos(self.pose[2] + math.pi / 2)
                aim_y += 0.6 * math.sin(self.pose[2] + math.pi / 2)
            sigma = 0.03 * dist
            aim_x += self.rng.gauss(0.0, sigma)
            aim_y += self.rng.gauss(0.0, sigma)
            flight = 0.7 + 0.25 * dist  # a lob: it drops in steeply
            vz = ((f.top + 0.05 - start[2]) + 0.5 * 9.81 * flight * flight) / flight
            p.resetBaseVelocity(body, ((aim_x - start[0]) / flight, (aim_y - start[1]) / flight,
                                       vz), (0, 0, 0), physicsClientId=self.client)
        yield from self.move_fingers(panda.FINGER_OPEN)
        yield from self.settle(40)
        self.hand_collides(body, True)
        yield from self.move_joints(panda.POSES["stow"])
        self.arm_pose = "stow"  # type: ignore[attr-defined]
        pos, _ = self.body_pose(body)  # type: ignore[attr-defined]
        x0, y0, x1, y1 = f.rect
        landed = x0 < pos[0] < x1 and y0 < pos[1] < y1 and pos[2] < f.top
        self.remember(name, pos, "thrown")
        if not landed:
            detail = (self.faults.detail("throw") + ": " if injected else "") + \
                f"{name} landed at ({pos[0]:.2f}, {pos[1]:.2f}, {pos[2]:.2f}), outside {f.name}"
            return SkillStatus.failure("missed", detail)
        return SkillStatus.success(landed=True, pose=tuple(round(v, 4) for v in pos))

    # -- doors and boxes --------------------------------------------------------------------------
    def _door_skill(self, door: str, goal: float) -> Gen:
        r = self.resolve(door, ("door",))
        if r is None:
            return SkillStatus.failure("unknown_target", f"'{door}' is not a door")
        name = r[1]
        d = self.door(name)
        dist = math.dist(d.at, self.pose[:2])
        if dist > 1.3:
            return SkillStatus.failure("out_of_reach", f"{name} is {dist:.1f} m away: go to it "
                                       "first")
        if goal > 0.5 and self.faults.fires("door"):
            return SkillStatus.failure("out_of_reach", self.faults.detail("door"))
        start = self.door_open[name]  # type: ignore[attr-defined]
        yield
        yield from self.turn_to(math.atan2(d.at[1] - self.pose[1], d.at[0] - self.pose[0]))
        yield from self.move_joints(panda.POSES["ready"])
        n = 12
        for k in range(1, n + 1):
            self.pose_door(name, start + (goal - start) * k / n)  # type: ignore[attr-defined]
            self.disturb(2)  # type: ignore[attr-defined]
            yield
        yield from self.move_joints(panda.POSES["stow"])
        self.arm_pose = "stow"  # type: ignore[attr-defined]
        return SkillStatus.success(door=name, open=goal > 0.5, was_open=start > 0.5)

    def skill_open_door(self, door: str = "") -> Gen:
        return (yield from self._door_skill(door, 1.0))

    def skill_close_door(self, door: str = "") -> Gen:
        return (yield from self._door_skill(door, 0.0))

    def forget_push(self) -> None:
        cid = getattr(self, "_push_cid", None)
        if cid is not None:
            p.removeConstraint(cid, physicsClientId=self.client)
        self._push_cid = None
        self._push_target = None

    def before_step(self) -> None:
        if getattr(self, "_push_cid", None) is not None and self._push_target is not None:
            p.changeConstraint(self._push_cid, self._push_target, maxForce=120.0,
                               physicsClientId=self.client)

    def _shove(self, object: str, distance: Any, sign: float) -> Gen:  # noqa: A002
        r = self.resolve(object, ("object",))
        if r is None:
            return SkillStatus.failure("unknown_target", f"'{object}' is not an object here")
        name = r[1]
        dist = _num(distance, "distance", 0.3)
        if dist <= 0:
            raise BadParam(f"distance {dist} must be positive")
        o = self.obj(name)
        body = self.scene.objects[name]
        (ox, oy, oz), orn = self.body_pose(body)  # type: ignore[attr-defined]
        x, y, _ = self.pose
        gap = math.hypot(ox - x, oy - y) - ROBOT_RADIUS - max(o.size[:2]) / 2
        if gap > 0.6 or name == self.held:
            return SkillStatus.failure("out_of_reach", f"{name} is {gap:.2f} m from the robot")
        if not o.pushable:
            return SkillStatus.failure("blocked", f"{name} is not something to push or pull")
        yield
        yield from self.turn_to(math.atan2(oy - self.pose[1], ox - self.pose[0]))
        # close in until the base touches it
        while not p.getClosestPoints(self.scene.base, body, 0.01, physicsClientId=self.client):
            x, y, yaw = self.pose
            self.set_base(x + math.cos(yaw) * 0.02, y + math.sin(yaw) * 0.02,  # type: ignore
                          yaw)
            hit = self.clearance(ignore=(body,))
            if hit is not None:
                self.set_base(x, y, yaw)  # type: ignore[attr-defined]
                return SkillStatus.failure("blocked", f"{hit[0]} is in the way")
            if math.hypot(self.pose[0] - ox, self.pose[1] - oy) < ROBOT_RADIUS:
                return SkillStatus.failure("out_of_reach", f"cannot get to {name}")
            yield
        (ox, oy, oz), _ = self.body_pose(body)  # type: ignore[attr-defined]
        start_xy = (ox, oy)
        self._push_cid = p.createConstraint(body, -1, -1, -1, p.JOINT_FIXED, (0, 0, 0),
                                            (0, 0, 0), (ox, oy, oz), physicsClientId=self.client)
        self._push_target = (ox, oy, oz)
        yaw = self.pose[2]
        ux, uy = math.cos(yaw) * sign, math.sin(yaw) * sign
        moved_cmd = 0.0
        speed = 0.15
        blocked_by = ""
        try:
            while moved_cmd < dist - 1e-6:
                step = min(speed * DT, dist - moved_cmd)
                moved_cmd += step
                x, y, _ = self.pose
                self.set_base(x + ux * step, y + uy * step, yaw)  # type: ignore[attr-defined]
                hit = self.clearance(ignore=(body,))
                if hit is not None:
                    self.set_base(x, y, yaw)  # type: ignore[attr-defined]
                    blocked_by = hit[0]
                    break
                self._push_target = (start_xy[0] + ux * moved_cmd, start_xy[1] + uy * moved_cmd,
                                     oz)
                self.disturb(3)  # type: ignore[attr-defined]
                yield
                (bx, by, _), _ = self.body_pose(body)  # type: ignore[attr-defined]
                lag = moved_cmd - ((bx - start_xy[0]) * ux + (by - start_xy[1]) * uy)
                if lag > 0.05:
                    blocked_by = "something"
                    break
        finally:
            self.forget_push()
        yield from self.settle(10)
        (bx, by, _), _ = self.body_pose(body)  # type: ignore[attr-defined]
        moved = math.hypot(bx - start_xy[0], by - start_xy[1])
        self.remember(name, self.true_xyz(name), "pushed")
        if blocked_by or moved < 0.5 * dist:
            return SkillStatus.failure("blocked", f"{name} moved only {moved:.2f} m of {dist:g}"
                                       + (f" ({blocked_by} is in the way)" if blocked_by else ""))
        return SkillStatus.success(moved=round(moved, 4), pose=self.pose_result())

    def skill_push(self, object: str = "", distance: Any = None) -> Gen:  # noqa: A002
        return (yield from self._shove(object, distance, 1.0))

    def skill_pull(self, object: str = "", distance: Any = None) -> Gen:  # noqa: A002
        return (yield from self._shove(object, distance, -1.0))

    # -- perception ------------------------------------------------------------------------------
    def _candidates(self, target: str) -> list[tuple[str, str]]:
        names = self.world.names()
        if target in names:
            return [(names[target], target)]
        return [("object", o.name) for o in self.world.objects if o.type == target]

    def _hints(self, cands: list[tuple[str, str]]) -> list[tuple[float, float, float]]:
        """Where to point the camera first: the belief, else where the knowledge base says."""
        out = []
        for kind, name in cands:
            if kind == "room":
                continue
            if kind == "object" and name in self.belief:
                out.append(tuple(self.belief[name]["pose"]))
            else:
                out.append(tuple(self.kb_pose(kind, name)))
        return out  # type: ignore[return-value]

    def _scan(self, cands: list[tuple[str, str]], fld: camera.Field, steps: tuple[int, ...],
              injected: bool, seen: set[str]) -> Generator[None, None, dict[str, Any] | None]:
        """Turn through headings (the hints first), one image each; the first detection."""
        base_yaw = self.pose[2]
        headings = [(base_yaw, fld.tilt)]
        for hx, hy, hz in self._hints(cands):
            d = math.dist((hx, hy), self.pose[:2])
            if d > 0.05:
                # tilt down far enough to have the hinted spot in the middle of the image
                tilt = math.degrees(math.atan2(self.eye[2] - hz, d))  # type: ignore[attr-defined]
                headings.append((math.atan2(hy - self.pose[1], hx - self.pose[0]),
                                 min(60.0, max(fld.tilt, tilt))))
        headings += [(base_yaw + math.radians(d), fld.tilt) for d in steps]
        tried: list[tuple[float, float]] = []
        for yaw, tilt in headings:
            if any(abs(_wrap(yaw - ty)) < math.radians(10) and abs(tilt - tt) < 8
                   for ty, tt in tried):
                continue
            tried.append((yaw, tilt))
            yield from self.turn_to(yaw)
            frame = self.capture(replace(fld, tilt=tilt) if tilt != fld.tilt else fld)
            yield
            seen |= set(self.visible_names(frame))
            if injected:
                continue
            for kind, name in cands:
                if kind == "object" and name == self.held:
                    continue
                det = self.detect(frame, name, kind)
                if det is None or det.distance > fld.far:
                    continue
                pose = self.belief_from(det, name, kind)
                info: dict[str, Any] = {"found": name, "kind": kind, "field": fld.name,
                                        "pose": tuple(round(v, 4) for v in pose),
                                        "pixels": det.pixels, "distance": round(det.distance, 3)}
                if kind == "object":
                    o = self.obj(name)
                    yaw_obj = self.box_yaw(frame, name) if o.shape == "box" else 0.0
                    self.remember(name, pose, f"vision_{fld.name}", yaw_obj)
                    info.update(type=o.type, container=o.container, state=o.state,
                                shape=o.shape)
                else:
                    info.update(type=kind if kind != "furniture" else self.furniture(name).kind,
                                container="", state="")
                return info
        return None

    def viewpoint(self, room: str, hints: list[tuple[float, float, float]]
                  ) -> Generator[None, None, str | None]:
        """Drive to a spot just inside an open doorway of `room`, facing in; None if none.

        Spots 0.45-1.3 m in from each doorway are tried; one with a clear line of sight (a ray
        test) to where the target should be wins, then the shortest drive."""
        r = self.room(room)
        g = self.grid()
        start = (self.pose[0], self.pose[1])
        gaps = [(d.at, d.axis, self.door_open[d.name] >= 0.5)  # type: ignore[attr-defined]
                for d in self.world.doors] + [(o.at, o.axis, True) for o in self.world.openings]
        xs, ys = g.centres()
        own = {self.scene.base, self.scene.arm}
        options: list[tuple[bool, float, list[tuple[float, float]], tuple[float, float]]] = []
        for at, axis, is_open in gaps:
            if not is_open:
                continue
            for depth in (0.45, 0.9, 1.3):
                inward = (0.0, depth if r.center[1] > at[1] else -depth) if axis == "x" else (
                    depth if r.center[0] > at[0] else -depth, 0.0)
                vx, vy = at[0] + inward[0], at[1] + inward[1]
                if self.world.room_at(vx, vy) != room:
                    continue
                goals = ~g.blocked & (np.hypot(xs - vx, ys - vy) <= 0.2)
                if not goals.any():
                    continue
                raw = g.astar(start, goals, (vx, vy), 0.2)
                if raw is None:
                    continue
                end = raw[-1]
                clear = False
                for hx, hy, hz in hints:
                    hit = p.rayTest((end[0], end[1], self.eye[2]), (hx, hy, hz),  # type: ignore
                                    physicsClientId=self.client)[0]
                    if hit[0] < 0 or hit[0] in own or hit[2] > 0.97 or self.scene.names.get(
                            hit[0]) in {n for _, n in self._candidates_at(hx, hy)}:
                        clear = True
                options.append((clear, path_length(raw), g.smooth(raw), end))
        if not options:
            return None
        options.sort(key=lambda o: (not o[0], o[1]))
        path = options[0][2]
        self.path = path  # type: ignore[attr-defined]
        failed = yield from self.follow(path, DEFAULT_SPEED)
        if failed is not None:
            return None
        yield from self.turn_to(math.atan2(r.center[1] - self.pose[1], r.center[0] - self.pose[0]))
        return room

    def _candidates_at(self, x: float, y: float) -> list[tuple[str, str]]:
        """Things the knowledge base places within 0.3 m of (x, y)."""
        out = []
        for o in self.world.objects:
            if math.dist(o.at, (x, y)) < 0.3:
                out.append(("object", o.name))
        for pe in self.world.people:
            if math.dist(pe.at, (x, y)) < 0.3:
                out.append(("person", pe.name))
        for f in self.world.furniture:
            if math.dist(f.center, (x, y)) < 0.3:
                out.append(("furniture", f.name))
        return out

    def skill_look(self, target: str = "", field: str = "far") -> Gen:
        field = field or "far"
        if field not in camera.FIELDS:
            raise BadParam(f"field '{field}' is not far|near")
        cands = self._candidates(target) if isinstance(target, str) else []
        fault = "vision_far" if field == "far" else "vision_near"
        injected = self.faults.fires(fault)
        fld = camera.FIELDS[field]
        steps = (45, -45, 90, -90, 135, -135, 180) if field == "far" else (30, -30, 60, -60)
        seen: set[str] = set()
        yield
        info = yield from self._scan(cands, fld, steps, injected, seen)
        if info is None and field == "far" and cands and not injected:
            # not from here: look into the room where it should be, from its doorway
            here = self.world.room_at(self.pose[0], self.pose[1])
            rooms = []
            for hx, hy, _ in self._hints(cands):
                room = self.world.room_at(hx, hy)
                if room and room != here and room not in rooms:
                    rooms.append(room)
            for room in rooms:
                if (yield from self.viewpoint(room, self._hints(cands))) is not None:
                    info = yield from self._scan(cands, fld, (30, -30, 60, -60), False, seen)
                    if info is not None:
                        info["viewpoint"] = room
                        break
        if info is not None:
            info["visible"] = sorted(seen)
            return SkillStatus.success(**info)
        if injected:
            return SkillStatus.failure("not_visible", self.faults.detail(fault))
        if self.held is not None and any(n == self.held for _, n in cands):
            o = self.obj(self.held)
            return SkillStatus.success(found=o.name, kind="object", field=field,
                                       pose=self.true_xyz(o.name), type=o.type,
                                       container=o.container, state=o.state,
                                       visible=sorted(seen), in_hand=True)
        what = target if cands else f"'{target}' (nothing of that name or type here)"
        return SkillStatus.failure("not_visible", f"{what} is not in the {field} field of view")

    def skill_locate_kb(self, target: str = "") -> Gen:
        r = self.resolve(target)
        if r is None:
            return SkillStatus.failure("unknown_target", f"'{target}' is not in the knowledge "
                                       "base")
        kind, name = r
        pose = self.kb_pose(kind, name)
        room = self.world.room_at(pose[0], pose[1])
        result: dict[str, Any] = {"found": name, "kind": kind, "pose": pose, "room": room}
        if kind == "object":
            o = self.obj(name)
            if name not in self.belief or self.belief[name]["how"] == "kb":
                self.remember(name, pose, "kb")
            result.update(on=o.on, type=o.type, container=o.container, state=o.state)
        return SkillStatus.success(**result)
        yield

    def skill_inspect(self, kind: str = "", target: str = "") -> Gen:
        if kind == "liquid" or kind == "stability":
            r = self.resolve(target or self.held or "", ("object",))
            if r is None:
                return SkillStatus.failure("unknown_target", f"'{target}' is not an object here")
            name = r[1]
            if name != self.held:
                frame = self.capture(camera.FIELDS["near"])
                if self.detect(frame, name, "object") is None:
                    frame = self.capture(camera.FIELDS["far"])
                    if self.detect(frame, name, "object") is None:
                        return SkillStatus.failure("not_visible", f"{name} is not in view")
            yield
            o = self.obj(name)
            if kind == "liquid":
                return SkillStatus.success(value=o.fill, object=name,
                                           state=o.state, container=o.container)
            body = self.scene.objects[name]
            _, orn = self.body_pose(body)  # type: ignore[attr-defined]
            m = p.getMatrixFromQuaternion(orn)
            tilt = math.degrees(math.acos(max(-1.0, min(1.0, m[8]))))
            v, _ = p.getBaseVelocity(body, physicsClientId=self.client)
            stable = tilt < 10.0 and math.hypot(*v) < 0.05
            if name == self.held:
                stable = stable and self.touching(FINGERS[0], body, 0.004) and self.touching(
                    FINGERS[1], body, 0.004)
            return SkillStatus.success(value=stable, tilt_deg=round(tilt, 2), object=name)
        if kind == "door":
            r = self.resolve(target, ("door",))
            if r is None:
                return SkillStatus.failure("unknown_target", f"'{target}' is not a door")
            _, orn = self.body_pose(self.scene.doors[r[1]])  # type: ignore[attr-defined]
            d = self.door(r[1])
            yaw = p.getEulerFromQuaternion(orn)[2]
            shut_yaw = 0.0 if d.axis == "x" else math.pi / 2
            is_open = abs(_wrap(yaw - shut_yaw)) > math.radians(30)
            return SkillStatus.success(value="open" if is_open else "closed", door=r[1])
            yield
        if kind == "obstacle":
            x, y, yaw = self.pose
            rays_from, rays_to = [], []
            for lateral in (-0.2, 0.0, 0.2):
                for z in (0.1, 0.3):
                    sx, sy = self.to_world(BASE_SIZE[0] / 2 + 0.01, lateral)  # type: ignore
                    rays_from.append((sx, sy, z))
                    rays_to.append((sx + math.cos(yaw) * 1.5, sy + math.sin(yaw) * 1.5, z))
            hits = p.rayTestBatch(rays_from, rays_to, physicsClientId=self.client)
            near = min((h[2] * 1.5 for h in hits if h[0] >= 0), default=None)
            yield
            if near is not None and near < 0.5:
                hit = next(h for h in hits if h[0] >= 0 and h[2] * 1.5 == near)
                what = self.scene.names.get(hit[0], "a wall")
                return SkillStatus.failure("path_blocked", f"{what} is {near:.2f} m ahead")
            return SkillStatus.success(value=None if near is None else round(near, 3),
                                       clear=True)
        if kind == "floor":
            r = self.resolve(target, ("room",))
            if r is None:
                return SkillStatus.failure("unknown_target", f"'{target}' is not a room")
            return SkillStatus.success(value=self.coverage.get(r[1], 0.0),  # type: ignore
                                       room=r[1])
            yield
        raise BadParam(f"inspect kind '{kind}' is not liquid|stability|door|obstacle|floor")

    def skill_listen(self, sound: str = "any", timeout: Any = None) -> Gen:
        sound = sound or "any"
        if sound not in ("doorbell", "knock", "call", "any"):
            raise BadParam(f"sound '{sound}' is not doorbell|knock|call|any")
        limit = _num(timeout, "timeout", 30.0)
        start = self.time  # type: ignore[attr-defined]
        injected = self.faults.fires("listen")
        while True:
            now = self.time  # type: ignore[attr-defined]
            if not injected:
                for s in self.world.sounds:
                    if sound != "any" and s.kind != sound:
                        continue
                    if s.time > now:
                        continue
                    last = s.time if s.every <= 0 else s.time + math.floor(
                        (now - s.time) / s.every) * s.every
                    if last >= start - 1.0:
                        src = s.source if not s.source_name or s.source_name not in \
                            self.people_at else self.people_at[s.source_name]  # type: ignore
                        bearing = math.degrees(_wrap(math.atan2(src[1] - self.pose[1],
                                                                src[0] - self.pose[0])
                                                     - self.pose[2]))
                        return SkillStatus.success(event=s.kind, direction=round(bearing, 1),
                                                   source=s.source_name or tuple(src),
                                                   at=round(last, 2))
            if now - start >= limit:
                break
            yield
        if injected:
            return SkillStatus.failure("not_heard", self.faults.detail("listen"))
        return SkillStatus.failure("not_heard", f"no {sound} sound in {limit:g} s")

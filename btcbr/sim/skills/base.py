"""The shared machinery of the skills: names and places, the occupancy grid, base and arm
motion, the camera. The skills themselves are in `movement`, `manipulation` and `perception`.

A skill is a generator the robot resumes once per tick: its code up to the first `yield` runs
inside `start` (checks, planning: no simulated time); each later `yield` is one tick of motion;
it returns a `SkillStatus`. Robot state (pose, belief, held object, doors, people) lives on
`PyBulletRobot`. Skills toward an object use the robot's belief (what `look`/`locate_kb`
recorded), never the true pose.
"""

from __future__ import annotations

import math
import time
from collections.abc import Generator
from typing import Any

import numpy as np

from btcbr.core.robot import TICK_SECONDS, SkillStatus
from btcbr.core.status import State
from btcbr.sim import arm as panda
from btcbr.sim import camera
from btcbr.sim.grid import Grid, rect_distance
from btcbr.sim.pb import p
from btcbr.sim.scene import BASE_SIZE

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


def number(value: Any, name: str, default: float | None = None) -> float:
    if value is None or value == "":
        if default is None:
            raise BadParam(f"missing {name}")
        return default
    try:
        return float(value)
    except (TypeError, ValueError):
        raise BadParam(f"{name} = {value!r} is not a number") from None


def blocked(failed: tuple[str, str, str], reason: str = "") -> SkillStatus:
    """A failure from `follow`'s (reason, detail, what blocked): the result names the door or
    the thing in the way, so recovery reads the cause from what the robot perceived."""
    why, detail, what = failed
    key = "door" if why == "door_closed" else "blocker"
    return SkillStatus(State.FAILURE, reason or why, detail, {key: what} if what else {})


def wrap_angle(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


class SkillBase:
    """What every skill needs: names and places, the grid, base and arm motion, the camera."""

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
        """Cells where the robot may stand to act on the target, the point to aim at, slack.
        Only the cells near the target are looked at (`Grid.window`): the rest are no goal."""
        goals = np.zeros_like(g.blocked)
        region, aim, slack = self._goal_window(g, kind, name, xy)
        win, region = region
        goals[win] = region
        return goals, aim, slack

    def _goal_window(self, g: Grid, kind: str, name: str, xy: tuple[float, float]
                     ) -> tuple[tuple[tuple[slice, slice], np.ndarray], tuple[float, float], float]:
        def near(reach: float, rect: tuple[float, float, float, float] | None = None):
            r = rect or (xy[0], xy[1], xy[0], xy[1])
            win, xs, ys = g.window((r[0] - reach, r[1] - reach, r[2] + reach, r[3] + reach))
            return win, xs, ys, ~g.blocked[win]

        if kind == "object":
            o = self.obj(name)
            lo, hi = (0.42, 0.62) if o.on else (o.size[0] / 2 + 0.3, o.size[0] / 2 + 0.6)
            win, xs, ys, free = near(hi)
            d = np.hypot(xs - xy[0], ys - xy[1])
            ring = free & (d >= lo) & (d <= hi)
            if o.on and ring.any():  # as close as the furniture lets the base come
                ring &= d <= d[ring].min() + 0.06
            return (win, ring), xy, hi
        if kind == "person":
            win, xs, ys, free = near(1.25)
            d = np.hypot(xs - xy[0], ys - xy[1])
            return (win, free & (d >= 0.75) & (d <= 1.25)), xy, 1.25
        if kind == "furniture":
            f = self.furniture(name)
            if f.floor:
                win, xs, ys, free = near(0.08)
                d = np.hypot(xs - xy[0], ys - xy[1])
                return (win, free & (d <= 0.08)), xy, 0.08
            win, xs, ys, free = near(0.55, f.rect)
            d = rect_distance(xs, ys, f.rect)
            reach = max(f.size[0], f.size[1]) / 2
            return (win, free & (d >= 0.3) & (d <= 0.55)), xy, 0.55 + reach
        if kind == "door":
            door = self.door(name)
            win, xs, ys, free = near(1.0)
            d = np.hypot(xs - xy[0], ys - xy[1])
            here = self.world.room_at(self.pose[0], self.pose[1])
            side = np.ones_like(free)
            if here in door.rooms:
                normal = ys - xy[1] if door.axis == "x" else xs - xy[0]
                r = self.room(here)
                sign = 1 if (r.center[1] > xy[1] if door.axis == "x" else r.center[0] > xy[0]) \
                    else -1
                side = normal * sign > 0
            return (win, free & side & (d >= 0.6) & (d <= 1.0)), xy, 1.0
        r = self.room(name)
        x0, y0, x1, y1 = r.rect
        win, xs, ys, free = near(0.0, r.rect)
        inside = free & (xs > x0) & (xs < x1) & (ys > y0) & (ys < y1)
        if not inside.any():
            return (win, inside), xy, 0.0
        d = np.hypot(xs - xy[0], ys - xy[1])
        best = d[inside].min()
        return (win, inside & (d <= best + 0.3)), xy, best + 0.3

    def plan(self, kind: str, name: str, xy: tuple[float, float],
             ignore: tuple[str, ...] = ()) -> tuple[list[tuple[float, float]] | None, str]:
        """The shortest way to the target's standing region: (path, blocking closed door or
        "")."""
        start = (self.pose[0], self.pose[1])
        for open_doors in (False, True):
            g = self.grid(ignore, open_doors)
            goals, aim, slack = self.goal_region(g, kind, name, xy)
            if not goals.any():
                continue
            path = g.route(start, goals, aim, slack)
            if path is not None:
                if open_doors:
                    doors = self.doors_crossed(path)
                    return None, doors[0] if doors else "a closed door"
                return path, ""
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
            score = (round(free, 1), -abs(wrap_angle(yaw - prefer)), yaw)
            if score > best:
                best = score
        return wrap_angle(best[2])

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
            diff = wrap_angle(yaw - self.pose[2])
            if abs(diff) < 1e-3:
                return
            step = max(-rate * DT, min(rate * DT, diff))
            self.set_base(self.pose[0], self.pose[1], self.pose[2] + step)  # type: ignore
            self.drain(0.0002)
            yield

    def drive_to(self, x: float, y: float, speed: float, ignore: tuple[int, ...] = ()
                 ) -> Generator[None, None, str | None]:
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
               ) -> Generator[None, None, tuple[str, str, str] | None]:
        """Drive a path (turn, then straight, per leg); returns (reason, detail, the door or
        thing in the way) on failure."""
        for k, (wx, wy) in enumerate(path):
            x, y, _ = self.pose
            if math.hypot(wx - x, wy - y) < 0.02:
                continue
            doors = self.doors_crossed([(x, y), *path[k:]])
            if doors:
                return "door_closed", f"{doors[0]} is closed", doors[0]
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
                return ("path_blocked", f"{blocker} is in the way at ({self.pose[0]:.2f}, "
                                        f"{self.pose[1]:.2f})", blocker)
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
        for listener in self.frame_listeners:  # type: ignore[attr-defined]  # --trace-frames
            listener(frame)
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

    def touching(self, link: int, body: int, within: float = 0.002) -> bool:
        return bool(p.getClosestPoints(self.scene.arm, body, within, linkIndexA=link,
                                       physicsClientId=self.client))

    def hand_collides(self, body: int, enable: bool) -> None:
        for link in range(-1, p.getNumJoints(self.scene.arm, physicsClientId=self.client)):
            p.setCollisionFilterPair(self.scene.arm, body, link, -1, int(enable),
                                     physicsClientId=self.client)

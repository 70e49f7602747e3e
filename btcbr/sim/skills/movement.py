"""Skills that move the base: plan, drive, turn, dock, guide a person, vacuum a room."""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from btcbr.core.robot import SkillStatus, State
from btcbr.sim.components.base import DEFAULT_SPEED, DT, TURN_RATE
from btcbr.sim.components.planner import INFLATION
from btcbr.sim.grid import Grid, path_length
from btcbr.sim.scene import BASE_SIZE
from btcbr.sim.skills.common import BadParam, Gen, SkillSet, blocked, number


class MovementSkills(SkillSet):
    """Skills that move the base: plan, drive, turn, dock, guide a person, vacuum a room."""

    def skill_plan_path(self, target: str = "") -> Gen:
        r = self.belief.resolve(target)
        if r is None:
            return SkillStatus.failure("unknown_target", f"'{target}' is not in this world")
        kind, name = r
        xy = self.belief.believed_xy(kind, name)
        if xy is None:
            return SkillStatus.failure("unknown_location",
                                       f"where {name} is is not known: look for it first")
        if self.faults.fires("navigation"):
            return SkillStatus.failure("no_path", self.faults.detail("navigation"))
        t = time.perf_counter()
        path, door = self.planner.plan(kind, name, xy)
        self.house.stats.setdefault("plan_seconds", 0.0)
        self.house.stats["plan_seconds"] += time.perf_counter() - t
        asked = ""
        if path is None and not door:
            # someone stands in the only way (a doorway): they are asked to let the robot by
            who, spot = self._person_in_the_way(kind, name, xy)
            if spot is not None:
                asked = f"Excuse me, {who.replace('_', ' ')}, may I pass?"
                self.body.said.append(asked)
                for _ in range(10):  # they step aside
                    yield
                self.house.move_person(who, *spot, self.body.xy)
                path, door = self.planner.plan(kind, name, xy)
        if path is None:
            if door:
                return SkillStatus(State.FAILURE, "no_path",
                                   f"the way to {name} is shut by {door} (closed)",
                                   {"door": door})
            blocker = self._movable_in_the_way(kind, name, xy)
            if blocker:
                return SkillStatus(State.FAILURE, "no_path",
                                   f"the only way to {name} is blocked by {blocker}",
                                   {"blocker": blocker})
            if not self.planner.standing_room(kind, name, xy):
                return SkillStatus.failure("no_path", f"no free floor within reach of {name}: "
                                           "the base cannot stand near enough")
            return SkillStatus.failure("no_path", self._shut_in(xy) or
                                       f"no collision-free path to {name}")
        end = path[-1]
        travel = math.atan2(end[1] - path[-2][1], end[0] - path[-2][0]) if len(path) > 1 \
            else self.body.pose[2]
        if kind == "room":
            yaw = self.planner.open_heading(end, travel)  # arrive looking into the room
        else:
            yaw = math.atan2(xy[1] - end[1], xy[0] - end[0]) if math.dist(end, xy) > 0.1 \
                else travel
        path = [(round(a, 4), round(b, 4)) for a, b in path]
        self.planner.path = path
        self.planner.goal = (path[-1][0], path[-1][1], yaw)
        return SkillStatus.success(path=path, length=round(path_length(path), 3),
                                   goal=(path[-1][0], path[-1][1], round(math.degrees(yaw), 2)),
                                   target=name, **({"asked": asked} if asked else {}))
        yield  # a generator, though it never moves

    def _shut_in(self, xy: tuple[float, float]) -> str:
        """Why no way leads into the room of `xy` from another, when furniture stands in each
        of its doorways (the house file's fault: 'the office_desk stands in front of the
        bathroom_door'); '' when it is something else."""
        w = self.world
        room = w.room_at(*xy)
        if not room or room == w.room_at(*self.body.xy):
            return ""
        r = self.belief.room(room).rect
        ways = [(d.name, d.at, d.width, d.axis) for d in w.doors if room in d.rooms]
        ways += [(f"opening at ({o.at[0]:g}, {o.at[1]:g})", o.at, o.width, o.axis)
                 for o in w.openings
                 if r[0] <= o.at[0] <= r[2] and r[1] <= o.at[1] <= r[3]]
        reach = INFLATION + 0.05  # a centre this near the gap is the base in the doorway
        blocked = []
        for way, (x, y), width, axis in ways:
            half = width / 2 - INFLATION  # the part of the gap a base centre can pass
            gap = (x - half, y - reach, x + half, y + reach) if axis == "x" else \
                (x - reach, y - half, x + reach, y + half)
            inside = [f.name for f in w.furniture if not f.floor
                      and gap[0] <= f.rect[2] + INFLATION and f.rect[0] - INFLATION <= gap[2]
                      and gap[1] <= f.rect[3] + INFLATION and f.rect[1] - INFLATION <= gap[3]]
            if not inside:
                return ""
            blocked.append(f"the {' and the '.join(inside)} in front of the {way}")
        return f"no way into the {room}: {'; '.join(blocked)}" if blocked else ""

    def _person_in_the_way(self, kind: str, name: str, xy: tuple[float, float]
                           ) -> tuple[str, tuple[float, float] | None]:
        """The person standing nearest the way that exists without the people (not the one
        the way leads to), and where they step to let it by (clear of it, the nearest spot
        they walk to), if anyone blocks it and has room to step aside."""
        people = [pe for pe in self.world.people if pe.present and pe.name != name]
        if not people:
            return "", None
        path, _ = self.planner.plan(kind, name, xy, ignore=tuple(pe.name for pe in people))
        if path is None:
            return "", None
        points = np.asarray(_along(path))
        at = {pe.name: self.house.people_at[pe.name] for pe in people}
        who = min(at, key=lambda n: float(np.hypot(*(points - at[n]).T).min()))
        pe = next(q for q in people if q.name == who)
        g = self._walking_grid(who, pe.radius)
        xs, ys = g.centres()
        clear = np.full(xs.shape, np.inf)
        for px, py in points[::4]:  # (every fifth sample: 0.05 m apart at most on a leg)
            np.minimum(clear, np.hypot(xs - px, ys - py), out=clear)
        aside = ~g.blocked & (clear >= math.hypot(*BASE_SIZE[:2]) / 2 + pe.radius + 0.1)
        if not aside.any():
            return who, None
        way = g.astar(at[who], aside, at[who], 0.0)
        return who, (way[-1] if way and math.dist(way[-1], at[who]) <= 2.0 else None)

    def _movable_in_the_way(self, kind: str, name: str, xy: tuple[float, float]) -> str:
        """The pushable floor object nearest the path that exists without those objects (what
        the planner's map shows blocking the only way), or ''."""
        movable = {o.name: self.belief.true_xyz(o.name) for o in self.world.objects
                   if o.pushable and o.name not in (name, self.body.held)
                   and o.name not in self.house.given}
        movable = {n: xyz for n, xyz in movable.items() if xyz[2] < 0.5}
        path, _ = self.planner.plan(kind, name, xy, ignore=tuple(movable)) if movable else (
            None, "")
        if path is None:
            return ""
        points = _along(path)
        blocker = min(movable, key=lambda n: min(math.dist(movable[n][:2], q) for q in points))
        self.belief.remember(blocker, movable[blocker], "map")  # the planner's map shows it
        return blocker

    def skill_follow_path(self, path: Any = None, speed: Any = None) -> Gen:
        if path is None or path == "":
            path = self.planner.path
        try:
            pts = [(float(a), float(b)) for a, b in path]
        except (TypeError, ValueError):
            raise BadParam(f"path {path!r} is not a list of (x, y)") from None
        if not pts:
            return SkillStatus.failure("no_path", "the path is empty: plan one first")
        v = max(0.05, min(1.0, number(speed, "speed", DEFAULT_SPEED)))
        fault_at = None
        if self.faults.fires("path_blocked"):
            fault_at = self.house.time + min(1.0, path_length(pts) / v / 2)
        yield
        gen = self.base.follow(pts, v)
        while True:
            try:
                next(gen)
            except StopIteration as stop:
                failed = stop.value
                break
            if fault_at is not None and self.house.time >= fault_at:
                return SkillStatus.failure("path_blocked", self.faults.detail("path_blocked"))
            yield
        if failed is not None:
            return blocked(failed)
        goal = self.planner.goal
        if goal is not None and math.dist(goal[:2], pts[-1]) < 1e-3:
            yield from self.base.turn_to(goal[2])
        return SkillStatus.success(pose=self.body.pose_result())

    def _standoff(self, kind: str, name: str) -> float:
        """How far short of a `kind` target go_toward stops (m)."""
        if kind == "object":
            return 0.6
        if kind == "person":
            return 0.9
        if kind == "furniture":
            f = self.belief.furniture(name)
            return 0.0 if f.floor else max(f.size[0], f.size[1]) / 2 + 0.45
        if kind == "door":
            return 0.7
        return 0.0

    def skill_go_toward(self, target: str = "", speed: Any = None) -> Gen:
        r = self.belief.resolve(target)
        if r is None:
            return SkillStatus.failure("unknown_target", f"'{target}' is not in this world")
        kind, name = r
        xy = self.belief.believed_xy(kind, name) or self.belief.kb_pose(kind, name)[:2]
        v = max(0.05, min(1.0, number(speed, "speed", DEFAULT_SPEED)))
        x, y, _ = self.body.pose
        d = math.hypot(xy[0] - x, xy[1] - y)
        stand = self._standoff(kind, name)
        yield
        yield from self.base.turn_to(math.atan2(xy[1] - y, xy[0] - x))
        if d > stand:
            k = (d - stand) / d
            blocker = yield from self.base.drive_to(x + (xy[0] - x) * k, y + (xy[1] - y) * k, v)
            if blocker is not None:
                return blocked(("path_blocked", f"{blocker} is in the way", blocker))
        return SkillStatus.success(pose=self.body.pose_result())

    def skill_go_between(self, a: str = "", b: str = "") -> Gen:
        if b == "" and isinstance(a, str) and "|" in a:
            a, b = a.split("|", 1)
        ra, rb = self.belief.resolve(a), self.belief.resolve(b)
        if ra is None or rb is None:
            return SkillStatus.failure("unknown_target",
                                       f"'{a if ra is None else b}' is not in this world")
        pa = self.belief.believed_xy(*ra) or self.belief.kb_pose(*ra)[:2]
        pb = self.belief.believed_xy(*rb) or self.belief.kb_pose(*rb)[:2]
        mid = ((pa[0] + pb[0]) / 2, (pa[1] + pb[1]) / 2)
        g = self.planner.grid()
        xs, ys = g.centres()
        d = np.hypot(xs - mid[0], ys - mid[1])
        free = ~g.blocked
        if not (free & (d <= 0.6)).any():
            return SkillStatus.failure("path_blocked", f"the middle of {ra[1]} and {rb[1]} is "
                                       "taken")
        best = d[free].min()
        raw = g.astar(self.body.xy, free & (d <= best + 0.05), mid, best + 0.05)
        if raw is None:
            return SkillStatus.failure("path_blocked", "no way to the midpoint")
        path = g.smooth(raw)
        self.planner.path = path
        yield
        failed = yield from self.base.follow(path, DEFAULT_SPEED)
        if failed is not None:
            return blocked(failed, "path_blocked")
        return SkillStatus.success(pose=self.body.pose_result())

    def skill_go_along(self, target: str = "") -> Gen:
        r = self.belief.resolve(target, ("furniture", "room"))
        if r is None:
            return SkillStatus.failure("unknown_target", f"'{target}' is not furniture or a room")
        kind, name = r
        if kind == "furniture":
            x0, y0, x1, y1 = self.belief.furniture(name).rect
            off = 0.45
            sides = [((x0, y0 - off), (x1, y0 - off)), ((x0, y1 + off), (x1, y1 + off)),
                     ((x0 - off, y0), (x0 - off, y1)), ((x1 + off, y0), (x1 + off, y1))]
        else:
            x0, y0, x1, y1 = self.belief.room(name).rect
            off = 0.5
            sides = [((x0 + off, y0 + off), (x1 - off, y0 + off)),
                     ((x0 + off, y1 - off), (x1 - off, y1 - off)),
                     ((x0 + off, y0 + off), (x0 + off, y1 - off)),
                     ((x1 - off, y0 + off), (x1 - off, y1 - off))]
        g = self.planner.grid()
        here = (self.body.pose[0], self.body.pose[1])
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
        self.planner.path = path
        yield
        failed = yield from self.base.follow(path, DEFAULT_SPEED * 0.6)
        if failed is not None:
            return blocked(failed, "path_blocked")
        return SkillStatus.success(pose=self.body.pose_result(), along=name,
                                   length=round(math.dist(a, b), 3))

    def skill_drive(self, direction: str = "forward", distance: Any = None) -> Gen:
        dist = number(distance, "distance", 0.5)
        if dist <= 0:
            raise BadParam(f"distance {dist} must be positive")
        angle = {"forward": 0.0, "backward": math.pi, "left": math.pi / 2,
                 "right": -math.pi / 2}.get(direction)
        if angle is None:
            raise BadParam(f"direction '{direction}' is not forward|backward|left|right")
        x, y, yaw = self.body.pose
        tx, ty = x + math.cos(yaw + angle) * dist, y + math.sin(yaw + angle) * dist
        yield
        blocker = yield from self.base.drive_to(tx, ty, DEFAULT_SPEED * 0.6)
        if blocker is not None:
            return blocked(("path_blocked", f"{blocker} is in the way", blocker))
        return SkillStatus.success(pose=self.body.pose_result())

    def skill_turn(self, degrees: Any = None) -> Gen:
        deg = number(degrees, "degrees", 90.0)
        goal = self.body.pose[2] + math.radians(deg)
        yield
        remaining = math.radians(deg)
        while abs(remaining) > 1e-3:
            step = max(-TURN_RATE * DT, min(TURN_RATE * DT, remaining))
            self.body.set_base(self.body.pose[0], self.body.pose[1], self.body.pose[2] + step)
            remaining -= step
            yield
        self.body.set_base(self.body.pose[0], self.body.pose[1], goal)
        return SkillStatus.success(pose=self.body.pose_result())

    def skill_face(self, target: str = "") -> Gen:
        r = self.belief.resolve(target)
        if r is None:
            return SkillStatus.failure("unknown_target", f"'{target}' is not in this world")
        xy = self.belief.believed_xy(*r) or self.belief.kb_pose(*r)[:2]
        yield
        yield from self.base.turn_to(self.body.heading_to(xy))
        return SkillStatus.success(pose=self.body.pose_result())

    def skill_stop(self) -> Gen:
        self.jobs.cancel_all(("follow_path", "go_toward", "go_between", "go_along", "drive", "turn",
                         "face", "dock", "guide", "vacuum"))
        return SkillStatus.success(pose=self.body.pose_result())
        yield

    def skill_wait(self, seconds: Any = None) -> Gen:
        s = number(seconds, "seconds", 1.0)
        if s < 0:
            raise BadParam(f"seconds {s} is negative")
        end = self.house.time + s
        while self.house.time + 1e-9 < end:
            yield
        return SkillStatus.success(waited=s)

    def skill_dock(self) -> Gen:
        docks = [f for f in self.world.furniture if f.kind == "dock"]
        if not docks:
            return SkillStatus.failure("no_path", "this house has no dock")
        dock = docks[0]
        path, door = self.planner.plan("furniture", dock.name, dock.center)
        if path is None:
            why = f" ({door} is closed)" if door else ""
            return SkillStatus.failure("no_path", f"no way to the dock{why}")
        self.planner.path = path
        yield
        failed = yield from self.base.follow(path, DEFAULT_SPEED)
        if failed is not None:
            return blocked(failed, "no_path")
        yield from self.base.turn_to(self.world.start[2])
        for _ in range(20):  # two seconds of charging, then it keeps charging while docked
            yield
        return SkillStatus.success(battery=round(self.body.battery, 3),
                                   pose=self.body.pose_result())

    def skill_guide(self, person: str = "", target: str = "") -> Gen:
        rp = self.belief.resolve(person, ("person",))
        rt = self.belief.resolve(target)
        if rp is None or rt is None:
            return SkillStatus.failure("unknown_target", f"'{person if rp is None else target}' "
                                       "is not in this world")
        who = rp[1]
        pe = self.belief.person(who)
        px, py = self.house.people_at[who]
        if not pe.present or math.dist((px, py), self.body.pose[:2]) > 2.0:
            return SkillStatus.failure("person_absent", f"{who} is not beside the robot "
                                       f"({math.dist((px, py), self.body.pose[:2]):.1f} m away)")
        xy = self.belief.believed_xy(*rt) or self.belief.kb_pose(*rt)[:2]
        path, door = self.planner.plan(rt[0], rt[1], xy, ignore=(who,))
        if path is None:
            if door:
                return blocked(("door_closed", f"{door} is closed", door))
            return SkillStatus.failure("no_path", f"no way to {rt[1]}")
        self.planner.path = path
        trail: list[tuple[float, float]] = [(px, py), (self.body.pose[0], self.body.pose[1])]
        body = self.scene.people[who]

        def follow_me() -> None:
            trail.append((self.body.pose[0], self.body.pose[1]))
            back, k = 0.9, len(trail) - 1
            while k > 0 and back > 0:
                seg = math.dist(trail[k], trail[k - 1])
                if seg >= back:
                    t = back / seg
                    x = trail[k][0] + (trail[k - 1][0] - trail[k][0]) * t
                    y = trail[k][1] + (trail[k - 1][1] - trail[k][1]) * t
                    self.house.move_person(who, x, y, self.body.xy)
                    return
                back -= seg
                k -= 1

        yield
        failed = yield from self.base.follow(path, 0.35, ignore=(body,), on_step=follow_me)
        if failed is not None:
            return blocked(failed)
        if rt[0] == "room" and self.world.room_at(*self.house.people_at[who]) != rt[1]:
            # the robot stopped just inside (a small room): it makes way, the person walks in
            inside = self._step_in(who, pe.radius, rt[1], self.body.xy)
            way = None
            if inside is None:
                way, inside = self._make_way(who, pe.radius, rt[1])
            if inside is None:
                return SkillStatus.failure("path_blocked", f"{who} cannot follow into the "
                                           f"{rt[1].replace('_', ' ')}: no room past the robot")
            if way:
                failed = yield from self.base.follow(way, 0.35, ignore=(body,))
                if failed is not None:
                    return blocked(failed)
            self.body.said.append("Please come in.")
            for _ in range(10):  # they walk in
                yield
            self.house.move_person(who, *inside, self.body.xy)
        return SkillStatus.success(pose=self.body.pose_result(),
                                   person=(round(self.house.people_at[who][0], 3),
                                           round(self.house.people_at[who][1], 3)))

    def _walking_grid(self, who: str, radius: float, *more: tuple[float, float, float, float]
                      ) -> Grid:
        """Where `who` (of `radius`) can stand: the house's footprints but theirs, and `more`."""
        return Grid.build(self.planner.bounds, self.planner.rooms,
                          [*self.planner.obstacles(ignore=(who,)), *more], radius)

    def _make_way(self, who: str, radius: float, room: str
                  ) -> tuple[list[tuple[float, float]] | None, tuple[float, float] | None]:
        """Where the robot drives in `room` so that `who` can walk in past it (its way there,
        and the person's spot): the free floor farthest from the person first."""
        g = self.planner.grid(ignore=(who,))
        xs, ys = g.centres()
        x0, y0, x1, y1 = self.belief.room(room).rect
        here = g.cell(*self.body.xy)
        free = g.free_cells() & (xs > x0) & (xs < x1) & (ys > y0) & (ys < y1) \
            & (g.areas() == g.areas()[here])  # (where the robot can drive)
        fx, fy = xs[free], ys[free]
        px, py = self.house.people_at[who]
        for k in np.argsort(-np.hypot(fx - px, fy - py), kind="stable")[:12:3]:
            at = (float(fx[k]), float(fy[k]))
            spot = self._step_in(who, radius, room, at)
            raw = g.astar(self.body.xy, (xs == at[0]) & (ys == at[1]), at, 0.0) \
                if spot is not None else None
            if raw is not None:
                return g.smooth(raw), spot
        return None, None

    def _step_in(self, who: str, radius: float, room: str, robot_at: tuple[float, float]
                 ) -> tuple[float, float] | None:
        """The spot in `room` nearest to `who` by the way they walk there, around walls,
        furniture, things and the robot at `robot_at` (they pass beside it), if any."""
        rx, ry = robot_at
        half = math.hypot(*BASE_SIZE[:2]) / 2  # (the robot as a person walking by sees it)
        g = self._walking_grid(who, radius, (rx - half, ry - half, rx + half, ry + half))
        xs, ys = g.centres()
        x0, y0, x1, y1 = self.belief.room(room).rect
        inside = ~g.blocked & (xs > x0 + radius) & (xs < x1 - radius) & (ys > y0 + radius) \
            & (ys < y1 - radius)
        if not inside.any():
            return None
        way = g.astar(self.house.people_at[who], inside, (rx, ry), math.dist((x0, y0), (x1, y1)))
        return way[-1] if way else None

    def skill_vacuum(self, room: str = "") -> Gen:
        """Sweep a room in lanes (boustrophedon) over the floor the base can reach.

        The coverage reported is the share of the room's *reachable* floor swept by the base's
        footprint - as real vacuum robots report it: the free floor cells under some position of
        the footprint whose centre is a free planning-grid cell connected to the robot. The band
        along walls and furniture that no footprint can touch is not counted (nor is floor
        walled off); a goal of 0.5 means half of what could be vacuumed was."""
        r = self.belief.resolve(room, ("room",))
        if r is None:
            return SkillStatus.failure("unknown_target", f"'{room}' is not a room")
        name = r[1]
        rm = self.belief.room(name)
        g = self.planner.grid()
        x0, y0, x1, y1 = rm.rect
        floor = Grid.build(self.world.bounds, [rm.rect], self.planner.obstacles(), 0.0)
        xs, ys = floor.centres()
        in_rect = (xs > x0) & (xs < x1) & (ys > y0) & (ys < y1)
        radius = BASE_SIZE[0] / 2
        reach = in_rect & reachable(g, self.body.pose[0], self.body.pose[1])
        target = dilate(reach, int(math.floor(radius / g.res + 0.5))) & in_rect & ~floor.blocked
        total = int(target.sum())
        lanes = coverage_lanes(g, reach, LANE_SPACING)
        if not lanes:
            if (in_rect & ~g.blocked).any():
                return SkillStatus.failure("no_path",
                                           f"no free floor of {name} can be reached from here")
            return SkillStatus.failure("path_blocked", f"no free floor in {name}")
        covered = self.house.covered.setdefault(name, set())

        def sweep() -> None:
            cx, cy, _ = self.body.pose
            i0, j0 = floor.cell(cx - radius, cy - radius)
            i1, j1 = floor.cell(cx + radius, cy + radius)
            for i in range(max(0, i0), min(floor.blocked.shape[0], i1 + 1)):
                for j in range(max(0, j0), min(floor.blocked.shape[1], j1 + 1)):
                    if target[i, j]:
                        covered.add((i, j))

        yield
        for lane in lanes:
            a = lane[0]
            here = (self.body.pose[0], self.body.pose[1])
            if math.dist(here, a) > 0.05:
                gi = np.zeros_like(g.blocked)
                gi[g.cell(*a)] = True
                raw = g.astar(here, gi, a, 0.0)
                if raw is None:
                    continue  # cannot happen for a connected lane; coverage would say so
                failed = yield from self.base.follow([*g.smooth(raw)[1:], a], DEFAULT_SPEED,
                                                     on_step=sweep)
                if failed is not None:
                    return blocked(failed, "path_blocked")
            failed = yield from self.base.follow(lane[1:], DEFAULT_SPEED, on_step=sweep)
            if failed is not None:
                return blocked(failed, "path_blocked")
        frac = sum(1 for c in covered if target[c]) / total if total else 0.0
        self.house.coverage[name] = round(frac, 4)
        return SkillStatus.success(coverage=round(frac, 4), room=name)


LANE_SPACING = 0.4  # m between vacuum lanes: under the footprint's width, so lanes overlap


def reachable(g: Grid, x: float, y: float) -> np.ndarray:
    """The free cells of `g` connected to the one nearest (x, y): where the centre can go."""
    i, j = g.cell(x, y)
    if not g.inside(i, j) or g.blocked[i, j]:
        near = g.nearest_free(x, y)
        if near is None:
            return np.zeros_like(g.blocked)
        i, j = near
    areas = g.areas()
    return np.asarray(areas == areas[i, j])


def dilate(mask: np.ndarray, k: int) -> np.ndarray:
    """`mask` grown by k cells in x and y (a square): the cells a square footprint of half-width
    k cells covers from some True centre."""
    out = mask.copy()
    for axis in (0, 1):
        src, n = out.copy(), out.shape[axis]
        for d in range(1, min(k, n - 1) + 1):
            lo = [slice(None)] * 2
            hi = [slice(None)] * 2
            lo[axis], hi[axis] = slice(0, n - d), slice(d, n)
            out[tuple(lo)] |= src[tuple(hi)]
            out[tuple(hi)] |= src[tuple(lo)]
    return out


def coverage_lanes(g: Grid, reach: np.ndarray, spacing: float) -> list[list[tuple[float, float]]]:
    """Boustrophedon lanes over the `reach` cells: the rows are cut into bands `spacing` high
    and each band's lane takes, per column, the reachable row nearest the band's middle - so a
    strip of floor narrower than a band (between a table and a counter, along a wall) still
    gets a lane. A lane breaks where a column has no reachable cell in its band or the step to
    the next column is not free; lanes alternate direction. Waypoints are kept only where the
    lane changes row."""
    rows = np.nonzero(reach.any(axis=0))[0]
    if rows.size == 0:
        return []
    step = max(1, int(round(spacing / g.res)))
    lanes: list[list[tuple[float, float]]] = []
    flip = False
    for b0 in range(int(rows[0]), int(rows[-1]) + 1, step):
        band = reach[:, b0:b0 + step]
        mid = (band.shape[1] - 1) / 2
        order = np.argsort(np.abs(np.arange(band.shape[1]) - mid), kind="stable")
        runs: list[list[tuple[int, int]]] = []
        cur: list[tuple[int, int]] = []
        for i in np.nonzero(band.any(axis=1))[0].tolist():
            j = b0 + int(order[np.argmax(band[i, order])])
            if cur and (cur[-1][0] != i - 1 or not g.line_free(g.center(*cur[-1]),
                                                                g.center(i, j))):
                runs.append(cur)
                cur = []
            cur.append((i, j))
        if cur:
            runs.append(cur)
        band_lanes = []
        for run in runs:
            if len(run) < 3:
                continue
            keep = [c for k, c in enumerate(run)
                    if k in (0, len(run) - 1) or run[k - 1][1] != c[1] or run[k + 1][1] != c[1]]
            band_lanes.append([g.center(*c) for c in keep])
        if flip:
            band_lanes = [lane[::-1] for lane in reversed(band_lanes)]
        lanes.extend(band_lanes)
        flip = not flip
    return lanes


def _along(path: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Points along a path's legs, 21 a leg (the path itself when it has one point)."""
    return [(a[0] + (b[0] - a[0]) * k / 20, a[1] + (b[1] - a[1]) * k / 20)
            for a, b in zip(path, path[1:], strict=False) for k in range(21)] or list(path)

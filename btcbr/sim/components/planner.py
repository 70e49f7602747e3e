"""`Planner`: the occupancy grid of what the base must avoid now, and the shortest way to the
region where the robot may stand to act on a target (a ring around an object or person, the
near side of a door, the inside of a room), through the grid's roadmap (`Grid.route`).
Planning costs no simulated time.
"""

from __future__ import annotations

import math

import numpy as np

from btcbr.sim.components.arm import REACH
from btcbr.sim.components.base import CLEARANCE
from btcbr.sim.components.belief import Belief
from btcbr.sim.components.body import Body, wrap_angle
from btcbr.sim.components.house import House, Rect
from btcbr.sim.grid import Grid, Layout, hypot_within, rect_offsets
from btcbr.sim.pb import p
from btcbr.sim.scene import ARM_MOUNT, BASE_SIZE

INFLATION = 0.33  # base half-diagonal + a little: a free cell is a safe centre
NO_REACH_RADIUS = 0.12  # m: standing spots this near one the arm failed from are passed over
EDGE = 0.2  # a wall within this of the house's bounds is an outer wall
# how far from a thing on furniture the base may stand when nearer is blocked: the arm's
# reach from its mount, ahead of the base's centre, less a margin for the grasp's approach
STRETCH = REACH + ARM_MOUNT[0] - 0.03
CLOSE_IN = INFLATION - BASE_SIZE[0] / 2 - CLEARANCE  # how much nearer a base that faces a
# side squarely may come than a free cell's centre (`Base.close_in`)

Path = list[tuple[float, float]]


class Planner:
    """Plans paths; keeps the last one (`path`, drawn on the dashboard's map) and its goal."""

    def __init__(self, house: House, body: Body, belief: Belief) -> None:
        self.house = house
        self.body = body
        self.belief = belief
        self.world = house.world
        self.path: Path = []
        self.goal: tuple[float, float, float] | None = None  # x, y, yaw at the path's end
        self.no_reach: dict[str, list[tuple[float, float]]] = {}  # target -> spots the arm
        #   could not reach it from (`unreachable_from`)
        # what never moves (the world's walls, furniture, zones and rooms), read once
        self.walls = [wall.rect for wall in self.world.walls]
        x0, y0, x1, y1 = self.world.bounds  # the walls that part rooms (one along the house's
        # edge parts no two points inside it)
        self.inner_walls = [r for r in self.walls
                            if not (r[2] <= x0 + EDGE or r[0] >= x1 - EDGE
                                    or r[3] <= y0 + EDGE or r[1] >= y1 - EDGE)]
        self._doors: tuple[tuple, list[Rect]] = ((), [])
        self.furniture = [(f.name, f.rect) for f in self.world.furniture if not f.floor]
        self._furniture_rects = [rect for _, rect in self.furniture]  # (`placed`, no ignore)
        self.forbidden = [f.rect for f in self.world.forbidden]
        self.bounds, self.rooms = self.world.bounds, [r.rect for r in self.world.rooms]
        self.layout = Layout(self.bounds, tuple(self.rooms), tuple(self.walls))  # (`Grid.of`)

    def obstacles(self, ignore: tuple[str, ...] = ()) -> list[Rect]:
        """Footprints the base must avoid now: walls, doors, furniture, people, floor objects."""
        return self.walls + self.placed(ignore)

    def placed(self, ignore: tuple[str, ...] = ()) -> list[Rect]:
        """`obstacles` but the walls: what is placed in the house (doors as they stand,
        furniture, people, floor objects, forbidden zones)."""
        h = self.house
        rects = list(self.door_rects())
        rects += [rect for name, rect in self.furniture if name not in ignore] if ignore \
            else self._furniture_rects
        for pe in self.world.people:
            if pe.present and pe.name not in ignore:
                x, y = h.people_at[pe.name]
                rects.append((x - pe.radius, y - pe.radius, x + pe.radius, y + pe.radius))
        for name, body in h.scene.objects.items():
            if name == self.body.held or name in h.given or name in ignore:
                continue
            lo, hi = p.getAABB(body, -1, h.client)  # (positional: parsed faster)
            if lo[2] < 0.1:
                rects.append((lo[0], lo[1], hi[0], hi[1]))
        return rects + self.forbidden

    def grid(self, ignore: tuple[str, ...] = (), open_doors: bool = False) -> Grid:
        """The grid of free centres now; with `open_doors`, as if every closed door were open."""
        placed = self.placed(ignore)
        if open_doors:  # (the doors are placed, never walls)
            h = self.house
            closed = {h.scene.doors[n] for n, f in h.door_open.items() if f < 0.5}
            keep = [h.aabb_rect(body) for body in closed]
            placed = [r for r in placed if r not in keep]
        return Grid.of(self.layout, placed, INFLATION)

    def goal_region(self, g: Grid, kind: str, name: str,
                    xy: tuple[float, float]) -> tuple[np.ndarray, tuple[float, float], float]:
        """Cells where the robot may stand to act on the target, the point to aim at, slack.
        Only the cells near the target are looked at (`Grid.window`): the rest are no goal."""
        goals = np.zeros_like(g.blocked)
        (at, region), aim, slack = self.goal_window(g, kind, name, xy)
        goals[at[0]:at[0] + region.shape[0], at[1]:at[1] + region.shape[1]] = region
        return goals, aim, slack

    def goal_window(self, g: Grid, kind: str, name: str, xy: tuple[float, float]
                    ) -> tuple[tuple[tuple[int, int], np.ndarray], tuple[float, float], float]:
        """`goal_region` as ((first cell, goal cells) of a window of the grid, aim, slack): what
        `Grid.route` takes, without a grid-sized array."""
        (win, region), aim, slack = self._goal_window(g, kind, name, xy)
        spots = self.no_reach.get(name)
        if spots and region.any():  # not where the arm could not reach it from, if elsewhere
            i = g.origin[0] + (np.arange(win[0].start, win[0].stop) + 0.5) * g.res
            j = g.origin[1] + (np.arange(win[1].start, win[1].stop) + 0.5) * g.res
            away = np.ones_like(region)
            for x, y in spots:
                away &= (i[:, None] - x) ** 2 + (j[None, :] - y) ** 2 > NO_REACH_RADIUS ** 2
            if (region & away).any():
                region = region & away
        return ((win[0].start, win[1].start), region), aim, slack

    def unreachable_from(self, target: str, at: tuple[float, float]) -> None:
        """The arm could not reach `target` with the base at `at`: the way planned to it next
        ends at another standing spot when there is one (until the robot is reset)."""
        self.no_reach.setdefault(target, []).append((float(at[0]), float(at[1])))

    def _goal_window(self, g: Grid, kind: str, name: str, xy: tuple[float, float]
                     ) -> tuple[tuple[tuple[slice, slice], np.ndarray], tuple[float, float], float]:
        def near(reach: float, rect: Rect | None = None, sight: bool = True
                 ) -> tuple[tuple[slice, slice], np.ndarray, np.ndarray, np.ndarray]:
            r = rect or (xy[0], xy[1], xy[0], xy[1])
            around = (r[0] - reach, r[1] - reach, r[2] + reach, r[3] + reach)
            win, xs, ys = g.window(around)
            free = g.free_cells()[win]
            if sight:  # not behind a wall or a shut door: a hand-over or a grasp through it
                seen = self.in_sight(xs, ys, ((r[0] + r[2]) / 2, (r[1] + r[3]) / 2), around)
                if seen is not True:  # (True: no wall or door near, every cell sees it)
                    free = free & seen
            return win, xs, ys, free

        b = self.belief
        if kind == "object":
            o = b.obj(name)
            lo, hi = (0.42, 0.62) if o.on else (o.size[0] / 2 + 0.3, o.size[0] / 2 + 0.6)
            win, xs, ys, free = near(hi)
            if not o.on:
                return (win, free & hypot_within(xs - xy[0], ys - xy[1], lo, hi)), xy, hi
            d = np.hypot(xs - xy[0], ys - xy[1])  # (a small window: its distances are read)
            within = (d >= lo) & (d <= hi)
            ring = free & within
            if not ring.any() and not self._movable_keeps_away(g, win, within):
                # a thing far in on its furniture: the arm at full stretch; farther in still,
                # from in front of a side, where the base closes in first (`Base.close_in`)
                for hi, facing in ((STRETCH, False), (STRETCH + CLOSE_IN + g.res, True)):
                    win, xs, ys, free = near(hi)
                    d = np.hypot(xs - xy[0], ys - xy[1])
                    ring = free & (d >= lo) & (d <= hi)
                    if facing:
                        dx, dy = rect_offsets(xs, ys, b.furniture(o.on).rect)
                        ring &= (dx == 0) | (dy == 0)
                    if ring.any():
                        break
            if ring.any():  # as close as the furniture lets the base come
                ring &= d <= d[ring].min() + 0.06
            return (win, ring), xy, hi
        if kind == "person":
            win, xs, ys, free = near(1.25)
            return (win, free & hypot_within(xs - xy[0], ys - xy[1], 0.75, 1.25)), xy, 1.25
        if kind == "furniture":
            f = b.furniture(name)
            if f.floor:
                win, xs, ys, free = near(0.08, sight=False)
                return (win, free & hypot_within(xs - xy[0], ys - xy[1], 0.0, 0.08)), xy, 0.08
            win, xs, ys, free = near(0.55, f.rect)
            reach = max(f.size[0], f.size[1]) / 2
            dx, dy = rect_offsets(xs, ys, f.rect)
            ring = free & hypot_within(dx, dy, 0.3, 0.55)
            facing = ring & ((dx == 0) | (dy == 0))  # in front of a side, not at a corner
            if facing.any():  # and as close as it lets the base come: the arm reaches over
                # the edge onto a worktop's near spots (diagonal from a corner, or 0.55 m off,
                # they are out of reach at its height)
                gap = dx + dy  # (one of them is 0)
                ring = facing & (gap <= gap[facing].min() + 0.06)
            return (win, ring), xy, 0.55 + reach
        if kind == "door":
            door = b.door(name)
            win, xs, ys, free = near(1.0, sight=False)
            here = self.world.room_at(self.body.pose[0], self.body.pose[1])
            side = np.ones_like(free)
            if here in door.rooms:
                normal = ys - xy[1] if door.axis == "x" else xs - xy[0]
                r = b.room(here)
                sign = 1 if (r.center[1] > xy[1] if door.axis == "x" else r.center[0] > xy[0]) \
                    else -1
                side = np.asarray(normal * sign > 0)
            return (win, free & side & hypot_within(xs - xy[0], ys - xy[1], 0.6, 1.0)), xy, 1.0
        r = b.room(name)
        x0, y0, x1, y1 = r.rect
        win, xs, ys, free = near(0.0, r.rect, sight=False)
        inside = free & (xs > x0) & (xs < x1) & (ys > y0) & (ys < y1)
        if not inside.any():
            return (win, inside), xy, 0.0
        d = np.hypot(xs - xy[0], ys - xy[1])
        best = d[inside].min()
        return (win, inside & (d <= best + 0.3)), xy, best + 0.3

    def in_sight(self, xs: np.ndarray, ys: np.ndarray, target: tuple[float, float],
                 around: Rect | None = None) -> np.ndarray | bool:
        """Which of the points (xs, ys, broadcast) see `target` past the walls and the doors
        as they stand: the straight line between crosses none of their footprints (touching a
        corner is no crossing; Liang-Barsky clipping, all footprints at once). Only those in
        `around` (a rect holding the points and the target; by default their bounds) are
        looked at: True when there are none (a room's middle)."""
        lo_x, lo_y, hi_x, hi_y = around or (
            min(float(xs.min()), target[0]), min(float(ys.min()), target[1]),
            max(float(xs.max()), target[0]), max(float(ys.max()), target[1]))
        rects = [r for r in (*self.inner_walls, *self.door_rects())
                 if r[0] < hi_x and r[2] > lo_x and r[1] < hi_y and r[3] > lo_y]
        if not rects:
            return True
        box = np.asarray(rects)[:, :, None, None]  # (barrier, x0 y0 x1 y1, points...)
        enter: np.ndarray | float = 0.0
        leave: np.ndarray | float = 1.0
        with np.errstate(divide="ignore", invalid="ignore"):
            for at, to, a, b in ((xs, target[0], box[:, 0], box[:, 2]),
                                 (ys, target[1], box[:, 1], box[:, 3])):
                d = to - at
                t0, t1 = (a - at) / d, (b - at) / d
                inside = (at > a) & (at < b)  # (parallel to the slab: inside it, or never)
                enter = np.maximum(enter, np.where(d == 0, np.where(inside, 0.0, 2.0),
                                                   np.minimum(t0, t1)))
                leave = np.minimum(leave, np.where(d == 0, np.where(inside, 1.0, -1.0),
                                                   np.maximum(t0, t1)))
        return ~np.logical_or.reduce(enter < leave, axis=0)

    def door_rects(self) -> list[Rect]:
        """The doors' footprints as they stand now (asked anew when a door has moved)."""
        state = tuple(self.house.door_open.values())
        if self._doors[0] != state:
            h = self.house
            self._doors = (state, [h.aabb_rect(body) for body in h.scene.doors.values()])
        return self._doors[1]

    def plan(self, kind: str, name: str, xy: tuple[float, float],
             ignore: tuple[str, ...] = ()) -> tuple[Path | None, str]:
        """The shortest way to the target's standing region (`Grid.route`): (path, blocking
        closed door or "")."""
        start = (self.body.pose[0], self.body.pose[1])
        for open_doors in (False, True):
            g = self.grid(ignore, open_doors)
            (at, goals), aim, slack = self.goal_window(g, kind, name, xy)
            if not goals.any():
                continue
            path = g.route(start, goals, aim, slack, at)
            if path is not None:
                if open_doors:
                    doors = self.house.doors_crossed(path)
                    return None, doors[0] if doors else "a closed door"
                return path, ""
        return None, ""

    def _movable_keeps_away(self, g: Grid, win: tuple[slice, slice], near: np.ndarray) -> bool:
        """Whether the cells `near` (of `g`'s window `win`) are free but for the things on the
        floor: then what blocks them can be moved (the default recovery pulls a box aside),
        and the arm is not sent to full stretch past it."""
        fixed = self.grid(ignore=tuple(self.house.scene.objects))
        return fixed.blocked.shape == g.blocked.shape and \
            bool((fixed.free_cells()[win] & near).any())

    def standing_room(self, kind: str, name: str, xy: tuple[float, float]) -> bool:
        """Whether any free floor lies where the base may stand to act on the target (doors as
        if open): without it no way can end there, however often it is planned."""
        return bool(self.goal_window(self.grid(open_doors=True), kind, name, xy)[0][1].any())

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

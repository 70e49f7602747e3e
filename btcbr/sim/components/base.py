"""`Base`: motion of the mobile base — turn, drive straight keeping clear, follow a path; the
dock's charging; the constraint that moves an object the base pushes or pulls.

Motions are generators: each `yield` is one tick (`TICK_SECONDS`) of motion.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Generator

from btcbr.core.robot import TICK_SECONDS
from btcbr.sim.components.body import Body, wrap_angle
from btcbr.sim.components.house import House
from btcbr.sim.pb import p
from btcbr.sim.scene import BASE_SIZE

DT = TICK_SECONDS
CLEARANCE = 0.02  # the base must keep this far from anything static
TURN_RATE = 1.5  # rad/s
DEFAULT_SPEED = 0.5  # m/s
ROBOT_RADIUS = math.hypot(BASE_SIZE[0], BASE_SIZE[1]) / 2
CLOSE_IN_MAX = 0.2  # the farthest `close_in` drives: from a free cell beside the furniture

Failed = tuple[str, str, str]  # (reason, detail, the door or thing in the way)


class Base:
    """Moves `body` through `house`, stopping short of anything in the way."""

    def __init__(self, house: House, body: Body) -> None:
        self.house = house
        self.body = body
        self.client = house.client
        self.scene = house.scene
        self._push_cid: int | None = None
        self._push_target: tuple[float, float, float] | None = None

    def clearance(self, ignore: tuple[int, ...] = ()) -> tuple[str, float] | None:
        """The nearest thing closer than CLEARANCE to the base, or None if clear."""
        c = self.client
        lo, hi = p.getAABB(self.scene.base, physicsClientId=c)
        m = CLEARANCE + 0.01
        hits = p.getOverlappingObjects((lo[0] - m, lo[1] - m, 0.0), (hi[0] + m, hi[1] + m, hi[2]),
                                       physicsClientId=c) or []
        skip = {self.scene.base, self.scene.arm, self.scene.floor, *ignore}
        if self.body.held is not None:
            skip.add(self.scene.objects[self.body.held])
        for body in {b for b, _ in hits} - skip:
            if body in self.scene.furniture.values() and self.scene.names[body] in {
                    f.name for f in self.house.world.furniture if f.floor}:
                continue
            pts = p.getClosestPoints(self.scene.base, body, CLEARANCE, physicsClientId=c)
            if pts:
                return self.scene.names.get(body, "a wall"), min(q[8] for q in pts)
        return None

    def turn_to(self, yaw: float, rate: float = TURN_RATE) -> Generator[None, None, None]:
        body = self.body
        while True:
            diff = wrap_angle(yaw - body.pose[2])
            if abs(diff) < 1e-3:
                return
            step = max(-rate * DT, min(rate * DT, diff))
            body.set_base(body.pose[0], body.pose[1], body.pose[2] + step)
            body.drain(0.0002)
            yield

    def drive_to(self, x: float, y: float, speed: float, ignore: tuple[int, ...] = ()
                 ) -> Generator[None, None, str | None]:
        """Straight to (x, y) keeping the heading; returns the name of what blocked, if any.

        A step that leaves the base no nearer the thing it already touches is not blocked by
        it: a base that turned against a table can still back away from it."""
        body = self.body
        near = self.clearance(ignore)
        while True:
            cx, cy, yaw = body.pose
            d = math.hypot(x - cx, y - cy)
            if d < 1e-4:
                return None
            step = min(d, speed * DT)
            nx, ny = cx + (x - cx) / d * step, cy + (y - cy) / d * step
            body.set_base(nx, ny, yaw)
            hit = self.clearance(ignore)
            if hit is not None and (near is None or hit[0] != near[0] or hit[1] < near[1]):
                body.set_base(cx, cy, yaw)
                return hit[0]
            near = hit
            body.drain(0.001 * step)
            self.near_dynamic()
            yield

    def near_dynamic(self) -> None:
        """Moving close to a loose object: let physics run so contacts are real."""
        x, y, _ = self.body.pose
        for name, body in self.scene.objects.items():
            if name == self.body.held:
                continue
            (ox, oy, oz), _ = self.house.body_pose(body)
            if oz < 0.5 and math.hypot(ox - x, oy - y) < ROBOT_RADIUS + 0.4:
                self.house.disturb(3)
                return

    def follow(self, path: list[tuple[float, float]], speed: float,
               ignore: tuple[int, ...] = (), on_step: Callable[[], None] | None = None
               ) -> Generator[None, None, Failed | None]:
        """Drive a path (turn, then straight, per leg); returns (reason, detail, the door or
        thing in the way) on failure."""
        yield from self.back_out()
        for k, (wx, wy) in enumerate(path):
            x, y, _ = self.body.pose
            if math.hypot(wx - x, wy - y) < 0.02:
                continue
            doors = self.house.doors_crossed([(x, y), *path[k:]])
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
                return ("path_blocked", f"{blocker} is in the way at ({self.body.pose[0]:.2f}, "
                                        f"{self.body.pose[1]:.2f})", blocker)
        return None

    def close_in(self, rect: tuple[float, float, float, float], speed: float = 0.2
                 ) -> Generator[None, None, bool]:
        """From in front of a side of the furniture `rect`, face it squarely and drive
        straight up to it (to CLEARANCE: nearer than a free cell of the planning grid, whose
        margin lets the base turn anywhere); whether it moved. `back_out` undoes it."""
        x0, y0, x1, y1 = rect
        x, y, _ = self.body.pose
        if x0 <= x <= x1 and (y < y0 or y > y1):
            (dx, dy), gap = ((0.0, 1.0), y0 - y) if y < y0 else ((0.0, -1.0), y - y1)
        elif y0 <= y <= y1 and (x < x0 or x > x1):
            (dx, dy), gap = ((1.0, 0.0), x0 - x) if x < x0 else ((-1.0, 0.0), x - x1)
        else:
            return False  # at a corner: no side faces the base
        gap -= BASE_SIZE[0] / 2 + CLEARANCE
        if not 0.01 <= gap <= CLOSE_IN_MAX:
            return False  # already there, or not standing at the furniture at all
        return (yield from self._drive_in(dx, dy, gap, speed))

    def approach(self, xy: tuple[float, float], distance: float, speed: float = 0.2
                 ) -> Generator[None, None, bool]:
        """Face the point `xy` and drive straight toward it until `distance` from it (or
        CLEARANCE from what is in the way), at most CLOSE_IN_MAX; whether it moved. A loose
        thing on the floor is come nearer to as furniture is (`close_in`); `back_out` undoes
        it."""
        x, y, _ = self.body.pose
        far = math.dist((x, y), xy)
        step = min(far - distance, CLOSE_IN_MAX)
        if step < 0.01:
            return False
        return (yield from self._drive_in((xy[0] - x) / far, (xy[1] - y) / far, step, speed))

    def _drive_in(self, dx: float, dy: float, step: float, speed: float
                  ) -> Generator[None, None, bool]:
        """Face (dx, dy), drive `step` along it, and remember where from (`back_out`)."""
        x, y, _ = self.body.pose
        yield from self.turn_to(math.atan2(dy, dx))
        yield from self.drive_to(x + dx * step, y + dy * step, speed)
        self.body.closed_in_from = (x, y)
        return True

    def back_out(self) -> Generator[None, None, None]:
        """Back to where `close_in` or `approach` started, heading kept (before the base
        turns)."""
        start, self.body.closed_in_from = self.body.closed_in_from, None
        if start is not None:
            yield from self.drive_to(*start, 0.2)

    # -- the dock -----------------------------------------------------------------------------
    def docked(self) -> bool:
        return self.house.on_dock(self.body.pose[:2])

    def charge(self) -> None:
        """End of every tick: the dock charges the battery (10 % per second)."""
        if self.body.battery < 1.0 and self.docked():
            self.body.battery = min(1.0, self.body.battery + 0.01)

    # -- pushing ------------------------------------------------------------------------------
    def pin(self, body: int, at: tuple[float, float, float]) -> None:
        """Hold a pushed object to a point that `drag` moves (the base's contact, modelled)."""
        self._push_cid = p.createConstraint(body, -1, -1, -1, p.JOINT_FIXED, (0, 0, 0),
                                            (0, 0, 0), at, physicsClientId=self.client)
        self._push_target = at

    def drag(self, to: tuple[float, float, float]) -> None:
        self._push_target = to

    def unpin(self) -> None:
        if self._push_cid is not None:
            p.removeConstraint(self._push_cid, physicsClientId=self.client)
        self._push_cid = None
        self._push_target = None

    def before_step(self) -> None:
        """Before each physics step: the pinned object is pulled toward its target."""
        if self._push_cid is not None and self._push_target is not None:
            p.changeConstraint(self._push_cid, self._push_target, maxForce=120.0,
                               physicsClientId=self.client)

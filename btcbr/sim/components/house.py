"""`House`: the physical house in one PyBullet client — bodies, doors, people, the clock.

State that the world keeps whatever the robot believes: how far each door is open, where each
person stands, which object a person took, how much floor was vacuumed, simulated time, and
how many more ticks physics must run because something was disturbed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from btcbr.sim.pb import p
from btcbr.sim.scene import Scene, door_pose
from btcbr.sim.world import World

Pose = tuple[tuple[float, float, float], tuple[float, float, float, float]]
Rect = tuple[float, float, float, float]


class House:
    """Bodies of one world in one client, and the state of the things in it."""

    def __init__(self, scene: Scene, stats: dict[str, float]) -> None:
        self.scene = scene
        self.world: World = scene.world
        self.client = scene.client
        self.stats = stats  # physics steps, camera images: kept across resets
        self.time = 0.0
        self.door_open = {d.name: (1.0 if d.open else 0.0) for d in self.world.doors}
        self.people_at = {pe.name: pe.at for pe in self.world.people}
        self.given: dict[str, str] = {}  # object -> person who took it
        self.covered: dict[str, set[tuple[int, int]]] = {}  # room -> vacuumed grid cells
        self.coverage: dict[str, float] = {}  # room -> vacuumed share of its reachable floor
        self._settle = 0

    def body_pose(self, body: int) -> Pose:
        pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=self.client)
        return tuple(pos), tuple(orn)

    def aabb_rect(self, body: int) -> Rect:
        """A body's footprint on the floor (x0, y0, x1, y1)."""
        lo, hi = p.getAABB(body, physicsClientId=self.client)
        return (lo[0], lo[1], hi[0], hi[1])

    # -- physics budget -----------------------------------------------------------------------
    def disturb(self, ticks: int = 10) -> None:
        """Something may set dynamic bodies moving: step physics for at least `ticks` ticks."""
        self._settle = max(self._settle, ticks)

    def must_step(self, held: str | None) -> bool:
        """Physics runs this tick: a disturbance is still settling, or an object moves."""
        return self._settle > 0 or self.moving(held)

    def stepped(self) -> None:
        self._settle = max(0, self._settle - 1)

    def moving(self, held: str | None) -> bool:
        """A loose object (not the held one, nor one a person holds) is in motion."""
        for name, body in self.scene.objects.items():
            if name == held or name in self.given:
                continue
            v, w = p.getBaseVelocity(body, physicsClientId=self.client)
            if v[0] * v[0] + v[1] * v[1] + v[2] * v[2] > 1e-4 or (
                    w[0] * w[0] + w[1] * w[1] + w[2] * w[2] > 1e-2):
                return True
        return False

    # -- doors and people ---------------------------------------------------------------------
    def pose_door(self, name: str, fraction: float) -> None:
        door = next(d for d in self.world.doors if d.name == name)
        self.door_open[name] = fraction
        pos, orn = door_pose(door, fraction)
        p.resetBasePositionAndOrientation(self.scene.doors[name], pos, orn,
                                          physicsClientId=self.client)

    def doors_crossed(self, path: list[tuple[float, float]]) -> list[str]:
        """Closed doors whose panels a path crosses (the panel grown by the robot's radius),
        in the order the path meets them: the first is the one to open first (behind a shut
        study door, the pantry's was opened first, and its way was shut)."""
        met = []
        for name, frac in self.door_open.items():
            if frac >= 0.5:
                continue
            lo, hi = p.getAABB(self.scene.doors[name], physicsClientId=self.client)
            r = (lo[0] - 0.2, lo[1] - 0.2, hi[0] + 0.2, hi[1] + 0.2)
            along = 0.0
            for a, b in zip(path, path[1:], strict=False):
                n = max(2, int(math.dist(a, b) / 0.05))
                k = next((k for k in range(n + 1)
                          if r[0] <= a[0] + (b[0] - a[0]) * k / n <= r[2]
                          and r[1] <= a[1] + (b[1] - a[1]) * k / n <= r[3]), None)
                if k is not None:
                    met.append((along + math.dist(a, b) * k / n, name))
                    break
                along += math.dist(a, b)
        return [name for _, name in sorted(met)]

    def on_dock(self, xy: Sequence[float]) -> bool:
        """Whether a base centred at `xy` sits on a dock (its charging contacts touch)."""
        return any(f.kind == "dock" and math.dist(f.center, xy[:2]) < 0.15
                   for f in self.world.furniture)

    def move_person(self, name: str, x: float, y: float, facing: tuple[float, float]) -> None:
        """A person walks to (x, y); what they hold stays in their hand, toward `facing`."""
        person = next(pe for pe in self.world.people if pe.name == name)
        self.people_at[name] = (x, y)
        z = person.height / 2 if person.present else -10.0
        p.resetBasePositionAndOrientation(self.scene.people[name], (x, y, z), (0, 0, 0, 1),
                                          physicsClientId=self.client)
        for obj, holder in self.given.items():
            if holder == name:
                self.put_in_hand(obj, name, facing)

    def put_in_hand(self, obj: str, person: str, facing: tuple[float, float]) -> None:
        """An object a person took stays in their hand (static), toward `facing` (the robot)."""
        pe = next(q for q in self.world.people if q.name == person)
        px, py = self.people_at[person]
        x, y = facing
        d = math.hypot(x - px, y - py) or 1.0
        hx, hy = px + (x - px) / d * (pe.radius + 0.05), py + (y - py) / d * (pe.radius + 0.05)
        body = self.scene.objects[obj]
        p.resetBasePositionAndOrientation(body, (hx, hy, 1.0), (0, 0, 0, 1),
                                          physicsClientId=self.client)
        p.resetBaseVelocity(body, (0, 0, 0), (0, 0, 0), physicsClientId=self.client)

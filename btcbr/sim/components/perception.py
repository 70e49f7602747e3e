"""`Perception`: the head camera (RGB, depth, segmentation) and what it tells — detections
and their positions, a box's yaw, a door's state — and the world state the goals are checked
on, as the robot's senses give it. Sounds heard are kept here too.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

from btcbr.core.robot import WorldState
from btcbr.sim import camera
from btcbr.sim.components.belief import Belief
from btcbr.sim.components.body import Body, wrap_angle
from btcbr.sim.components.house import House
from btcbr.sim.pb import p

FrameListener = Callable[[camera.Frame], None]


class Perception:
    """Senses of `body` in `house`; `listeners` get every rendered frame (--trace-frames)."""

    def __init__(self, house: House, body: Body, belief: Belief,
                 listeners: list[FrameListener]) -> None:
        self.house = house
        self.body = body
        self.belief = belief
        self.scene = house.scene
        self.listeners = listeners
        self.heard: list[str] = []  # sounds the robot heard, oldest first

    def capture(self, field: camera.Field) -> camera.Frame:
        t = time.perf_counter()
        frame = camera.capture(self.house.client, self.body.eye, self.body.pose[2], field)
        stats = self.house.stats
        stats["camera_seconds"] += time.perf_counter() - t
        stats["camera_images"] += 1
        for listener in self.listeners:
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
            o = self.belief.obj(name)
            radius = o.size[0] / 2 if o.shape != "box" else min(o.size[:2]) / 2
            return camera.detect(frame, self.scene.objects[name], radius, cap=True)
        if kind == "person":
            return camera.detect(frame, self.scene.people[name],
                                 self.belief.person(name).radius, cap=False)
        body = {**self.scene.furniture, **self.scene.doors}.get(name)
        return None if body is None else camera.detect(frame, body, 0.0, cap=False)

    def position(self, det: camera.Detection, name: str, kind: str) -> tuple[float, ...]:
        """Where a detection puts the thing's centre (a person's at half their height)."""
        x, y, top = det.position
        if kind == "object":
            o = self.belief.obj(name)
            return (x, y, top - o.size[2] / 2)
        if kind == "person":
            return (x, y, self.belief.person(name).height / 2)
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
        o = self.belief.obj(name)
        yaw = math.atan2(major[1], major[0])
        return yaw if o.size[0] >= o.size[1] else yaw - math.pi / 2

    def door_state(self, name: str) -> str:
        """"open" or "closed", as the camera sees the panel: open when swung over 30 degrees."""
        _, orn = self.house.body_pose(self.scene.doors[name])
        yaw = p.getEulerFromQuaternion(orn)[2]
        shut_yaw = 0.0 if self.belief.door(name).axis == "x" else math.pi / 2
        return "open" if abs(wrap_angle(yaw - shut_yaw)) > math.radians(30) else "closed"

    def world_state(self) -> WorldState:
        """The Robot protocol's world query: what the robot's senses tell now."""
        h = self.house
        w = h.world
        positions: dict[str, tuple[float, float, float]] = {}
        for o in w.objects:
            (x, y, z), _ = h.body_pose(self.scene.objects[o.name])
            positions[o.name] = (round(x, 4), round(y, 4), round(z, 4))
        for pe in w.people:
            x, y = h.people_at[pe.name]
            positions[pe.name] = (round(x, 4), round(y, 4), round(pe.height / 2, 4))
        inside: dict[str, str] = {}
        on: dict[str, str] = {}
        for o in w.objects:
            if o.name in h.given or o.name == self.body.held:
                continue
            how, where = w.support(o, positions[o.name])
            if how:
                (inside if how == "inside" else on)[o.name] = where
        return WorldState(
            held=self.body.held, in_hand=dict(h.given), inside=inside, on=on,
            doors={d.name: self.door_state(d.name) for d in w.doors},
            coverage=dict(h.coverage),
            rooms={n: w.room_at(x, y) for n, (x, y, _) in positions.items()},
            positions=positions, heard=tuple(self.heard), docked=h.on_dock(self.body.pose),
            base=(round(self.body.pose[0], 4), round(self.body.pose[1], 4)),
            base_room=w.room_at(self.body.pose[0], self.body.pose[1]))

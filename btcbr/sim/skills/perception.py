"""Skills that perceive: camera look (far/near), the knowledge base, inspections, listening."""

from __future__ import annotations

import math
from collections.abc import Generator
from dataclasses import replace
from typing import Any

import numpy as np

from btcbr.core.robot import SkillStatus
from btcbr.core.status import State
from btcbr.sim import camera
from btcbr.sim.components.base import DEFAULT_SPEED
from btcbr.sim.components.body import wrap_angle
from btcbr.sim.grid import path_length
from btcbr.sim.pb import p
from btcbr.sim.scene import BASE_SIZE
from btcbr.sim.skills.common import BadParam, Gen, SkillSet, number


class PerceptionSkills(SkillSet):
    """Skills that perceive: camera look (far/near), the knowledge base, inspections, listening."""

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
            if kind == "object" and name in self.belief.objects:
                out.append(tuple(self.belief.objects[name]["pose"]))
            else:
                out.append(tuple(self.belief.kb_pose(kind, name)))
        return out

    def _surfaces(self, where: str) -> list[tuple[float, float, float]]:
        """Where to look in a place someone named (a room: its furniture tops and its floor; a
        piece of furniture: its top); none for a name that is not a room or furniture."""
        names = self.world.names()
        if names.get(where) == "furniture":
            f = self.belief.furniture(where)
            return [(f.center[0], f.center[1], f.top)]
        if names.get(where) != "room":
            return []
        r = self.belief.room(where)
        return [*((f.center[0], f.center[1], f.top) for f in self.world.furniture
                  if f.room == where and not f.floor), (r.center[0], r.center[1], 0.0)]

    def _scan(self, cands: list[tuple[str, str]], fld: camera.Field, steps: tuple[int, ...],
              injected: bool, seen: set[str], told: list[tuple[float, float, float]]
              ) -> Generator[None, None, dict[str, Any] | None]:
        """Turn through headings (the hints first, then where it was said to be), one image
        each; the first detection."""
        base_yaw = self.body.pose[2]
        headings = [(base_yaw, fld.tilt)]
        for hx, hy, hz in [*self._hints(cands), *told]:
            d = math.dist((hx, hy), self.body.pose[:2])
            if d > 0.05:
                # tilt down far enough to have the hinted spot in the middle of the image (down
                # to 80 degrees: a can on the floor by the robot's feet)
                tilt = math.degrees(math.atan2(self.body.eye[2] - hz, d))
                headings.append((math.atan2(hy - self.body.pose[1], hx - self.body.pose[0]),
                                 min(80.0, max(fld.tilt, tilt))))
        headings += [(base_yaw + math.radians(d), fld.tilt) for d in steps]
        tried: list[tuple[float, float]] = []
        for yaw, tilt in headings:
            if any(abs(wrap_angle(yaw - ty)) < math.radians(10) and abs(tilt - tt) < 8
                   for ty, tt in tried):
                continue
            tried.append((yaw, tilt))
            yield from self.base.turn_to(yaw)
            frame = self.perception.capture(replace(fld, tilt=tilt) if tilt != fld.tilt else fld)
            yield
            seen |= set(self.perception.visible_names(frame))
            if injected:
                continue
            for kind, name in cands:
                if kind == "object" and name == self.body.held:
                    continue
                det = self.perception.detect(frame, name, kind)
                if det is None or det.distance > fld.far:
                    continue
                pose = self.perception.position(det, name, kind)
                info: dict[str, Any] = {"found": name, "kind": kind, "field": fld.name,
                                        "pose": tuple(round(v, 4) for v in pose),
                                        "pixels": det.pixels, "distance": round(det.distance, 3)}
                if kind == "object":
                    o = self.belief.obj(name)
                    yaw_obj = self.perception.box_yaw(frame, name) if o.shape == "box" else 0.0
                    self.belief.remember(name, pose, f"vision_{fld.name}", yaw_obj)
                    info.update(type=o.type, container=o.container, state=o.state,
                                shape=o.shape)
                else:
                    kind_of = kind if kind != "furniture" else self.belief.furniture(name).kind
                    info.update(type=kind_of, container="", state="")
                return info
        return None

    def viewpoint(self, room: str, hints: list[tuple[float, float, float]]
                  ) -> Generator[None, None, str | None]:
        """Drive to a spot just inside an open doorway of `room`, facing in; None if none.

        Spots 0.45-1.3 m in from each doorway are tried; one with a clear line of sight (a ray
        test) to where the target should be wins, then the shortest drive."""
        r = self.belief.room(room)
        g = self.planner.grid()
        start = (self.body.pose[0], self.body.pose[1])
        gaps = [(d.at, d.axis, self.house.door_open[d.name] >= 0.5)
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
                    hit = p.rayTest((end[0], end[1], self.body.eye[2]), (hx, hy, hz),
                                    physicsClientId=self.house.client)[0]
                    if hit[0] < 0 or hit[0] in own or hit[2] > 0.97 or self.scene.names.get(
                            hit[0]) in {n for _, n in self._candidates_at(hx, hy)}:
                        clear = True
                options.append((clear, path_length(raw), g.smooth(raw), end))
        if not options:
            return None
        options.sort(key=lambda o: (not o[0], o[1]))
        path = options[0][2]
        self.planner.path = path
        failed = yield from self.base.follow(path, DEFAULT_SPEED)
        if failed is not None:
            return None
        yield from self.base.turn_to(self.body.heading_to(r.center))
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

    def skill_look(self, target: str = "", field: str = "far", where: str = "") -> Gen:
        field = field or "far"
        if field not in camera.FIELDS:
            raise BadParam(f"field '{field}' is not far|near")
        cands = self._candidates(target) if isinstance(target, str) else []
        fault = "vision_far" if field == "far" else "vision_near"
        injected = self.faults.fires(fault)
        fld = camera.FIELDS[field]
        steps = (45, -45, 90, -90, 135, -135, 180) if field == "far" else (30, -30, 60, -60)
        seen: set[str] = set()
        told = self._surfaces(where) if isinstance(where, str) else []  # "it is in the …"
        yield
        info = yield from self._scan(cands, fld, steps, injected, seen, told)
        if info is None and field == "far" and cands and not injected:
            # not from here: look into the room where it should be (or was said to be), from
            # its doorway
            here = self.world.room_at(self.body.pose[0], self.body.pose[1])
            rooms = []
            for hx, hy, _ in [*told, *self._hints(cands)]:
                room = self.world.room_at(hx, hy)
                if room and room != here and room not in rooms:
                    rooms.append(room)
            for room in rooms:
                if (yield from self.viewpoint(room, [*self._hints(cands), *told])) is not None:
                    info = yield from self._scan(cands, fld, (30, -30, 60, -60), False, seen,
                                                 told)
                    if info is not None:
                        info["viewpoint"] = room
                        break
        if info is not None:
            info["visible"] = sorted(seen)
            return SkillStatus.success(**info)
        if injected:
            return SkillStatus.failure("not_visible", self.faults.detail(fault))
        if self.body.held is not None and any(n == self.body.held for _, n in cands):
            o = self.belief.obj(self.body.held)
            return SkillStatus.success(found=o.name, kind="object", field=field,
                                       pose=self.belief.true_xyz(o.name), type=o.type,
                                       container=o.container, state=o.state,
                                       visible=sorted(seen), in_hand=True)
        what = target if cands else f"'{target}' (nothing of that name or type here)"
        shut = self._shut_doors_to(cands) if field == "far" else []
        if shut:  # what the robot sees: the room it should be in is closed off by this door
            return SkillStatus(State.FAILURE, "not_visible",
                               f"{what} is not in view: {shut[0]} is shut", {"door": shut[0]})
        return SkillStatus.failure("not_visible", f"{what} is not in the {field} field of view")

    def _shut_doors_to(self, cands: list[tuple[str, str]]) -> list[str]:
        """Shut doors of the rooms where the targets should be, when none of those rooms has an
        open doorway (so no viewpoint could see in); the robot's own room excluded."""
        here = self.world.room_at(self.body.pose[0], self.body.pose[1])
        out: list[str] = []
        for hx, hy, _ in self._hints(cands):
            room = self.world.room_at(hx, hy)
            if not room or room == here:
                continue
            doors = [d for d in self.world.doors if room in d.rooms]
            if any(self.house.door_open[d.name] >= 0.5 for d in doors) or any(
                    room == self.world.room_at(o.at[0] + 0.3, o.at[1] + 0.3)
                    or room == self.world.room_at(o.at[0] - 0.3, o.at[1] - 0.3)
                    for o in self.world.openings):
                continue
            out += [d.name for d in doors if d.name not in out]
        return out

    def skill_locate_kb(self, target: str = "") -> Gen:
        r = self.belief.resolve(target)
        if r is None:
            return SkillStatus.failure("unknown_target", f"'{target}' is not in the knowledge "
                                       "base")
        kind, name = r
        known = self.belief.objects.get(name) if kind == "object" else None
        pose = known["pose"] if known else self.belief.kb_pose(kind, name)  # (where the robot
        room = self.world.room_at(pose[0], pose[1])  # left it, else where the house file has it)
        result: dict[str, Any] = {"found": name, "kind": kind, "pose": pose, "room": room}
        if kind == "object":
            o = self.belief.obj(name)
            if known is None:
                self.belief.remember(name, pose, "kb")
            result.update(on=self.belief.knowledge()[name].get("on", ""), type=o.type,
                          container=o.container, state=o.state)
        return SkillStatus.success(**result)
        yield

    def skill_inspect(self, kind: str = "", target: str = "") -> Gen:
        if kind == "liquid" or kind == "stability":
            r = self.belief.resolve(target or self.body.held or "", ("object",))
            if r is None:
                return SkillStatus.failure("unknown_target", f"'{target}' is not an object here")
            name = r[1]
            if name != self.body.held:
                frame = self.perception.capture(camera.FIELDS["near"])
                if self.perception.detect(frame, name, "object") is None:
                    frame = self.perception.capture(camera.FIELDS["far"])
                    if self.perception.detect(frame, name, "object") is None:
                        return SkillStatus.failure("not_visible", f"{name} is not in view")
            yield
            o = self.belief.obj(name)
            if kind == "liquid":
                return SkillStatus.success(value=o.fill, object=name,
                                           state=o.state, container=o.container)
            body = self.scene.objects[name]
            _, orn = self.house.body_pose(body)
            m = p.getMatrixFromQuaternion(orn)
            tilt = math.degrees(math.acos(max(-1.0, min(1.0, m[8]))))
            v, _ = p.getBaseVelocity(body, physicsClientId=self.house.client)
            stable = tilt < 10.0 and math.hypot(*v) < 0.05
            if name == self.body.held:
                stable = stable and self.body.grips(body)
            return SkillStatus.success(value=stable, tilt_deg=round(tilt, 2), object=name)
        if kind == "door":
            r = self.belief.resolve(target, ("door",))
            if r is None:
                return SkillStatus.failure("unknown_target", f"'{target}' is not a door")
            return SkillStatus.success(value=self.perception.door_state(r[1]), door=r[1])
            yield
        if kind == "obstacle":
            x, y, yaw = self.body.pose
            rays_from, rays_to = [], []
            for lateral in (-0.2, 0.0, 0.2):
                for z in (0.1, 0.3):
                    sx, sy = self.body.to_world(BASE_SIZE[0] / 2 + 0.01, lateral)
                    rays_from.append((sx, sy, z))
                    rays_to.append((sx + math.cos(yaw) * 1.5, sy + math.sin(yaw) * 1.5, z))
            hits = p.rayTestBatch(rays_from, rays_to, physicsClientId=self.house.client)
            near = min((h[2] * 1.5 for h in hits if h[0] >= 0), default=None)
            yield
            if near is not None and near < 0.5:
                hit = next(h for h in hits if h[0] >= 0 and h[2] * 1.5 == near)
                what = self.scene.names.get(hit[0], "a wall")
                return SkillStatus.failure("path_blocked", f"{what} is {near:.2f} m ahead")
            return SkillStatus.success(value=None if near is None else round(near, 3),
                                       clear=True)
        if kind == "floor":
            r = self.belief.resolve(target, ("room",))
            if r is None:
                return SkillStatus.failure("unknown_target", f"'{target}' is not a room")
            return SkillStatus.success(value=self.house.coverage.get(r[1], 0.0),
                                       room=r[1])
            yield
        raise BadParam(f"inspect kind '{kind}' is not liquid|stability|door|obstacle|floor")

    def skill_listen(self, sound: str = "any", timeout: Any = None) -> Gen:
        sound = sound or "any"
        if sound not in ("doorbell", "knock", "call", "voice", "any"):
            raise BadParam(f"sound '{sound}' is not doorbell|knock|call|voice|any")
        start = self.house.time
        injected = self.faults.fires("listen")
        if sound == "voice":  # the user speaking to the robot: heard at once, or not at all
            yield
            if injected:
                for _ in range(9):
                    yield
                return SkillStatus.failure("not_heard", self.faults.detail("listen"))
            user = self.house.people_at.get("user")
            bearing = 0.0 if user is None else math.degrees(wrap_angle(math.atan2(
                user[1] - self.body.pose[1], user[0] - self.body.pose[0]) - self.body.pose[2]))
            return SkillStatus.success(event="voice", direction=round(bearing, 1))
        limit = number(timeout, "timeout", 30.0)
        while True:
            now = self.house.time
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
                            self.house.people_at else self.house.people_at[s.source_name]
                        bearing = math.degrees(wrap_angle(self.body.heading_to(src)
                                                     - self.body.pose[2]))
                        self.perception.heard.append(s.kind)
                        return SkillStatus.success(event=s.kind, direction=round(bearing, 1),
                                                   source=s.source_name or tuple(src),
                                                   at=round(last, 2))
            if now - start >= limit:
                break
            yield
        if injected:
            return SkillStatus.failure("not_heard", self.faults.detail("listen"))
        return SkillStatus.failure("not_heard", f"no {sound} sound in {limit:g} s")

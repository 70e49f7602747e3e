"""Skills of the arm and hand: plan, preshape, grasp, hand over, place, throw; doors, pushing."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from btcbr.core.robot import SkillStatus
from btcbr.sim import arm as panda
from btcbr.sim import camera
from btcbr.sim.components.arm import LOW_REACH, REACH
from btcbr.sim.components.base import DT, ROBOT_RADIUS, TURN_RATE
from btcbr.sim.grid import Grid
from btcbr.sim.pb import p
from btcbr.sim.scene import ARM_MOUNT, FINGERS
from btcbr.sim.skills.common import BadParam, Gen, SkillSet, number
from btcbr.sim.world import Furniture

MANNERS = {  # handover: approach distance (m, centre to person), base speed, arm speed, words
    "normally": (0.65, 0.3, 1.2, "Here you are: your {thing}."),
    "politely": (0.9, 0.15, 0.6,
                 "Excuse me, {person}. I have brought your {thing}; please take it whenever "
                 "you are ready."),
}

# place: how far above its spot the object is brought before it is lowered (m), highest first:
# over a high counter the arm cannot rise 10 cm more, and a shorter way down still clears it
PLACE_LIFTS = (0.1, 0.05, 0.025)
HAND_GAP = 0.12  # m: a hand-over presents the thing this far short of the person's body
PLACE_WAYPOINT_ERROR = 0.025  # m: the pose above is a waypoint (the spot itself: 1.5 cm)


class ManipulationSkills(SkillSet):
    """Skills of the arm and hand: plan, preshape, grasp, hand over, place, throw; doors, boxes."""

    def skill_grasp_type(self, object: str = "") -> Gen:  # noqa: A002
        r = self.belief.resolve(object, ("object",))
        if r is None:
            return SkillStatus.failure("unknown_target", f"'{object}' is not an object here")
        o = self.belief.obj(r[1])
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

    def skill_arm_plan(self, object: str = "", grasp: str = "") -> Gen:  # noqa: A002
        r = self.belief.resolve(object, ("object",))
        if r is None or r[1] not in self.belief.objects:
            return SkillStatus.failure("unknown_location", f"where '{object}' is is not known")
        name = r[1]
        grasp = grasp or self.arm.default_grasp(name)
        if self.faults.fires("arm_plan"):
            return SkillStatus.failure("out_of_reach", self.faults.detail("arm_plan"))
        plan, why = self.arm.new_plan(name, grasp)
        if plan is None and self.body.closed_in_from is None:
            # far in on its furniture, or low on the floor: the base closes in on the side of
            # the furniture (or the thing) it stands before
            on = self.belief.obj(name).on
            if on:
                moved = yield from self.base.close_in(self.belief.furniture(on).rect)
            else:  # (the arm reaches lowest at its middle distances: `LOWEST_GRASP`)
                x, y, _ = self.belief.objects[name]["pose"]
                moved = yield from self.base.approach((x, y), ARM_MOUNT[0] + LOW_REACH)
            if moved:
                plan, why = self.arm.new_plan(name, grasp)
        if plan is None:
            return SkillStatus.failure("out_of_reach", why)
        self.arm.plans[name] = plan
        return SkillStatus.success(joints=[round(v, 5) for v in plan["joints"]],
                                   grasp_pose=plan["grasp_pose"], grasp=grasp,
                                   pregrasp_joints=[round(v, 5) for v in plan["pregrasp"]],
                                   ik_error=round(plan["error"], 5))
        yield

    def skill_move_arm(self, pose: str = "stow") -> Gen:
        goal = panda.POSES.get(pose)
        if goal is None:
            raise BadParam(f"arm pose '{pose}' is not one of {', '.join(panda.POSES)}")
        yield
        yield from self.arm.move_joints(goal)
        self.body.arm_pose = pose
        return SkillStatus.success(pose=pose)

    def skill_preshape(self, grasp: str = "", object: str = "") -> Gen:  # noqa: A002
        if self.body.held is not None:
            return SkillStatus.failure("holding", f"already holding {self.body.held}")
        r = self.belief.resolve(object, ("object",))
        if r is None or r[1] not in self.belief.objects:
            return SkillStatus.failure("not_visible", f"'{object}' has not been seen")
        name = r[1]
        grasp = grasp or self.arm.default_grasp(name)
        plan, why = self.arm.plan_for(name, grasp)
        if plan is None:
            return SkillStatus.failure("out_of_reach", why)
        if self.faults.fires("preshape"):
            return SkillStatus.failure("not_visible", self.faults.detail("preshape"))
        # watch the object while the hand comes in: it must be in the head camera's view
        frame = self.perception.capture(camera.FIELDS["near"])
        if self.perception.detect(frame, name, "object") is None:
            return SkillStatus.failure("not_visible", f"{name} is not in view of the camera")
        yield
        width = self.arm.finger_width_for(name)
        yield from self.arm.move_fingers(width)
        yield from self.arm.move_joints(plan["pregrasp"])
        self.body.arm_pose = "pregrasp"
        return SkillStatus.success(width=round(2 * width, 4), object=name, grasp=grasp)

    def skill_grasp(self, object: str = "", grasp: str = "") -> Gen:  # noqa: A002
        if self.body.held is not None:
            return SkillStatus.failure("holding", f"already holding {self.body.held}")
        r = self.belief.resolve(object, ("object",))
        if r is None:
            return SkillStatus.failure("nothing_in_reach", f"'{object}' is not an object here")
        name = r[1]
        if name not in self.belief.objects:
            return SkillStatus.failure("nothing_in_reach", f"{name} has not been located")
        grasp = grasp or self.arm.default_grasp(name)
        plan, why = self.arm.plan_for(name, grasp)
        if plan is None:
            return SkillStatus.failure("out_of_reach", why)
        body = self.scene.objects[name]
        c, a = self.house.client, self.arm.arm
        yield
        if panda.fingers(c, a) < self.arm.finger_width_for(name) - 1e-3:
            yield from self.arm.move_fingers(self.arm.finger_width_for(name))
        yield from self.arm.move_joints(plan["pregrasp"])
        yield from self.arm.move_joints(plan["joints"], speed=0.6)
        self.house.disturb(5)
        # close until both fingers touch the object
        w = panda.fingers(c, a)
        both = False
        while w > 0.0005 and not both:
            for _ in range(10):
                w = max(0.0, w - 0.001)
                panda.set_fingers(c, a, w)
                both = self.body.touching(FINGERS[0], body) and self.body.touching(FINGERS[1], body)
                if both or w <= 0.0:
                    break
            yield
        if not both:
            yield from self.arm.move_joints(plan["pregrasp"])
            yield from self.arm.move_fingers(panda.FINGER_OPEN)
            return SkillStatus.failure("nothing_in_reach",
                                       f"the fingers closed on nothing where {name} was believed"
                                       f" to be {self.belief.objects[name]['pose']}")
        self.body.attach(name)
        self.house.given.pop(name, None)  # taken from someone's hand: they let go of it
        self.belief.forget(name)
        yield from self.arm.move_joints(plan["pregrasp"], speed=0.8)
        if self.faults.fires("grasp"):
            self.body.detach()
            self.house.disturb(20)
            for _ in range(10):
                yield
            self.belief.remember(name, self.belief.true_xyz(name), "dropped")
            return SkillStatus.failure("slipped", self.faults.detail("grasp"))
        yield from self.arm.move_joints(panda.POSES["carry"], speed=0.8)
        self.body.arm_pose = "carry"
        yield from self.base.back_out()
        return SkillStatus.success(held=name, grasp=grasp, width=round(2 * w, 4))

    def skill_verify_grasp(self) -> Gen:
        if self.body.held is None:
            return SkillStatus.failure("not_holding", "the hand is empty")
        body = self.scene.objects[self.body.held]
        ok = self.body.grips(body)
        if not ok:
            name = self.body.detach()
            return SkillStatus.failure("slipped", f"{name} is no longer between the fingers")
        return SkillStatus.success(held=self.body.held)
        yield

    def skill_handover(self, person: str = "", manner: str = "") -> Gen:
        if self.body.held is None:
            return SkillStatus.failure("not_holding", "nothing to hand over")
        manner = manner or "normally"
        if manner not in MANNERS:
            raise BadParam(f"manner '{manner}' is not normally|politely")
        r = self.belief.resolve(person, ("person",))
        if r is None:
            return SkillStatus.failure("person_absent", f"'{person}' is not a person here")
        who = r[1]
        pe = self.belief.person(who)
        px, py = self.house.people_at[who]
        dist = math.dist((px, py), self.body.pose[:2])
        if not pe.present or dist > 2.5:
            return SkillStatus.failure("person_absent", f"{who} is not near the robot "
                                       f"({dist:.1f} m away): go to them first")
        if self.faults.fires("handover"):
            return SkillStatus.failure("person_absent", self.faults.detail("handover"))
        stand, speed, arm_speed, words = MANNERS[manner]
        thing = self.belief.obj(self.body.held).type
        yield
        yield from self.base.turn_to(math.atan2(py - self.body.pose[1], px - self.body.pose[0]),
                                TURN_RATE * speed / 0.3)
        if dist > stand + 0.05:
            # approach to the manner's distance along a planned path, at the manner's speed
            g = self.planner.grid(ignore=(who,))
            xs, ys = g.centres()
            d = np.hypot(xs - px, ys - py)
            here = (self.body.pose[0], self.body.pose[1])
            free = ~g.blocked & self.planner.in_sight(xs, ys, (px, py))  # (not through a wall)
            ring = free & (d >= stand - 0.05) & (d <= stand + 0.08)
            raw = g.astar(here, ring, (px, py), stand + 0.08) if ring.any() else None
            if raw is None:  # furniture keeps the base from the manner's distance: anywhere
                # the hand still reaches them from (beside the table, not across it)
                reach = REACH + ARM_MOUNT[0] + pe.radius + HAND_GAP - 0.05
                near = free & (d >= stand - 0.05) & (d <= reach)
                raw = g.astar(here, near, (px, py), reach) if near.any() else None
            if raw is not None:
                yield from self.base.follow(g.smooth(raw), speed)
            else:
                x, y, _ = self.body.pose
                k = (dist - stand) / dist
                yield from self.base.drive_to(x + (px - x) * k, y + (py - y) * k, speed)
            yield from self.base.turn_to(math.atan2(py - self.body.pose[1], px - self.body.pose[0]))
        # present: the hand a little in front of the person, at chest height
        ax, ay, _ = self.body.arm_base
        apart = math.dist((px, py), (ax, ay))
        reach = apart - pe.radius - HAND_GAP
        asked = ""
        if reach > REACH:  # furniture keeps the base away: the person is asked to step closer
            closer = self._step_closer(who, pe.radius, (px, py), (ax, ay))
            if closer is None:
                return SkillStatus.failure("out_of_reach", f"{who} is {apart:.2f} m from the "
                                           f"hand and cannot come closer")
            asked = "Could you come a little closer, please? "
            self.body.said.append(asked.strip())
            for _ in range(10):  # they step over
                yield
            self.house.move_person(who, *closer, self.body.xy)
            px, py = closer
            apart = math.dist((px, py), (ax, ay))
            reach = apart - pe.radius - HAND_GAP
        target = (ax + (px - ax) / apart * reach, ay + (py - ay) / apart * reach, 1.05)
        _, grip = panda.ee_pose(self.house.client, self.arm.arm)
        q, err = panda.ik(self.house.client, self.arm.arm, target, grip)
        if err > 0.03:
            return SkillStatus.failure("out_of_reach", f"cannot present to {who} (IK error "
                                       f"{err * 100:.1f} cm)")
        yield from self.arm.move_joints(q, arm_speed)
        self.body.arm_pose = "present"
        said = words.format(thing=thing, person=who)
        self.body.said.append(said)
        for _ in range(10 if manner == "normally" else 15):  # the person reaches and takes it
            yield
        name = self.body.detach()
        self.house.given[name] = who
        self.house.put_in_hand(name, who, self.body.xy)
        yield from self.arm.move_fingers(panda.FINGER_OPEN)
        yield from self.arm.move_joints(panda.POSES["stow"], arm_speed)
        self.body.arm_pose = "stow"
        return SkillStatus.success(given=name, person=who, manner=manner,
                                   announcement=asked + said,
                                   approach_distance=stand, speed=speed,
                                   pose=self.body.pose_result())

    def _step_closer(self, who: str, radius: float, at: tuple[float, float],
                     hand: tuple[float, float]) -> tuple[float, float] | None:
        """Where `who` stands when they step toward the arm until the hand can reach them, if
        the floor there and on the way is clear for a person (walls, furniture, things; the
        robot stays where it is): None if it is not."""
        apart = math.dist(at, hand)
        want = REACH - 0.05 + radius + HAND_GAP  # the hand's reach, a little inside
        k = (apart - want) / apart
        spot = (at[0] + (hand[0] - at[0]) * k, at[1] + (hand[1] - at[1]) * k)
        g = Grid.build(self.planner.bounds, self.planner.rooms,
                       self.planner.obstacles(ignore=(who,)), radius)
        step = min(1.0, 0.1 / math.dist(at, spot))  # (from a stride on: they may stand close
        # to the furniture that keeps the robot away)
        first = (at[0] + (spot[0] - at[0]) * step, at[1] + (spot[1] - at[1]) * step)
        return spot if g.line_free(first, spot) else None

    def _surface_spot(self, f: Furniture, size: tuple[float, float, float]
                      ) -> tuple[float, float] | None:
        """A free spot on a surface nearest the arm, clear of the objects already there."""
        ax, ay, _ = self.body.arm_base
        x0, y0, x1, y1 = f.rect
        m = max(size[0], size[1]) / 2 + 0.04
        if x1 - x0 < 2 * m or y1 - y0 < 2 * m:
            return None
        best = None
        others = [self.house.body_pose(b)[0] for n, b in self.scene.objects.items()
                  if n != self.body.held]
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
        if self.body.held is None:
            return SkillStatus.failure("not_holding", "nothing to place")
        r = self.belief.resolve(target, ("furniture",))
        if r is None:
            raise BadParam(f"'{target}' is not a piece of furniture to place on")
        f = self.belief.furniture(r[1])
        o = self.belief.obj(self.body.held)
        spot = self._surface_spot(f, o.size)
        if spot is None:
            return SkillStatus.failure("out_of_reach", f"no free spot on {f.name}")
        base_z = 0.03 if f.open_top else f.top
        center = (spot[0], spot[1], base_z + o.size[2] / 2 + 0.005)
        if self.arm.reach_to(center) > REACH:
            return SkillStatus.failure("out_of_reach", f"{f.name} is "
                                       f"{self.arm.reach_to(center):.2f} m from the arm: go closer")
        # the hand goal that puts the object's centre there (same grip as now)
        rp = self.body.held_offset
        _, orn = panda.ee_pose(self.house.client, self.arm.arm)  # keep the grip as it is
        offset = p.multiplyTransforms((0, 0, 0), orn, rp, (0, 0, 0, 1))[0]
        hand = (center[0] - offset[0], center[1] - offset[1], center[2] - offset[2])
        q, err = panda.ik(self.house.client, self.arm.arm, hand, orn)
        for lift in PLACE_LIFTS:  # come down onto the spot from as high as the arm reaches
            qa, erra = panda.ik(self.house.client, self.arm.arm,
                                (hand[0], hand[1], hand[2] + lift), orn)
            if erra <= PLACE_WAYPOINT_ERROR:
                break
        if err > 0.015 or erra > PLACE_WAYPOINT_ERROR:
            return SkillStatus.failure("out_of_reach", f"no arm solution over {f.name}")
        yield
        yield from self.arm.move_joints(qa, 0.8)
        yield from self.arm.move_joints(q, 0.5)
        name = self.body.detach()
        yield from self.arm.move_fingers(panda.FINGER_OPEN)
        yield from self.arm.settle(20)
        yield from self.arm.move_joints(qa, 0.8)
        yield from self.arm.move_joints(panda.POSES["stow"])
        self.body.arm_pose = "stow"
        pos = self.belief.true_xyz(name)
        self.belief.remember(name, pos, "placed")
        return SkillStatus.success(pose=tuple(round(v, 4) for v in pos), object=name,
                                   on=f.name)

    def skill_release(self) -> Gen:
        if self.body.held is None:
            return SkillStatus.failure("not_holding", "the hand is empty")
        name = self.body.detach()
        yield
        yield from self.arm.move_fingers(panda.FINGER_OPEN)
        yield from self.arm.settle(30)
        pos = self.belief.true_xyz(name)
        self.belief.remember(name, pos, "released")
        return SkillStatus.success(released=name, pose=tuple(round(v, 4) for v in pos))

    def skill_throw(self, target: str = "") -> Gen:
        if self.body.held is None:
            return SkillStatus.failure("not_holding", "nothing to throw")
        r = self.belief.resolve(target, ("furniture",))
        if r is None:
            raise BadParam(f"'{target}' is not a container")
        f = self.belief.furniture(r[1])
        ax, ay, _ = self.body.arm_base
        dist = math.dist((ax, ay), f.center)
        if dist > 2.5:
            return SkillStatus.failure("out_of_reach", f"{f.name} is {dist:.1f} m away (at most "
                                       "2.5 m)")
        injected = self.faults.fires("throw")
        name = self.body.held
        body = self.scene.objects[name]
        yield
        yield from self.base.turn_to(self.body.heading_to(f.center))
        ax, ay, _ = self.body.arm_base
        dist = math.dist((ax, ay), f.center)
        if dist <= 0.7 and not injected:
            # over the bin: hold the object above its mouth and let go
            over = (f.center[0], f.center[1], f.top + 0.2)
            _, grip = panda.ee_pose(self.house.client, self.arm.arm)
            q, err = panda.ik(self.house.client, self.arm.arm, over, grip)
            if err > 0.03:
                return SkillStatus.failure("out_of_reach", f"cannot reach over {f.name}")
            yield from self.arm.move_joints(q)
            self.body.detach()
        else:
            yield from self.arm.move_joints(panda.POSES["ready"])
            self.body.detach()
            panda.set_fingers(self.house.client, self.arm.arm, panda.FINGER_OPEN)  # let go at once
            self.body.hand_collides(body, False)  # a clean release: the hand does not swat it
            start, _ = self.house.body_pose(body)
            aim_x, aim_y = f.center
            if injected:
                aim_x += 0.6 * math.cos(self.body.pose[2] + math.pi / 2)
                aim_y += 0.6 * math.sin(self.body.pose[2] + math.pi / 2)
            sigma = 0.03 * dist
            aim_x += self.rng.gauss(0.0, sigma)
            aim_y += self.rng.gauss(0.0, sigma)
            flight = 0.7 + 0.25 * dist  # a lob: it drops in steeply
            vz = ((f.top + 0.05 - start[2]) + 0.5 * 9.81 * flight * flight) / flight
            p.resetBaseVelocity(body, ((aim_x - start[0]) / flight, (aim_y - start[1]) / flight,
                                       vz), (0, 0, 0), physicsClientId=self.house.client)
        yield from self.arm.move_fingers(panda.FINGER_OPEN)
        yield from self.arm.settle(40)
        self.body.hand_collides(body, True)
        yield from self.arm.move_joints(panda.POSES["stow"])
        self.body.arm_pose = "stow"
        pos, _ = self.house.body_pose(body)
        x0, y0, x1, y1 = f.rect
        landed = x0 < pos[0] < x1 and y0 < pos[1] < y1 and pos[2] < f.top
        self.belief.remember(name, pos, "thrown")
        if not landed:
            detail = (self.faults.detail("throw") + ": " if injected else "") + \
                f"{name} landed at ({pos[0]:.2f}, {pos[1]:.2f}, {pos[2]:.2f}), outside {f.name}"
            return SkillStatus.failure("missed", detail)
        return SkillStatus.success(landed=True, pose=tuple(round(v, 4) for v in pos))

    # -- doors and boxes --------------------------------------------------------------------------
    def _door_skill(self, door: str, goal: float) -> Gen:
        r = self.belief.resolve(door, ("door",))
        if r is None:
            return SkillStatus.failure("unknown_target", f"'{door}' is not a door")
        name = r[1]
        d = self.belief.door(name)
        dist = math.dist(d.at, self.body.pose[:2])
        if dist > 1.3:
            return SkillStatus.failure("out_of_reach", f"{name} is {dist:.1f} m away: go to it "
                                       "first")
        if goal > 0.5 and self.faults.fires("door"):
            return SkillStatus.failure("out_of_reach", self.faults.detail("door"))
        start = self.house.door_open[name]
        yield
        yield from self.base.turn_to(self.body.heading_to(d.at))
        yield from self.arm.move_joints(panda.POSES["ready"])
        n = 12
        for k in range(1, n + 1):
            self.house.pose_door(name, start + (goal - start) * k / n)
            self.house.disturb(2)
            yield
        yield from self.arm.move_joints(panda.POSES["stow"])
        self.body.arm_pose = "stow"
        return SkillStatus.success(door=name, open=goal > 0.5, was_open=start > 0.5)

    def skill_open_door(self, door: str = "") -> Gen:
        return (yield from self._door_skill(door, 1.0))

    def skill_close_door(self, door: str = "") -> Gen:
        return (yield from self._door_skill(door, 0.0))

    def _shove(self, object: str, distance: Any, sign: float) -> Gen:  # noqa: A002
        r = self.belief.resolve(object, ("object",))
        if r is None:
            return SkillStatus.failure("unknown_target", f"'{object}' is not an object here")
        name = r[1]
        dist = number(distance, "distance", 0.3)
        if dist <= 0:
            raise BadParam(f"distance {dist} must be positive")
        o = self.belief.obj(name)
        body = self.scene.objects[name]
        (ox, oy, oz), orn = self.house.body_pose(body)
        x, y, _ = self.body.pose
        gap = math.hypot(ox - x, oy - y) - ROBOT_RADIUS - max(o.size[:2]) / 2
        if gap > 0.6 or name == self.body.held:
            return SkillStatus.failure("out_of_reach", f"{name} is {gap:.2f} m from the robot")
        if not o.pushable:
            return SkillStatus.failure("blocked", f"{name} is not something to push or pull")
        yield
        yield from self.base.turn_to(math.atan2(oy - self.body.pose[1], ox - self.body.pose[0]))
        # close in until the base touches it
        while not p.getClosestPoints(self.scene.base, body, 0.01,
                                     physicsClientId=self.house.client):
            x, y, yaw = self.body.pose
            self.body.set_base(x + math.cos(yaw) * 0.02, y + math.sin(yaw) * 0.02,
                          yaw)
            hit = self.base.clearance(ignore=(body,))
            if hit is not None:
                self.body.set_base(x, y, yaw)
                return SkillStatus.failure("blocked", f"{hit[0]} is in the way")
            if math.hypot(self.body.pose[0] - ox, self.body.pose[1] - oy) < ROBOT_RADIUS:
                return SkillStatus.failure("out_of_reach", f"cannot get to {name}")
            yield
        (ox, oy, oz), _ = self.house.body_pose(body)
        start_xy = (ox, oy)
        self.base.pin(body, (ox, oy, oz))
        yaw = self.body.pose[2]
        ux, uy = math.cos(yaw) * sign, math.sin(yaw) * sign
        moved_cmd = 0.0
        speed = 0.15
        blocked_by = ""
        try:
            while moved_cmd < dist - 1e-6:
                step = min(speed * DT, dist - moved_cmd)
                moved_cmd += step
                x, y, _ = self.body.pose
                self.body.set_base(x + ux * step, y + uy * step, yaw)
                hit = self.base.clearance(ignore=(body,))
                if hit is not None:
                    self.body.set_base(x, y, yaw)
                    blocked_by = hit[0]
                    break
                self.base.drag((start_xy[0] + ux * moved_cmd, start_xy[1] + uy * moved_cmd, oz))
                self.house.disturb(3)
                yield
                (bx, by, _), _ = self.house.body_pose(body)
                lag = moved_cmd - ((bx - start_xy[0]) * ux + (by - start_xy[1]) * uy)
                if lag > 0.05:
                    blocked_by = "something"
                    break
        finally:
            self.base.unpin()
        yield from self.arm.settle(10)
        (bx, by, _), _ = self.house.body_pose(body)
        moved = math.hypot(bx - start_xy[0], by - start_xy[1])
        self.belief.remember(name, self.belief.true_xyz(name), "pushed")
        if blocked_by or moved < 0.5 * dist:
            return SkillStatus.failure("blocked", f"{name} moved only {moved:.2f} m of {dist:g}"
                                       + (f" ({blocked_by} is in the way)" if blocked_by else ""))
        return SkillStatus.success(moved=round(moved, 4), pose=self.body.pose_result())

    def skill_push(self, object: str = "", distance: Any = None) -> Gen:  # noqa: A002
        return (yield from self._shove(object, distance, 1.0))

    def skill_pull(self, object: str = "", distance: Any = None) -> Gen:  # noqa: A002
        return (yield from self._shove(object, distance, -1.0))

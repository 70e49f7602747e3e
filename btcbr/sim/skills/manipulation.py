"""Skills of the arm and hand: plan, preshape, grasp, hand over, place, throw; doors, pushing."""

from __future__ import annotations

import math
from collections.abc import Generator
from typing import Any

import numpy as np

from btcbr.core.robot import SkillStatus
from btcbr.sim import arm as panda
from btcbr.sim import camera
from btcbr.sim.pb import p
from btcbr.sim.scene import EE_LINK, FINGERS
from btcbr.sim.skills.base import (
    DT,
    MANNERS,
    PREGRASP_RISE,
    REACH,
    ROBOT_RADIUS,
    TURN_RATE,
    BadParam,
    Gen,
    SkillBase,
    number,
    wrap_angle,
)


class ManipulationSkills(SkillBase):
    """Skills of the arm and hand: plan, preshape, grasp, hand over, place, throw; doors, boxes."""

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

    def plan_for(self, name: str, grasp: str) -> tuple[dict[str, Any] | None, str]:
        """The arm plan to reach `name`: the one made before if still valid, else a new one
        (kept for the next skill); None and why when it cannot be reached."""
        plan = self.valid_plan(name, grasp)
        if plan is not None:
            return plan, ""
        plan, why = self._arm_plan(name, grasp)
        if plan is not None:
            self.arm_plans[name] = plan  # type: ignore[attr-defined]
        return plan, why

    def valid_plan(self, name: str, grasp: str) -> dict[str, Any] | None:
        """The last arm plan for `name`, if made from here for the same grasp and belief."""
        plan = self.arm_plans.get(name)  # type: ignore[attr-defined]
        if plan is None or plan["grasp"] != grasp or name not in self.belief:
            return None
        if plan["belief"] != self.belief[name]["pose"] or math.dist(plan["base"][:2],
                                                                   self.pose[:2]) > 1e-4 \
                or abs(wrap_angle(plan["base"][2] - self.pose[2])) > 1e-4:
            return None
        return plan

    def _default_grasp(self, name: str) -> str:
        o = self.obj(name)
        return {"cylinder": "cylinder", "sphere": "sphere"}.get(o.shape, "box")

    def _finger_width_for(self, name: str) -> float:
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
        plan, why = self.plan_for(name, grasp)
        if plan is None:
            return SkillStatus.failure("out_of_reach", why)
        if self.faults.fires("preshape"):
            return SkillStatus.failure("not_visible", self.faults.detail("preshape"))
        # watch the object while the hand comes in: it must be in the head camera's view
        frame = self.capture(camera.FIELDS["near"])
        if self.detect(frame, name, "object") is None:
            return SkillStatus.failure("not_visible", f"{name} is not in view of the camera")
        yield
        width = self._finger_width_for(name)
        yield from self.move_fingers(width)
        yield from self.move_joints(plan["pregrasp"])
        self.arm_pose = "pregrasp"  # type: ignore[attr-defined]
        return SkillStatus.success(width=round(2 * width, 4), object=name, grasp=grasp)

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
        plan, why = self.plan_for(name, grasp)
        if plan is None:
            return SkillStatus.failure("out_of_reach", why)
        body = self.scene.objects[name]
        c, a = self.client, self.scene.arm
        yield
        if panda.fingers(c, a) < self._finger_width_for(name) - 1e-3:
            yield from self.move_fingers(self._finger_width_for(name))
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
        dist = number(distance, "distance", 0.3)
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

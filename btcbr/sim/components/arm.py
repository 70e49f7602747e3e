"""`Arm`: motion of the Panda on the base — joint moves, the fingers, top-down grasp poses and
the IK plans made for them (kept while the base and the belief stay as they were).

Motions are generators: each `yield` is one tick of motion.
"""

from __future__ import annotations

import math
from collections.abc import Generator
from typing import Any

from btcbr.core.robot import TICK_SECONDS
from btcbr.sim import arm as panda
from btcbr.sim.components.belief import Belief
from btcbr.sim.components.body import Body, wrap_angle
from btcbr.sim.components.house import House

DT = TICK_SECONDS
REACH = 0.65  # from the arm's base, horizontally
PREGRASP_RISE = 0.1  # the pre-grasp pose is this far above the grasp pose
PREGRASP_RISES = (PREGRASP_RISE, 0.05, 0.03)  # ... or less where the arm cannot rise that far
GRASP_DEPTH = {"cylinder": 0.03, "box": 0.04, "sphere": 0.02, "pinch": 0.015}
# the lowest the hand's grasp point comes from above, at the arm's working distances (0.3-0.5 m
# from its mount, 0.5 m up): lower, the IK misses by centimetres; a thing on the floor whose
# top is not a centimetre above this cannot be picked up (`Capabilities.lowest_top_m`)
LOWEST_GRASP = 0.06
HIGHEST_GRASP = 1.1  # the highest the grasp point comes, at the same distances (IK misses above)
LOW_REACH = 0.45  # from its mount: near enough to grasp that low, far enough for the head
# camera to still see the thing on the floor (nearer, the base hides it)

Plan = dict[str, Any]  # object, grasp, joints, pregrasp, base, belief, grasp_pose, yaw, error


class Arm:
    """Moves the arm of `body`; `plans` holds the last IK plan per object."""

    def __init__(self, house: House, body: Body, belief: Belief) -> None:
        self.house = house
        self.body = body
        self.belief = belief
        self.client = house.client
        self.arm = house.scene.arm
        self.plans: dict[str, Plan] = {}

    # -- motion -------------------------------------------------------------------------------
    def move_joints(self, goal: tuple[float, ...], speed: float = panda.JOINT_SPEED
                    ) -> Generator[None, None, None]:
        c, a = self.client, self.arm
        for q in panda.motion(panda.joints(c, a), goal, DT, speed):
            panda.set_joints(c, a, q)
            self.body.sync_held()
            if self.hand_near_objects():
                self.house.disturb(4)
            self.body.drain(0.0002)
            yield

    def move_fingers(self, width: float) -> Generator[None, None, None]:
        c, a = self.client, self.arm
        start = panda.fingers(c, a)
        n = max(1, math.ceil(abs(width - start) / 0.01))
        for k in range(1, n + 1):
            panda.set_fingers(c, a, start + (width - start) * k / n)
            yield

    def settle(self, max_ticks: int = 30) -> Generator[None, None, None]:
        """Wait (with physics on) until what the hand let go of comes to rest."""
        for _ in range(max_ticks):
            self.house.disturb(2)
            yield
            if not self.house.moving(self.body.held):
                return

    def hand_near_objects(self) -> bool:
        pos, _ = panda.ee_pose(self.client, self.arm)
        for name, body in self.house.scene.objects.items():
            if name == self.body.held:
                continue
            (ox, oy, oz), _ = self.house.body_pose(body)
            if math.dist(pos, (ox, oy, oz)) < 0.4:
                return True
        return False

    def reach_to(self, pos: tuple[float, ...]) -> float:
        """Horizontal distance from the arm's base to `pos`."""
        ax, ay, _ = self.body.arm_base
        return math.hypot(pos[0] - ax, pos[1] - ay)

    # -- grasp plans --------------------------------------------------------------------------
    def grasp_pose(self, name: str, grasp: str) -> tuple[tuple[float, float, float], float]:
        """Top-down grasp target (link 11) from the believed pose; and the hand's yaw."""
        o = self.belief.obj(name)
        b = self.belief.objects[name]
        x, y, zc = b["pose"]
        top = zc + o.size[2] / 2
        # (no lower than the hand reaches: a low thing is gripped nearer its top)
        depth = max(0.01, min(GRASP_DEPTH.get(grasp, 0.03), o.size[2] / 2, top - LOWEST_GRASP))
        yaw = self.body.pose[2]
        if o.shape == "box":
            # close across the thin side: fingers travel along the hand's y axis
            thin_is_y = o.size[1] <= o.size[0]
            yaw = b.get("yaw", 0.0) + (math.pi / 2 if thin_is_y else 0.0) - math.pi / 2
        return (x, y, top - depth), yaw

    def new_plan(self, name: str, grasp: str) -> tuple[Plan | None, str]:
        """IK to the grasp and pre-grasp poses of `name` from here; None and why if none. The
        hand closes across the same sides turned half round as well (a remote put down from
        here was out of reach of the wrist one way, 3.3 cm off, and the base had nowhere
        better to stand)."""
        pos, yaw = self.grasp_pose(name, grasp)
        if self.reach_to(pos) > REACH:
            return None, f"{name} is {self.reach_to(pos):.2f} m from the arm (reach {REACH} m)"
        worst = 0.0
        for turned in (yaw, yaw + math.pi):
            orn = panda.top_down(turned)
            q, err = panda.ik(self.client, self.arm, pos, orn)
            for rise in PREGRASP_RISES:  # high up (a bottle on a worktop): the arm comes lower
                pre = (pos[0], pos[1], pos[2] + rise)
                qp, errp = panda.ik(self.client, self.arm, pre, orn)
                if err > 0.01 or errp <= 0.02:
                    break
            if err <= 0.01 and errp <= 0.02:
                return {"object": name, "grasp": grasp, "joints": q, "pregrasp": qp,
                        "base": tuple(self.body.pose),
                        "belief": self.belief.objects[name]["pose"],
                        "grasp_pose": tuple(round(v, 4) for v in pos), "yaw": turned,
                        "error": err}, ""
            worst = worst or max(err, errp)
        return None, f"no arm solution for {name} (IK error {worst * 100:.1f} cm)"

    def plan_for(self, name: str, grasp: str) -> tuple[Plan | None, str]:
        """The arm plan to reach `name`: the one made before if still valid, else a new one
        (kept for the next skill); None and why when it cannot be reached."""
        plan = self.valid_plan(name, grasp)
        if plan is not None:
            return plan, ""
        plan, why = self.new_plan(name, grasp)
        if plan is not None:
            self.plans[name] = plan
        return plan, why

    def valid_plan(self, name: str, grasp: str) -> Plan | None:
        """The last arm plan for `name`, if made from here for the same grasp and belief."""
        plan = self.plans.get(name)
        believed = self.belief.objects
        if plan is None or plan["grasp"] != grasp or name not in believed:
            return None
        pose = self.body.pose
        if plan["belief"] != believed[name]["pose"] or math.dist(plan["base"][:2],
                                                                pose[:2]) > 1e-4 \
                or abs(wrap_angle(plan["base"][2] - pose[2])) > 1e-4:
            return None
        return plan

    def default_grasp(self, name: str) -> str:
        o = self.belief.obj(name)
        return {"cylinder": "cylinder", "sphere": "sphere"}.get(o.shape, "box")

    def finger_width_for(self, name: str) -> float:
        o = self.belief.obj(name)
        need = min(o.size[:2]) if o.shape == "box" else o.size[0]
        return min(panda.FINGER_OPEN, need / 2 + 0.012)

"""`Body`: the robot's own body — where the base stands, the battery, the hand and its load.

The base is kinematic: `set_base` teleports the base box and the Panda on it, and the held
object rides rigidly with the hand (re-posed, with a fixed constraint that agrees).
"""

from __future__ import annotations

import math

from btcbr.sim import arm as panda
from btcbr.sim.components.house import House
from btcbr.sim.pb import p
from btcbr.sim.scene import ARM_MOUNT, BASE_SIZE, CAMERA_MOUNT, EE_LINK, FINGERS


def wrap_angle(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


class Body:
    """Base pose (x, y, yaw in radians), battery 0..1, the held object and the arm's pose name."""

    def __init__(self, house: House) -> None:
        self.house = house
        self.client = house.client
        self.scene = house.scene
        self.pose = list(house.world.start)
        self.battery = house.world.battery
        self.held: str | None = None
        self.arm_pose = "stow"
        self.said: list[str] = []  # what the robot said, oldest first
        # where the base stood before it closed in on furniture to reach a thing far in on it
        # (nearer than its turning circle allows: it backs out there before it moves on)
        self.closed_in_from: tuple[float, float] | None = None
        self._held_rel: tuple[tuple[float, ...], tuple[float, ...]] | None = None
        self._held_cid: int | None = None

    @property
    def xy(self) -> tuple[float, float]:
        return (self.pose[0], self.pose[1])

    def set_base(self, x: float, y: float, yaw: float) -> None:
        """Teleport the base (and the arm on it), carry the held object along."""
        self.pose = [x, y, wrap_angle(yaw)]
        q = p.getQuaternionFromEuler((0, 0, yaw))
        c = self.client
        p.resetBasePositionAndOrientation(self.scene.base, (x, y, BASE_SIZE[2] / 2 + 0.005), q,
                                          physicsClientId=c)
        ax, ay = self.to_world(ARM_MOUNT[0], ARM_MOUNT[1])
        p.resetBasePositionAndOrientation(self.scene.arm, (ax, ay, ARM_MOUNT[2]), q,
                                          physicsClientId=c)
        self.sync_held()

    def to_world(self, fx: float, fy: float) -> tuple[float, float]:
        """A point in the base frame (x forward, y left) -> world xy."""
        x, y, yaw = self.pose
        return (x + math.cos(yaw) * fx - math.sin(yaw) * fy,
                y + math.sin(yaw) * fx + math.cos(yaw) * fy)

    @property
    def eye(self) -> tuple[float, float, float]:
        ex, ey = self.to_world(CAMERA_MOUNT[0], CAMERA_MOUNT[1])
        return (ex, ey, CAMERA_MOUNT[2])

    @property
    def arm_base(self) -> tuple[float, float, float]:
        ax, ay = self.to_world(ARM_MOUNT[0], ARM_MOUNT[1])
        return (ax, ay, ARM_MOUNT[2])

    def heading_to(self, xy: tuple[float, ...]) -> float:
        """The yaw that faces the point xy from where the base stands."""
        return math.atan2(xy[1] - self.pose[1], xy[0] - self.pose[0])

    def pose_result(self) -> tuple[float, float, float]:
        x, y, yaw = self.pose
        return (round(x, 4), round(y, 4), round(math.degrees(yaw), 2))

    def drain(self, amount: float) -> None:
        self.battery = max(0.0, self.battery - amount)

    # -- the hand -----------------------------------------------------------------------------
    def sync_held(self) -> None:
        """Re-pose the held object rigidly with the hand (the fixed constraint agrees), and the
        objects people hold in their hands. Masses never change: a mass toggled to 0 and back
        leaves Bullet in a different state and would break bit-identical resets."""
        for obj, person in self.house.given.items():
            self.house.put_in_hand(obj, person, self.xy)
        if self.held is None or self._held_rel is None:
            return
        pos, orn = panda.ee_pose(self.client, self.scene.arm)
        rp, ro = self._held_rel
        wp, wo = p.multiplyTransforms(pos, orn, rp, ro)
        body = self.scene.objects[self.held]
        p.resetBasePositionAndOrientation(body, wp, wo, physicsClientId=self.client)
        p.resetBaseVelocity(body, (0, 0, 0), (0, 0, 0), physicsClientId=self.client)

    @property
    def held_offset(self) -> tuple[float, ...]:
        """Where the held object's centre sits in the hand's frame."""
        assert self._held_rel is not None
        return self._held_rel[0]

    def attach(self, name: str) -> None:
        """Both fingers touch: a fixed constraint hand-object; the object rides kinematically."""
        c, a = self.client, self.scene.arm
        body = self.scene.objects[name]
        pos, orn = panda.ee_pose(c, a)
        op, oo = self.house.body_pose(body)
        inv_p, inv_o = p.invertTransform(pos, orn)
        rp, ro = p.multiplyTransforms(inv_p, inv_o, op, oo)
        self._held_rel = (tuple(rp), tuple(ro))
        self.hand_collides(body, False)  # held: it rides with the hand, re-posed every step
        self._held_cid = p.createConstraint(
            a, EE_LINK, body, -1, p.JOINT_FIXED, (0, 0, 0), rp, (0, 0, 0), ro, (0, 0, 0, 1),
            physicsClientId=c)
        self.held = name

    def detach(self) -> str:
        """Let go: the constraint goes, the object gets its mass back and falls under physics."""
        name = self.held
        assert name is not None
        c = self.client
        if self._held_cid is not None:
            p.removeConstraint(self._held_cid, physicsClientId=c)
        self._held_cid = None
        self._held_rel = None
        body = self.scene.objects[name]
        p.resetBaseVelocity(body, (0, 0, 0), (0, 0, 0), physicsClientId=c)
        self.hand_collides(body, True)
        self.held = None
        self.house.disturb(15)
        return name

    def forget_held(self) -> None:
        """On reset: the hand's constraint goes with the old state."""
        if self._held_cid is not None:
            p.removeConstraint(self._held_cid, physicsClientId=self.client)

    def touching(self, link: int, body: int, within: float = 0.002) -> bool:
        return bool(p.getClosestPoints(self.scene.arm, body, within, linkIndexA=link,
                                       physicsClientId=self.client))

    def grips(self, body: int, within: float = 0.004) -> bool:
        """Both fingers touch `body`."""
        return self.touching(FINGERS[0], body, within) and self.touching(FINGERS[1], body, within)

    def hand_collides(self, body: int, enable: bool) -> None:
        for link in range(-1, p.getNumJoints(self.scene.arm, physicsClientId=self.client)):
            p.setCollisionFilterPair(self.scene.arm, body, link, -1, int(enable),
                                     physicsClientId=self.client)

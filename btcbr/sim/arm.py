"""The Franka Panda, driven kinematically: named poses, forward and inverse kinematics.

Joints are set with `resetJointState` along an interpolated joint-space motion (and re-imposed
before every physics step; the motors are off), so arm motion is exactly repeatable. IK is
`calculateInverseKinematics` seeded from the rest pose with 100 iterations (the default 20 misses
by centimetres), then checked by forward kinematics.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from btcbr.sim.pb import p
from btcbr.sim.scene import ARM_JOINTS, EE_LINK, FINGERS

LOWER = (-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973)
UPPER = (2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973)
RANGES = tuple(u - lo for lo, u in zip(LOWER, UPPER, strict=True))
REST = (0.0, -0.3, 0.0, -2.2, 0.0, 2.0, math.pi / 4)

# Named poses. `stow` folds the arm low over the base so the head camera sees past it to the
# far field; `behind` is stow turned back over the base, so not even the floor at the robot's
# feet (what the camera looks down at, past the arm's mount) is hidden by it.
POSES: dict[str, tuple[float, ...]] = {
    "stow": (0.0, -1.76, 0.0, -3.0, 0.0, 1.55, math.pi / 4),
    "behind": (2.8, -1.76, 0.0, -3.0, 0.0, 1.55, math.pi / 4),
    "ready": REST,
    "carry": (0.0, -0.9, 0.0, -2.6, 0.0, 1.75, math.pi / 4),
    "present": (0.0, 0.35, 0.0, -1.6, 0.0, 1.95, math.pi / 4),
}
FINGER_OPEN = 0.04  # per finger: 8 cm between the pads
JOINT_SPEED = 1.2  # rad/s for the fastest joint of an interpolated motion


def joints(client: int, arm: int) -> tuple[float, ...]:
    return tuple(s[0] for s in p.getJointStates(arm, ARM_JOINTS, physicsClientId=client))


def set_joints(client: int, arm: int, q: Sequence[float]) -> None:
    for j, v in zip(ARM_JOINTS, q, strict=True):
        p.resetJointState(arm, j, v, 0.0, physicsClientId=client)


def fingers(client: int, arm: int) -> float:
    return p.getJointState(arm, FINGERS[0], physicsClientId=client)[0]


def set_fingers(client: int, arm: int, w: float) -> None:
    for j in FINGERS:
        p.resetJointState(arm, j, w, 0.0, physicsClientId=client)


def motors_off(client: int, arm: int) -> None:
    """No joint motors at all: the arm is posed kinematically (motor impulses would carry over
    a `restoreState` and break bit-identical resets)."""
    p.setJointMotorControlArray(arm, (*ARM_JOINTS, *FINGERS), p.VELOCITY_CONTROL,
                                targetVelocities=[0.0] * 9, forces=[0.0] * 9,
                                physicsClientId=client)


def freeze(client: int, arm: int) -> list[float]:
    """The arm's joint values now, to re-impose before every physics step."""
    return [s[0] for s in p.getJointStates(arm, (*ARM_JOINTS, *FINGERS), physicsClientId=client)]


def impose(client: int, arm: int, q: list[float]) -> None:
    for j, v in zip((*ARM_JOINTS, *FINGERS), q, strict=True):
        p.resetJointState(arm, j, v, 0.0, physicsClientId=client)


def ee_pose(client: int, arm: int) -> tuple[tuple[float, float, float], tuple[float, ...]]:
    s = p.getLinkState(arm, EE_LINK, computeForwardKinematics=True, physicsClientId=client)
    return tuple(s[4]), tuple(s[5])


def ik(client: int, arm: int, pos: Sequence[float], orn: Sequence[float]
       ) -> tuple[tuple[float, ...], float]:
    """Joint values reaching `pos`/`orn` and the position error (m) they actually achieve."""
    saved = joints(client, arm)
    set_joints(client, arm, REST)
    q = p.calculateInverseKinematics(
        arm, EE_LINK, pos, orn, lowerLimits=LOWER, upperLimits=UPPER, jointRanges=RANGES,
        restPoses=REST, maxNumIterations=100, residualThreshold=1e-5, physicsClientId=client)
    q7 = tuple(max(lo, min(u, v)) for v, lo, u in zip(q[:7], LOWER, UPPER, strict=True))
    set_joints(client, arm, q7)
    got, _ = ee_pose(client, arm)
    err = math.dist(got, pos)
    set_joints(client, arm, saved)
    return q7, err


def top_down(yaw: float) -> tuple[float, ...]:
    """Gripper pointing down, fingers closing across `yaw` + 90 degrees."""
    return p.getQuaternionFromEuler((math.pi, 0.0, yaw))


def motion(start: Sequence[float], goal: Sequence[float], dt: float,
           speed: float = JOINT_SPEED) -> list[tuple[float, ...]]:
    """Joint-space waypoints, one per control tick, from start to goal (goal included)."""
    span = max(abs(g - s) for s, g in zip(start, goal, strict=True))
    n = max(1, math.ceil(span / (speed * dt)))
    return [tuple(s + (g - s) * (k / n) for s, g in zip(start, goal, strict=True))
            for k in range(1, n + 1)]

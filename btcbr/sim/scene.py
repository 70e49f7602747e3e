"""Build a world's bodies in one PyBullet client, once; posing doors and the robot is cheap.

Everything is static (mass 0) except the world's objects. The robot is a kinematic base box
(teleported each control step) with a mast and head camera, carrying a fixed-base Franka Panda
from `pybullet_data` whose collisions with the base are switched off.
"""

from __future__ import annotations

import hashlib
import math
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from btcbr.sim.pb import DATA_PATH, p
from btcbr.sim.quiet import quiet
from btcbr.sim.world import Door, World

BASE_SIZE = (0.46, 0.46, 0.50)  # the robot's base box (x forward, y left, z up)
ARM_MOUNT = (0.10, 0.0, 0.50)  # Panda base relative to the robot base origin (floor centre)
CAMERA_MOUNT = (-0.18, 0.0, 1.45)  # head camera on the mast, at the back of the base
EE_LINK = 11  # panda_grasptarget
FINGERS = (9, 10)
ARM_JOINTS = tuple(range(7))
DOOR_THICKNESS = 0.04


@dataclass
class Scene:
    """Body ids by world name, plus the robot's parts."""

    client: int
    world: World
    floor: int = -1
    walls: list[int] = field(default_factory=list)
    doors: dict[str, int] = field(default_factory=dict)
    furniture: dict[str, int] = field(default_factory=dict)
    objects: dict[str, int] = field(default_factory=dict)
    people: dict[str, int] = field(default_factory=dict)
    base: int = -1
    arm: int = -1
    names: dict[int, str] = field(default_factory=dict)  # body id -> world name


def _box(client: int, half: tuple[float, float, float], pos: tuple[float, float, float],
         color: tuple[float, ...], mass: float = 0.0) -> int:
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client)
    vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=[*color[:3], 1.0],
                              physicsClientId=client)
    return p.createMultiBody(mass, col, vis, pos, physicsClientId=client)


def door_pose(door: Door, open_fraction: float) -> tuple[tuple[float, float, float], tuple]:
    """Where the door panel is at 0 (shut, in the doorway) .. 1 (swung 90 degrees open)."""
    w = door.width - 0.02
    hx, hy = door.at
    angle = open_fraction * math.pi / 2 * door.swing_sign
    # hinge at the low end of the doorway; the panel extends along +axis when shut
    if door.axis == "x":
        hinge = (hx - door.width / 2 + 0.01, hy)
        yaw = angle
    else:
        hinge = (hx, hy - door.width / 2 + 0.01)
        yaw = math.pi / 2 - angle
    cx = hinge[0] + math.cos(yaw) * w / 2
    cy = hinge[1] + math.sin(yaw) * w / 2
    return (cx, cy, 1.0), p.getQuaternionFromEuler((0, 0, yaw))


def build(world: World, client: int) -> Scene:
    """Create every body of the world and the robot in `client` (already connected)."""
    s = Scene(client, world)
    with quiet():
        p.setAdditionalSearchPath(DATA_PATH, physicsClientId=client)
        p.setGravity(0, 0, -9.81, physicsClientId=client)
        p.setTimeStep(1.0 / 240.0, physicsClientId=client)
        # sorted contact pairs: the solver order must not depend on how bodies moved before
        p.setPhysicsEngineParameter(deterministicOverlappingPairs=1, physicsClientId=client)
        x0, y0, x1, y1 = world.bounds
        s.floor = _box(client, ((x1 - x0) / 2 + 0.5, (y1 - y0) / 2 + 0.5, 0.01),
                       ((x0 + x1) / 2, (y0 + y1) / 2, -0.01), (0.75, 0.75, 0.72))
        h = world.wall_height
        for wall in world.walls:
            wx0, wy0, wx1, wy1 = wall.rect
            s.walls.append(_box(client, ((wx1 - wx0) / 2, (wy1 - wy0) / 2, h / 2),
                                ((wx0 + wx1) / 2, (wy0 + wy1) / 2, h / 2), (0.92, 0.9, 0.85)))
        for door in world.doors:
            half = ((door.width - 0.02) / 2, DOOR_THICKNESS / 2, 1.0)
            pos, orn = door_pose(door, 1.0 if door.open else 0.0)
            body = _box(client, half, pos, (0.55, 0.4, 0.25))
            p.resetBasePositionAndOrientation(body, pos, orn, physicsClientId=client)
            s.doors[door.name] = body
        for f in world.furniture:
            s.furniture[f.name] = _furniture(client, f)
        for o in world.objects:
            s.objects[o.name] = make_object(client, o)
        for person in world.people:
            s.people[person.name] = _person(client, person)
        s.base, s.arm = _robot(client)
    for group in (s.doors, s.furniture, s.objects, s.people):
        for name, body in group.items():
            s.names[body] = name
    return s


def _furniture(client: int, f) -> int:
    (x, y), (sx, sy, sz) = f.center, f.size
    if not f.open_top:
        return _box(client, (sx / 2, sy / 2, sz / 2), (x, y, sz / 2), f.color)
    t = 0.015  # a bin: bottom and four thin walls, open at the top
    parts = [((sx / 2, sy / 2, t / 2), (0, 0, t / 2 - sz / 2)),
             ((t / 2, sy / 2, sz / 2), (sx / 2 - t / 2, 0, 0)),
             ((t / 2, sy / 2, sz / 2), (-sx / 2 + t / 2, 0, 0)),
             ((sx / 2, t / 2, sz / 2), (0, sy / 2 - t / 2, 0)),
             ((sx / 2, t / 2, sz / 2), (0, -sy / 2 + t / 2, 0))]
    col = p.createCollisionShapeArray([p.GEOM_BOX] * 5, halfExtents=[h for h, _ in parts],
                                      collisionFramePositions=[c for _, c in parts],
                                      physicsClientId=client)
    vis = p.createVisualShapeArray([p.GEOM_BOX] * 5, halfExtents=[h for h, _ in parts],
                                   visualFramePositions=[c for _, c in parts],
                                   rgbaColors=[[*f.color, 1.0]] * 5, physicsClientId=client)
    return p.createMultiBody(0, col, vis, (x, y, sz / 2), physicsClientId=client)


def make_object(client: int, o) -> int:
    """A loose object as a dynamic body at its world-file pose."""
    sx, sy, sz = o.size
    color = [*o.color, 1.0]
    if o.shape == "cylinder":
        col = p.createCollisionShape(p.GEOM_CYLINDER, radius=sx / 2, height=sz,
                                     physicsClientId=client)
        vis = p.createVisualShape(p.GEOM_CYLINDER, radius=sx / 2, length=sz, rgbaColor=color,
                                  physicsClientId=client)
    elif o.shape == "sphere":
        col = p.createCollisionShape(p.GEOM_SPHERE, radius=sx / 2, physicsClientId=client)
        vis = p.createVisualShape(p.GEOM_SPHERE, radius=sx / 2, rgbaColor=color,
                                  physicsClientId=client)
    else:
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=(sx / 2, sy / 2, sz / 2),
                                     physicsClientId=client)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=(sx / 2, sy / 2, sz / 2),
                                  rgbaColor=color, physicsClientId=client)
    body = p.createMultiBody(o.mass, col, vis, (o.at[0], o.at[1], o.z), physicsClientId=client)
    p.changeDynamics(body, -1, lateralFriction=0.9, rollingFriction=0.001,
                     spinningFriction=0.001, activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING,
                     physicsClientId=client)
    return body


def _person(client: int, person) -> int:
    r, h = person.radius, person.height
    length = max(h - 2 * r, 0.05)
    col = p.createCollisionShape(p.GEOM_CAPSULE, radius=r, height=length, physicsClientId=client)
    vis = p.createVisualShape(p.GEOM_CAPSULE, radius=r, length=length,
                              rgbaColor=[*person.color, 1.0], physicsClientId=client)
    z = h / 2 if person.present else -10.0
    return p.createMultiBody(0, col, vis, (person.at[0], person.at[1], z), physicsClientId=client)


def _panda_urdf() -> str:
    """pybullet_data's Panda with its collision meshes as visuals (halves camera time)."""
    src = Path(DATA_PATH) / "franka_panda" / "panda.urdf"
    meshes = (src.parent / "meshes").as_posix()
    text = src.read_text(encoding="utf-8")
    text = text.replace("package://meshes/visual/", f"{meshes}/collision/")
    text = text.replace("package://meshes/", f"{meshes}/")
    digest = hashlib.sha1(text.encode()).hexdigest()[:12]
    out = Path(tempfile.gettempdir()) / f"btcbr-panda-{digest}.urdf"
    if not out.exists():
        tmp = out.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, out)
    return str(out)


def _robot(client: int) -> tuple[int, int]:
    bx, by, bz = BASE_SIZE
    mast = ((0.04, 0.04, (CAMERA_MOUNT[2] - bz) / 2),
            (CAMERA_MOUNT[0], 0.0, (CAMERA_MOUNT[2] + bz) / 2 - bz / 2))
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=(bx / 2, by / 2, bz / 2),
                                 physicsClientId=client)
    vis = p.createVisualShapeArray(
        [p.GEOM_BOX, p.GEOM_BOX], halfExtents=[(bx / 2, by / 2, bz / 2), mast[0]],
        visualFramePositions=[(0, 0, 0), mast[1]],
        rgbaColors=[[0.25, 0.25, 0.3, 1], [0.4, 0.4, 0.45, 1]], physicsClientId=client)
    base = p.createMultiBody(0, col, vis, (0, 0, bz / 2 + 0.005), physicsClientId=client)
    arm = p.loadURDF(_panda_urdf(), ARM_MOUNT, useFixedBase=True,
                     flags=p.URDF_USE_SELF_COLLISION_EXCLUDE_PARENT, physicsClientId=client)
    for link in range(-1, p.getNumJoints(arm, physicsClientId=client)):
        p.setCollisionFilterPair(base, arm, -1, link, 0, physicsClientId=client)
    return base, arm

"""The head camera: a small TinyRenderer image, its segmentation mask and depth -> detections.

Detection is real: a body counts as seen when enough of its pixels are in the mask, and its
position comes from back-projecting those pixels' depths (the topmost pixels, the cap of a can,
give the centre; the side of a body seen edge-on is pushed back by its radius). Nothing here reads
an object's true pose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from btcbr.sim.pb import p

WIDTH, HEIGHT = 160, 120


@dataclass(frozen=True)
class Field:
    """A camera setting: vertical field of view, tilt below the horizon, range, min pixels."""

    name: str
    fov: float
    tilt: float
    near: float
    far: float
    min_pixels: int


FIELDS = {
    "far": Field("far", 40.0, 10.0, 0.1, 9.0, 4),
    "near": Field("near", 60.0, 38.0, 0.05, 2.5, 30),
}


@dataclass(frozen=True)
class Detection:
    body: int
    pixels: int
    position: tuple[float, float, float]  # estimated centre (x, y, top z for people)
    top: float  # highest seen point
    distance: float  # from the camera, horizontal


@dataclass
class Frame:
    seg: np.ndarray  # body ids, -1 = nothing
    points: np.ndarray  # (H, W, 3) world coordinates of each pixel
    eye: tuple[float, float, float]
    field: Field
    rgb: np.ndarray  # (H, W, 3) uint8, what a person would see (btcbr.sim.frames saves it)

    @property
    def depth(self) -> np.ndarray:
        """(H, W) distance of each pixel from the eye, in metres."""
        return np.linalg.norm(self.points - np.asarray(self.eye), axis=-1)


def capture(client: int, eye: tuple[float, float, float], yaw: float, field: Field) -> Frame:
    """Render one image from `eye` looking along `yaw`, tilted down by the field's tilt."""
    tilt = math.radians(field.tilt)
    d = (math.cos(yaw) * math.cos(tilt), math.sin(yaw) * math.cos(tilt), -math.sin(tilt))
    target = (eye[0] + d[0], eye[1] + d[1], eye[2] + d[2])
    view = p.computeViewMatrix(eye, target, (0, 0, 1), physicsClientId=client)
    proj = p.computeProjectionMatrixFOV(field.fov, WIDTH / HEIGHT, field.near, field.far,
                                        physicsClientId=client)
    _, _, rgba, depth, seg = p.getCameraImage(
        WIDTH, HEIGHT, view, proj, renderer=p.ER_TINY_RENDERER,
        flags=p.ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX,
        physicsClientId=client)
    seg = np.asarray(seg, dtype=np.int64).reshape(HEIGHT, WIDTH)
    body = np.where(seg >= 0, seg & 0xFFFFFF, -1)
    depth = np.asarray(depth, dtype=np.float64).reshape(HEIGHT, WIDTH)
    v = np.array(view, dtype=np.float64).reshape(4, 4, order="F")
    pm = np.array(proj, dtype=np.float64).reshape(4, 4, order="F")
    inv = np.linalg.inv(pm @ v)
    us = (2 * (np.arange(WIDTH) + 0.5) / WIDTH) - 1
    vs = 1 - (2 * (np.arange(HEIGHT) + 0.5) / HEIGHT)
    ndc = np.stack(np.broadcast_arrays(us[None, :], vs[:, None], 2 * depth - 1,
                                       np.ones_like(depth)), axis=-1)
    world = ndc @ inv.T
    points = world[..., :3] / world[..., 3:4]
    rgb = np.asarray(rgba, dtype=np.uint8).reshape(HEIGHT, WIDTH, 4)[..., :3]
    return Frame(body, points, eye, field, rgb)


def detect(frame: Frame, body: int, radius: float = 0.0, cap: bool = True) -> Detection | None:
    """Find `body` in the frame; None if too few pixels. `radius` corrects side-on views."""
    mask = frame.seg == body
    n = int(mask.sum())
    if n < frame.field.min_pixels:
        return None
    pts = frame.points[mask]
    top = float(pts[:, 2].max())
    ex, ey, _ = frame.eye
    if cap:
        cap_pts = pts[pts[:, 2] > top - 0.006]
        cx, cy = float(cap_pts[:, 0].mean()), float(cap_pts[:, 1].mean())
        # a cap seen at a glancing angle is only its near rim: push back along the view
        spread = float(np.ptp(cap_pts[:, 0]) ** 2 + np.ptp(cap_pts[:, 1]) ** 2) ** 0.5
        if radius > 0 and spread < radius:
            cx, cy = _push(cx, cy, ex, ey, radius * 0.8)
    else:
        cx, cy = float(pts[:, 0].mean()), float(pts[:, 1].mean())
        if radius > 0:
            cx, cy = _push(cx, cy, ex, ey, radius * 0.8)
    return Detection(body, n, (cx, cy, top), top, math.hypot(cx - ex, cy - ey))


def _push(x: float, y: float, ex: float, ey: float, by: float) -> tuple[float, float]:
    dx, dy = x - ex, y - ey
    d = math.hypot(dx, dy) or 1.0
    return x + dx / d * by, y + dy / d * by

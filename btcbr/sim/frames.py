"""What the robot's camera saw, as PNG files people can open: RGB, depth and segmentation.

`save` writes one frame as `<stem>-rgb.png`, `<stem>-depth.png` (near is bright, nothing in
range is black) and `<stem>-seg.png` (one colour per body, nothing black). `FrameRecorder`
keeps every image a look renders (`btcbr run --trace T --trace-frames`: in `T.frames/`, named
by order, simulated time and field so they line up with the trace). `btcbr camera` saves the
far and near view from a pose, and so does the dashboard's F9 key.

PNG is written here (zlib, no imaging library): 8-bit grey or RGB, one IDAT chunk.
"""

from __future__ import annotations

import struct
import zlib
from collections.abc import Callable
from pathlib import Path

import numpy as np

from btcbr.sim.camera import Frame

KINDS = ("rgb", "depth", "seg")


def write_png(path: Path, pixels: np.ndarray) -> None:
    """`pixels`: (H, W) grey or (H, W, 3) RGB, uint8."""
    pixels = np.ascontiguousarray(pixels, dtype=np.uint8)
    height, width = pixels.shape[:2]
    colour = 2 if pixels.ndim == 3 else 0
    rows = pixels.reshape(height, -1)
    raw = np.hstack([np.zeros((height, 1), np.uint8), rows]).tobytes()  # filter 0 per row

    def chunk(kind: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

    header = struct.pack(">IIBBBBB", width, height, 8, colour, 0, 0, 0)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
                     + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))


def depth_image(frame: Frame) -> np.ndarray:
    """Distance as grey: the field's near plane white, its far plane (or nothing) black."""
    near, far = frame.field.near, frame.field.far
    metres = np.where(frame.seg >= 0, frame.depth, far)
    return np.round(255 * (1 - (np.clip(metres, near, far) - near) / (far - near))).astype(
        np.uint8)


def segmentation_image(frame: Frame) -> np.ndarray:
    """One fixed colour per body id (the same body has the same colour in every frame)."""
    ids = frame.seg.astype(np.int64)
    mixed = (ids + 1) * np.int64(2654435761) % (1 << 24)
    rgb = np.stack([(mixed >> 16) & 255, (mixed >> 8) & 255, mixed & 255], axis=-1)
    rgb = 64 + rgb * 191 // 255  # never black: black is "nothing"
    return np.where((ids >= 0)[..., None], rgb, 0).astype(np.uint8)


def save(frame: Frame, folder: Path, stem: str) -> list[Path]:
    """Write the frame's three images into `folder`; returns their paths."""
    folder.mkdir(parents=True, exist_ok=True)
    images = {"rgb": frame.rgb, "depth": depth_image(frame), "seg": segmentation_image(frame)}
    paths = []
    for kind in KINDS:
        path = folder / f"{stem}-{kind}.png"
        write_png(path, images[kind])
        paths.append(path)
    return paths


def frames_folder(trace: Path) -> Path:
    """Where `--trace-frames` keeps the frames of trace `run.jsonl`: `run.frames/` beside it."""
    return trace.with_name(trace.stem + ".frames")


class FrameRecorder:
    """A capture listener that saves every frame, numbered, with the simulated time."""

    def __init__(self, folder: Path, clock: Callable[[], float]) -> None:
        self.folder = folder
        self.clock = clock
        self.count = 0
        self.written: list[Path] = []

    def __call__(self, frame: Frame) -> None:
        self.count += 1
        stem = f"{self.count:04d}-{self.clock():07.1f}s-{frame.field.name}"
        self.written += save(frame, self.folder, stem)


def save_view(robot, folder: Path) -> list[Path]:
    """Render the far and the near field from where `robot` (a `PyBulletRobot`) is now and
    save both (`far-rgb.png`, ..., `near-seg.png`); the robot's listeners are not told."""
    from btcbr.sim import camera

    paths = []
    for name, field in camera.FIELDS.items():
        frame = camera.capture(robot.client, robot.eye, robot.pose[2], field)
        paths += save(frame, folder, name)
    return paths

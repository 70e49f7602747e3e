"""Camera frames as PNG: `btcbr camera`, and `--trace-frames` keeping what each look rendered."""

from __future__ import annotations

import struct
import zlib

import numpy as np

from btcbr.cli import main
from btcbr.sim.frames import FrameRecorder, frames_folder


def read_png(path) -> np.ndarray:
    """Decode the PNGs btcbr writes (8-bit grey or RGB, filter 0): enough to check pixels."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    width, height, depth, colour = struct.unpack(">IIBB", data[16:26])
    assert depth == 8 and colour in (0, 2)
    at, idat = 8, b""
    while at < len(data):
        (length,), kind = struct.unpack(">I", data[at:at + 4]), data[at + 4:at + 8]
        body = data[at + 8:at + 8 + length]
        assert zlib.crc32(kind + body) & 0xFFFFFFFF == struct.unpack(
            ">I", data[at + 8 + length:at + 12 + length])[0]
        idat += body if kind == b"IDAT" else b""
        at += 12 + length
    channels = 3 if colour == 2 else 1
    rows = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(height, -1)
    assert not rows[:, 0].any()  # filter byte 0
    return rows[:, 1:].reshape(height, width, channels)


def test_camera_command_saves_far_and_near_rgb_depth_and_segmentation(tmp_path, capsys):
    assert main(["camera", "-o", str(tmp_path)]) == 0
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == sorted(f"{f}-{k}.png" for f in ("far", "near")
                           for k in ("rgb", "depth", "seg"))
    for field in ("far", "near"):
        rgb, depth, seg = (read_png(tmp_path / f"{field}-{k}.png") for k in ("rgb", "depth", "seg"))
        assert rgb.shape == (120, 160, 3) and depth.shape == (120, 160, 1)
        assert len(np.unique(rgb.reshape(-1, 3), axis=0)) >= 3  # a picture, not a blank
        assert depth.min() < depth.max()  # near and far differ
        assert len(np.unique(seg.reshape(-1, 3), axis=0)) >= 3  # several bodies in view
    assert "wrote " in capsys.readouterr().out
    assert main(["camera", "-o", str(tmp_path / "there"), "--pose", "1.5,1.0,90"]) == 0
    assert not np.array_equal(read_png(tmp_path / "far-rgb.png"),
                              read_png(tmp_path / "there" / "far-rgb.png"))


def test_recorder_keeps_every_frame_a_look_renders(pybullet_robot, tmp_path):
    robot = pybullet_robot
    robot.reset(seed=0)
    folder = frames_folder(tmp_path / "run.jsonl")
    assert folder == tmp_path / "run.frames"
    recorder = FrameRecorder(folder, lambda: robot.time)
    robot.frame_listeners.append(recorder)
    try:
        before = robot.stats["camera_images"]
        robot.run("look", target="coke", field="far")
        rendered = robot.stats["camera_images"] - before
    finally:
        robot.frame_listeners.remove(recorder)
    assert rendered >= 1 and recorder.count == rendered
    assert len(list(folder.glob("*-far-rgb.png"))) == rendered
    assert len(recorder.written) == 3 * rendered


def test_trace_frames_needs_a_trace(capsys):
    assert main(["run", "Bring me a coke", "--trace-frames"]) == 2
    assert "give --trace FILE too" in capsys.readouterr().err

"""`btcbr camera`: save what the robot's head camera sees now, far and near, as PNG files."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from btcbr.core.errors import CommandError


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser(
        "camera", help="save the camera's far/near RGB, depth and segmentation frames as PNG",
        description="Build the house, put the robot at its start (or at --pose) and save the "
                    "far- and near-field frames: far-rgb.png, far-depth.png, far-seg.png and the "
                    "same for near. `btcbr run --trace T --trace-frames` keeps every frame "
                    "a look used; in the dashboard (`btcbr tui`) F9 saves the same frames "
                    "from where the robot is, into camera-<sim time>s/ in its export folder.")
    parser.add_argument("-o", "--output", type=Path, default=Path("."), metavar="DIR",
                        help="folder for the PNG files (default: here)")
    parser.add_argument("--world", type=Path, help="another house file (TOML)")
    parser.add_argument("--seed", type=int, default=0, help="random seed")
    parser.add_argument("--pose", metavar="X,Y,YAW", type=_pose,
                        help="put the robot here first (metres, metres, degrees)")
    parser.set_defaults(func=cmd_camera)


def _pose(text: str) -> tuple[float, float, float]:
    try:
        x, y, yaw = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not X,Y,YAW (e.g. 1.0,2.5,90)") from None
    if not all(math.isfinite(v) and abs(v) <= 1e4 for v in (x, y, yaw)):
        raise argparse.ArgumentTypeError(f"'{text}': give finite numbers within ±10000")
    return x, y, yaw


def cmd_camera(args: argparse.Namespace) -> int:
    from btcbr.sim import PyBulletRobot
    from btcbr.sim.frames import save_view

    robot = PyBulletRobot(args.world, seed=args.seed)
    try:
        if args.pose is not None:
            x, y, yaw = args.pose
            robot.set_base(x, y, math.radians(yaw))
        try:
            written = save_view(robot, args.output)
        except OSError as error:
            raise CommandError(f"cannot write the frames ({error.strerror})",
                               "check the folder is writable", path=str(args.output)) from None
    finally:
        robot.close()
    print("wrote " + ", ".join(str(p) for p in written))
    return 0

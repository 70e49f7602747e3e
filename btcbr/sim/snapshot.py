"""Plain data for the dashboard's map: what is where right now, no PyBullet types."""

from __future__ import annotations

from dataclasses import dataclass

Rect = tuple[float, float, float, float]


@dataclass(frozen=True)
class RoomView:
    name: str
    rect: Rect


@dataclass(frozen=True)
class DoorView:
    name: str
    doorway: tuple[tuple[float, float], tuple[float, float]]  # the gap in the wall
    panel: tuple[tuple[float, float], tuple[float, float]]  # where the panel is now
    open: bool


@dataclass(frozen=True)
class Footprint:
    """Something on the map: a rect (furniture, box-shaped objects) or a disc (radius > 0)."""

    name: str
    kind: str  # furniture | object | person
    x: float
    y: float
    rect: Rect
    radius: float = 0.0
    z: float = 0.0
    room: str = ""
    detail: str = ""  # type / furniture kind


@dataclass(frozen=True)
class RobotView:
    x: float
    y: float
    yaw_deg: float
    held: str | None
    arm_pose: str
    battery: float
    skills: tuple[str, ...]  # skills running now


@dataclass(frozen=True)
class WorldSnapshot:
    world: str
    time: float
    bounds: Rect
    rooms: tuple[RoomView, ...]
    walls: tuple[Rect, ...]
    doors: tuple[DoorView, ...]
    furniture: tuple[Footprint, ...]
    objects: tuple[Footprint, ...]
    people: tuple[Footprint, ...]
    robot: RobotView
    path: tuple[tuple[float, float], ...]  # the current planned path, empty if none
    said: tuple[str, ...]  # what the robot announced, oldest first
    believed: tuple[tuple[str, float, float, str], ...] = ()  # (object, x, y, how it knows)

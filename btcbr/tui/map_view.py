"""The map panel: the house from above, redrawn when the robot, a door or an object moves.

`scene_from_snapshot` turns the simulator's `WorldSnapshot` into the drawing's `Scene`; the
drawing itself is `map_draw.draw` (pure, tested alone).
"""

from __future__ import annotations

import math
from typing import Any

from rich.text import Text
from textual.widget import Widget

from btcbr.tui.map_draw import Door, Scene, Thing, draw, legend


def scene_from_snapshot(snapshot: Any) -> Scene:
    """The simulator's `WorldSnapshot` (btcbr.sim.snapshot) as a drawable scene."""
    robot = snapshot.robot
    return Scene(
        bounds=tuple(snapshot.bounds),
        rooms=[(room.name, tuple(room.rect)) for room in snapshot.rooms],
        walls=[tuple(rect) for rect in snapshot.walls],
        doors=[Door(d.name, tuple(d.doorway[0]), tuple(d.doorway[1]), d.open)
               for d in snapshot.doors],
        furniture=[(f.name, tuple(f.rect)) for f in snapshot.furniture],
        objects=[Thing(o.name, o.x, o.y) for o in snapshot.objects if o.name != robot.held],
        people=[Thing(p.name, p.x, p.y) for p in snapshot.people],
        robot=(robot.x, robot.y, math.radians(robot.yaw_deg)),
        path=[tuple(point) for point in snapshot.path],
        docks=tuple(f.name for f in snapshot.furniture if f.detail == "dock"),
    )


def room_of(snapshot: Any, x: float, y: float) -> str:
    inside = [r for r in snapshot.rooms if r.rect[0] <= x <= r.rect[2]
              and r.rect[1] <= y <= r.rect[3]]
    if not inside:
        return ""
    return min(inside, key=lambda r: (r.rect[2] - r.rect[0]) * (r.rect[3] - r.rect[1])).name


def world_facts(snapshot: Any) -> dict[str, str]:
    """The robot's and the house's state in a few short lines (the blackboard panel)."""
    robot = snapshot.robot
    facts = {
        "robot": f"{room_of(snapshot, robot.x, robot.y) or '?'} ({robot.x:.1f}, {robot.y:.1f}) "
                 f"{robot.yaw_deg:.0f}°, battery {robot.battery:.0%}",
        "hand": f"{robot.held or 'empty'}, arm {robot.arm_pose}",
        "doors": ", ".join(f"{d.name.removesuffix('_door')} {'open' if d.open else 'closed'}"
                           for d in snapshot.doors),
    }
    if robot.skills:
        facts["skills"] = ", ".join(robot.skills)
    return facts


def robot_line(snapshot: Any) -> Text:
    """The map's caption: where the robot is (what it holds is on the blackboard panel)."""
    robot = snapshot.robot
    room = room_of(snapshot, robot.x, robot.y).replace("_", " ")
    return Text(f"robot in {room or '?'}")


class MapView(Widget):
    """Draws at whatever size the layout gives it (render is lazy, so the first frame and
    every resize are right). Where the robot is goes in the title, the legend in the subtitle."""

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.border_title = "Map"
        self.border_subtitle = legend(24)
        self.scene: Scene | None = None
        self.caption: Text = Text("")
        self._map_key: Any = None

    def show(self, scene: Scene, caption: Text | None = None) -> None:
        caption = caption or Text("")
        key = (repr(scene), caption.plain)
        if key == self._map_key:
            return
        self._map_key = key
        self.scene, self.caption = scene, caption
        self.border_title = f"Map: {caption.plain}" if caption.plain else "Map"
        self.refresh()

    def note(self, text: str) -> None:
        """A remark in the title (e.g. during a replay, which has no poses)."""
        self.border_title = f"Map: {text}" if text else "Map"
        self._map_key = None

    def on_resize(self) -> None:
        self.border_subtitle = legend(max(self.outer_size.width - 6, 8))

    def render(self) -> Text:
        width, height = self.content_size
        if self.scene is None or width < 8 or height < 4:
            return Text("the house appears when the simulator starts", style="dim")
        return draw(self.scene, width, height)

"""The map panel: the house from above, redrawn when the robot, a door or an object moves.

`scene_from_snapshot` turns the simulator's `WorldSnapshot` into the drawing's `Scene`; the
drawing itself is `map_draw.draw` (pure, tested alone).
"""

from __future__ import annotations

from typing import Any

from rich.console import Group
from rich.text import Text
from textual.widgets import Static

from btcbr.tui.map_draw import LEGEND, Door, Scene, Thing, draw


def scene_from_snapshot(snapshot: Any) -> Scene:
    """The sim's snapshot as a drawable scene (see btcbr.sim for the snapshot's fields)."""
    return Scene(
        bounds=tuple(snapshot.bounds),
        rooms=[(room.name, tuple(room.rect)) for room in snapshot.rooms],
        walls=[tuple(rect) for rect in snapshot.walls],
        doors=[Door(d.name, d.at[0], d.at[1], d.width, d.axis, d.open) for d in snapshot.doors],
        furniture=[(f.name, tuple(f.rect)) for f in snapshot.furniture],
        objects=[Thing(o.name, o.x, o.y) for o in snapshot.objects if not o.held],
        people=[Thing(p.name, p.x, p.y) for p in snapshot.people],
        robot=(snapshot.robot.x, snapshot.robot.y, snapshot.robot.yaw),
        path=[tuple(p) for p in snapshot.path or ()],
    )


def robot_line(snapshot: Any) -> Text:
    robot = snapshot.robot
    held = snapshot.held or "nothing"
    return Text.assemble(("robot ", "bold"), f"{snapshot.robot_room or '?'} ",
                         (f"({robot.x:.1f}, {robot.y:.1f})", "dim"), "  holding ",
                         (held, "bold magenta" if snapshot.held else "dim"))


class MapView(Static):
    def __init__(self, **kwargs) -> None:
        super().__init__(Text("the house appears when the simulator starts", style="dim"),
                         **kwargs)
        self.border_title = "Map"
        self.scene: Scene | None = None
        self.caption: Text = Text("")
        self._key: Any = None

    def show(self, scene: Scene, caption: Text | None = None) -> None:
        caption = caption or Text("")
        key = (repr(scene), caption.plain)
        if key == self._key:
            return
        self._key = key
        self.scene, self.caption = scene, caption
        self._redraw()

    def on_resize(self) -> None:
        self._redraw()

    def _redraw(self) -> None:
        if self.scene is None:
            return
        width, height = self.content_size
        if width < 8 or height < 4:
            return
        self.update(Group(draw(self.scene, width, height - 2), self.caption, LEGEND))

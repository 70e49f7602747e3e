"""Draw a top-down house plan as terminal text: walls, doors, furniture, objects, people, the
robot (an arrow for its heading) and its planned path. Pure: a `Scene` in, a Rich `Text` out,
so the drawing is tested without a screen or a simulator.

Terminal cells are about twice as tall as wide; the scale keeps that aspect when it can.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from rich.text import Text

Rect = tuple[float, float, float, float]

WALL, OPEN_DOOR, CLOSED_DOOR = "█", "░", "▬"
FURNITURE, PATH, OBJECT, PERSON = "▒", "•", "*", "P"
ARROWS = "▶▲◀▼"  # heading east, north, west, south
ASPECT = (1.4, 2.2)  # allowed height/width of a cell in metres: stretch a little, not more

STYLE = {
    WALL: "grey50", OPEN_DOOR: "green", CLOSED_DOOR: "bold red", FURNITURE: "dark_goldenrod",
    PATH: "bold yellow", OBJECT: "bold magenta", PERSON: "bold green",
}
LEGEND = Text(f"▶ robot {PATH} path {OBJECT} object {PERSON} person {CLOSED_DOOR} closed")


@dataclass(frozen=True)
class Thing:
    name: str
    x: float
    y: float


@dataclass(frozen=True)
class Door:
    name: str
    a: tuple[float, float]  # the doorway: the gap in the wall, end to end
    b: tuple[float, float]
    open: bool


@dataclass
class Scene:
    """What the map shows; built from the simulator's snapshot by `MapView`."""

    bounds: Rect
    rooms: list[tuple[str, Rect]] = field(default_factory=list)
    walls: list[Rect] = field(default_factory=list)
    doors: list[Door] = field(default_factory=list)
    furniture: list[tuple[str, Rect]] = field(default_factory=list)
    objects: list[Thing] = field(default_factory=list)
    people: list[Thing] = field(default_factory=list)
    robot: tuple[float, float, float] | None = None  # x, y, yaw (radians)
    path: list[tuple[float, float]] = field(default_factory=list)


class _Canvas:
    def __init__(self, bounds: Rect, cols: int, rows: int) -> None:
        x0, y0, x1, y1 = bounds
        width, height = max(x1 - x0, 1e-6), max(y1 - y0, 1e-6)
        sx, sy = width / cols, height / rows  # metres per cell
        if sy / sx > ASPECT[1]:
            sx = sy / ASPECT[1]
        elif sy / sx < ASPECT[0]:
            sy = sx * ASPECT[0]
        self.sx, self.sy = sx, sy
        self.cols, self.rows = cols, rows
        used_cols, used_rows = width / sx, height / sy
        self.ox = x0 - (cols - used_cols) / 2 * sx
        self.oy = y0 - (rows - used_rows) / 2 * sy
        self.chars = [[" "] * cols for _ in range(rows)]
        self.styles: list[list[str]] = [[""] * cols for _ in range(rows)]

    def cell(self, x: float, y: float) -> tuple[int, int]:
        """(column, row) of a point; north (larger y) is up."""
        c = int((x - self.ox) / self.sx)
        r = self.rows - 1 - int((y - self.oy) / self.sy)
        return c, r

    def put(self, c: int, r: int, char: str, style: str = "") -> None:
        if 0 <= c < self.cols and 0 <= r < self.rows:
            self.chars[r][c] = char
            self.styles[r][c] = style or STYLE.get(char, "")

    def fill(self, rect: Rect, char: str, style: str = "") -> None:
        c0, r1 = self.cell(rect[0], rect[1])
        c1, r0 = self.cell(rect[2] - 1e-9, rect[3] - 1e-9)
        for r in range(min(r0, r1), max(r0, r1) + 1):
            for c in range(min(c0, c1), max(c0, c1) + 1):
                self.put(c, r, char, style)

    def write(self, c: int, r: int, text: str, style: str, limit: int) -> None:
        for i, ch in enumerate(text[: max(limit, 0)]):
            self.put(c + i, r, ch, style)

    def line(self, a: tuple[float, float], b: tuple[float, float], char: str) -> None:
        steps = max(int(math.hypot((b[0] - a[0]) / self.sx, (b[1] - a[1]) / self.sy) * 2), 1)
        for i in range(steps + 1):
            t = i / steps
            self.put(*self.cell(a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t), char)

    def text(self) -> Text:
        out = Text(no_wrap=True, overflow="crop")
        for r in range(self.rows):
            if r:
                out.append("\n")
            row, styles = self.chars[r], self.styles[r]
            start = 0
            for c in range(1, self.cols + 1):
                if c == self.cols or styles[c] != styles[start]:
                    out.append("".join(row[start:c]), styles[start] or None)
                    start = c
        return out


def _short(name: str, room: str = "") -> str:
    """kitchen_table -> table (room prefixes add nothing on a map that names the rooms)."""
    for prefix in (room + "_", "kitchen_", "living_room_", "bedroom_", "hallway_"):
        if prefix != "_" and name.startswith(prefix) and len(name) > len(prefix):
            return name[len(prefix):]
    return name


def draw(scene: Scene, cols: int, rows: int) -> Text:
    """The plan of `scene` in a `cols` × `rows` character grid."""
    cols, rows = max(cols, 8), max(rows, 4)
    canvas = _Canvas(scene.bounds, cols, rows)
    for rect in scene.walls:
        canvas.fill(rect, WALL)
    for door in scene.doors:
        canvas.line(door.a, door.b, OPEN_DOOR if door.open else CLOSED_DOOR)
    for name, rect in scene.rooms:
        c, r = canvas.cell(rect[0] + canvas.sx, rect[3] - canvas.sy)
        c1, _ = canvas.cell(rect[2], rect[3])
        canvas.write(c, r, name.replace("_", " "), "italic", c1 - c - 1)
    for name, rect in scene.furniture:
        canvas.fill(rect, FURNITURE)
        c0, r = canvas.cell(rect[0], (rect[1] + rect[3]) / 2)
        c1, _ = canvas.cell(rect[2] - 1e-9, rect[1])
        label = _short(name)
        width = c1 - c0 + 1
        if width >= 3:
            start = c0 + max((width - len(label)) // 2, 0)
            canvas.write(start, r, label, "black on dark_goldenrod", c1 - start + 1)
    for a, b in zip(scene.path, scene.path[1:], strict=False):
        canvas.line(a, b, PATH)
    for thing in scene.objects:
        canvas.put(*canvas.cell(thing.x, thing.y), OBJECT)
    for thing in scene.people:
        canvas.put(*canvas.cell(thing.x, thing.y), PERSON)
    if scene.robot is not None:
        x, y, yaw = scene.robot
        quadrant = int(((yaw % (2 * math.pi)) + math.pi / 4) // (math.pi / 2)) % 4
        canvas.put(*canvas.cell(x, y), ARROWS[quadrant], "bold white on blue")
    return canvas.text()

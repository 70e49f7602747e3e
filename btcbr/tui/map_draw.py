"""Draw a top-down house plan as terminal text: walls, doors, furniture, objects, people, the
robot (an arrow for its heading) and its planned path. Pure: a `Scene` in, a Rich `Text` out,
so the drawing is tested without a screen or a simulator.

Two layers, so no text is ever drawn over another thing:
- a raster of "pixels" half a cell tall (walls, doors, furniture), drawn with the half-block
  characters ▀ ▄ █: twice the vertical resolution, and a pixel is about square on a terminal;
- cell overlays on top: labels only where they fit on free cells (room names dim on the floor,
  furniture names on the furniture), then the path `•`, objects `*`, people `P` and the robot.
What has no room for a name on the plan goes in a key under it ("* coke_can (table)"), cut with
an ellipsis when the key is full. A bigger terminal gives more pixels, so more names fit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from rich.text import Text

Rect = tuple[float, float, float, float]

# raster classes (a pixel is one of these) and their colours
EMPTY, WALL, FURN, DOCK, DOOR_OPEN, DOOR_SHUT = range(6)
COLOUR = {WALL: "#a8a8a8", FURN: "#a0783c", DOCK: "#2e7d32", DOOR_OPEN: "#3cb043",
          DOOR_SHUT: "#e8453c"}
FULL, TOP, BOTTOM = "█", "▀", "▄"

PATH, OBJECT, PERSON = "•", "*", "P"
ARROWS = "▶▲◀▼"  # heading east, north, west, south
OPEN_DOOR, CLOSED_DOOR = "open door", "closed door"  # what the legend calls them
PIXEL_ASPECT = (0.7, 1.1)  # allowed height/width of a pixel in metres: stretch a little
KEY_SHARE = 5  # at most one key line per this many rows
HANDS_REACH = 0.6  # m: an object this close to a person off any furniture is in their hands

STYLE = {PATH: "bold #ffd23f", OBJECT: "bold #ff5fd7", PERSON: "bold #5fff87",
         "robot": "bold white on #1e5bd6", "room": "italic dim",
         "label": "#1c1c1c", "key": "dim"}
LEGEND_PARTS = (("▶", "robot"), (PATH, "path"), (OBJECT, "object"), (PERSON, "person"),
                ("█", "door open"), ("█", "shut"))
LEGEND_STYLE = ("bold #6f9bff", STYLE[PATH], STYLE[OBJECT], STYLE[PERSON],
                COLOUR[DOOR_OPEN], COLOUR[DOOR_SHUT])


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
    docks: tuple[str, ...] = ("dock",)  # furniture drawn as a floor patch, not a block


def legend(width: int) -> Text:
    """The map's legend, as many entries as fit in `width` cells."""
    out = Text()
    for (mark, word), style in zip(LEGEND_PARTS, LEGEND_STYLE, strict=True):
        piece = len(mark) + 1 + len(word) + (1 if out else 0)
        if out.cell_len + piece > width:
            break
        if out:
            out.append(" ")
        out.append(mark, style)
        out.append(f" {word}")
    return out


class _Canvas:
    """A `cols` × `rows` cell grid over a `cols` × 2·`rows` pixel raster."""

    def __init__(self, bounds: Rect, cols: int, rows: int) -> None:
        x0, y0, x1, y1 = bounds
        width, height = max(x1 - x0, 1e-6), max(y1 - y0, 1e-6)
        sx, sy = width / cols, height / (2 * rows)  # metres per column / per pixel row
        if sy / sx > PIXEL_ASPECT[1]:
            sx = sy / PIXEL_ASPECT[1]
        elif sy / sx < PIXEL_ASPECT[0]:
            sy = sx * PIXEL_ASPECT[0]
        self.sx, self.sy = sx, sy
        self.cols, self.rows, self.prows = cols, rows, 2 * rows
        self.ox = x0 - (cols - width / sx) / 2 * sx
        self.oy = y0 - (self.prows - height / sy) / 2 * sy
        self.pixels = [[EMPTY] * cols for _ in range(self.prows)]
        self.chars: list[list[str | None]] = [[None] * cols for _ in range(rows)]
        self.styles: list[list[str]] = [[""] * cols for _ in range(rows)]
        self.taken: set[tuple[int, int]] = set()  # cells a label must not cover

    # -- coordinates ---------------------------------------------------------------------------
    def pixel(self, x: float, y: float) -> tuple[int, int]:
        """(column, pixel row) of a point; north (larger y) is up."""
        return (math.floor((x - self.ox) / self.sx),
                self.prows - 1 - math.floor((y - self.oy) / self.sy))

    def cell(self, x: float, y: float) -> tuple[int, int]:
        c, p = self.pixel(x, y)
        return c, p // 2

    def span(self, rect: Rect) -> tuple[int, int, int, int]:
        """Columns c0..c1 and pixel rows p0..p1 a rect covers (at least one pixel)."""
        x0, y0, x1, y1 = rect
        if x1 - x0 < self.sx:  # thinner than a pixel (a wall): the pixel of its middle line
            x0 = x1 = (x0 + x1) / 2 + 1e-9
        if y1 - y0 < self.sy:
            y0 = y1 = (y0 + y1) / 2 + 1e-9
        c0, p1 = self.pixel(x0, y0)
        c1, p0 = self.pixel(x1 - 1e-9, y1 - 1e-9)
        return min(c0, c1), max(c0, c1), min(p0, p1), max(p0, p1)

    def inside(self, c: int, r: int) -> bool:
        return 0 <= c < self.cols and 0 <= r < self.rows

    # -- raster --------------------------------------------------------------------------------
    def fill(self, rect: Rect, kind: int) -> None:
        c0, c1, p0, p1 = self.span(rect)
        if c1 < -1 or p1 < -1 or c0 > self.cols or p0 > self.prows:
            return
        # clamped: an outer wall just past the edge (the bounds are the rooms') stays drawn
        for p in range(max(min(p0, self.prows - 1), 0), min(max(p1, 0), self.prows - 1) + 1):
            for c in range(max(min(c0, self.cols - 1), 0), min(max(c1, 0), self.cols - 1) + 1):
                self.pixels[p][c] = kind

    def line(self, a: tuple[float, float], b: tuple[float, float], kind: int) -> None:
        steps = max(int(math.hypot((b[0] - a[0]) / self.sx, (b[1] - a[1]) / self.sy) * 2), 1)
        for i in range(steps + 1):
            t = i / steps
            c, p = self.pixel(a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t)
            if 0 <= c < self.cols and 0 <= p < self.prows:
                self.pixels[p][c] = kind

    def free(self, c: int, r: int) -> bool:
        """Nothing drawn in the cell yet (no wall, furniture, mark or label)."""
        return (self.inside(c, r) and (c, r) not in self.taken and self.chars[r][c] is None
                and self.pixels[2 * r][c] == EMPTY and self.pixels[2 * r + 1][c] == EMPTY)

    def quiet(self, c: int, r: int) -> bool:
        """Nothing but floor or wall in the cell: a label may end beside it."""
        return (not self.inside(c, r) or ((c, r) not in self.taken and self.chars[r][c] is None
                and {self.pixels[2 * r][c], self.pixels[2 * r + 1][c]} <= {EMPTY, WALL}))

    def solid(self, c: int, r: int, kind: int) -> bool:
        """The cell is all `kind` (both pixels) and no label or mark is on it."""
        return (self.inside(c, r) and (c, r) not in self.taken and self.chars[r][c] is None
                and self.pixels[2 * r][c] == kind == self.pixels[2 * r + 1][c])

    # -- overlays ------------------------------------------------------------------------------
    def background(self, c: int, r: int) -> str:
        top, bottom = self.pixels[2 * r][c], self.pixels[2 * r + 1][c]
        kind = bottom or top
        return COLOUR.get(kind, "")

    def put(self, c: int, r: int, char: str, style: str) -> None:
        if self.inside(c, r):
            self.chars[r][c] = char
            bg = self.background(c, r)
            self.styles[r][c] = f"{style} on {bg}" if bg and " on " not in style else style

    def write(self, c: int, r: int, text: str, style: str) -> None:
        for i, ch in enumerate(text):
            self.put(c + i, r, ch, style)

    def cells_of_line(self, a: tuple[float, float],
                      b: tuple[float, float]) -> list[tuple[int, int]]:
        dx, dy = (b[0] - a[0]) / self.sx, (b[1] - a[1]) / (2 * self.sy)
        steps = max(int(math.hypot(dx, dy) * 2), 1)
        out: list[tuple[int, int]] = []
        for i in range(steps + 1):
            t = i / steps
            cell = self.cell(a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t)
            if not out or out[-1] != cell:
                out.append(cell)
        return out

    # -- output --------------------------------------------------------------------------------
    def _raster_cell(self, c: int, r: int) -> tuple[str, str]:
        top, bottom = self.pixels[2 * r][c], self.pixels[2 * r + 1][c]
        if top == bottom:
            return (" ", "") if top == EMPTY else (FULL, COLOUR[top])
        if bottom == EMPTY:
            return TOP, COLOUR[top]
        if top == EMPTY:
            return BOTTOM, COLOUR[bottom]
        return TOP, f"{COLOUR[top]} on {COLOUR[bottom]}"

    def text(self) -> Text:
        out = Text(no_wrap=True, overflow="crop")
        for r in range(self.rows):
            if r:
                out.append("\n")
            run: list[str] = []
            run_style: str | None = None
            for c in range(self.cols):
                char = self.chars[r][c]
                char, style = ((char, self.styles[r][c]) if char is not None
                               else self._raster_cell(c, r))
                if style != run_style and run:
                    out.append("".join(run), run_style or None)
                    run = []
                run_style = style
                run.append(char)
            if run:
                out.append("".join(run), run_style or None)
        return out


def _names(name: str, room: bool = False) -> list[str]:
    """Ways to write a name on the map, longest first: kitchen_table → kitchen table, table;
    a room: living_room → living room, living, livi…, liv…"""
    words = name.split("_")
    out = [" ".join(words)]
    if room:
        out += [words[0]] + [words[0][:n] + "…" for n in range(len(words[0]) - 2, 2, -1)]
    else:
        out += [_short(name).replace("_", " "), words[-1]]
    return list(dict.fromkeys(out))


def _short(name: str) -> str:
    """kitchen_table -> table (the room is on the map already)."""
    for prefix in ("kitchen_", "living_room_", "bedroom_", "hallway_"):
        if name.startswith(prefix) and len(name) > len(prefix):
            return name[len(prefix):]
    return name


def _place_in_row(fits, r: int, c0: int, c1: int, length: int, centred: bool,
                  beside=None) -> int | None:
    """The first column where `length` cells from it all `fits` (and the cells just before and
    after it are `beside`, if given), in c0..c1; None if there is none."""
    starts = list(range(c0, c1 - length + 2))
    if centred:
        middle = (c0 + c1 - length + 1) / 2
        starts.sort(key=lambda s: abs(s - middle))
    for start in starts:
        if all(fits(c, r) for c in range(start, start + length)) and (
                beside is None or (beside(start - 1, r) and beside(start + length, r))):
            return start
    return None


def _support(thing: Thing, scene: Scene) -> str:
    """Where an object is, for the key: the furniture under it, the person holding it, or the
    room whose floor it stands on."""
    margin = 0.05
    for name, rect in scene.furniture:
        if (rect[0] - margin <= thing.x <= rect[2] + margin
                and rect[1] - margin <= thing.y <= rect[3] + margin):
            return _short(name)
    for person in scene.people:
        if math.hypot(person.x - thing.x, person.y - thing.y) <= HANDS_REACH:
            return f"with {person.name}"
    for name, rect in scene.rooms:
        if rect[0] <= thing.x <= rect[2] and rect[1] <= thing.y <= rect[3]:
            return name.replace("_", " ")
    return "floor"


def _plan(scene: Scene, cols: int, rows: int) -> tuple[_Canvas, list[Thing], list[Thing]]:
    """The plan; returns the canvas and the objects and people whose names did not fit."""
    canvas = _Canvas(scene.bounds, cols, rows)
    for rect in scene.walls:
        canvas.fill(rect, WALL)
    for name, rect in scene.furniture:
        canvas.fill(rect, DOCK if name in scene.docks else FURN)
    for door in scene.doors:
        canvas.line(door.a, door.b, DOOR_OPEN if door.open else DOOR_SHUT)
    marks: dict[tuple[int, int], tuple[str, str]] = {}
    for a, b in zip(scene.path, scene.path[1:], strict=False):
        for cell in canvas.cells_of_line(a, b):
            marks[cell] = (PATH, STYLE[PATH])
    for thing in scene.objects:
        marks[canvas.cell(thing.x, thing.y)] = (OBJECT, STYLE[OBJECT])
    for thing in scene.people:
        marks[canvas.cell(thing.x, thing.y)] = (PERSON, STYLE[PERSON])
    robot_cell = None
    if scene.robot is not None:
        x, y, yaw = scene.robot
        quadrant = int(((yaw % (2 * math.pi)) + math.pi / 4) // (math.pi / 2)) % 4
        robot_cell = canvas.cell(x, y)
        marks[robot_cell] = (ARROWS[quadrant], STYLE["robot"])
    canvas.taken.update(marks)
    if robot_cell is not None:  # room to see the robot: no label right beside it
        canvas.taken.update((robot_cell[0] + d, robot_cell[1]) for d in (-1, 1))
    # furniture names on the furniture, on a row that is all furniture
    for name, rect in scene.furniture:
        if name in scene.docks:
            continue
        c0, c1, p0, p1 = canvas.span(rect)
        rows_in = [r for r in range((p0 + 1) // 2, p1 // 2 + 1) if 2 * r >= p0 and 2 * r + 1 <= p1]
        rows_in.sort(key=lambda r: abs(r - (p0 + p1) / 4))
        placed = False
        for label in _names(name):
            for r in rows_in:
                start = _place_in_row(lambda c, r: canvas.solid(c, r, FURN), r, c0, c1,
                                      len(label), centred=True,
                                      beside=lambda c, r: (c, r) not in marks)
                if start is not None:
                    canvas.write(start, r, label, f"{STYLE['label']} on {COLOUR[FURN]}")
                    placed = True
                    break
            if placed:
                break
    # room names, once, dim, on free floor near the room's top-left corner
    for name, rect in scene.rooms:
        c0, c1, p0, p1 = canvas.span(rect)
        placed = False
        for label in _names(name, room=True):
            for r in range(max(p0 // 2, 0), min(p1 // 2, rows - 1) + 1):
                start = _place_in_row(canvas.free, r, c0, c1, len(label), centred=False,
                                      beside=canvas.quiet)
                if start is not None:
                    canvas.write(start, r, label, STYLE["room"])
                    placed = True
                    break
            if placed:
                break
    # a name beside an object or a person, where the floor beside it is free
    unnamed: tuple[list[Thing], list[Thing]] = ([], [])
    for group, things in zip(unnamed, (scene.objects, scene.people), strict=True):
        for thing in things:
            c, r = canvas.cell(thing.x, thing.y)
            label = thing.name
            right = all(canvas.free(c + 1 + i, r) for i in range(len(label) + 1)) and \
                canvas.quiet(c + len(label) + 2, r)
            left = all(canvas.free(c - 1 - i, r) for i in range(len(label) + 1)) and \
                canvas.quiet(c - len(label) - 2, r)
            if right:
                canvas.write(c + 2, r, label, STYLE["key"])
            elif left:
                canvas.write(c - len(label) - 1, r, label, STYLE["key"])
            else:
                group.append(thing)
    for (c, r), (char, style) in marks.items():
        canvas.put(c, r, char, style)
    return canvas, *unnamed


def key(scene: Scene, objects: list[Thing], people: list[Thing]) -> Text:
    """The names the plan had no room for, people first (they are few):
    "P user · * coke_can (table) · cup, tea (counter)"."""
    groups: dict[str, list[str]] = {}
    for thing in objects:
        groups.setdefault(_support(thing, scene), []).append(thing.name)
    out = Text(no_wrap=True)
    if people:
        out.append(PERSON, STYLE[PERSON])
        out.append(" " + ", ".join(p.name for p in people), STYLE["key"])
    if groups:
        if out:
            out.append(" · ", STYLE["key"])
        out.append(OBJECT, STYLE[OBJECT])
        out.append(" " + " · ".join(f"{', '.join(names)} ({where})"
                                    for where, names in groups.items()), STYLE["key"])
    return out


def _fold(text: Text, width: int, lines: int) -> list[Text]:
    """`text` in at most `lines` lines of `width` cells, broken at spaces, … if it is cut."""
    words = text.split(" ", allow_blank=True)
    out: list[Text] = [Text()]
    for word in words:
        line = out[-1]
        need = word.cell_len + (1 if line.cell_len else 0)
        if line.cell_len and line.cell_len + need > width:
            out.append(Text())
            line = out[-1]
        elif line.cell_len:
            line.append(" ")
        line.append_text(word)
    if len(out) > lines:
        out = out[:lines]
        last = out[-1]
        last.truncate(max(width - 1, 0))
        last.append("…", STYLE["key"])
    for line in out:
        line.truncate(width, overflow="ellipsis")
    return out


def draw(scene: Scene, cols: int, rows: int) -> Text:
    """The plan of `scene` in a `cols` × `rows` character grid, a key at the bottom if needed."""
    cols, rows = max(cols, 8), max(rows, 4)
    most = rows // KEY_SHARE
    canvas, objects, people = _plan(scene, cols, rows - most)
    lines = _fold(key(scene, objects, people), cols, most) if most else []
    lines = [line for line in lines if line.cell_len]
    if len(lines) < most:  # the key is shorter: give the plan the rows back
        canvas, objects, people = _plan(scene, cols, rows - len(lines))
        lines = [line for line in _fold(key(scene, objects, people), cols, len(lines))
                 if line.cell_len] if lines else []
    out = canvas.text()
    for line in lines:
        out.append("\n")
        out.append_text(line)
        out.append(" " * (cols - line.cell_len))
    for _ in range(rows - canvas.rows - len(lines)):
        out.append("\n" + " " * cols)
    return out

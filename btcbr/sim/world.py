"""A house as data: load and check a world TOML file into plain frozen dataclasses.

Nothing about a particular house lives in Python; `btcbr/sim/worlds/home.toml` is the default.
Units are metres, degrees and seconds; every box is axis-aligned. Keys:

- top level: `name`, `description`, `wall_height` (default 2.0), `wall_thickness` (0.1).
- `[robot]`: `start` (a place name or `[x, y, yaw_deg]`), `yaw` (heading when `start` is a
  name), `battery` (0..1).
- `[[room]]`: `name`, `rect = [x0, y0, x1, y1]`. Walls are the rooms' outlines (shared edges
  merged), cut where a door or an opening is.
- `[[door]]`: `name`, `at = [x, y]` on a room edge, `width`, `open` (bool), `swing_into` (the room
  the panel swings into when open; default: the deeper of the two rooms across that wall, so
  not a corridor; the +x/+y one when they are as deep).
- `[[opening]]`: `at`, `width` - a doorway without a door.
- `[[furniture]]`: `name`, `kind`, `center = [x, y]`, `size = [sx, sy, sz]`, `open_top` (a
  container such as a wastebasket: walls and a bottom only), `floor` (flat, drivable, e.g. a
  dock), `color`.
- `[[object]]`: `name`, `type`, `container`, `state`, `shape` (cylinder | box | sphere), `size`
  (`[diameter, diameter, height]` for a cylinder), `on` (a furniture name; omit for the floor),
  `at = [x, y]`, `mass`, `fill` (0..1 liquid level), `trash`, `pushable`, `color`.
- `[[person]]`: `name`, `at`, `height`, `radius`, `present` (default true), `color`.
- `[[sound]]`: `kind` (doorbell | knock | call), `time` (first at t seconds), `every` (repeat
  period, 0 = once), `source` (a place name or `[x, y]`).
- `[[forbidden]]`: `name`, `rect` - floor the planner must not use.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from types import MappingProxyType
from typing import Any

from btcbr.core.errors import WorldError
from btcbr.core.names import did_you_mean
from btcbr.core.tomlfile import read_toml

WORLDS_DIR = Path(__file__).parent / "worlds"
DEFAULT_WORLD = WORLDS_DIR / "home.toml"

_NAME = re.compile(r"^[a-z][a-z0-9_]*$")
SHAPES = ("cylinder", "box", "sphere")
SOUNDS = ("doorbell", "knock", "call")

Rect = tuple[float, float, float, float]

# Every number in a house file is metres, degrees, seconds or a fraction: beyond this it is a
# typo (wall_height = 1e308), and it would overflow the grid or the physics.
MAX_MAGNITUDE = 1e7


ON_TOP = 0.03  # m: an object over a furniture's top, its centre no higher above it than half
#   its longest side and this, rests on it

@dataclass(frozen=True)
class Room:
    name: str
    rect: Rect

    def contains(self, x: float, y: float) -> bool:
        x0, y0, x1, y1 = self.rect
        return x0 <= x <= x1 and y0 <= y <= y1

    @property
    def center(self) -> tuple[float, float]:
        x0, y0, x1, y1 = self.rect
        return ((x0 + x1) / 2, (y0 + y1) / 2)


@dataclass(frozen=True)
class Door:
    """A door in a wall. `axis` is the wall's direction: "x" (wall along x) or "y"."""

    name: str
    at: tuple[float, float]
    width: float
    open: bool
    axis: str
    swing_sign: int  # +1: the panel swings to the +normal side when open, -1: the other side
    rooms: tuple[str, ...]


@dataclass(frozen=True)
class Opening:
    at: tuple[float, float]
    width: float
    axis: str


@dataclass(frozen=True)
class Wall:
    """A wall segment as an axis-aligned box footprint."""

    rect: Rect


@dataclass(frozen=True)
class Furniture:
    name: str
    kind: str
    center: tuple[float, float]
    size: tuple[float, float, float]
    room: str
    open_top: bool = False
    floor: bool = False
    color: tuple[float, float, float] = (0.6, 0.5, 0.4)

    @property
    def rect(self) -> Rect:
        (x, y), (sx, sy, _) = self.center, self.size
        return (x - sx / 2, y - sy / 2, x + sx / 2, y + sy / 2)

    @property
    def top(self) -> float:
        return self.size[2]


@dataclass(frozen=True)
class Obj:
    name: str
    type: str
    container: str
    state: str
    shape: str
    size: tuple[float, float, float]
    on: str
    at: tuple[float, float]
    z: float  # centre height at the start
    room: str
    mass: float
    fill: float
    trash: bool
    pushable: bool
    color: tuple[float, float, float]


@dataclass(frozen=True)
class Person:
    name: str
    at: tuple[float, float]
    height: float
    radius: float
    room: str
    present: bool
    color: tuple[float, float, float]


@dataclass(frozen=True)
class Sound:
    kind: str
    time: float
    every: float
    source: tuple[float, float]
    source_name: str


@dataclass(frozen=True)
class Forbidden:
    name: str
    rect: Rect


@dataclass(frozen=True)
class World:
    """A loaded, checked house."""

    name: str
    description: str
    path: str
    wall_height: float
    wall_thickness: float
    start: tuple[float, float, float]  # x, y, yaw (radians)
    battery: float
    rooms: tuple[Room, ...]
    doors: tuple[Door, ...]
    openings: tuple[Opening, ...]
    walls: tuple[Wall, ...]
    furniture: tuple[Furniture, ...]
    objects: tuple[Obj, ...]
    people: tuple[Person, ...]
    sounds: tuple[Sound, ...]
    forbidden: tuple[Forbidden, ...]

    @property
    def bounds(self) -> Rect:
        xs = [r.rect[0] for r in self.rooms] + [r.rect[2] for r in self.rooms]
        ys = [r.rect[1] for r in self.rooms] + [r.rect[3] for r in self.rooms]
        return (min(xs), min(ys), max(xs), max(ys))

    def support(self, o: Obj, at: tuple[float, float, float]) -> tuple[str, str]:
        """What the thing `o` with its centre at `at` rests on: ("on", furniture) on its top,
        ("inside", container) in an open-top one, ("", "") on the floor."""
        x, y, z = at
        for f in self.furniture:
            x0, y0, x1, y1 = f.rect
            if not (x0 < x < x1 and y0 < y < y1):
                continue
            if f.open_top and z < f.top:
                return "inside", f.name
            if not f.open_top and f.top < z < f.top + max(o.size) / 2 + ON_TOP:
                return "on", f.name  # (standing, or tipped over: centre above the top)
        return "", ""

    def room_at(self, x: float, y: float) -> str:
        """The room containing (x, y) (`Room.contains`); the smallest one if on a shared edge;
        "" if outside."""
        inside = [(area, name) for x0, y0, x1, y1, area, name in self._room_areas
                  if x0 <= x <= x1 and y0 <= y <= y1]
        if not inside:
            return ""
        return inside[0][1] if len(inside) == 1 else min(inside, key=_first)[1]

    @cached_property
    def _room_areas(self) -> tuple[tuple[float, float, float, float, float, str], ...]:
        """Each room's rect, area and name, in room order (made once per world: a look asks
        where it is)."""
        return tuple((*r.rect, (r.rect[2] - r.rect[0]) * (r.rect[3] - r.rect[1]), r.name)
                     for r in self.rooms)

    def knowledge(self) -> Mapping[str, Mapping[str, Any]]:
        """The house as a robot's knowledge base (`Robot.knowledge()`): name -> kind, type, room
        and what the cognitive models and the goal checks read. One definition, so every robot
        built from a world file knows the same house. The table built once per world (a World
        never changes), read-only: leaves ask for it on every start, so it is not copied (a
        caller that changes it copies it: `{name: dict(info) for name, info in kb.items()}`)."""
        return self._knowledge

    @cached_property
    def _knowledge(self) -> Mapping[str, Mapping[str, Any]]:
        kb: dict[str, dict[str, Any]] = {}
        for r in self.rooms:
            kb[r.name] = {"kind": "room", "type": "room", "room": r.name, "rect": r.rect}
        for d in self.doors:
            kb[d.name] = {"kind": "door", "type": "door", "rooms": d.rooms, "room": d.rooms[0]}
        for f in self.furniture:
            kb[f.name] = {"kind": "furniture", "type": f.kind, "room": f.room,
                          "size": f.size, "container": "bin" if f.open_top else ""}
        for o in self.objects:
            kb[o.name] = {"kind": "object", "type": o.type, "room": o.room, "shape": o.shape,
                          "state": o.state, "container": o.container, "on": o.on,
                          "home": o.on, "size": o.size, "trash": o.trash,
                          "pushable": o.pushable, "mass": o.mass}  # (home: where it is kept)
        for pe in self.people:
            kb[pe.name] = {"kind": "person", "type": "person", "room": pe.room,
                           "present": pe.present}
        return MappingProxyType({name: MappingProxyType(info) for name, info in kb.items()})

    def names(self) -> Mapping[str, str]:
        """Every world name -> its kind (room, door, furniture, object, person): the table
        built once per world (read-only; skills ask for it on every start)."""
        return self._names

    @cached_property
    def _names(self) -> Mapping[str, str]:
        out: dict[str, str] = {}
        for kind, items in (("room", self.rooms), ("door", self.doors),
                            ("furniture", self.furniture), ("object", self.objects),
                            ("person", self.people)):
            for item in items:
                out[item.name] = kind
        return MappingProxyType(out)


# -- loading ------------------------------------------------------------------------------------

KEYS: dict[str, tuple[str, ...]] = {  # the keys each table may hold (a typo is an error)
    "": ("name", "description", "wall_height", "wall_thickness", "robot", "room", "door",
         "opening", "furniture", "object", "person", "sound", "forbidden"),
    "robot": ("start", "yaw", "battery"),
    "room": ("name", "rect"),
    "door": ("name", "at", "width", "open", "swing_into"),
    "opening": ("at", "width"),
    "furniture": ("name", "kind", "center", "size", "open_top", "floor", "color"),
    "object": ("name", "type", "container", "state", "shape", "size", "on", "at", "mass", "fill",
               "trash", "pushable", "color"),
    "person": ("name", "at", "height", "radius", "present", "color"),
    "sound": ("kind", "time", "every", "source"),
    "forbidden": ("name", "rect"),
}
MAX_EXTENT = 200.0  # metres: a house larger than this is a typo (and a huge planning grid)

_HEADER = re.compile(r"^\s*(\[\[?)\s*([A-Za-z0-9_-]+)\s*\]\]?")
_KEY = re.compile(r"^\s*([A-Za-z0-9_-]+)\s*=")


class _Lines:
    """Where tables and keys are in the file text (tomllib gives no line numbers)."""

    def __init__(self, text: str) -> None:
        self.tables: dict[tuple[str, int], int] = {}  # (section, index) -> header line
        self.keys: dict[tuple[str, int, str], int] = {}  # (section, index, key) -> line
        counts: dict[str, int] = {}
        section, index = "", 0
        for number, line in enumerate(text.splitlines(), 1):
            if m := _HEADER.match(line):
                section = m.group(2)
                index = counts.get(section, 0) if m.group(1) == "[[" else 0
                counts[section] = index + 1
                self.tables.setdefault((section, index), number)
            elif m := _KEY.match(line):
                self.keys.setdefault((section, index, m.group(1)), number)


class _Ctx:
    def __init__(self, path: str, text: str = "") -> None:
        self.path = path
        self._lines = _Lines(text)
        self._tables: dict[int, tuple[str, int]] = {}  # id(table) -> (section, index)

    def line(self, table: dict[str, Any] | None = None, key: str | None = None) -> int | None:
        """The line of `key` in `table` (else the table's header), when the text shows it."""
        if table is None or id(table) not in self._tables:
            return None
        section, index = self._tables[id(table)]
        if key is not None and (section, index, key) in self._lines.keys:
            return self._lines.keys[(section, index, key)]
        if key is not None and not section and (key, 0) in self._lines.tables:
            return self._lines.tables[(key, 0)]  # a top-level [[key]] or [key] section
        return self._lines.tables.get((section, index))

    def fail(self, what: str, todo: str, table: dict[str, Any] | None = None,
             key: str | None = None) -> WorldError:
        return WorldError(what, todo, path=self.path, line=self.line(table, key))

    def table(self, table: dict[str, Any], section: str, index: int = 0,
              where: str = "") -> dict[str, Any]:
        """Remember where `table` is, and refuse keys its section does not know."""
        self._tables[id(table)] = (section, index)
        allowed = KEYS[section]
        for key in table:
            if key not in allowed:
                hint = did_you_mean(key, allowed)
                label = where or (f"[{section}]" if section else "the world file")
                raise self.fail(f"{label}: unknown key '{key}'",
                                hint or f"use one of {', '.join(allowed)}", table, key)
        return table

    def num(self, table: dict[str, Any], key: str, where: str, default: float | None = None,
            lo: float | None = None, hi: float | None = None) -> float:
        value = table.get(key, default)
        if value is None:
            raise self.fail(f"{where}: missing '{key}'", f"add {key} = <number>", table)
        if (isinstance(value, bool) or not isinstance(value, int | float)
                or not math.isfinite(value)):
            raise self.fail(f"{where}: '{key}' is {value!r}, not a number", f"write {key} = 1.0",
                            table, key)
        if abs(value) > MAX_MAGNITUDE:
            raise self.fail(f"{where}: '{key}' = {value} is out of range",
                            f"use a value within ±{MAX_MAGNITUDE:g}", table, key)
        if lo is not None and value < lo:
            raise self.fail(f"{where}: '{key}' = {value} is below {lo}", f"use {key} >= {lo}",
                            table, key)
        if hi is not None and value > hi:
            raise self.fail(f"{where}: '{key}' = {value} is above {hi}", f"use {key} <= {hi}",
                            table, key)
        return float(value)

    def vec(self, table: dict[str, Any], key: str, where: str, n: int,
            default: Any = None) -> tuple[float, ...]:
        value = table.get(key, default)
        if value is None:
            raise self.fail(f"{where}: missing '{key}'", f"add {key} = [{', '.join(['0.0'] * n)}]",
                            table)
        if (not isinstance(value, list) or len(value) != n
                or not all(isinstance(v, int | float) and not isinstance(v, bool)
                           and math.isfinite(v) for v in value)):
            raise self.fail(f"{where}: '{key}' is {value!r}, not {n} numbers",
                            f"write {key} = [{', '.join(['0.0'] * n)}]", table, key)
        if any(abs(v) > MAX_MAGNITUDE for v in value):
            raise self.fail(f"{where}: '{key}' = {value} is out of range",
                            f"use values within ±{MAX_MAGNITUDE:g}", table, key)
        return tuple(float(v) for v in value)

    def text(self, table: dict[str, Any], key: str, where: str, default: str | None = None) -> str:
        value = table.get(key, default)
        if value is None:
            raise self.fail(f"{where}: missing '{key}'", f'add {key} = "..."', table)
        if not isinstance(value, str):
            raise self.fail(f"{where}: '{key}' is {value!r}, not text", f'write {key} = "..."',
                            table, key)
        return value

    def name(self, table: dict[str, Any], where: str, seen: set[str]) -> str:
        value = self.text(table, "name", where)
        if not _NAME.match(value):
            raise self.fail(f"{where}: name '{value}' is not lower_snake_case",
                            "use lower-case letters, digits and '_' (e.g. kitchen_table)",
                            table, "name")
        if value in seen:
            raise self.fail(f"{where}: the name '{value}' is used twice", "give each thing its "
                            "own name", table, "name")
        seen.add(value)
        return value

    def flag(self, table: dict[str, Any], key: str, where: str, default: bool) -> bool:
        value = table.get(key, default)
        if not isinstance(value, bool):
            raise self.fail(f"{where}: '{key}' is {value!r}, not true/false",
                            f"write {key} = true", table, key)
        return value

    def items(self, data: dict[str, Any], key: str) -> list[dict[str, Any]]:
        value = data.get(key, [])
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            raise self.fail(f"'{key}' must be an array of tables", f"write [[{key}]] sections",
                            data, key)
        for i, t in enumerate(value):
            self.table(t, key, i, f"{key} #{i + 1}")
        return value


def _first(item: tuple[float, str]) -> float:
    return item[0]


def _wall_axis(rooms: tuple[Room, ...], at: tuple[float, ...], width: float, ctx: _Ctx,
               where: str, table: dict[str, Any]) -> tuple[str, tuple[str, ...]]:
    """Which wall a door/opening sits in: its direction and the two rooms it joins. It must be
    on an edge two rooms share, and fit in the part of the edge they share."""
    x, y = at
    eps = 1e-6
    for axis in ("x", "y"):
        touching: list[Room] = []
        for r in rooms:
            x0, y0, x1, y1 = r.rect
            if axis == "x" and (abs(y - y0) < eps or abs(y - y1) < eps) and x0 < x < x1:
                touching.append(r)
            if axis == "y" and (abs(x - x0) < eps or abs(x - x1) < eps) and y0 < y < y1:
                touching.append(r)
        if not touching:
            continue
        names = tuple(r.name for r in touching)
        if len(touching) < 2:
            raise ctx.fail(f"{where}: at = [{x}, {y}] is on an outer wall of '{names[0]}', so "
                           "it joins no other room", "put it on a wall line shared by two rooms",
                           table, "at")
        lo = max(r.rect[0] if axis == "x" else r.rect[1] for r in touching)
        hi = min(r.rect[2] if axis == "x" else r.rect[3] for r in touching)
        middle = x if axis == "x" else y
        if middle - width / 2 < lo - eps or middle + width / 2 > hi + eps:
            raise ctx.fail(f"{where}: width {width:g} does not fit in the wall "
                           f"'{names[0]}' and '{names[1]}' share ({lo:g}..{hi:g})",
                           "make it narrower or move it along the wall", table, "width")
        return axis, names
    raise ctx.fail(f"{where}: at = [{x}, {y}] is not on any room's edge",
                   "put it exactly on a wall line shared by two rooms", table, "at")


def _walls(rooms: tuple[Room, ...], gaps: list[tuple[str, float, float, float]],
           thickness: float) -> tuple[Wall, ...]:
    """Union the rooms' edges per line, subtract door gaps, and thicken into boxes."""
    lines: dict[tuple[str, float], list[tuple[float, float]]] = {}
    for r in rooms:
        x0, y0, x1, y1 = r.rect
        for key, span in ((("x", y0), (x0, x1)), (("x", y1), (x0, x1)),
                          (("y", x0), (y0, y1)), (("y", x1), (y0, y1))):
            lines.setdefault((key[0], round(key[1], 6)), []).append(span)
    walls: list[Wall] = []
    h = thickness / 2
    for (axis, c), spans in sorted(lines.items()):
        spans.sort()
        merged: list[list[float]] = []
        for a, b in spans:
            if merged and a <= merged[-1][1] + 1e-9:
                merged[-1][1] = max(merged[-1][1], b)
            else:
                merged.append([a, b])
        cuts = sorted((m - w / 2, m + w / 2) for ax, line, m, w in gaps
                      if ax == axis and abs(line - c) < 1e-6)
        for a, b in merged:
            pieces = [(a - h, b + h)]
            for ca, cb in cuts:
                nxt = []
                for pa, pb in pieces:
                    if cb <= pa or ca >= pb:
                        nxt.append((pa, pb))
                        continue
                    if ca > pa:
                        nxt.append((pa, ca))
                    if cb < pb:
                        nxt.append((cb, pb))
                pieces = nxt
            for pa, pb in pieces:
                if pb - pa < 1e-3:
                    continue
                if axis == "x":
                    walls.append(Wall((pa, c - h, pb, c + h)))
                else:
                    walls.append(Wall((c - h, pa, c + h, pb)))
    return tuple(walls)


def _depth(room: Room, axis: str) -> float:
    """How far `room` reaches away from a wall along `axis` (a door's panel, open, stands
    across that far: the deeper room takes it, not the corridor beside it; +x/+y on a tie)."""
    x0, y0, x1, y1 = room.rect
    return (y1 - y0 if axis == "x" else x1 - x0) + 1e-6 * (y0 + x0)


def load_world(path: str | Path | None = None) -> World:
    """Read and check a world file (None: the default house). Raises WorldError with what to fix."""
    p = Path(path) if path is not None else DEFAULT_WORLD
    data, text = read_toml(p, WorldError, "world file", "give the path of a .toml house file")
    ctx = _Ctx(str(p), text)
    ctx.table(data, "")
    seen: set[str] = set()

    rooms = tuple(_room(t, i, ctx, seen) for i, t in enumerate(ctx.items(data, "room")))
    if not rooms:
        raise ctx.fail("the world has no rooms", "add at least one [[room]] with name and rect")
    _check_rooms(rooms, ctx, data["room"])
    wall_height = ctx.num(data, "wall_height", "world", 2.0, lo=0.3)
    thickness = ctx.num(data, "wall_thickness", "world", 0.1, lo=0.01)

    doors = []
    gaps: list[tuple[str, float, float, float]] = []
    for i, t in enumerate(ctx.items(data, "door")):
        where = f"door #{i + 1}"
        name = ctx.name(t, where, seen)
        where = f"door '{name}'"
        at = ctx.vec(t, "at", where, 2)
        width = ctx.num(t, "width", where, 0.9, lo=0.3)
        axis, touching = _wall_axis(rooms, at, width, ctx, where, t)
        swing = ctx.text(t, "swing_into", where, "")
        if swing and swing not in touching:
            raise ctx.fail(f"{where}: swing_into '{swing}' is not a room beside the door",
                           f"use one of {', '.join(touching)}", t, "swing_into")
        beside = [r for r in rooms if r.name in touching]
        room = (next(r for r in beside if r.name == swing) if swing
                else max(beside, key=lambda r: _depth(r, axis)))  # not into a corridor
        cx, cy = room.center
        sign = 1 if ((cy > at[1]) if axis == "x" else (cx > at[0])) else -1
        doors.append(Door(name, (at[0], at[1]), width, ctx.flag(t, "open", where, True), axis,
                          sign, touching))
        gaps.append((axis, at[1] if axis == "x" else at[0], at[0] if axis == "x" else at[1],
                     width))
    openings = []
    for i, t in enumerate(ctx.items(data, "opening")):
        where = f"opening #{i + 1}"
        at = ctx.vec(t, "at", where, 2)
        width = ctx.num(t, "width", where, 1.0, lo=0.3)
        axis, _ = _wall_axis(rooms, at, width, ctx, where, t)
        openings.append(Opening((at[0], at[1]), width, axis))
        gaps.append((axis, at[1] if axis == "x" else at[0], at[0] if axis == "x" else at[1],
                     width))
    walls = _walls(rooms, gaps, thickness)

    def room_of(x: float, y: float, where: str, table: dict[str, Any] | None = None,
                key: str | None = None) -> str:
        inside = [r for r in rooms if r.contains(x, y)]
        if not inside:
            raise ctx.fail(f"{where}: [{x}, {y}] is outside every room",
                           "move it inside a room's rect", table, key)
        return min(inside, key=lambda r: (r.rect[2] - r.rect[0]) * (r.rect[3] - r.rect[1])).name

    furniture = []
    for i, t in enumerate(ctx.items(data, "furniture")):
        name = ctx.name(t, f"furniture #{i + 1}", seen)
        where = f"furniture '{name}'"
        c = ctx.vec(t, "center", where, 2)
        size = ctx.vec(t, "size", where, 3)
        if min(size) <= 0:
            raise ctx.fail(f"{where}: size {list(size)} has a non-positive side",
                           "give positive sizes", t, "size")
        furniture.append(Furniture(
            name, ctx.text(t, "kind", where, "furniture"), (c[0], c[1]), (size[0], size[1],
                                                                            size[2]),
            room_of(c[0], c[1], where, t, "center"), ctx.flag(t, "open_top", where, False),
            ctx.flag(t, "floor", where, False),
            tuple(ctx.vec(t, "color", where, 3, [0.6, 0.5, 0.4]))))  # type: ignore[arg-type]
    by_furniture = {f.name: f for f in furniture}

    objects = []
    for i, t in enumerate(ctx.items(data, "object")):
        name = ctx.name(t, f"object #{i + 1}", seen)
        where = f"object '{name}'"
        shape = ctx.text(t, "shape", where, "box")
        if shape not in SHAPES:
            raise ctx.fail(f"{where}: shape '{shape}' is unknown",
                           f"use one of {', '.join(SHAPES)}", t, "shape")
        size = ctx.vec(t, "size", where, 3)
        if min(size) <= 0:
            raise ctx.fail(f"{where}: size {list(size)} has a non-positive side",
                           "give positive sizes", t, "size")
        at = ctx.vec(t, "at", where, 2)
        on = ctx.text(t, "on", where, "")
        base = 0.0
        if on:
            if on not in by_furniture:
                hint = did_you_mean(on, by_furniture)
                raise ctx.fail(f"{where}: on = '{on}' is not a piece of furniture",
                               hint or (f"use one of {', '.join(sorted(by_furniture))}"
                                        if by_furniture else "add that [[furniture]] or drop "
                                        "'on' (the floor)"), t, "on")
            f = by_furniture[on]
            x0, y0, x1, y1 = f.rect
            if not (x0 <= at[0] <= x1 and y0 <= at[1] <= y1):
                raise ctx.fail(f"{where}: at = {list(at)} is not over '{on}' "
                               f"[{', '.join(f'{v:g}' for v in f.rect)}]",
                               "put the object inside the furniture's footprint", t, "at")
            base = 0.03 if f.open_top else f.top
        fill = ctx.num(t, "fill", where, 0.0, lo=0.0, hi=1.0)
        objects.append(Obj(
            name, ctx.text(t, "type", where, name), ctx.text(t, "container", where, ""),
            ctx.text(t, "state", where, ""), shape, (size[0], size[1], size[2]), on,
            (at[0], at[1]), base + size[2] / 2, room_of(at[0], at[1], where, t, "at"),
            ctx.num(t, "mass", where, 0.3, lo=0.001), fill, ctx.flag(t, "trash", where, False),
            ctx.flag(t, "pushable", where, False),
            tuple(ctx.vec(t, "color", where, 3, [0.7, 0.7, 0.7]))))  # type: ignore[arg-type]

    people = []
    for i, t in enumerate(ctx.items(data, "person")):
        name = ctx.name(t, f"person #{i + 1}", seen)
        where = f"person '{name}'"
        at = ctx.vec(t, "at", where, 2)
        people.append(Person(
            name, (at[0], at[1]), ctx.num(t, "height", where, 1.7, lo=0.5),
            ctx.num(t, "radius", where, 0.2, lo=0.05), room_of(at[0], at[1], where, t, "at"),
            ctx.flag(t, "present", where, True),
            tuple(ctx.vec(t, "color", where, 3, [0.9, 0.7, 0.5]))))  # type: ignore[arg-type]

    places: dict[str, tuple[float, float]] = {r.name: r.center for r in rooms}
    places.update({d.name: d.at for d in doors})
    places.update({f.name: f.center for f in furniture})
    places.update({o.name: o.at for o in objects})
    places.update({p_.name: p_.at for p_ in people})

    def place(table: dict[str, Any], key: str, where: str,
              default: Any = None) -> tuple[tuple[float, float], str]:
        value = table.get(key, default)
        if isinstance(value, str):
            if value not in places:
                raise ctx.fail(f"{where}: {key} = '{value}' is not a name in this world",
                               did_you_mean(value, places) or "use a room, door, furniture, "
                               "object or person name, or [x, y]", table, key)
            return places[value], value
        xy = ctx.vec(table, key, where, 2, default)
        return (xy[0], xy[1]), ""

    sounds = []
    for i, t in enumerate(ctx.items(data, "sound")):
        where = f"sound #{i + 1}"
        kind = ctx.text(t, "kind", where)
        if kind not in SOUNDS:
            raise ctx.fail(f"{where}: kind '{kind}' is unknown", f"use one of {', '.join(SOUNDS)}",
                           t, "kind")
        src, src_name = place(t, "source", where, [0.0, 0.0])
        sounds.append(Sound(kind, ctx.num(t, "time", where, lo=0.0),
                            ctx.num(t, "every", where, 0.0, lo=0.0), src, src_name))

    forbidden = []
    for i, t in enumerate(ctx.items(data, "forbidden")):
        name = ctx.name(t, f"forbidden #{i + 1}", seen)
        r = ctx.vec(t, "rect", f"forbidden '{name}'", 4)
        if r[2] <= r[0] or r[3] <= r[1]:
            raise ctx.fail(f"forbidden '{name}': rect {list(r)} is empty",
                           "write rect = [x0, y0, x1, y1] with x1 > x0 and y1 > y0", t, "rect")
        forbidden.append(Forbidden(name, (r[0], r[1], r[2], r[3])))

    robot = data.get("robot", {})
    if not isinstance(robot, dict):
        raise ctx.fail("'robot' must be a table", "write a [robot] section", data, "robot")
    ctx.table(robot, "robot")
    start_value = robot.get("start")
    if start_value is None:
        raise ctx.fail("[robot] has no 'start'", 'add start = "dock" or start = [x, y, yaw]',
                       robot)
    if isinstance(start_value, str):
        xy, _ = place(robot, "start", "[robot]")
        start = (xy[0], xy[1], math.radians(ctx.num(robot, "yaw", "[robot]", 0.0)))
    else:
        v = ctx.vec(robot, "start", "[robot]", 3)
        start = (v[0], v[1], math.radians(v[2]))
    room_of(start[0], start[1], "[robot] start", robot, "start")
    for f in furniture:
        x0, y0, x1, y1 = f.rect
        if not f.floor and x0 < start[0] < x1 and y0 < start[1] < y1:
            raise ctx.fail(f"[robot] start: [{start[0]:g}, {start[1]:g}] is inside '{f.name}'",
                           "start the robot on free floor (or on a floor = true dock)", robot,
                           "start")
    for w in walls:  # (on a room's edge, but for a doorway)
        x0, y0, x1, y1 = w.rect
        if x0 < start[0] < x1 and y0 < start[1] < y1:
            raise ctx.fail(f"[robot] start: [{start[0]:g}, {start[1]:g}] is inside a wall",
                           "start the robot on free floor inside a room", robot, "start")
    battery = ctx.num(robot, "battery", "[robot]", 1.0, lo=0.0, hi=1.0)

    return World(
        name=ctx.text(data, "name", "world", p.stem), description=ctx.text(
            data, "description", "world", ""), path=str(p), wall_height=wall_height,
        wall_thickness=thickness, start=start, battery=battery, rooms=rooms,
        doors=tuple(doors), openings=tuple(openings), walls=walls, furniture=tuple(furniture),
        objects=tuple(objects), people=tuple(people), sounds=tuple(sounds),
        forbidden=tuple(forbidden))


def _room(t: dict[str, Any], i: int, ctx: _Ctx, seen: set[str]) -> Room:
    name = ctx.name(t, f"room #{i + 1}", seen)
    r = ctx.vec(t, "rect", f"room '{name}'", 4)
    if r[2] <= r[0] or r[3] <= r[1]:
        raise ctx.fail(f"room '{name}': rect {list(r)} is empty",
                       "write rect = [x0, y0, x1, y1] with x1 > x0 and y1 > y0", t, "rect")
    return Room(name, (r[0], r[1], r[2], r[3]))


def _check_rooms(rooms: tuple[Room, ...], ctx: _Ctx, tables: list[dict[str, Any]]) -> None:
    """Rooms may share edges but not floor, and the house must be of a house's size."""
    eps = 1e-6
    for j, b in enumerate(rooms):
        for a in rooms[:j]:
            w = min(a.rect[2], b.rect[2]) - max(a.rect[0], b.rect[0])
            h = min(a.rect[3], b.rect[3]) - max(a.rect[1], b.rect[1])
            if w > eps and h > eps:
                raise ctx.fail(f"room '{b.name}' overlaps room '{a.name}' ({w:g} x {h:g} m)",
                               "rooms may share an edge, not floor: fix one rect", tables[j],
                               "rect")
    xs = [v for r in rooms for v in (r.rect[0], r.rect[2])]
    ys = [v for r in rooms for v in (r.rect[1], r.rect[3])]
    if max(xs) - min(xs) > MAX_EXTENT or max(ys) - min(ys) > MAX_EXTENT:
        far = max(range(len(rooms)), key=lambda k: max(abs(v) for v in rooms[k].rect))
        raise ctx.fail(f"the house is {max(xs) - min(xs):g} x {max(ys) - min(ys):g} m, larger "
                       f"than {MAX_EXTENT:g} m", "rect values are metres: check for a typo",
                       tables[far], "rect")

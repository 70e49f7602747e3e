"""Occupancy grid and A*: where the base may stand, and the shortest way there.

The grid is rebuilt from footprints (axis-aligned rects from the scene's AABBs and the world
data) whenever a plan is asked for, so an opened door or a pushed box changes the next plan. Cells
are inflated by the robot's radius, so a free cell is a place the base centre may be.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

Rect = tuple[float, float, float, float]
SQRT2 = math.sqrt(2.0)
_BUILT: dict[tuple, Grid] = {}  # Grid.build's recent grids, by their footprints


@dataclass
class Grid:
    """`blocked[i, j]` is True where the base centre may not be; i = x index, j = y index."""

    origin: tuple[float, float]
    res: float
    blocked: np.ndarray
    _centres: tuple[np.ndarray, np.ndarray] | None = None

    @classmethod
    def build(cls, bounds: Rect, free_areas: Iterable[Rect], obstacles: Iterable[Rect],
              inflation: float, res: float = 0.05) -> Grid:
        """The grid of these footprints; the same footprints give the same (read-only) grid
        back without rebuilding it (a plan asks for it several times while nothing moves)."""
        key = (tuple(bounds), tuple(map(tuple, free_areas)), tuple(map(tuple, obstacles)),
               inflation, res)
        grid = _BUILT.get(key)
        if grid is None:
            grid = cls._build(*key)
            grid.blocked.flags.writeable = False
            if len(_BUILT) >= 32:  # a few states of doors and people at a time
                _BUILT.pop(next(iter(_BUILT)))
            _BUILT[key] = grid
        return grid

    @classmethod
    def _build(cls, bounds: tuple[float, ...], free_areas: Iterable[tuple[float, ...]],
               obstacles: Iterable[tuple[float, ...]], inflation: float, res: float) -> Grid:
        x0, y0, x1, y1 = bounds
        margin = 2 * res
        origin = (x0 - margin, y0 - margin)
        nx = int(math.ceil((x1 - x0 + 2 * margin) / res))
        ny = int(math.ceil((y1 - y0 + 2 * margin) / res))
        grid = cls(origin, res, np.ones((nx, ny), dtype=bool))
        for r in free_areas:
            grid._fill(r, False)
        for r in obstacles:
            ox0, oy0, ox1, oy1 = r
            grid._fill((ox0 - inflation, oy0 - inflation, ox1 + inflation, oy1 + inflation), True)
        return grid

    def _fill(self, r: tuple[float, ...], value: bool) -> None:
        (ox, oy), res = self.origin, self.res
        # a cell is covered when its centre lies inside the rect
        i0 = max(0, int(math.ceil((r[0] - ox) / res - 0.5)))
        j0 = max(0, int(math.ceil((r[1] - oy) / res - 0.5)))
        i1 = min(self.blocked.shape[0], int(math.floor((r[2] - ox) / res - 0.5)) + 1)
        j1 = min(self.blocked.shape[1], int(math.floor((r[3] - oy) / res - 0.5)) + 1)
        if i1 > i0 and j1 > j0:
            self.blocked[i0:i1, j0:j1] = value

    def cell(self, x: float, y: float) -> tuple[int, int]:
        return (int(math.floor((x - self.origin[0]) / self.res)),
                int(math.floor((y - self.origin[1]) / self.res)))

    def center(self, i: int, j: int) -> tuple[float, float]:
        return (self.origin[0] + (i + 0.5) * self.res, self.origin[1] + (j + 0.5) * self.res)

    def inside(self, i: int, j: int) -> bool:
        return 0 <= i < self.blocked.shape[0] and 0 <= j < self.blocked.shape[1]

    def free(self, x: float, y: float) -> bool:
        i, j = self.cell(x, y)
        return self.inside(i, j) and not self.blocked[i, j]

    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        """Every cell's centre (x and y arrays, read-only: computed once per grid)."""
        if self._centres is None:
            nx, ny = self.blocked.shape
            xs = self.origin[0] + (np.arange(nx) + 0.5) * self.res
            ys = self.origin[1] + (np.arange(ny) + 0.5) * self.res
            self._centres = np.meshgrid(xs, ys, indexing="ij")
            for a in self._centres:
                a.flags.writeable = False
        return self._centres

    def line_free(self, a: tuple[float, float], b: tuple[float, float]) -> bool:
        """Every point of the segment a-b (sampled at half a cell) is in a free cell."""
        return bool(self.lines_free(a, [b])[0])

    def lines_free(self, a: tuple[float, float], ends: list[tuple[float, float]]) -> np.ndarray:
        """`line_free(a, b)` for every b in `ends`, in one vectorised pass over their samples
        (the same points, cells and arithmetic as sampling one by one)."""
        counts = [max(1, int(math.dist(a, b) / (self.res * 0.5))) for b in ends]
        sizes = np.asarray(counts) + 1
        line = np.repeat(np.arange(len(ends)), sizes)
        k = np.arange(int(sizes.sum())) - np.repeat(np.cumsum(sizes) - sizes, sizes)
        t = k / np.asarray(counts, dtype=np.int64)[line]
        bx = np.asarray([b[0] for b in ends])[line]
        by = np.asarray([b[1] for b in ends])[line]
        i = np.floor((a[0] + (bx - a[0]) * t - self.origin[0]) / self.res).astype(np.int64)
        j = np.floor((a[1] + (by - a[1]) * t - self.origin[1]) / self.res).astype(np.int64)
        nx, ny = self.blocked.shape
        inside = (i >= 0) & (i < nx) & (j >= 0) & (j < ny)
        ok = inside.copy()
        ok[inside] = ~self.blocked[i[inside], j[inside]]
        return np.logical_and.reduceat(ok, np.cumsum(sizes) - sizes)

    def nearest_free(self, x: float, y: float, max_dist: float = 0.5) -> tuple[int, int] | None:
        i, j = self.cell(x, y)
        reach = int(max_dist / self.res)
        best: tuple[float, tuple[int, int]] | None = None
        for di in range(-reach, reach + 1):
            for dj in range(-reach, reach + 1):
                ci, cj = i + di, j + dj
                if self.inside(ci, cj) and not self.blocked[ci, cj]:
                    d = di * di + dj * dj
                    if best is None or d < best[0]:
                        best = (d, (ci, cj))
        return None if best is None else best[1]

    def astar(self, start: tuple[float, float], goals: np.ndarray,
              heuristic_to: tuple[float, float], heuristic_slack: float
              ) -> list[tuple[float, float]] | None:
        """Shortest 8-connected path from `start` to any cell where `goals` is True.

        The heuristic is max(0, distance to `heuristic_to` - `heuristic_slack`) - admissible for
        goal sets within `heuristic_slack` of that point. Returns cell centres, start first, with
        the exact start point in front; None if no goal can be reached.
        """
        si, sj = self.cell(*start)
        if not self.inside(si, sj) or self.blocked[si, sj]:
            near = self.nearest_free(*start)
            if near is None:
                return None
            si, sj = near
        nx, ny = self.blocked.shape
        width = ny + 2  # cells are numbered in a grid padded by one blocked cell each side:
        pad = np.ones((nx + 2, width), dtype=bool)  # no bounds checks, the same order of ids
        pad[1:-1, 1:-1] = self.blocked
        blocked = pad.tobytes()
        pad[1:-1, 1:-1] = goals
        pad[0], pad[-1], pad[:, 0], pad[:, -1] = False, False, False, False
        goal = pad.tobytes()
        res, (ox, oy) = self.res, self.origin
        hx, hy = heuristic_to
        h_of: dict[int, float] = {}

        def h(cid: int) -> float:
            i, j = divmod(cid, width)
            d = math.hypot(ox + (i - 0.5) * res - hx, oy + (j - 0.5) * res - hy) \
                - heuristic_slack
            value = h_of[cid] = d / res if d > 0 else 0.0
            return value

        # (id step, cost, the two cells a diagonal step must not cut: 0 = not diagonal)
        steps = [(width, 1.0, 0, 0), (-width, 1.0, 0, 0), (1, 1.0, 0, 0), (-1, 1.0, 0, 0)]
        steps += [(di * width + dj, SQRT2, dj, di * width)
                  for di, dj in ((1, 1), (1, -1), (-1, 1), (-1, -1))]
        start_id = (si + 1) * width + sj + 1
        inf = math.inf
        g = [inf] * len(blocked)
        g[start_id] = 0.0
        parent = {start_id: -1}
        heap = [(h(start_id), 0.0, start_id)]
        done = bytearray(blocked)  # blocked or closed: never entered again
        found = -1
        pop, push = heapq.heappop, heapq.heappush
        while heap:
            _, gc, cid = pop(heap)
            if done[cid]:
                continue
            done[cid] = 1
            if goal[cid]:
                found = cid
                break
            for step, cost, side, other in steps:
                nid = cid + step
                if done[nid]:
                    continue
                if side and (blocked[cid + side] or blocked[cid + other]):
                    continue  # no corner cutting
                ng = gc + cost
                if ng < g[nid]:
                    g[nid] = ng
                    parent[nid] = cid
                    push(heap, (ng + (h_of[nid] if nid in h_of else h(nid)), ng, nid))
        if found < 0:
            return None
        cells = []
        cid = found
        while cid >= 0:
            i, j = divmod(cid, width)
            cells.append(self.center(i - 1, j - 1))
            cid = parent[cid]
        cells.reverse()
        return [start, *cells[1:]] if len(cells) > 1 else [start, cells[0]]

    def smooth(self, path: list[tuple[float, float]]) -> list[tuple[float, float]]:
        """Line-of-sight shortcutting: keep a waypoint only where the straight line is blocked."""
        if len(path) <= 2:
            return list(path)
        out = [path[0]]
        k = 0
        while k < len(path) - 1:  # the farthest waypoint in sight of this one
            free = np.flatnonzero(self.lines_free(path[k], path[k + 1:]))
            nxt = k + 1 + int(free[-1]) if free.size else k + 1
            out.append(path[nxt])
            k = nxt
        return out


def path_length(path: list[tuple[float, float]]) -> float:
    return sum(math.dist(a, b) for a, b in zip(path, path[1:], strict=False))


def rect_distance(x: np.ndarray | float, y: np.ndarray | float, r: Rect) -> np.ndarray | float:
    """Euclidean distance from points to an axis-aligned rect (0 inside)."""
    dx = np.maximum(np.maximum(r[0] - x, 0.0), x - r[2])
    dy = np.maximum(np.maximum(r[1] - y, 0.0), y - r[3])
    return np.hypot(dx, dy)

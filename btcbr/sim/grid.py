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


@dataclass
class Grid:
    """`blocked[i, j]` is True where the base centre may not be; i = x index, j = y index."""

    origin: tuple[float, float]
    res: float
    blocked: np.ndarray

    @classmethod
    def build(cls, bounds: Rect, free_areas: Iterable[Rect], obstacles: Iterable[Rect],
              inflation: float, res: float = 0.05) -> Grid:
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

    def _fill(self, r: Rect, value: bool) -> None:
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
        nx, ny = self.blocked.shape
        xs = self.origin[0] + (np.arange(nx) + 0.5) * self.res
        ys = self.origin[1] + (np.arange(ny) + 0.5) * self.res
        return np.meshgrid(xs, ys, indexing="ij")

    def line_free(self, a: tuple[float, float], b: tuple[float, float]) -> bool:
        """Every point of the segment a-b (sampled at half a cell) is in a free cell."""
        dist = math.dist(a, b)
        n = max(1, int(dist / (self.res * 0.5)))
        for k in range(n + 1):
            t = k / n
            if not self.free(a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t):
                return False
        return True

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
        blocked = self.blocked
        nx, ny = blocked.shape
        goal_flat = goals.ravel()
        blocked_flat = blocked.ravel()
        res, (ox, oy) = self.res, self.origin
        hx, hy = heuristic_to

        def h(i: int, j: int) -> float:
            d = math.hypot(ox + (i + 0.5) * res - hx, oy + (j + 0.5) * res - hy) - heuristic_slack
            return d / res if d > 0 else 0.0

        start_id = si * ny + sj
        g = {start_id: 0.0}
        parent = {start_id: -1}
        heap = [(h(si, sj), 0.0, start_id)]
        steps = ((1, 0, 1.0), (-1, 0, 1.0), (0, 1, 1.0), (0, -1, 1.0),
                 (1, 1, SQRT2), (1, -1, SQRT2), (-1, 1, SQRT2), (-1, -1, SQRT2))
        found = -1
        closed: set[int] = set()
        while heap:
            _, gc, cid = heapq.heappop(heap)
            if cid in closed:
                continue
            closed.add(cid)
            if goal_flat[cid]:
                found = cid
                break
            ci, cj = divmod(cid, ny)
            for di, dj, cost in steps:
                ni, nj = ci + di, cj + dj
                if ni < 0 or nj < 0 or ni >= nx or nj >= ny:
                    continue
                nid = ni * ny + nj
                if blocked_flat[nid] or nid in closed:
                    continue
                if di and dj and (blocked_flat[ci * ny + nj] or blocked_flat[ni * ny + cj]):
                    continue  # no corner cutting
                ng = gc + cost
                if ng < g.get(nid, math.inf):
                    g[nid] = ng
                    parent[nid] = cid
                    heapq.heappush(heap, (ng + h(ni, nj), ng, nid))
        if found < 0:
            return None
        cells = []
        cid = found
        while cid >= 0:
            cells.append(self.center(*divmod(cid, ny)))
            cid = parent[cid]
        cells.reverse()
        return [start, *cells[1:]] if len(cells) > 1 else [start, cells[0]]

    def smooth(self, path: list[tuple[float, float]]) -> list[tuple[float, float]]:
        """Line-of-sight shortcutting: keep a waypoint only where the straight line is blocked."""
        if len(path) <= 2:
            return list(path)
        out = [path[0]]
        k = 0
        while k < len(path) - 1:
            nxt = k + 1
            for m in range(len(path) - 1, k, -1):
                if self.line_free(path[k], path[m]):
                    nxt = m
                    break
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

"""Occupancy grid and A*: where the base may stand, and the shortest way there.

The grid is rebuilt from footprints (axis-aligned rects from the scene's AABBs and the world
data) whenever a plan is asked for, so an opened door or a pushed box changes the next plan. Cells
are inflated by the robot's radius, so a free cell is a place the base centre may be.

`Grid.route` is the planner's query: the shortest way from a point to a set of goal cells as a
few straight legs. It searches a `Roadmap`, the visibility graph of the grid's convex obstacle
corners (a few dozen cells in a house), built once per grid - i.e. once per layout of doors,
people and objects, the house as loaded being the first - and falls back to the cell-by-cell
A* (then smoothing) only when the roadmap misses a way the grid has.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

Rect = tuple[float, float, float, float]
SQRT2 = math.sqrt(2.0)
PROBES = 7  # samples of a segment looked at before all of them (see Grid.segments_free)
_BUILT: dict[tuple, Grid] = {}  # Grid.build's recent grids, by their footprints


def forget_grids() -> None:
    """Drop the kept grids (and their roadmaps): the next plan builds its own anew."""
    _BUILT.clear()


@dataclass
class Grid:
    """`blocked[i, j]` is True where the base centre may not be; i = x index, j = y index."""

    origin: tuple[float, float]
    res: float
    blocked: np.ndarray
    _centres: tuple[np.ndarray, np.ndarray] | None = None
    _roadmap: Roadmap | None = None
    _areas: np.ndarray | None = None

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

    def window(self, r: Rect) -> tuple[tuple[slice, slice], np.ndarray, np.ndarray]:
        """The cells whose centres may lie in rect `r`: their index window (into `blocked`) and
        their centres (x, y arrays of the window's shape) - so a goal region near a target is
        computed over a few cells, not the whole house."""
        (ox, oy), res = self.origin, self.res
        nx, ny = self.blocked.shape
        i0 = min(nx, max(0, int(math.floor((r[0] - ox) / res))))
        j0 = min(ny, max(0, int(math.floor((r[1] - oy) / res))))
        i1 = max(i0, min(nx, int(math.ceil((r[2] - ox) / res)) + 1))
        j1 = max(j0, min(ny, int(math.ceil((r[3] - oy) / res)) + 1))
        xs, ys = self.centres()
        win = (slice(i0, i1), slice(j0, j1))
        return win, xs[win], ys[win]

    def line_free(self, a: tuple[float, float], b: tuple[float, float]) -> bool:
        """Every point of the segment a-b (sampled at half a cell) is in a free cell."""
        return bool(self.lines_free(a, [b])[0])

    def lines_free(self, a: tuple[float, float], ends: list[tuple[float, float]]) -> np.ndarray:
        """`line_free(a, b)` for every b in `ends`, in one vectorised pass over their samples
        (the same points, cells and arithmetic as sampling one by one)."""
        counts = np.asarray([max(1, int(math.dist(a, b) / (self.res * 0.5))) for b in ends])
        ends_xy = np.asarray(ends, dtype=float).reshape(-1, 2)
        return self._samples_free(np.broadcast_to(np.asarray(a, dtype=float), ends_xy.shape),
                                  ends_xy, counts)

    def segments_free(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """For every row k, whether the segment a[k]-b[k] is `line_free` (same sampling)."""
        counts = np.maximum(1, (np.hypot(b[:, 0] - a[:, 0], b[:, 1] - a[:, 1])
                                / (self.res * 0.5)).astype(np.int64))
        # a few of each segment's samples first: most blocked segments fail there, cheaply
        t = (counts[:, None] * np.arange(1, PROBES + 1) // (PROBES + 1)) / counts[:, None]
        x = a[:, 0, None] + (b[:, 0, None] - a[:, 0, None]) * t
        y = a[:, 1, None] + (b[:, 1, None] - a[:, 1, None]) * t
        ok = np.asarray(self._points_free(x, y).all(axis=1))
        if ok.any():
            ok[ok] = self._samples_free(a[ok], b[ok], counts[ok])
        return ok

    def _samples_free(self, a: np.ndarray, b: np.ndarray, counts: np.ndarray) -> np.ndarray:
        if len(counts) == 0:
            return np.zeros(0, dtype=bool)
        sizes = counts + 1
        line = np.repeat(np.arange(len(counts)), sizes)
        k = np.arange(int(sizes.sum())) - np.repeat(np.cumsum(sizes) - sizes, sizes)
        t = k / counts.astype(np.int64)[line]
        ax, ay = a[:, 0][line], a[:, 1][line]
        ok = self._points_free(ax + (b[:, 0][line] - ax) * t, ay + (b[:, 1][line] - ay) * t)
        return np.logical_and.reduceat(ok, np.cumsum(sizes) - sizes)

    def _points_free(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """`free(x, y)` of every point."""
        i = np.floor((x - self.origin[0]) / self.res).astype(np.int64)
        j = np.floor((y - self.origin[1]) / self.res).astype(np.int64)
        nx, ny = self.blocked.shape
        inside = (i >= 0) & (i < nx) & (j >= 0) & (j < ny)
        ok = inside.copy()
        ok[inside] = ~self.blocked[i[inside], j[inside]]
        return ok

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

    def areas(self) -> np.ndarray:
        """The connected free areas of this grid (`free_areas`), numbered on first use: the
        roadmap's "no way" and the vacuum's reachable floor read the same labels."""
        if self._areas is None:
            self._areas = free_areas(self.blocked)
        return self._areas

    def roadmap(self) -> Roadmap:
        """This grid's roadmap, built on first use (the grid is read-only, so it stays valid)."""
        if self._roadmap is None:
            self._roadmap = Roadmap.build(self)
        return self._roadmap

    def route(self, start: tuple[float, float], goals: np.ndarray,
              heuristic_to: tuple[float, float], heuristic_slack: float
              ) -> list[tuple[float, float]] | None:
        """The shortest way from `start` to any cell where `goals` is True, as straight legs
        between free cells (start first, a goal cell's centre last); None if none is reachable.

        The roadmap answers; where it has no way although the grid has one (or the start is
        not on a free cell) this is `smooth(astar(...))`, whose arguments the last two are."""
        si, sj = self.cell(*start)
        if self.inside(si, sj) and not self.blocked[si, sj]:
            if goals[si, sj]:
                return [start, self.center(si, sj)]
            roadmap, labels = self.roadmap(), self.areas()
            gi, gj = np.divmod(np.flatnonzero(goals), goals.shape[1])
            if not gi.size:
                return None
            edge = entry_cells(goals, gi, gj) & (labels[gi, gj] == labels[si, sj])
            if not edge.any():
                return None  # no goal cell in the start's free area
            path = roadmap.route(start, gi[edge], gj[edge])
            if path is not None:
                return path
        raw = self.astar(start, goals, heuristic_to, heuristic_slack)
        return None if raw is None else self.smooth(raw)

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


DIAGONALS = ((1, 1), (1, -1), (-1, 1), (-1, -1))


@dataclass(frozen=True)
class Roadmap:
    """The visibility graph of a grid: shortest ways bend only at convex obstacle corners.

    Its nodes are the free cells diagonal to a blocked cell at a convex corner (both cells
    beside that diagonal free); two nodes are joined where the straight line between their
    centres is `line_free`. `dist`/`hop` hold every pair's shortest way (Floyd-Warshall), so a
    query only adds its start's and its goal's straight legs. The grid's `areas` (4-neighbours:
    A* never cuts a corner, so its diagonal steps join nothing more) answer "no way" without a
    search; the roadmap numbers them when it is built."""

    grid: Grid
    nodes: np.ndarray  # (n, 2) node cell centres
    dist: np.ndarray  # (n, n) shortest distance between nodes along edges, inf if none
    hop: np.ndarray  # (n, n) the node after i on the shortest way from i to j

    @classmethod
    def build(cls, grid: Grid) -> Roadmap:
        b = np.pad(grid.blocked, 1, constant_values=True)
        nx, ny = grid.blocked.shape
        corner = np.zeros((nx, ny), dtype=bool)
        for di, dj in DIAGONALS:
            corner |= (b[1 + di:nx + 1 + di, 1 + dj:ny + 1 + dj]
                       & ~b[1 + di:nx + 1 + di, 1:-1] & ~b[1:-1, 1 + dj:ny + 1 + dj])
        ci, cj = np.nonzero(corner & ~grid.blocked)
        nodes = np.column_stack((grid.origin[0] + (ci + 0.5) * grid.res,
                                 grid.origin[1] + (cj + 0.5) * grid.res))
        n = len(nodes)
        dist = np.full((n, n), math.inf)
        ia, ib = np.triu_indices(n, 1)
        seen = grid.segments_free(nodes[ia], nodes[ib])
        ia, ib = ia[seen], ib[seen]
        dist[ia, ib] = dist[ib, ia] = np.hypot(*(nodes[ia] - nodes[ib]).T)
        np.fill_diagonal(dist, 0.0)
        hop = np.where(np.isfinite(dist), np.arange(n)[None, :], -1)
        for k in range(n):
            through = dist[:, k:k + 1] + dist[k:k + 1, :]
            better = through < dist
            dist = np.where(better, through, dist)
            hop = np.where(better, hop[:, k:k + 1], hop)
        grid.areas()  # numbered with the rest of the house-load work, not in the first plan
        return cls(grid, nodes, dist, hop)

    def route(self, start: tuple[float, float], gi: np.ndarray, gj: np.ndarray
              ) -> list[tuple[float, float]] | None:
        """Start -> nodes -> goal cell: the shortest way through the roadmap to one of the goal
        cells (gi, gj) in sight of its last point. Each point (the start, the nodes) tries its
        1st, 2nd, 3rd, 5th, 9th, ... nearest goal cells, the most promising point first, then
        every point that may still do better (a point that sees none of those is passed over:
        this keeps a query to a few vectorised line checks); the winner then takes its nearest
        goal cell in sight. None if no point sees any goal cell tried."""
        g, nodes, n = self.grid, self.nodes, len(self.nodes)
        ends = np.column_stack((g.origin[0] + (gi + 0.5) * g.res,
                                g.origin[1] + (gj + 0.5) * g.res))
        here = np.asarray(start, dtype=float)
        leg = np.hypot(*(nodes - here).T)
        leg[~g.segments_free(np.broadcast_to(here, nodes.shape), nodes)] = math.inf
        through = leg[:, None] + self.dist  # start -> u -> ... -> v, for every (u, v)
        first = through.argmin(axis=0) if n else np.zeros(0, dtype=np.int64)
        # the points a last leg may start from: the start (0), then node v (v + 1)
        so_far = np.concatenate(([0.0], through[first, np.arange(n)]))
        via = np.flatnonzero(np.isfinite(so_far))
        points, so_far = np.vstack((here, nodes))[via], so_far[via]
        last = np.hypot(points[:, 0, None] - ends[None, :, 0],
                        points[:, 1, None] - ends[None, :, 1])
        m = len(ends)
        ranks = sorted({0, 1, *(2 ** k for k in range(1, m.bit_length())), m - 1} - {m})
        order = np.argsort(last, axis=1, kind="stable")
        tried = order[:, ranks]
        total = so_far[:, None] + np.take_along_axis(last, tried, axis=1)
        best, best_at, best_end = math.inf, -1, -1
        for rows in (np.argmin(total[:, 0], keepdims=True), None):
            pw, pk = np.nonzero(total < best) if rows is None else (
                np.repeat(rows, len(ranks)), np.arange(len(ranks)))
            if not pw.size:
                break
            seen = g.segments_free(points[pw], ends[tried[pw, pk]])
            if seen.any():
                k = int(np.flatnonzero(seen)[np.argmin(total[pw, pk][seen])])
                best, best_at, best_end = float(total[pw[k], pk[k]]), int(pw[k]), int(pk[k])
            total[pw, pk] = math.inf  # tried
        if best_at < 0:
            return None
        end = int(tried[best_at, best_end])
        if best_end > 0:  # goal cells between the last rank it missed and the one it saw
            between = order[best_at, ranks[best_end - 1] + 1:ranks[best_end]]
            seen = g.segments_free(np.broadcast_to(points[best_at], (len(between), 2)),
                                   ends[between])
            if seen.any():
                end = int(between[int(seen.argmax())])
        best_at = int(via[best_at])
        path = [start]
        if best_at > 0:
            v = best_at - 1
            u = int(first[v])
            path.append((float(nodes[u, 0]), float(nodes[u, 1])))
            while u != v:
                u = int(self.hop[u, v])
                path.append((float(nodes[u, 0]), float(nodes[u, 1])))
        path.append((float(ends[end, 0]), float(ends[end, 1])))
        return path


def entry_cells(goals: np.ndarray, gi: np.ndarray, gj: np.ndarray) -> np.ndarray:
    """Which goal cells (gi, gj) lie beside a non-goal cell (4-neighbours): a way from outside
    reaches the goal set at one of them first."""
    pad = np.pad(goals[max(0, gi.min() - 1):gi.max() + 2, max(0, gj.min() - 1):gj.max() + 2], 1)
    i, j = gi - max(0, gi.min() - 1) + 1, gj - max(0, gj.min() - 1) + 1
    return ~(pad[i - 1, j] & pad[i + 1, j] & pad[i, j - 1] & pad[i, j + 1])


def free_areas(blocked: np.ndarray) -> np.ndarray:
    """Connected free areas (4-neighbours) numbered 1, 2, ...; 0 where blocked. Runs of free
    cells along each column are joined with the overlapping runs of the next column."""
    nx, ny = blocked.shape
    edges = np.diff(np.pad(~blocked, ((0, 0), (1, 1))).astype(np.int8), axis=1)
    si, sj = np.nonzero(edges == 1)  # run starts, column by column, bottom up
    _, ej = np.nonzero(edges == -1)  # their ends (exclusive), in the same order
    parent = list(range(len(si)))

    def root(r: int) -> int:
        while parent[r] != r:
            parent[r] = parent[parent[r]]
            r = parent[r]
        return r

    cols = np.searchsorted(si, np.arange(nx + 1)).tolist()
    starts, ends = sj.tolist(), ej.tolist()
    for i in range(nx - 1):
        a, a_end, b, b_end = cols[i], cols[i + 1], cols[i + 1], cols[i + 2]
        while a < a_end and b < b_end:
            if starts[a] < ends[b] and starts[b] < ends[a]:
                ra, rb = root(a), root(b)
                if ra != rb:
                    parent[max(ra, rb)] = min(ra, rb)
            if ends[a] < ends[b]:
                a += 1
            else:
                b += 1
    ids = np.asarray([root(r) for r in range(len(si))], dtype=np.int64)
    _, ids = np.unique(ids, return_inverse=True)
    labels = np.zeros(nx * ny + 1, dtype=np.int64)
    np.add.at(labels, si * ny + sj, ids + 1)
    np.add.at(labels, si * ny + ej, -(ids + 1))
    return np.cumsum(labels[:-1]).reshape(nx, ny)


def path_length(path: list[tuple[float, float]]) -> float:
    return sum(math.dist(a, b) for a, b in zip(path, path[1:], strict=False))


def rect_distance(x: np.ndarray | float, y: np.ndarray | float, r: Rect) -> np.ndarray | float:
    """Euclidean distance from points to an axis-aligned rect (0 inside)."""
    dx = np.maximum(np.maximum(r[0] - x, 0.0), x - r[2])
    dy = np.maximum(np.maximum(r[1] - y, 0.0), y - r[3])
    return np.hypot(dx, dy)

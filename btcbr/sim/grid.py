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
import struct
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

try:
    from btcbr.sim import _sight
except ImportError as missing:  # a source tree never installed, or installed without a compiler
    raise ImportError("btcbr.sim._sight (the roadmap search, in C) is not built: install btcbr "
                      "with `pip install -e .` (it needs a C compiler and Python's headers)"
                      ) from missing

Rect = tuple[float, float, float, float]
SQRT2 = math.sqrt(2.0)
PROBES = 8  # samples of a segment looked at before all of them (see Grid.segments_free)
PROBE_STEPS = np.arange(1, PROBES + 1)
SAMPLE_BLOCK = 1 << 16  # the most samples looked at in one array (see Grid._samples_free)
_BUILT: dict[tuple, Grid] = {}  # Grid.build's recent grids, by their footprints


def forget_grids() -> None:
    """Drop the kept grids (and their roadmaps): the next plan builds its own anew."""
    _BUILT.clear()


@dataclass(frozen=True, eq=False)
class Layout:
    """What of a house's footprints never moves: its bounds, the free areas (rooms) and the
    walls. Made once per house; `Grid.of` keys its grids by the object itself (its identity:
    eq=False), so asking for a grid hashes only what is placed in the house."""

    bounds: Rect
    free_areas: tuple[Rect, ...]
    walls: tuple[Rect, ...]


@dataclass
class Grid:
    """`blocked[i, j]` is True where the base centre may not be; i = x index, j = y index."""

    origin: tuple[float, float]
    res: float
    blocked: np.ndarray
    _axes: tuple[np.ndarray, np.ndarray] | None = None
    _centres: tuple[np.ndarray, np.ndarray] | None = None
    _roadmap: Roadmap | None = None
    _areas: np.ndarray | None = None
    _free: np.ndarray | None = None
    _probe_t: np.ndarray | None = None
    _free_b: bytes | None = None
    _lattice_at: tuple[np.ndarray, np.ndarray] | None = None
    _columns: tuple[np.ndarray, np.ndarray] | None = None
    _free_view: np.ndarray | None = None

    @classmethod
    def build(cls, bounds: Rect, free_areas: Iterable[Rect], obstacles: Iterable[Rect],
              inflation: float, res: float = 0.05) -> Grid:
        """The grid of these footprints; the same footprints give the same (read-only) grid
        back without rebuilding it (a plan asks for it several times while nothing moves)."""
        key = (tuple(bounds), tuple(map(tuple, free_areas)), tuple(map(tuple, obstacles)),
               inflation, res)
        grid = _BUILT.get(key)
        return grid if grid is not None else cls._keep(key, cls._build(*key))

    @classmethod
    def of(cls, layout: Layout, placed: Iterable[Rect], inflation: float,
           res: float = 0.05) -> Grid:
        """`build` of the layout's bounds, free areas and walls and the footprints `placed`
        (what may move), kept by the layout itself (one object, hashed by identity) and what
        is placed: a grid asked for again costs the hash of what moves, not of the house."""
        key = (layout, tuple(placed), inflation, res)
        grid = _BUILT.get(key)
        if grid is None:
            grid = cls._keep(key, cls._build(layout.bounds, layout.free_areas,
                                             (*layout.walls, *key[1]), inflation, res))
        return grid

    @staticmethod
    def _keep(key: tuple, grid: Grid) -> Grid:
        """`grid`, read-only, kept under `key` among the last few grids built."""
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

    def axes(self) -> tuple[np.ndarray, np.ndarray]:
        """The cells' centre x along axis 0 and centre y along axis 1 (read-only, computed once
        per grid): cell (i, j)'s centre is (axes()[0][i], axes()[1][j])."""
        if self._axes is None:
            nx, ny = self.blocked.shape
            self._axes = (self.origin[0] + (np.arange(nx) + 0.5) * self.res,
                          self.origin[1] + (np.arange(ny) + 0.5) * self.res)
            for a in self._axes:
                a.flags.writeable = False
        return self._axes

    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        """Every cell's centre (x and y arrays, read-only: computed once per grid)."""
        if self._centres is None:
            self._centres = np.meshgrid(*self.axes(), indexing="ij")
            for a in self._centres:
                a.flags.writeable = False
        return self._centres

    def window(self, r: Rect) -> tuple[tuple[slice, slice], np.ndarray, np.ndarray]:
        """The cells whose centres may lie in rect `r`: their index window (into `blocked`) and
        their centres (x as a column, y as a row: they broadcast to the window's shape) - so a
        goal region near a target is computed over a few cells, not the whole house."""
        (ox, oy), res = self.origin, self.res
        nx, ny = self.blocked.shape
        i0 = min(nx, max(0, math.floor((r[0] - ox) / res)))
        j0 = min(ny, max(0, math.floor((r[1] - oy) / res)))
        i1 = max(i0, min(nx, math.ceil((r[2] - ox) / res) + 1))
        j1 = max(j0, min(ny, math.ceil((r[3] - oy) / res) + 1))
        column, row = self._column_row()
        return (slice(i0, i1), slice(j0, j1)), column[i0:i1], row[:, j0:j1]

    def _column_row(self) -> tuple[np.ndarray, np.ndarray]:
        """`axes()` as a column (x) and a row (y): `window`'s centres are slices of them."""
        if self._columns is None:
            xs, ys = self.axes()
            self._columns = (xs[:, None], ys[None, :])
        return self._columns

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

    def segments_free(self, a: np.ndarray, b: np.ndarray, inside: bool = False) -> np.ndarray:
        """For every row k, whether the segment a[k]-b[k] is `line_free` (same sampling); `a`
        may be one row for all. `inside`: every a and b is known to lie in a free cell (so every
        sample lies in the grid, which is convex), which spares the bounds checks."""
        _, counts, ok = self._probes_free(a, b, inside)
        if np.logical_or.reduce(ok):
            ok[ok] = self._samples_free(a[ok] if len(a) > 1 else a, b[ok], counts[ok], inside)
        return ok

    def _probes_free(self, a: np.ndarray, b: np.ndarray, inside: bool
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Each segment's length, its sample count (`line_free`'s) and whether a few of its
        samples (spread along it) are free: most blocked segments fail there, cheaply."""
        d = b - a
        span = np.hypot(d[:, 0], d[:, 1])
        counts = (span / (self.res * 0.5)).astype(np.intp)
        np.maximum(counts, 1, out=counts)
        if inside:  # (no segment inside the grid is longer than its diagonal)
            t = self._probe_fractions().take(counts, axis=1)
        else:
            t = (PROBE_STEPS[:, None] * counts // (PROBES + 1)) / counts
        # one row of probes per step along the segments, a column per segment: numpy's loops
        # run along the segments, not along a segment's 8 probes
        probes = self._points_free(a, d, t, inside, across=True)
        return span, counts, np.logical_and.reduce(probes, axis=0)

    def _free_bytes(self) -> bytes:
        """`_free_padded` as bytes (computed once per grid), as the roadmap search reads them."""
        if self._free_b is None:
            self._free_b = self._free_padded().tobytes()
        return self._free_b

    def _probe_fractions(self) -> np.ndarray:
        """Column n: where a segment of n + 1 samples is probed (`_probes_free`'s fractions),
        for every n up to the most a segment inside the grid has (computed once per grid)."""
        if self._probe_t is None:
            n = np.arange(int(2 * math.hypot(*self.blocked.shape)) + 2)
            self._probe_t = (PROBE_STEPS[:, None] * n // (PROBES + 1)) / np.maximum(n, 1)
            self._probe_t.flags.writeable = False
        return self._probe_t

    def _samples_free(self, a: np.ndarray, b: np.ndarray, counts: np.ndarray,
                      inside: bool = False) -> np.ndarray:
        """Whether all counts[k] + 1 samples of each segment k are free: one block of samples,
        or when they are many, blocks of segments of similar length, shortest first."""
        most = int(np.maximum.reduce(counts, initial=0))
        if len(counts) * (most + 1) <= SAMPLE_BLOCK:
            return self._block_free(a, b, counts, inside, most)
        a = np.broadcast_to(a, b.shape)
        order = np.argsort(counts, kind="stable")
        sizes = counts[order] + 1
        ok = np.empty(len(counts), dtype=bool)
        at = 0
        while at < len(order):  # the most segments whose block of samples fits
            rows = np.arange(1, len(order) - at + 1) * sizes[at:]
            end = at + max(1, int(np.searchsorted(rows, SAMPLE_BLOCK, side="right")))
            block = order[at:end]
            ok[block] = self._block_free(a[block], b[block], counts[block], inside)
            at = end
        return ok

    def _block_free(self, a: np.ndarray, b: np.ndarray, counts: np.ndarray,
                    inside: bool, most: int | None = None) -> np.ndarray:
        """`_samples_free` as one (segments x samples) array, shorter rows repeating their end
        point: sample k of segment i is a[i] + (b[i] - a[i]) * (k / counts[i]). `most`: the
        largest count, if known."""
        if len(counts) == 0:
            return np.zeros(0, dtype=bool)
        if most is None:
            most = int(np.maximum.reduce(counts))
        per_row = counts[:, None]
        t = np.minimum(np.arange(most + 1), per_row)
        t = t / per_row
        return np.logical_and.reduce(self._points_free(a, b - a, t, inside), axis=1)

    def _points_free(self, a: np.ndarray, d: np.ndarray, t: np.ndarray,
                     inside: bool = False, across: bool = False) -> np.ndarray:
        """`free` of the points a[k] + d[k] * t[k, s] (a: a row per segment or one for all);
        `inside`: every point is known to lie in the grid. `across`: t is t[s, k] instead,
        and so is the answer. Both axes at once (one (2, ...) array: half the numpy calls of
        one pass per axis, the same arithmetic: ((d * t + a) - origin) / res)."""
        if across:
            u = np.multiply(d.T[:, None], t, order="C")  # (C order: the big axes innermost)
            u += a.T[:, None]
        else:
            u = np.multiply(d.T[:, :, None], t, order="C")
            u += a.T[:, :, None]
        u -= self._lattice()[0]
        u /= self.res
        if inside:  # non-negative: truncation is the floor
            cells = u.astype(np.intp)
        else:  # outside the grid: index -1 or n, the padding's cells
            cells = np.floor(u, out=u).astype(np.intp)
            np.minimum(cells, self._lattice()[1], out=cells)
            np.maximum(cells, -1, out=cells)
        i = cells[0]
        i *= self.blocked.shape[1] + 1
        i += cells[1]
        return self._free_padded().take(i)

    def _lattice(self) -> tuple[np.ndarray, np.ndarray]:
        """The origin and the cell counts as (2, 1, 1) arrays, to broadcast over both axes'
        points in `_points_free` (computed once per grid)."""
        if self._lattice_at is None:
            self._lattice_at = (np.asarray(self.origin, dtype=float).reshape(2, 1, 1),
                                np.asarray(self.blocked.shape, dtype=np.intp).reshape(2, 1, 1))
        return self._lattice_at

    def _free_padded(self) -> np.ndarray:
        """`~blocked` with a row and a column of blocked cells after the last, flattened: the
        cell (i, j) for -1 <= i <= nx, -1 <= j <= ny is at i * (ny + 1) + j (negative from
        the end), every one outside the grid being a padding cell."""
        if self._free is None:
            pad = np.zeros((self.blocked.shape[0] + 1, self.blocked.shape[1] + 1), dtype=bool)
            pad[:-1, :-1] = ~self.blocked
            self._free = pad.ravel()
            self._free.flags.writeable = False
        return self._free

    def free_cells(self) -> np.ndarray:
        """`~blocked`, read-only, computed once per grid (a view of `_free_padded`'s cells)."""
        if self._free_view is None:
            nx, ny = self.blocked.shape
            self._free_view = self._free_padded().reshape(nx + 1, ny + 1)[:-1, :-1]
        return self._free_view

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
              heuristic_to: tuple[float, float], heuristic_slack: float,
              at: tuple[int, int] = (0, 0)) -> list[tuple[float, float]] | None:
        """The shortest way from `start` to any goal cell, as straight legs between free cells
        (start first, a goal cell's centre last); None if none is reachable. `goals` covers the
        window of the grid whose first cell is `at` (by default the whole grid): a goal region
        is a few cells near its target.

        The roadmap answers; where it has no way although the grid has one (or the start is
        not on a free cell) this is `smooth(astar(...))`, whose arguments the last two are."""
        si, sj = self.cell(*start)
        if self.inside(si, sj) and not self.blocked[si, sj]:
            (ai, aj), (h, w) = at, goals.shape
            if 0 <= si - ai < h and 0 <= sj - aj < w and goals[si - ai, sj - aj]:
                return [start, self.center(si, sj)]
            labels = self.areas()
            ends, ei, ej = _sight.ends_of(np.ascontiguousarray(goals), h, w, ai, aj, labels,
                                          labels.shape[1], int(labels[si, sj]), *self.origin,
                                          self.res)
            if not ei:
                return None  # no goal cell in the start's free area
            path = self.roadmap().search(start, ends, ei, ej)
            if path is not None:
                return path
        if at != (0, 0) or goals.shape != self.blocked.shape:
            full = np.zeros_like(self.blocked)
            full[at[0]:at[0] + goals.shape[0], at[1]:at[1] + goals.shape[1]] = goals
            goals = full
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
    centres is `line_free`. `dist`/`hops` hold every pair's shortest way (Floyd-Warshall), so a
    query only adds its start's and its goal's straight legs. The grid's `areas` (4-neighbours:
    A* never cuts a corner, so its diagonal steps join nothing more) answer "no way" without a
    search; the roadmap numbers them when it is built."""

    grid: Grid
    nodes: np.ndarray  # (n, 2) node cell centres
    dist: np.ndarray  # (n, n) shortest distance between nodes along edges, inf if none
    cells: tuple[np.ndarray, np.ndarray]  # the nodes' cells: i and j indices (64 bits)
    points: list[tuple[float, float]]  # the nodes' centres as Python floats (a route's path)
    hops: list[list[int]]  # hops[i][j]: the node after i on the shortest way from i to j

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
        # made with the rest of the house-load work, not in the first plan: what a route reads
        # (the areas, the free cells' bytes) and what its goal windows read
        grid.areas()
        grid._free_bytes()
        grid._column_row()
        grid.free_cells()
        return cls(grid, np.ascontiguousarray(nodes), np.ascontiguousarray(dist),
                   (ci.astype(np.int64), cj.astype(np.int64)),
                   [(float(x), float(y)) for x, y in nodes.tolist()], hop.tolist())

    def route(self, start: tuple[float, float], ends: np.ndarray,
              cells: tuple[np.ndarray, np.ndarray] | None = None
              ) -> list[tuple[float, float]] | None:
        """Start -> nodes -> end: the shortest way through the roadmap to one of the points
        `ends` (centres of goal cells, whose i and j indices `cells` holds if given) in sight
        of its last point; None if there is none. The start must lie in a free cell.

        The last leg may start at the start or at a node reached start -> node in sight ->
        the node's shortest roadmap way; each such point tries its 1st, 2nd, 3rd, 5th, 9th,
        ... nearest ends (a point that sees none of those is passed over), the shortest try in
        sight wins (ties: the start, then the nodes in order, then the nearer try), then the
        winner takes its nearest end in sight between the rank it missed and the one it saw.
        Nearest: by distance, ties by index; from a node (a cell's centre, as every end) by
        the exact distance in cells, di * di + dj * dj. The search is `_sight.route` (C: a
        query's few thousand line samples and comparisons, which numpy's calls cost many
        times over); it looks at a node only while its way may still beat the best so far."""
        ends = np.ascontiguousarray(ends, dtype=float)
        if cells is None:  # (centres: exact)
            g = self.grid
            cells = (((ends[:, 0] - g.origin[0]) / g.res).astype(np.intp),
                     ((ends[:, 1] - g.origin[1]) / g.res).astype(np.intp))
        return self.search(start, ends.tobytes(), np.asarray(cells[0], dtype=np.int64).tobytes(),
                           np.asarray(cells[1], dtype=np.int64).tobytes())

    def search(self, start: tuple[float, float], ends: bytes, ei: bytes, ej: bytes
               ) -> list[tuple[float, float]] | None:
        """`route` of ends given as bytes: their centres (x, y float64 pairs) and their cells'
        i and j (int64), as `_sight.ends_of` makes them."""
        g = self.grid
        nx, ny = g.blocked.shape
        found = _sight.route(g._free_bytes(), nx, ny, g.origin[0], g.origin[1], g.res,
                             (float(start[0]), float(start[1])), ends, ei, ej,
                             self.nodes, self.cells[0], self.cells[1], self.dist)
        if found is None:
            return None
        point, end, u = found
        path = [start]
        if point > 0:
            v = point - 1
            path.append(self.points[u])
            while u != v:
                u = self.hops[u][v]
                path.append(self.points[u])
        last = struct.unpack_from("2d", ends, 16 * end)
        if path[-1] != last:  # (a node in a goal cell is its end: no leg of no length)
            path.append(last)
        return path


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


def rect_offsets(x: np.ndarray, y: np.ndarray, r: Rect) -> tuple[np.ndarray, np.ndarray]:
    """How far points lie beyond an axis-aligned rect along x and along y (0 inside): their
    Euclidean distance to it is the hypot of the two."""
    return (np.maximum(np.maximum(r[0] - x, 0.0), x - r[2]),
            np.maximum(np.maximum(r[1] - y, 0.0), y - r[3]))


def hypot_within(dx: np.ndarray, dy: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """`lo <= np.hypot(dx, dy) <= hi` for dx a column (h, 1) and dy a row (1, w), as a goal
    window's offsets are: one C pass (`_sight.within`: the squared distance decides every
    cell but those within a hair of a bound, which hypot decides), not a dozen array calls."""
    within = np.empty((dx.shape[0], dy.shape[1]), dtype=bool)
    _sight.within(np.ascontiguousarray(dx, dtype=float), np.ascontiguousarray(dy, dtype=float),
                  lo, hi, within)
    return within

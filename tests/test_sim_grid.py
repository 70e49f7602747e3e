"""The grid's A* and smoothing against the plain reference they replaced (dicts, per-cell bounds
checks, one sample at a time): on random floors, the same path cell for cell, the same smoothing."""

import heapq
import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from btcbr.sim.grid import SQRT2, Grid, free_areas, path_length


def reference_astar(grid, start, goals, heuristic_to, slack):
    si, sj = grid.cell(*start)
    if not grid.inside(si, sj) or grid.blocked[si, sj]:
        near = grid.nearest_free(*start)
        if near is None:
            return None
        si, sj = near
    nx, ny = grid.blocked.shape
    goal, blocked = goals.ravel(), grid.blocked.ravel()
    res, (ox, oy), (hx, hy) = grid.res, grid.origin, heuristic_to

    def h(i, j):
        d = math.hypot(ox + (i + 0.5) * res - hx, oy + (j + 0.5) * res - hy) - slack
        return d / res if d > 0 else 0.0

    start_id = si * ny + sj
    g, parent, closed = {start_id: 0.0}, {start_id: -1}, set()
    heap = [(h(si, sj), 0.0, start_id)]
    steps = ((1, 0, 1.0), (-1, 0, 1.0), (0, 1, 1.0), (0, -1, 1.0),
             (1, 1, SQRT2), (1, -1, SQRT2), (-1, 1, SQRT2), (-1, -1, SQRT2))
    found = -1
    while heap:
        _, gc, cid = heapq.heappop(heap)
        if cid in closed:
            continue
        closed.add(cid)
        if goal[cid]:
            found = cid
            break
        ci, cj = divmod(cid, ny)
        for di, dj, cost in steps:
            ni, nj = ci + di, cj + dj
            if ni < 0 or nj < 0 or ni >= nx or nj >= ny:
                continue
            nid = ni * ny + nj
            if blocked[nid] or nid in closed:
                continue
            if di and dj and (blocked[ci * ny + nj] or blocked[ni * ny + cj]):
                continue
            if gc + cost < g.get(nid, math.inf):
                g[nid], parent[nid] = gc + cost, cid
                heapq.heappush(heap, (gc + cost + h(ni, nj), gc + cost, nid))
    if found < 0:
        return None
    cells, cid = [], found
    while cid >= 0:
        cells.append(grid.center(*divmod(cid, ny)))
        cid = parent[cid]
    cells.reverse()
    return [start, *cells[1:]] if len(cells) > 1 else [start, cells[0]]


def reference_line_free(grid, a, b):
    n = max(1, int(math.dist(a, b) / (grid.res * 0.5)))
    return all(grid.free(a[0] + (b[0] - a[0]) * (k / n), a[1] + (b[1] - a[1]) * (k / n))
               for k in range(n + 1))


def reference_smooth(grid, path):
    if len(path) <= 2:
        return list(path)
    out, k = [path[0]], 0
    while k < len(path) - 1:
        nxt = next((m for m in range(len(path) - 1, k, -1)
                    if reference_line_free(grid, path[k], path[m])), k + 1)
        out.append(path[nxt])
        k = nxt
    return out


rects = st.tuples(st.floats(0, 3.5), st.floats(0, 2.5), st.floats(0.05, 1.2),
                  st.floats(0.05, 1.2)).map(lambda r: (r[0], r[1], r[0] + r[2], r[1] + r[3]))
points = st.tuples(st.floats(-0.2, 4.2), st.floats(-0.2, 3.2))


@settings(max_examples=60, deadline=None)
@given(obstacles=st.lists(rects, max_size=8), start=points, aim=points,
       radius=st.floats(0.05, 1.5), slack=st.sampled_from([0.0, 0.2, 1.0]))
def test_astar_and_smoothing_are_the_reference(obstacles, start, aim, radius, slack):
    grid = Grid.build((0, 0, 4, 3), [(0, 0, 4, 3)], obstacles, 0.1, res=0.1)
    xs, ys = grid.centres()
    goals = ~grid.blocked & (np.hypot(xs - aim[0], ys - aim[1]) <= radius)
    want = reference_astar(grid, start, goals, aim, slack)
    assert grid.astar(start, goals, aim, slack) == want
    if want is not None:
        assert grid.smooth(want) == reference_smooth(grid, want)
        assert [grid.line_free(want[0], p) for p in want] == \
            [reference_line_free(grid, want[0], p) for p in want]


def test_the_same_footprints_give_the_same_read_only_grid():
    a = Grid.build((0, 0, 4, 3), [(0, 0, 4, 3)], [(1, 1, 2, 2)], 0.1)
    b = Grid.build((0, 0, 4, 3), [(0, 0, 4, 3)], [(1, 1, 2, 2)], 0.1)
    c = Grid.build((0, 0, 4, 3), [(0, 0, 4, 3)], [(1, 1, 2, 2.5)], 0.1)
    assert a is b and c is not a and c.blocked.sum() > a.blocked.sum()
    assert not a.blocked.flags.writeable


@settings(max_examples=60, deadline=None)
@given(obstacles=st.lists(rects, max_size=8), start=points, aim=points,
       radius=st.floats(0.05, 1.5))
def test_a_roadmap_route_is_free_ends_in_a_goal_and_is_no_longer_than_smoothed_astar(
        obstacles, start, aim, radius):
    grid = Grid.build((0, 0, 4, 3), [(0, 0, 4, 3)], obstacles, 0.1, res=0.1)
    xs, ys = grid.centres()
    goals = ~grid.blocked & (np.hypot(xs - aim[0], ys - aim[1]) <= radius)
    raw = grid.astar(start, goals, aim, 0.0)
    path = grid.route(start, goals, aim, 0.0)
    assert (path is None) == (raw is None)
    if path is None:
        return
    assert path[0] == start and goals[grid.cell(*path[-1])]
    if grid.free(*start):  # (else A* from the nearest free cell, smoothed, is the answer)
        assert all(grid.line_free(a, b) for a, b in zip(path, path[1:], strict=False))
    assert path_length(path) <= path_length(grid.smooth(raw)) + 2 * grid.res


@settings(max_examples=40, deadline=None)
@given(obstacles=st.lists(rects, max_size=10))
def test_free_areas_are_the_four_connected_components(obstacles):
    grid = Grid.build((0, 0, 4, 3), [(0, 0, 4, 3)], obstacles, 0.1, res=0.1)
    labels = free_areas(grid.blocked)
    assert ((labels == 0) == grid.blocked).all()
    nx, ny = grid.blocked.shape
    for i in range(nx):  # neighbours share a label, and one flood fill covers one label
        for j in range(ny):
            if labels[i, j] and i + 1 < nx and labels[i + 1, j]:
                assert labels[i, j] == labels[i + 1, j]
            if labels[i, j] and j + 1 < ny and labels[i, j + 1]:
                assert labels[i, j] == labels[i, j + 1]
    for label in np.unique(labels[labels > 0]):
        seed = tuple(np.argwhere(labels == label)[0])
        seen, todo = {seed}, [seed]
        while todo:
            i, j = todo.pop()
            for c in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
                if 0 <= c[0] < nx and 0 <= c[1] < ny and labels[c] and c not in seen:
                    seen.add(c)
                    todo.append(c)
        assert len(seen) == (labels == label).sum()

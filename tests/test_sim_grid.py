"""The grid's A* and smoothing against the plain reference they replaced (dicts, per-cell bounds
checks, one sample at a time): on random floors, the same path cell for cell, the same smoothing."""

import heapq
import math
from functools import partial

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from btcbr.sim import _sight
from btcbr.sim.components.planner import CLOSE_IN, INFLATION, STRETCH
from btcbr.sim.grid import (
    SAMPLE_BLOCK,
    SQRT2,
    Grid,
    Layout,
    free_areas,
    hypot_within,
    path_length,
)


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


def test_a_layouts_grids_are_those_of_its_footprints_kept_by_what_is_placed():
    """`Grid.of` (the planner's): the grid of the layout's walls and what is placed, as
    `build` makes it; the same layout and placed footprints give the same grid back, other
    placed footprints or another layout object (even an equal one) their own."""
    layout = Layout((0, 0, 4, 3), ((0, 0, 4, 3),), ((0, 1.4, 2.5, 1.6),))
    placed = [(3, 0.2, 3.4, 0.6), (1, 2, 1.3, 2.4)]
    a = Grid.of(layout, placed, 0.1)
    assert Grid.of(layout, list(placed), 0.1) is a and not a.blocked.flags.writeable
    assert (a.blocked == Grid.build((0, 0, 4, 3), [(0, 0, 4, 3)], [(0, 1.4, 2.5, 1.6), *placed],
                                    0.1).blocked).all()
    moved = Grid.of(layout, [placed[0], (1, 2.2, 1.3, 2.6)], 0.1)
    assert moved is not a and (moved.blocked != a.blocked).any()
    twin = Grid.of(Layout(layout.bounds, layout.free_areas, layout.walls), placed, 0.1)
    assert twin is not a and (twin.blocked == a.blocked).all()


@settings(max_examples=60, deadline=None)
@given(obstacles=st.lists(rects, max_size=8), start=points, aim=points,
       radius=st.floats(0.05, 1.5))
@example(obstacles=[(0, 0, 1, 1), (1.625, 1.3125, 2.625, 1.4375), (0.875, 0.5, 1.375, 1.125)],
         start=(2, 0), aim=(0, 1), radius=1)  # (smoothed A* slips through a corner there)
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
    smoothed = grid.smooth(raw)
    if all(densely_free(grid, a, b) for a, b in zip(smoothed, smoothed[1:], strict=False)):
        # (a shortcut of the smoothing may slip through two blocked cells that touch at a
        # corner between line_free's samples: then it is no way, and no bound)
        assert path_length(path) <= path_length(smoothed) + 2 * grid.res


def densely_free(grid, a, b, step=0.005):
    """Every point of the segment a-b, 5 mm apart, on a free cell."""
    n = max(2, int(math.dist(a, b) / step))
    return all(grid.free(a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n)
               for k in range(n + 1))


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


segments = st.lists(st.tuples(points, points), min_size=1, max_size=12)


@settings(max_examples=60, deadline=None)
@given(obstacles=st.lists(rects, max_size=8), pairs=segments)
def test_segment_checks_are_the_reference_line_check(obstacles, pairs):
    """`segments_free` (probes, then whole blocks of samples) and the roadmap search's line
    check say what sampling one point at a time says, for points anywhere (outside the grid
    too), and with `inside` for segments between free cells."""
    grid = Grid.build((0, 0, 4, 3), [(0, 0, 4, 3)], obstacles, 0.1, res=0.1)
    a = np.asarray([p for p, _ in pairs], dtype=float)
    b = np.asarray([q for _, q in pairs], dtype=float)
    want = [reference_line_free(grid, p, q) for p, q in pairs]
    assert grid.segments_free(a, b).tolist() == want
    assert grid.segments_free(a[:1], b).tolist() == [reference_line_free(grid, pairs[0][0], q)
                                                     for _, q in pairs]
    free = [k for k, (p, q) in enumerate(pairs) if grid.free(*p) and grid.free(*q)]
    if free:
        assert grid.segments_free(a[free], b[free], inside=True).tolist() == \
            [want[k] for k in free]
    # the roadmap search's own line check (C): the same points and cells
    assert [_sight.segment_free(grid._free_bytes(), *grid.blocked.shape, *grid.origin,
                                grid.res, p, q) for p, q in pairs] == want


def entry_cells(goals):
    """The goal cells beside a non-goal cell (4-neighbours; none beyond the array), plainly."""
    h, w = goals.shape

    def goal(i, j):
        return 0 <= i < h and 0 <= j < w and bool(goals[i, j])

    return np.asarray([[goal(i, j) and not all(goal(i + di, j + dj) for di, dj in
                                                ((1, 0), (-1, 0), (0, 1), (0, -1)))
                        for j in range(w)] for i in range(h)], dtype=bool).reshape(h, w)


@settings(max_examples=60, deadline=None)
@given(cells=st.lists(st.booleans(), min_size=1, max_size=48), width=st.integers(1, 8),
       at=st.tuples(st.integers(0, 3), st.integers(0, 3)), area=st.integers(0, 2))
def test_the_searchs_ends_are_the_entry_cells_of_the_starts_area(cells, width, at, area):
    """`_sight.ends_of`: a goal window's entry cells whose free area is the start's, in order
    (i, then j), their centres and their cells in the grid."""
    goals = np.resize(np.asarray(cells), (max(1, len(cells) // width), width))
    h, w = goals.shape
    labels = np.arange((at[0] + h + 1) * (at[1] + w + 2), dtype=np.int64) % 3
    labels = labels.reshape(at[0] + h + 1, at[1] + w + 2)
    res, origin = 0.1, (-0.35, 1.25)
    ends, ei, ej = _sight.ends_of(np.ascontiguousarray(goals), h, w, *at, labels,
                                  labels.shape[1], area, *origin, res)
    want = [(at[0] + i, at[1] + j) for i, j in zip(*np.nonzero(entry_cells(goals)), strict=True)
            if labels[at[0] + i, at[1] + j] == area]
    assert list(zip(np.frombuffer(ei, np.int64).tolist(), np.frombuffer(ej, np.int64).tolist(),
                    strict=True)) == want
    grid = Grid(origin, res, np.zeros(labels.shape, dtype=bool))
    assert np.frombuffer(ends).reshape(-1, 2).tolist() == [list(grid.center(i, j))
                                                            for i, j in want]


def test_long_segments_are_checked_in_blocks_like_short_ones():
    """More samples than one block holds: blocks of similar lengths give the same answers."""
    rng = np.random.default_rng(7)
    grid = Grid.build((0, 0, 60, 3), [(0, 0, 60, 3)], [(20, 0, 21, 2.2), (40, 0.8, 41, 3)], 0.1)
    a = rng.uniform((0, 0), (60, 3), (300, 2))
    b = rng.uniform((0, 0), (60, 3), (300, 2))
    counts = np.maximum(1, (np.hypot(*(b - a).T) / (grid.res * 0.5)).astype(np.intp))
    assert counts.sum() > 3 * SAMPLE_BLOCK
    assert grid._samples_free(a, b, counts).tolist() == \
        [reference_line_free(grid, p, q) for p, q in zip(a, b, strict=True)]


def cell_distance(cells, here, e):
    """The squared distance in cells from cell `here` to cell `cells[e]`."""
    return (cells[e][0] - here[0]) ** 2 + (cells[e][1] - here[1]) ** 2


def reference_roadmap_length(grid, start, goals):
    """The length of `Grid.route`'s way by the definition in `Roadmap.route`, plainly, with
    one-sample-at-a-time line checks: the start or a node (reached start -> node in sight ->
    shortest roadmap way) tries its 1st, 2nd, 3rd, 5th, 9th, ... nearest goal entry cells of
    the start's free area (ties by index; from a node, by the distance in cells, di * di + dj * dj);
    the shortest try in sight wins, then takes its nearest end in sight between the rank it
    missed and the one it saw. None if no try is in sight."""
    roadmap, labels = grid.roadmap(), grid.areas()
    si, sj = grid.cell(*start)
    edge = entry_cells(goals) & (labels == labels[si, sj])
    cells = list(zip(*np.nonzero(edge), strict=True))
    ends = [grid.center(i, j) for i, j in cells]
    if not ends:
        return None
    nodes = [tuple(v) for v in roadmap.nodes.tolist()]
    seen = [k for k, u in enumerate(nodes) if reference_line_free(grid, start, u)]
    so_far = [0.0] + [min((math.dist(start, nodes[k]) + roadmap.dist[k, v] for k in seen),
                          default=math.inf) for v in range(len(nodes))]
    m = len(ends)
    ranks = sorted({0, 1, *(2 ** k for k in range(1, m.bit_length())), m - 1} - {m})
    best = None
    for k, (p, reach) in enumerate(zip([start, *nodes], so_far, strict=True)):
        if reach == math.inf:
            continue
        if k == 0:
            near = sorted(range(m), key=lambda e: math.dist(start, ends[e]))
        else:
            near = sorted(range(m), key=partial(cell_distance, cells, grid.cell(*p)))
        for r, e in enumerate(near[k] for k in ranks):
            total = reach + math.dist(p, ends[e])
            if (best is None or total < best[0]) and reference_line_free(grid, p, ends[e]):
                best = (total, p, reach, near, r)
    if best is None:
        return None
    _, p, reach, near, r = best
    between = near[ranks[r - 1] + 1:ranks[r]] if r else []
    end = next((e for e in between if reference_line_free(grid, p, ends[e])), near[ranks[r]])
    return reach + math.dist(p, ends[end])


@settings(max_examples=80, deadline=None)
@given(obstacles=st.lists(rects, max_size=8), start=points, aim=points,
       radius=st.floats(0.05, 1.5))
def test_a_roadmap_route_is_as_long_as_its_definition_says(obstacles, start, aim, radius):
    """The pruned search (`Roadmap.route` checks only what may beat its best so far) finds
    the way the plain definition does, to the same length, and every leg of it is in sight."""
    grid = Grid.build((0, 0, 4, 3), [(0, 0, 4, 3)], obstacles, 0.1, res=0.1)
    if not grid.free(*start):
        return
    xs, ys = grid.centres()
    goals = ~grid.blocked & (np.hypot(xs - aim[0], ys - aim[1]) <= radius)
    if not goals.any() or goals[grid.cell(*start)]:
        return
    want = reference_roadmap_length(grid, start, goals)
    labels = grid.areas()
    cells = np.nonzero(entry_cells(goals) & (labels == labels[grid.cell(*start)]))
    ends = np.asarray([grid.center(i, j) for i, j in zip(*cells, strict=True)]).reshape(-1, 2)
    path = grid.roadmap().route(start, ends) if len(ends) else None
    assert (path is None) == (want is None)
    if path is not None:  # the cells given or found from the centres: the same way
        assert grid.roadmap().route(start, ends, cells) == path
    if path is not None:
        assert path_length(path) == pytest.approx(want, abs=1e-9)
        assert path[0] == start and goals[grid.cell(*path[-1])]
        assert all(reference_line_free(grid, a, b) for a, b in zip(path, path[1:], strict=False))


def house_targets(robot):
    """(kind, name) of everything in the house a plan may go to."""
    return [(kind, name) for kind, names in (
        ("object", [o.name for o in robot.world.objects]),
        ("furniture", [f.name for f in robot.world.furniture]),
        ("person", [pe.name for pe in robot.world.people]),
        ("door", [d.name for d in robot.world.doors]),
        ("room", [r.name for r in robot.world.rooms])) for name in names]


def tiled(grid, copies):
    """The grid copied `copies` times side by side along x: a house that many times the size
    (a roadmap with that many times the nodes), each copy on its own."""
    blocked = np.concatenate([grid.blocked] * copies, axis=0)
    blocked.flags.writeable = False
    return Grid(grid.origin, grid.res, blocked)


def check_routes(robot, grid, starts, rng, copies=1):
    """Routes from random free starts to the targets' standing regions (in a random copy of
    the house when tiled) have the definition's length, end in a goal and are in sight."""
    planner, targets = robot.planner, house_targets(robot)
    if copies > 1:  # (the regions that follow their target's point into another copy)
        targets = [(kind, name) for kind, name in targets if kind in ("object", "person")]
    nx = grid.blocked.shape[0] // copies  # one copy's cells along x
    free = np.argwhere(~grid.blocked[:nx])
    routed = 0
    for k in range(starts):
        copy = int(rng.integers(copies))
        i, j = free[rng.integers(len(free))] + (copy * nx, 0)
        start = tuple(float(c) for c in np.asarray(grid.center(i, j)) + rng.uniform(-0.02, 0.02, 2))
        kind, name = targets[k % len(targets)]
        xy = robot.true_xyz(name)[:2] if kind == "object" else robot.believed_xy(kind, name)
        xy = (xy[0] + copy * nx * grid.res, xy[1])
        (at, region), aim, slack = planner.goal_window(grid, kind, name, xy)
        goals = np.zeros_like(grid.blocked)
        goals[at[0]:at[0] + region.shape[0], at[1]:at[1] + region.shape[1]] = region
        if not grid.free(*start) or not goals.any() or goals[grid.cell(*start)]:
            continue
        path = grid.route(start, region, aim, slack, at)
        want = reference_roadmap_length(grid, start, goals)
        if want is None:
            continue  # (then the A* fallback answers, as before)
        routed += 1
        assert path_length(path) == pytest.approx(want, abs=1e-9), (kind, name, start)
        assert goals[grid.cell(*path[-1])]
        assert all(reference_line_free(grid, a, b) for a, b in zip(path, path[1:], strict=False))
    return routed


def test_the_planners_grids_are_those_of_the_houses_footprints(pybullet_robot):
    """The planner asks for its grids by its Layout (`Grid.of`): the grid of the walls, rooms
    and what is placed, as `Grid.build` makes it from all its obstacles - doors as they stand
    and as if open; asked again while nothing moved, the same grid."""
    robot = pybullet_robot
    robot.reset(seed=0)
    planner = robot.planner
    shut = next(d.name for d in robot.world.doors if d.open)
    robot.house.pose_door(shut, 0.0)  # (one more door shut: the two grids differ there)
    try:
        for open_doors in (False, True):
            grid = planner.grid(open_doors=open_doors)
            obstacles = planner.obstacles()
            if open_doors:
                h = robot.house
                keep = [h.aabb_rect(h.scene.doors[n]) for n, f in h.door_open.items() if f < 0.5]
                obstacles = [r for r in obstacles if r not in keep]
            want = Grid.build(planner.bounds, planner.rooms, obstacles, INFLATION)
            assert want is not grid and (want.blocked == grid.blocked).all()
            assert planner.grid(open_doors=open_doors) is grid
        assert (planner.grid().blocked != planner.grid(open_doors=True).blocked).any()
    finally:
        robot.reset(seed=0)


def test_house_routes_are_as_long_as_their_definition_says(pybullet_robot):
    """On the shipped house's grid, from random free starts to the standing regions of its
    objects, furniture, people, doors and rooms (the planner's goal windows, as `plan`
    routes them): the same lengths as the plain definition, every leg in sight."""
    pybullet_robot.reset(seed=0)
    grid = pybullet_robot.planner.grid()
    assert check_routes(pybullet_robot, grid, 60, np.random.default_rng(3)) >= 30


def test_routes_in_a_house_four_times_the_size_are_as_long_as_their_definition_says(
        pybullet_robot):
    """The same over the house copied four times side by side: a roadmap four times the size,
    routes in every copy."""
    pybullet_robot.reset(seed=0)
    grid = tiled(pybullet_robot.planner.grid(), 4)
    assert len(grid.roadmap().nodes) >= 4 * len(pybullet_robot.planner.grid().roadmap().nodes)
    assert check_routes(pybullet_robot, grid, 24, np.random.default_rng(5), copies=4) >= 12


def test_a_moved_blocker_gives_a_new_grid_whose_routes_go_around_it(pybullet_robot):
    """What the house's grid keeps (roadmap, areas, axes) belongs to one layout: a person who
    steps into the way (its last leg, in a room) gives a new grid with its own roadmap, whose
    route goes around them (in sight on the new grid, as long as its definition says); back
    where they were, the first grid and the first route again."""
    robot = pybullet_robot
    robot.reset(seed=0)
    planner = robot.planner
    first = planner.grid()
    target = ("person", "user", robot.believed_xy("person", "user"))
    before, _ = robot.plan(*target)
    person = next(pe for pe in robot.world.people if pe.name != "user")
    was = robot.house.people_at[person.name]
    middle = ((before[-2][0] + before[-1][0]) / 2, (before[-2][1] + before[-1][1]) / 2)
    robot.house.move_person(person.name, middle[0], middle[1], facing=robot.body.xy)
    try:
        moved = planner.grid()
        assert moved is not first and moved.roadmap() is not first.roadmap()
        assert moved.blocked[moved.cell(*middle)] and not first.blocked[first.cell(*middle)]
        after, _ = robot.plan(*target)
        assert after is not None and not moved.blocked[moved.cell(*after[-1])]
        assert all(reference_line_free(moved, a, b) for a, b in zip(after, after[1:],
                                                                     strict=False))
        assert not all(reference_line_free(moved, a, b) for a, b in zip(before, before[1:],
                                                                        strict=False))
        (at, region), _, _ = planner.goal_window(moved, *target)
        goals = np.zeros_like(moved.blocked)
        goals[at[0]:at[0] + region.shape[0], at[1]:at[1] + region.shape[1]] = region
        assert path_length(after) == pytest.approx(
            reference_roadmap_length(moved, after[0], goals), abs=1e-9)
    finally:
        robot.house.move_person(person.name, *was, facing=robot.body.xy)
    assert planner.grid() is first and robot.plan(*target)[0] == before


bounds = st.sampled_from([0.0, 0.08, 0.3, 0.42, 0.55, 0.6, 0.75, 1.0, 1.25])


@settings(max_examples=80, deadline=None)
@given(lo=bounds, hi=bounds, seed=st.integers(0, 2 ** 16))
def test_hypot_within_says_what_hypot_says(lo, hi, seed):
    """On random offsets and on offsets a few last bits either side of a bound (where the
    squared distance and hypot may disagree): the same cells as np.hypot's comparison."""
    rng = np.random.default_rng(seed)
    angle = rng.uniform(0, 2 * np.pi, 40)
    edge = np.asarray([b * (1 + k * np.finfo(float).eps) for b in (lo, hi)
                       for k in (-3, -1, 0, 1, 3)])
    r = np.concatenate([rng.uniform(0, 1.5, 40), np.resize(edge, 40)])
    dx = np.concatenate([r * np.cos(np.tile(angle, 2)), [lo, 0.0, hi, 0.6, -0.6]])
    dy = np.concatenate([r * np.sin(np.tile(angle, 2)), [0.0, hi, 0.0, 0.8, 0.8]])
    column, row = dx[:, None], dy[None, :]  # as goal windows' offsets are (the pairs given
    d = np.hypot(column, row)  # above on the diagonal)
    assert (hypot_within(column, row, lo, hi) == ((d >= lo) & (d <= hi))).all()


def reference_in_sight(planner, xs, ys, target):
    """Point by point, the line to `target` crosses no wall or door (Liang-Barsky clipping
    against each footprint; a line that only touches one does not cross it)."""
    house = planner.house
    barriers = planner.walls + [house.aabb_rect(b) for b in house.scene.doors.values()]
    seen = np.ones(xs.shape, dtype=bool)
    for k in np.ndindex(xs.shape):
        px, py = float(xs[k]), float(ys[k])
        for x0, y0, x1, y1 in barriers:
            lo, hi, crossed = 0.0, 1.0, True
            for p, d, a, b in ((px, target[0] - px, x0, x1), (py, target[1] - py, y0, y1)):
                if d == 0:
                    if not a < p < b:
                        crossed = False
                    continue
                t0, t1 = sorted(((a - p) / d, (b - p) / d))
                lo, hi = max(lo, t0), min(hi, t1)
            if crossed and lo < hi:
                seen[k] = False
                break
    return seen


def reference_goal_window(planner, grid, kind, name, xy):
    """`Planner.goal_window`'s cells as it defined them with np.hypot distances, plainly (the
    kinds whose bounds `hypot_within` now checks)."""
    b = planner.belief
    reach = {"person": 1.25, "door": 1.0}.get(kind)
    if kind == "object":
        o = b.obj(name)
        lo, hi = (0.42, 0.62) if o.on else (o.size[0] / 2 + 0.3, o.size[0] / 2 + 0.6)
        reach = hi
    wide = kind == "furniture" and not b.furniture(name).floor  # (its rect, not a point)
    rect = b.furniture(name).rect if wide else (*xy, *xy)
    reach = reach if reach is not None else (0.55 if wide else 0.08)
    win, xs, ys = grid.window((rect[0] - reach, rect[1] - reach, rect[2] + reach,
                               rect[3] + reach))
    xs, ys = np.broadcast_arrays(xs, ys)
    free = ~grid.blocked[win]
    if kind in ("object", "person") or wide:  # what is behind a wall or a shut door: no goal
        free &= reference_in_sight(planner, xs, ys, ((rect[0] + rect[2]) / 2,
                                                     (rect[1] + rect[3]) / 2))
    d = np.hypot(xs - xy[0], ys - xy[1])
    if kind == "object":
        ring = free & (d >= lo) & (d <= hi)
        fixed = planner.grid(ignore=tuple(planner.house.scene.objects))  # what does not move
        if o.on and not ring.any() and not (~fixed.blocked[win] & (d >= lo) & (d <= hi)).any():
            # nowhere as near as usual, and no thing on the floor to move: full stretch
            win, xs, ys = grid.window((xy[0] - STRETCH, xy[1] - STRETCH, xy[0] + STRETCH,
                                       xy[1] + STRETCH))
            xs, ys = np.broadcast_arrays(xs, ys)
            free = ~grid.blocked[win]
            d = np.hypot(xs - xy[0], ys - xy[1])
            ring = free & (d >= lo) & (d <= STRETCH)
            if not ring.any():  # farther in: in front of a side, where the base closes in
                hi = STRETCH + CLOSE_IN + grid.res
                win, xs, ys = grid.window((xy[0] - hi, xy[1] - hi, xy[0] + hi, xy[1] + hi))
                xs, ys = np.broadcast_arrays(xs, ys)
                free = ~grid.blocked[win] & reference_in_sight(planner, xs, ys, xy)
                d = np.hypot(xs - xy[0], ys - xy[1])
                x0, y0, x1, y1 = b.furniture(o.on).rect
                facing = ((xs >= x0) & (xs <= x1)) | ((ys >= y0) & (ys <= y1))
                ring = free & (d >= lo) & (d <= hi) & facing
        if o.on and ring.any():
            ring &= d <= d[ring].min() + 0.06
        return win, ring
    if kind == "person":
        return win, free & (d >= 0.75) & (d <= 1.25)
    if kind == "door":
        return win, free & (d >= 0.6) & (d <= 1.0)  # (either side: the robot is in no room)
    if b.furniture(name).floor:
        return win, free & (d <= 0.08)
    dx = np.maximum(np.maximum(rect[0] - xs, 0.0), xs - rect[2])
    dy = np.maximum(np.maximum(rect[1] - ys, 0.0), ys - rect[3])
    gap = np.hypot(dx, dy)
    ring = free & (gap >= 0.3) & (gap <= 0.55)
    facing = ring & ((dx == 0) | (dy == 0))  # in front of a side, as near as it lets the base
    return win, facing & (gap <= gap[facing].min() + 0.06) if facing.any() else ring


def test_goal_regions_are_what_their_distances_say(pybullet_robot):
    """Every object, person, door and piece of furniture of the house, at its place and at
    random points (a third of them on the grid's cell boundaries, where distances tie): the
    planner's goal cells are those its np.hypot distances say."""
    robot = pybullet_robot
    robot.reset(seed=0)
    planner, grid = robot.planner, robot.planner.grid()
    robot.set_base(-5.0, -5.0, 0.0)  # in no room: a door's region is both its sides
    rng = np.random.default_rng(11)
    try:
        for kind, name in house_targets(robot):
            if kind == "room":
                continue
            xy = robot.true_xyz(name)[:2] if kind == "object" else robot.believed_xy(kind, name)
            for k in range(6):
                if k:
                    xy = tuple(rng.uniform((1, 1), (9, 8)))
                if k % 3 == 2:
                    xy = grid.center(*grid.cell(*xy))
                (at, region), _, _ = planner.goal_window(grid, kind, name, xy)
                win, want = reference_goal_window(planner, grid, kind, name, xy)
                assert at == (win[0].start, win[1].start) and (region == want).all(), \
                    (kind, name, xy)
    finally:
        robot.reset(seed=0)

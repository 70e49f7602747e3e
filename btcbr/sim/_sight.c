/* A roadmap route's search, in C: which way through the roadmap `Roadmap.route` takes.

The definition is `Roadmap.route`'s docstring (and the plain Python reference in
tests/test_sim_grid.py): the start, and every node reached start -> node in sight -> shortest
roadmap way, tries its 1st, 2nd, 3rd, 5th, 9th, ... nearest goal ends (from the start by
distance, from a node by the distance in cells, ties by index); the shortest try in sight wins
(ties: the start first, then the nodes in order, then the nearer try), then takes its nearest
end in sight between the rank it missed and the one it saw. A line is in sight when every one
of its samples (at half a cell) lies in a free cell: the same points, by the same arithmetic,
as `Grid.line_free`. In numpy this was a few hundred small array operations a query, each
costing more than the arithmetic it does; here it is the arithmetic. Nodes are taken in the
order of a lower bound of their ways (their way there plus their distance to the ends'
bounding box), and a node is looked at only while it may still beat the best way so far.
Beside it, what a query needs before the search, in one pass each: a goal window's ring test
(`within`, as `hypot_within`) and its entry cells in the start's free area (`ends_of`); and
one line check (`segment_free`) for the tests to hold against the plain reference.
*/
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

typedef struct {
    const unsigned char *free; /* 1 where free: cell (i, j) at i * width + j */
    Py_ssize_t nx, ny, width;
    double ox, oy, res, half;
} Grid;

static int cell_free(const Grid *g, double x, double y) {
    double u = (x - g->ox) / g->res, v = (y - g->oy) / g->res;
    /* (below 0: outside, as its floor; from 0 up the floor is the truncation) */
    if (!(u >= 0 && v >= 0 && u < (double)g->nx && v < (double)g->ny)) return 0;
    return g->free[(Py_ssize_t)u * g->width + (Py_ssize_t)v] != 0;
}

static int sample_free(const Grid *g, double ax, double ay, double dx, double dy, long k,
                       long count) {
    double t = (double)k / (double)count;
    double x = dx * t, y = dy * t;  /* (as numpy: the product, then the start added) */
    x += ax;
    y += ay;
    return cell_free(g, x, y);
}

/* Every sample of the segment a-b free: a few spread along it first (most blocked segments
   fail there), then all of them. */
static int line_free(const Grid *g, double ax, double ay, double bx, double by) {
    double dx = bx - ax, dy = by - ay;
    long count = (long)(hypot(dx, dy) / g->half);
    if (count < 1) count = 1;
    for (long step = 1; step <= 8; step++)
        if (!sample_free(g, ax, ay, dx, dy, count * step / 9, count)) return 0;
    for (long k = 0; k <= count; k++)
        if (!sample_free(g, ax, ay, dx, dy, k, count)) return 0;
    return 1;
}

typedef struct {
    double d;
    Py_ssize_t e;
} Near;

static int by_distance(const void *a, const void *b) {
    const Near *p = a, *q = b;
    if (p->d != q->d) return p->d < q->d ? -1 : 1;
    return p->e < q->e ? -1 : (p->e > q->e);
}

typedef struct {
    double total;      /* a try's length; a node's step: a lower bound of the tries it makes */
    Py_ssize_t point;  /* 0: the start, v + 1: node v */
    Py_ssize_t rank;   /* a try: its rank among the point's tries; NEXT: the rank to make */
    Py_ssize_t end;    /* a try: the end it tries */
    int kind;          /* TRY, or a node's step: NODE (its first try), NEXT (its next) */
} Try;

enum { TRY = 0, NODE = 1, NEXT = 2 };

/* Shorter first; at equal lengths a node's step before any try (the tries it makes may tie),
   and among tries the earlier point, then the nearer rank: the definition's ties. */
static int before(const Try *a, const Try *b) {
    if (a->total != b->total) return a->total < b->total;
    if (a->kind != b->kind) return a->kind > b->kind;
    return a->point < b->point || (a->point == b->point && a->rank < b->rank);
}

static void push(Try *heap, Py_ssize_t *size, Try t) {
    Py_ssize_t k = (*size)++;
    while (k > 0 && before(&t, &heap[(k - 1) / 2])) {
        heap[k] = heap[(k - 1) / 2];
        k = (k - 1) / 2;
    }
    heap[k] = t;
}

static Try pop(Try *heap, Py_ssize_t *size) {
    Try top = heap[0], last = heap[--*size];
    Py_ssize_t k = 0, n = *size;
    for (;;) {
        Py_ssize_t c = 2 * k + 1;
        if (c >= n) break;
        if (c + 1 < n && before(&heap[c + 1], &heap[c])) c++;
        if (!before(&heap[c], &last)) break;
        heap[k] = heap[c];
        k = c;
    }
    if (n > 0) heap[k] = last;
    return top;
}

/* The ends by their distance in cells from cell (vi, vj), ties by index, as distinct keys:
   distance * m + index. */
static void cell_keys(const int64_t *ei, const int64_t *ej, Py_ssize_t m, int64_t vi,
                      int64_t vj, int64_t *keys) {
    for (Py_ssize_t e = 0; e < m; e++) {
        int64_t di = vi - ei[e], dj = vj - ej[e];
        keys[e] = (di * di + dj * dj) * (int64_t)m + (int64_t)e;
    }
}

/* Rearrange keys[lo..hi) so that every position in want[0..w) (ascending) holds the key a
   sort would put there, each part between two such positions holding the keys of that part
   (in some order): a quickselect that goes only where a wanted position lies; the smallest
   alone (a node's nearest end) by one scan. */
static void select_at(int64_t *keys, Py_ssize_t lo, Py_ssize_t hi, const Py_ssize_t *want,
                      Py_ssize_t w) {
    if (w == 1 && want[0] == lo && hi > lo) {
        Py_ssize_t at = lo;
        for (Py_ssize_t k = lo + 1; k < hi; k++) at = keys[k] < keys[at] ? k : at;
        int64_t t = keys[lo];
        keys[lo] = keys[at];
        keys[at] = t;
        return;
    }
    while (w > 0 && hi - lo > 1) {
        int64_t a = keys[lo], b = keys[lo + (hi - lo) / 2], c = keys[hi - 1];
        int64_t pivot = a < b ? (b < c ? b : (a < c ? c : a)) : (a < c ? a : (b < c ? c : b));
        Py_ssize_t i = lo, j = hi - 1;
        while (i <= j) { /* (keys are distinct) */
            while (keys[i] < pivot) i++;
            while (keys[j] > pivot) j--;
            if (i <= j) {
                int64_t t = keys[i];
                keys[i++] = keys[j];
                keys[j--] = t;
            }
        }
        /* [lo, j] < or = pivot <= [i, hi): positions between j and i hold the pivot */
        Py_ssize_t split = 0;
        while (split < w && want[split] <= j) split++;
        Py_ssize_t skip = split;
        while (skip < w && want[skip] < i) skip++;
        select_at(keys, lo, j + 1, want, split);
        want += skip;
        w -= skip;
        lo = i;
    }
}

static void sort_keys(int64_t *keys, Py_ssize_t n) { /* insertion: the few between two ranks */
    for (Py_ssize_t k = 1; k < n; k++) {
        int64_t v = keys[k];
        Py_ssize_t j = k;
        while (j > 0 && keys[j - 1] > v) {
            keys[j] = keys[j - 1];
            j--;
        }
        keys[j] = v;
    }
}

/* How far cell (i, j) lies from the box [i0, i1] x [j0, j1], squared, in cells: no more than
   its distance to any cell inside. */
static int64_t box_d2(int64_t i, int64_t j, int64_t i0, int64_t i1, int64_t j0, int64_t j1) {
    int64_t di = i < i0 ? i0 - i : (i > i1 ? i - i1 : 0);
    int64_t dj = j < j0 ? j0 - j : (j > j1 ? j - j1 : 0);
    return di * di + dj * dj;
}

static PyObject *route(PyObject *self, PyObject *args) {
    Py_buffer free_b, ends_b, ei_b, ej_b, nodes_b, ni_b, nj_b, dist_b;
    Grid g;
    double sx, sy;
    if (!PyArg_ParseTuple(args, "y*nnddd(dd)y*y*y*y*y*y*y*", &free_b, &g.nx, &g.ny, &g.ox,
                          &g.oy, &g.res, &sx, &sy, &ends_b, &ei_b, &ej_b, &nodes_b, &ni_b,
                          &nj_b, &dist_b))
        return NULL;
    PyObject *out = NULL;
    Near *near = NULL;
    int64_t *pool = NULL;
    double *reach = NULL;
    Py_ssize_t *first = NULL, *seen = NULL, *slot = NULL;
    Try *heap = NULL;
    Py_ssize_t m = ends_b.len / (Py_ssize_t)(2 * sizeof(double));
    Py_ssize_t n = nodes_b.len / (Py_ssize_t)(2 * sizeof(double));
    g.width = g.ny + 1;
    g.half = g.res * 0.5;
    g.free = free_b.buf;
    if (g.nx < 0 || g.ny < 0 || free_b.len < g.nx * g.width ||
        ends_b.len != m * 2 * (Py_ssize_t)sizeof(double) ||
        ei_b.len != m * (Py_ssize_t)sizeof(int64_t) || ej_b.len != ei_b.len ||
        ni_b.len != n * (Py_ssize_t)sizeof(int64_t) || nj_b.len != ni_b.len ||
        dist_b.len != n * n * (Py_ssize_t)sizeof(double)) {
        PyErr_SetString(PyExc_ValueError, "route: buffers of mismatched sizes");
        goto done;
    }
    const double *ends = ends_b.buf, *nodes = nodes_b.buf, *dist = dist_b.buf;
    const int64_t *ei = ei_b.buf, *ej = ej_b.buf, *ni = ni_b.buf, *nj = nj_b.buf;
    if (m == 0) {
        out = Py_NewRef(Py_None);
        goto done;
    }
    Py_ssize_t ranks[66], r = 0; /* 0, 1, 2, 4, 8, ... below m - 1, and m - 1 */
    ranks[r++] = 0;
    for (Py_ssize_t p = 1; p < m - 1; p *= 2) ranks[r++] = p;
    if (m > 1) ranks[r++] = m - 1;
    Py_ssize_t slots = n ? n : 1, made = 0, room = 0;
    near = PyMem_Malloc((size_t)m * sizeof(Near));
    reach = PyMem_Malloc((size_t)slots * 2 * sizeof(double));
    first = PyMem_Malloc((size_t)slots * 3 * sizeof(Py_ssize_t));
    /* (at most: the start's tries, each node's first step, a try and a step per rank) */
    heap = PyMem_Malloc((size_t)(n + 1) * (size_t)(2 * r + 1) * sizeof(Try));
    if (!near || !reach || !first || !heap) {
        PyErr_NoMemory();
        goto done;
    }
    double *leg = reach + n; /* per node: its way there, the start's line to it */
    seen = first + n;        /* the nodes in sight of the start */
    slot = seen + n;         /* per node whose tries are made: its keys' place in `pool` */
    Py_ssize_t size = 0;
    Try best = {INFINITY, -1, -1, -1, TRY};

    /* the start: its tries by distance, the nearest in sight the shortest way of all (so
       the rest are sorted only when it is not) */
    Py_ssize_t nearest = 0;
    for (Py_ssize_t e = 0; e < m; e++) {
        near[e].d = hypot(ends[2 * e] - sx, ends[2 * e + 1] - sy);
        near[e].e = e;
        if (by_distance(&near[e], &near[nearest]) < 0) nearest = e;
    }
    if (line_free(&g, sx, sy, ends[2 * nearest], ends[2 * nearest + 1])) {
        best = (Try){near[nearest].d, 0, 0, nearest, TRY};
    } else {
        qsort(near, (size_t)m, sizeof(Near), by_distance);
        for (Py_ssize_t k = 1; k < r; k++)
            push(heap, &size, (Try){near[ranks[k]].d, 0, k, near[ranks[k]].e, TRY});
        /* each node, at a lower bound of its tries: its way there (start -> the first
           node in sight that leads there shortest -> roadmap; ties: the first) plus its
           distance to the ends' bounding box (in cells: a hair below the float distance) */
        Py_ssize_t s = 0;
        for (Py_ssize_t u = 0; u < n; u++)
            if (line_free(&g, sx, sy, nodes[2 * u], nodes[2 * u + 1])) {
                leg[u] = hypot(nodes[2 * u] - sx, nodes[2 * u + 1] - sy);
                seen[s++] = u;
            }
        int64_t i0 = ei[0], i1 = ei[0], j0 = ej[0], j1 = ej[0];
        for (Py_ssize_t e = 1; e < m; e++) {
            i0 = ei[e] < i0 ? ei[e] : i0;
            i1 = ei[e] > i1 ? ei[e] : i1;
            j0 = ej[e] < j0 ? ej[e] : j0;
            j1 = ej[e] > j1 ? ej[e] : j1;
        }
        for (Py_ssize_t v = 0; v < n; v++) {
            reach[v] = INFINITY;
            first[v] = -1;
            for (Py_ssize_t k = 0; k < s; k++) {
                Py_ssize_t u = seen[k];
                double through = leg[u] + dist[u * n + v];
                if (through < reach[v]) {
                    reach[v] = through;
                    first[v] = u;
                }
            }
            if (reach[v] == INFINITY) continue;
            double d = sqrt((double)box_d2(ni[v], nj[v], i0, i1, j0, j1));
            push(heap, &size, (Try){reach[v] + d * g.res * (1 - 1e-9), v + 1, 0, 0, NODE});
        }
        /* best first: the shortest try in sight; a node's nearest try is made when its bound
           is reached, the others when that try's distance in cells is (no more than theirs):
           each before any longer try is looked at, most nodes' farther ranks never */
        while (size > 0) {
            Try t = pop(heap, &size);
            Py_ssize_t v = t.point - 1;
            if (t.kind == TRY) {
                double px = t.point ? nodes[2 * v] : sx, py = t.point ? nodes[2 * v + 1] : sy;
                if (line_free(&g, px, py, ends[2 * t.end], ends[2 * t.end + 1])) {
                    best = t;
                    break;
                }
                continue;
            }
            if (t.kind == NODE) {
                if (made == room) {
                    room = room ? 2 * room : 8;
                    int64_t *grown = PyMem_Realloc(pool, (size_t)room * (size_t)m *
                                                             sizeof(int64_t));
                    if (!grown) {
                        PyErr_NoMemory();
                        goto done;
                    }
                    pool = grown;
                }
                slot[v] = made++;
                cell_keys(ei, ej, m, ni[v], nj[v], pool + slot[v] * m);
            }
            /* NODE: its nearest end's try, and a step at that distance for the rest; NEXT:
               the rest, all ranks in one select */
            int64_t *keys = pool + slot[v] * m;
            Py_ssize_t q = t.rank, to = t.kind == NODE ? 1 : r;
            select_at(keys, q, m, ranks + q, to - q);
            for (; q < to; q++) {
                Py_ssize_t e = (Py_ssize_t)(keys[ranks[q]] % (int64_t)m);
                push(heap, &size,
                     (Try){reach[v] + hypot(nodes[2 * v] - ends[2 * e],
                                            nodes[2 * v + 1] - ends[2 * e + 1]),
                           t.point, q, e, TRY});
            }
            if (t.kind == NODE && r > 1)
                push(heap, &size,
                     (Try){reach[v] + sqrt((double)(keys[0] / (int64_t)m)) * g.res * (1 - 1e-9),
                           t.point, 1, 0, NEXT});
        }
    }
    if (best.point < 0) {
        out = Py_NewRef(Py_None);
        goto done;
    }
    /* the winner's end: its nearest in sight between the rank it missed and the one it saw
       (a node's keys hold them between those two ranks' places, which are made) */
    double px = sx, py = sy;
    Py_ssize_t end = best.end, via = -1;
    if (best.rank > 0) {
        Py_ssize_t from = ranks[best.rank - 1] + 1, to = ranks[best.rank];
        for (Py_ssize_t k = from; k < to; k++) {
            Py_ssize_t e;
            if (best.point == 0) {
                e = near[k].e;
            } else {
                int64_t *keys = pool + slot[best.point - 1] * m;
                if (k == from) sort_keys(keys + from, to - from);
                e = (Py_ssize_t)(keys[k] % (int64_t)m);
                px = nodes[2 * (best.point - 1)];
                py = nodes[2 * (best.point - 1) + 1];
            }
            if (line_free(&g, px, py, ends[2 * e], ends[2 * e + 1])) {
                end = e;
                break;
            }
        }
    }
    if (best.point > 0) via = first[best.point - 1];
    out = Py_BuildValue("nnn", best.point, end, via);
done:
    PyMem_Free(near);
    PyMem_Free(pool);
    PyMem_Free(reach);
    PyMem_Free(first);
    PyMem_Free(heap);
    PyBuffer_Release(&free_b);
    PyBuffer_Release(&ends_b);
    PyBuffer_Release(&ei_b);
    PyBuffer_Release(&ej_b);
    PyBuffer_Release(&nodes_b);
    PyBuffer_Release(&ni_b);
    PyBuffer_Release(&nj_b);
    PyBuffer_Release(&dist_b);
    return out;
}

/* The goal cells a way from outside reaches first (beside a non-goal cell, 4-neighbours;
   those on the window's border always) in the start's free area: `entry_cells` of a window
   `goals` (h x w, its first cell (ai, aj) of the grid) whose `labels` (the grid's
   `areas()`, ny a row) are `label`, in order (i, then j): their centres and cells. */
static PyObject *ends_of(PyObject *self, PyObject *args) {
    Py_buffer goals_b, labels_b;
    Py_ssize_t h, w, ai, aj, ny;
    long long label;
    double ox, oy, res;
    if (!PyArg_ParseTuple(args, "y*nnnny*nLddd", &goals_b, &h, &w, &ai, &aj, &labels_b, &ny,
                          &label, &ox, &oy, &res))
        return NULL;
    PyObject *out = NULL, *ends = NULL, *ei = NULL, *ej = NULL;
    if (h < 0 || w < 0 || ai < 0 || aj < 0 || goals_b.len != h * w ||
        labels_b.len < ((ai + h - 1) * ny + aj + w) * (Py_ssize_t)sizeof(int64_t) ||
        aj + w > ny) {
        PyErr_SetString(PyExc_ValueError, "ends_of: buffers of mismatched sizes");
        goto done;
    }
    const unsigned char *goal = goals_b.buf;
    const int64_t *labels = labels_b.buf;
    Py_ssize_t m = 0;
    for (int pass = 0; pass < 2; pass++) { /* count, then fill */
        double *xy = ends ? (double *)PyBytes_AS_STRING(ends) : NULL;
        int64_t *ci = ei ? (int64_t *)PyBytes_AS_STRING(ei) : NULL;
        int64_t *cj = ej ? (int64_t *)PyBytes_AS_STRING(ej) : NULL;
        Py_ssize_t k = 0;
        for (Py_ssize_t i = 0; i < h; i++)
            for (Py_ssize_t j = 0; j < w; j++) {
                const unsigned char *c = goal + i * w + j;
                if (!*c) continue;
                if (i > 0 && i < h - 1 && j > 0 && j < w - 1 && c[-1] && c[1] && c[-w] && c[w])
                    continue; /* inside the goal set */
                if (labels[(ai + i) * ny + aj + j] != label) continue;
                if (pass) {
                    ci[k] = ai + i;
                    cj[k] = aj + j;
                    xy[2 * k] = ox + ((double)(ai + i) + 0.5) * res;
                    xy[2 * k + 1] = oy + ((double)(aj + j) + 0.5) * res;
                }
                k++;
            }
        if (!pass) {
            m = k;
            ends = PyBytes_FromStringAndSize(NULL, m * 2 * (Py_ssize_t)sizeof(double));
            ei = PyBytes_FromStringAndSize(NULL, m * (Py_ssize_t)sizeof(int64_t));
            ej = PyBytes_FromStringAndSize(NULL, m * (Py_ssize_t)sizeof(int64_t));
            if (!ends || !ei || !ej) goto done;
        }
    }
    out = PyTuple_Pack(3, ends, ei, ej);
done:
    Py_XDECREF(ends);
    Py_XDECREF(ei);
    Py_XDECREF(ej);
    PyBuffer_Release(&goals_b);
    PyBuffer_Release(&labels_b);
    return out;
}

/* `lo <= hypot(dx[i], dy[j]) <= hi` for every i, j into out (h x w, row i): the squared
   distance decides every cell but those within a hair (a billionth) of a bound, which hypot
   decides (numpy's np.hypot is this libm hypot). */
static PyObject *within(PyObject *self, PyObject *args) {
    Py_buffer dx_b, dy_b, out_b;
    double lo, hi;
    if (!PyArg_ParseTuple(args, "y*y*ddw*", &dx_b, &dy_b, &lo, &hi, &out_b)) return NULL;
    Py_ssize_t h = dx_b.len / (Py_ssize_t)sizeof(double), w = dy_b.len / (Py_ssize_t)sizeof(double);
    PyObject *out = NULL;
    if (dx_b.len != h * (Py_ssize_t)sizeof(double) || dy_b.len != w * (Py_ssize_t)sizeof(double) ||
        out_b.len != h * w) {
        PyErr_SetString(PyExc_ValueError, "within: buffers of mismatched sizes");
        goto done;
    }
    const double *dx = dx_b.buf, *dy = dy_b.buf;
    unsigned char *cell = out_b.buf;
    double lo2 = lo * lo, hi2 = hi * hi;
    double in_lo = lo2 * (1 + 1e-9), in_hi = hi2 * (1 - 1e-9);
    double out_lo = lo2 * (1 - 1e-9), out_hi = hi2 * (1 + 1e-9);
    for (Py_ssize_t i = 0; i < h; i++)
        for (Py_ssize_t j = 0; j < w; j++) {
            double d2 = dx[i] * dx[i] + dy[j] * dy[j];
            unsigned char yes = d2 > in_lo && d2 < in_hi;
            if (!yes && d2 >= out_lo && d2 <= out_hi) {
                double d = hypot(dx[i], dy[j]);
                yes = d >= lo && d <= hi;
            }
            cell[i * w + j] = yes;
        }
    out = Py_NewRef(Py_None);
done:
    PyBuffer_Release(&dx_b);
    PyBuffer_Release(&dy_b);
    PyBuffer_Release(&out_b);
    return out;
}

static PyObject *segment_free(PyObject *self, PyObject *args) {
    Py_buffer free_b;
    Grid g;
    double ax, ay, bx, by;
    if (!PyArg_ParseTuple(args, "y*nnddd(dd)(dd)", &free_b, &g.nx, &g.ny, &g.ox, &g.oy, &g.res,
                          &ax, &ay, &bx, &by))
        return NULL;
    g.width = g.ny + 1;
    g.half = g.res * 0.5;
    g.free = free_b.buf;
    PyObject *out = NULL;
    if (g.nx < 0 || g.ny < 0 || free_b.len < g.nx * g.width)
        PyErr_SetString(PyExc_ValueError, "segment_free: buffers of mismatched sizes");
    else
        out = PyBool_FromLong(line_free(&g, ax, ay, bx, by));
    PyBuffer_Release(&free_b);
    return out;
}

static PyMethodDef methods[] = {
    {"route", route, METH_VARARGS,
     "route(free, nx, ny, ox, oy, res, start, ends, ei, ej, nodes, ni, nj, dist) -> "
     "(point, end, first) or None: the way `Roadmap.route` takes (point 0: from the start, "
     "v + 1: through node v, reached from the start by node `first`)."},
    {"segment_free", segment_free, METH_VARARGS,
     "segment_free(free, nx, ny, ox, oy, res, a, b) -> bool: every sample of a-b (at half a "
     "cell) in a free cell, as route sees it."},
    {"within", within, METH_VARARGS,
     "within(dx, dy, lo, hi, out): out[i, j] = lo <= hypot(dx[i], dy[j]) <= hi (float64 dx, "
     "dy; out h x w bools, written)."},
    {"ends_of", ends_of, METH_VARARGS,
     "ends_of(goals, h, w, ai, aj, labels, ny, label, ox, oy, res) -> (ends, ei, ej): the "
     "entry cells of a goal window in one free area, as buffers for route."},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_sight",
                                    "A roadmap route's search (see _sight.c).", -1, methods};

PyMODINIT_FUNC PyInit__sight(void) { return PyModule_Create(&module); }

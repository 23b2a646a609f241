"""A cell grid for neighbour candidates, built from Warp kernels and a radix sort.

Why not ``wp.HashGrid``: a step builds several grids (the stress->motion and motion->stress
lists, the hourglass pairs, contact), and in Warp 1.19 every ``HashGrid.build`` recorded
into one CUDA graph updates the grid's device descriptor by a host-to-device copy from a
single static host variable per scalar type. On replay all those copies read that variable
as the last build of the capture left it, so every grid but the last is queried through the
last grid's descriptor: its cell size, its points and its previous-step sorting. Candidates
are then silently missed on the GPU (the CPU replays builds in order and is unaffected).
This grid keeps its state in ordinary arrays passed to the query kernels by value, so a
captured build is replayed exactly, on every device.

Layout: space is cut into cubic cells of width ``1 / inv_width`` [cm], a cell's integer
coordinates are wrapped into ``dims`` (a periodic table: cells far apart may share a slot,
which only adds candidates, since every candidate gets an exact distance test). Each point
``i`` gets the key ``slot * groups + group[i]`` (``group``: the body index, so a query can
ask for one body's points only); a stable radix sort by key makes each key's points a
contiguous range ``[cell_start[key], cell_end[key])`` of ``sorted_ids``, in increasing index
order. Memory: ``2 n`` keys and ids for the sort plus two tables of ``prod(dims) * groups``
int32; a build first empties only the entries the previous build filled.

A query visits the slots of the cells overlapping ``[p - r, p + r]`` (at most one pass per
axis, so a wrapped axis is never visited twice) and, in each, the range of one group: the box
of cells is ``[query_low, query_high]``, its ``query_cell_count`` cells are numbered x fastest,
then y, then z, and ``query_cell_key`` gives the table entry of the ``c``-th cell and a group,
whose points are ``sorted_ids[cell_start[key]:cell_end[key]]`` (:func:`row_base` /
:func:`row_key` are the same visit written as three loops with the row's slot hoisted).
"""

import warp as wp

from .guards import halted

# Cell coordinates are clamped to +-2^29 so that far-away or non-finite positions (which the
# guards report) cannot overflow the integer arithmetic: the difference of two coordinates
# (2^30 at most) and a coordinate plus the table size both fit in int32.
COORD_LIMIT = wp.constant(wp.float64(536870912.0))


@wp.struct
class CellGrid:
    """A built grid as the query kernels see it (arrays by reference, sizes by value)."""

    inv_width: wp.float64
    dims: wp.vec3i
    groups: int
    cell_start: wp.array(dtype=wp.int32)
    cell_end: wp.array(dtype=wp.int32)
    sorted_ids: wp.array(dtype=wp.int32)
    #: the simulation's fault record (:mod:`.guards`): once ``fault[0]`` is set, builds and
    #: queries of this grid do nothing (the replayed steps after a fault must not index
    #: anything from a blown-up state)
    fault: wp.array(dtype=wp.int32)


@wp.func
def cell_coord(x: wp.float64, inv_width: wp.float64) -> int:
    """Integer cell coordinate of ``x`` [cm] (floor, clamped; NaN maps to 0)."""
    c = wp.floor(x * inv_width)
    if not (c == c):
        return 0
    return int(wp.clamp(c, -COORD_LIMIT, COORD_LIMIT))


@wp.func
def wrap(c: int, n: int) -> int:
    m = c % n
    if m < 0:
        m += n
    return m


@wp.func
def row_base(grid: CellGrid, cy: int, cz: int) -> int:
    """Table slot of cell (0, cy, cz): hoisted out of the innermost query loop."""
    return grid.dims[0] * (wrap(cy, grid.dims[1]) + grid.dims[1] * wrap(cz, grid.dims[2]))


@wp.func
def row_key(grid: CellGrid, base: int, cx: int, group: int) -> int:
    """Table entry of cell (cx, cy, cz) and one group, from its row's ``row_base``; a group
    outside ``[0, groups)`` is clamped, so the entry is always inside the table."""
    return (base + wrap(cx, grid.dims[0])) * grid.groups + wp.clamp(group, 0, grid.groups - 1)


@wp.func
def cell_key(grid: CellGrid, cx: int, cy: int, cz: int, group: int) -> int:
    """Table entry of cell (cx, cy, cz) and one group."""
    return row_key(grid, row_base(grid, cy, cz), cx, group)


@wp.func
def query_low(grid: CellGrid, p: wp.vec3d, radius: wp.float64) -> wp.vec3i:
    """Lowest cell coordinates a query of ``radius`` [cm] around ``p`` [cm] visits."""
    return wp.vec3i(cell_coord(p[0] - radius, grid.inv_width), cell_coord(p[1] - radius, grid.inv_width),
                    cell_coord(p[2] - radius, grid.inv_width))


@wp.func
def query_high(grid: CellGrid, p: wp.vec3d, radius: wp.float64, low: wp.vec3i) -> wp.vec3i:
    """Highest cell coordinates to visit: at most ``dims[k]`` cells along each axis, so a
    wrapped axis (or an unused one, ``dims = 1``) is visited once."""
    out = wp.vec3i(0, 0, 0)
    for k in range(3):
        hi = cell_coord(p[k] + radius, grid.inv_width)
        # (no overflow: both coordinates are within +-2^29) a huge radius (a blown-up spacing)
        # then costs one pass over the table, never a loop of 2^31 cells
        if hi - low[k] >= grid.dims[k]:
            hi = low[k] + grid.dims[k] - 1
        if hi < low[k]:  # a non-finite radius
            hi = low[k]
        out[k] = hi
    return out


@wp.func
def query_cell_count(low: wp.vec3i, high: wp.vec3i) -> int:
    """Number of cells of the box ``[low, high]`` (``high >= low``, from :func:`query_high`)."""
    return (high[0] - low[0] + 1) * (high[1] - low[1] + 1) * (high[2] - low[2] + 1)


@wp.func
def query_cell_key(grid: CellGrid, low: wp.vec3i, high: wp.vec3i, c: int, group: int) -> int:
    """Table entry of the ``c``-th cell of the box ``[low, high]`` (x fastest, then y, then z:
    the order of three nested loops over z, y, x) and one group."""
    nx = high[0] - low[0] + 1
    ny = high[1] - low[1] + 1
    return cell_key(grid, low[0] + c % nx, low[1] + (c // nx) % ny, low[2] + c // (nx * ny), group)


@wp.kernel
def cell_grid_keys(positions: wp.array(dtype=wp.vec3d), group: wp.array(dtype=wp.int32), grid: CellGrid,
                   keys: wp.array(dtype=wp.int32), ids: wp.array(dtype=wp.int32)):
    """keys[i] = table entry of point i's cell and group; ids[i] = i (sorted along).
    After a fault (:func:`.guards.halted`) the previous build's sorted keys and ids stay, so
    the sort that follows keeps them and the tables stay consistent."""
    i = wp.tid()
    if halted(grid.fault):
        return
    p = positions[i]
    keys[i] = cell_key(grid, cell_coord(p[0], grid.inv_width), cell_coord(p[1], grid.inv_width),
                       cell_coord(p[2], grid.inv_width), group[i])
    ids[i] = i


@wp.kernel
def cell_grid_clear_keys(keys: wp.array(dtype=wp.int32), grid: CellGrid):
    """Empty the table entries of the previous build's (sorted) keys: O(points), not O(cells).
    Threads sharing a key all write the same zero."""
    i = wp.tid()
    if halted(grid.fault):
        return
    k = keys[i]
    grid.cell_start[k] = 0
    grid.cell_end[k] = 0


@wp.kernel
def cell_grid_ranges(keys: wp.array(dtype=wp.int32), count: int, grid: CellGrid):
    """After the sort: the first and one-past-last sorted position of each key present
    (each entry is written by exactly one thread: the one at the range's edge)."""
    i = wp.tid()
    if halted(grid.fault):
        return
    k = keys[i]
    if i == 0:
        grid.cell_start[k] = 0
    elif keys[i - 1] != k:
        grid.cell_start[k] = i
    if i == count - 1:
        grid.cell_end[k] = count
    elif keys[i + 1] != k:
        grid.cell_end[k] = i + 1

"""Neighbour lists: hash-grid candidates turned into fixed-capacity lists.

Each query particle ``i`` (for example a motion particle) finds the source particles ``j``
(for example stress particles) within its own support radius ``R_i = radius_scale_i * h_i``.
Candidates come from a cell grid (:mod:`.cell_grid`) built over the source positions, grouped
by body so that two bodies never mix in one fit (they meet only through contact); the exact
distance test is done here in float64.

Storage is ELL-style: row ``i`` of ``neighbors`` (shape ``(n_query, capacity)``) holds the
first ``min(count[i], capacity)`` neighbour entries, sorted: an entry packs the neighbour
index and a mirror code for images in reflecting planes (:mod:`.mirror`; code 0 and the
entry equals ``index << 6`` when a scene has no planes). Sorting makes every
later sum over a list independent of the order in which the hash grid returned candidates,
so results are deterministic and identical across devices and grid cell sizes.

``count[i]`` is the *true* number of neighbours: when it exceeds the capacity the list is
incomplete, ``overflow[overflow_slot]`` is set to the largest count seen (the time-step
kernel then freezes the clock), and the host grows the
capacity and redoes the step. Nothing is dropped silently.

Bounds: a row is written only at slots ``0 <= k < capacity``, and the running count saturates
at ``COUNT_LIMIT`` (a blown-up support radius can make every source a candidate of every
visited cell; an int32 count that wrapped negative would otherwise pass the capacity test and
write before the row). After a fault (:func:`.guards.halted`) the builds and refreshes leave
the previous lists as they are.
"""

import warp as wp

from .cell_grid import CellGrid, query_cell_count, query_cell_key, query_high, query_low
from .guards import halted
from .mirror import MirrorPlanes, entry_code, entry_index, is_own_image, make_entry, mirror_code, reflect_point
from .views import Csr, Points, Rows

#: a count never grows past this (well above any capacity; far below the int32 limit)
COUNT_LIMIT = wp.constant(1 << 30)


@wp.func
def count_one_more(n: int) -> int:
    """``n + 1``, saturating at ``COUNT_LIMIT``."""
    if n < COUNT_LIMIT:
        return n + 1
    return n


@wp.func
def insert_sorted(neighbors: wp.array2d(dtype=wp.int32), i: int, n: int, entry: int):
    """Insert ``entry`` into row ``i`` of ``neighbors``, sorted, holding ``n`` entries; nothing
    once the row is full (the caller counts on, so the host sees the overflow)."""
    if n < neighbors.shape[1]:
        # slot k - 1 is read only while k > 0
        k = n
        while k > 0:
            if neighbors[i, k - 1] <= entry:
                break
            neighbors[i, k] = neighbors[i, k - 1]
            k -= 1
        neighbors[i, k] = entry


@wp.kernel
def build_neighbor_lists(grid: CellGrid, query: Points, source: Points, planes: MirrorPlanes, out: Rows,
                         overflow: wp.array(dtype=wp.int32), overflow_slot: int):
    """One thread per query particle; gather-only (writes its own row).

    Entries are ``make_entry(j, code)`` (:mod:`.mirror`): source ``j`` itself (code 0) or its
    mirror image in the reflecting planes of ``code``, found by querying the grid at the
    mirrored query position (a reflection is its own inverse). A source lying on a plane is
    its own image there and is not listed twice.
    """
    i = wp.tid()
    if halted(grid.fault):
        return
    capacity = out.neighbors.shape[1]
    p = query.positions[i]
    radius = query.radius_scale[i] * query.spacing[i]
    r2 = radius * radius
    n = int(0)
    for option in range(27):
        code = mirror_code(p, radius, option, planes)
        if code >= 0:
            image = reflect_point(p, code, planes)
            # the grid is grouped by body: particles only ever see their own body's particles
            group = query.body[i]
            lo = query_low(grid, image, radius)
            hi = query_high(grid, image, radius, lo)
            for c in range(query_cell_count(lo, hi)):
                key = query_cell_key(grid, lo, hi, c, group)
                for slot in range(grid.cell_start[key], grid.cell_end[key]):
                    j = grid.sorted_ids[slot]
                    xj = source.positions[j]
                    d = xj - image
                    if wp.dot(d, d) <= r2:
                        if code == 0 or not is_own_image(xj, code, planes, wp.float64(1.0e-9) * source.spacing[j]):
                            insert_sorted(out.neighbors, i, n, make_entry(j, code))
                            n = count_one_more(n)
    close_row(out.count, overflow, overflow_slot, i, n, capacity)


@wp.kernel
def transpose_keys(rows: Rows, n_targets: int, keys: wp.array(dtype=wp.int32), values: wp.array(dtype=wp.int32)):
    """Flatten list slots to (neighbour, owner) pairs; empty slots get the key ``n_targets``.

    The key is the neighbour's index, the value the owner's entry ``make_entry(i, code)``
    with the mirror code of the slot (which image of the neighbour the owner sees). After a
    stable sort by key, the owners of each neighbour are contiguous and in increasing
    order, so the transposed list is exact and deterministic.
    """
    i, k = wp.tid()
    capacity = rows.neighbors.shape[1]
    slot = i * capacity + k
    values[slot] = make_entry(i, 0)
    if k < wp.min(rows.count[i], capacity):
        entry = rows.neighbors[i, k]
        keys[slot] = entry_index(entry)
        values[slot] = make_entry(i, entry_code(entry))
    else:
        keys[slot] = n_targets


@wp.kernel
def transpose_offsets(keys: wp.array(dtype=wp.int32), n_pairs: int, offsets: wp.array(dtype=wp.int32)):
    """offsets[a] = first position of key a in the sorted keys (binary search; a = 0..n)."""
    a = wp.tid()
    lo = int(0)
    hi = n_pairs
    while lo < hi:
        mid = (lo + hi) // 2
        if keys[mid] < a:
            lo = mid + 1
        else:
            hi = mid
    offsets[a] = lo


@wp.func
def insert_unique(neighbors: wp.array2d(dtype=wp.int32), i: int, n: int, entry: int) -> int:
    """Insert ``entry`` into the sorted row ``i`` holding ``n`` entries (``n`` may exceed the
    capacity); returns the new count. An entry already in the row is not inserted again.

    While the row has room the count is exact; once it is full an entry not found among the
    stored ones is counted as new, so after an overflow the count is an upper bound (the
    host only needs a count larger than the capacity to grow the lists).
    """
    capacity = neighbors.shape[1]
    stored = wp.min(n, capacity)
    # binary search for the first stored entry >= entry
    lo = int(0)
    hi = stored
    while lo < hi:
        mid = (lo + hi) // 2
        if neighbors[i, mid] < entry:
            lo = mid + 1
        else:
            hi = mid
    if lo < stored:
        if neighbors[i, lo] == entry:
            return n
    if n < capacity:
        k = n
        while k > lo:
            neighbors[i, k] = neighbors[i, k - 1]
            k -= 1
        neighbors[i, lo] = entry
    return count_one_more(n)


@wp.func
def open_mirror_options(p: wp.vec3d, radius: wp.float64, planes: MirrorPlanes) -> int:
    """Bit ``option`` (0..26, as in :func:`build_neighbor_lists`) set when that combination of
    reflections can bring a neighbour within ``radius`` of ``p``; bit 0 (no reflection) always."""
    mask = int(0)
    for option in range(27):
        if mirror_code(p, radius, option, planes) >= 0:
            mask = mask | (1 << option)
    return mask


@wp.func
def query_row(query: Points, i: int, planes: MirrorPlanes):
    """Query particle ``i``'s position [cm], search radius [cm] and open mirror options."""
    p = query.positions[i]
    radius = query.radius_scale[i] * query.spacing[i]
    return p, radius, open_mirror_options(p, radius, planes)


@wp.func
def add_candidate(j: int, p: wp.vec3d, radius: wp.float64, options: int, source: Points, planes: MirrorPlanes,
                  neighbors: wp.array2d(dtype=wp.int32), i: int, n: int) -> int:
    """The exact test of :func:`build_neighbor_lists` for one candidate source ``j`` and every
    open mirror image of the query (same arithmetic, so the same entries); returns the count."""
    r2 = radius * radius
    xj = source.positions[j]
    m = options
    option = int(0)
    while m != 0:
        if (m & 1) == 1:
            code = mirror_code(p, radius, option, planes)  # an open option: never -1
            image = reflect_point(p, code, planes)
            d = xj - image
            if wp.dot(d, d) <= r2:
                if code == 0 or not is_own_image(xj, code, planes, wp.float64(1.0e-9) * source.spacing[j]):
                    n = insert_unique(neighbors, i, n, make_entry(j, code))
        m = m >> 1
        option += 1
    return n


@wp.func
def hop_is_near(x: wp.vec3d, y: wp.vec3d, code: int, planes: MirrorPlanes, reach2: wp.float64) -> bool:
    """Whether a list pair (``x`` and the image ``code`` of ``y``) is closer than sqrt(reach2)."""
    d = reflect_point(y, code, planes) - x
    return wp.dot(d, d) <= reach2


@wp.func
def hop_kept(hop_reach: wp.float64, x: wp.vec3d, y: wp.vec3d, code: int, planes: MirrorPlanes,
             reach2: wp.float64) -> bool:
    """Whether a refresh follows the hop from ``x`` to the image ``code`` of ``y``: always when
    ``hop_reach <= 0`` (the seed's full hops), else when :func:`hop_is_near`."""
    if hop_reach > wp.float64(0.0):
        return hop_is_near(x, y, code, planes, reach2)
    return True


@wp.func
def add_row_candidates(rows: Rows, b: int, p: wp.vec3d, radius: wp.float64, options: int, source: Points,
                       planes: MirrorPlanes, neighbors: wp.array2d(dtype=wp.int32), i: int, n: int) -> int:
    """:func:`add_candidate` for every source listed in row ``b`` of ``rows`` (its stored
    entries); returns the count of row ``i``."""
    stored = wp.min(rows.count[b], rows.neighbors.shape[1])
    for k in range(stored):
        n = add_candidate(entry_index(rows.neighbors[b, k]), p, radius, options, source, planes, neighbors, i, n)
    return n


@wp.func
def close_row(count: wp.array(dtype=wp.int32), overflow: wp.array(dtype=wp.int32), overflow_slot: int, i: int,
              n: int, capacity: int):
    """Store the true count ``n`` of row ``i``; past the capacity, raise ``overflow[overflow_slot]``
    to it (a benign race: every writer stores a value > capacity, and the host only asks whether it
    is larger than the capacity and grows to the largest count it sees)."""
    count[i] = n
    if n > capacity:
        wp.atomic_max(overflow, overflow_slot, n)


@wp.kernel
def refresh_lists(previous: Rows, partner: Rows, partner_csr: Csr, transposed: int, query: Points, source: Points,
                  planes: MirrorPlanes, hop_reach: wp.float64, out: Rows, overflow: wp.array(dtype=wp.int32),
                  overflow_slot: int, fault: wp.array(dtype=wp.int32)):
    """The seed's candidate refresh.

    Candidates of query ``i`` are the neighbours of the neighbours of the neighbours in the
    previous lists: ``j in previous[b]`` for ``b in partner[a]`` for ``a in previous[i]``,
    where ``partner`` maps the source set back to the query set (the motion->stress lists
    for stress->motion lists, the list itself for a motion->motion relation). Each candidate
    gets the exact test of :func:`build_neighbor_lists`, so the lists are the same as long as
    every new neighbour was within three hops (particles move far less than a spacing per
    step). Mirror codes are dropped along the hops and all open images re-tested at the end.
    Writes ``out`` (not ``previous``: other threads read it).

    ``hop_reach > 0`` keeps only the first two hops' pairs closer than ``hop_reach * h_i``
    [cm] (at the current positions, images included): the third hop then unions the previous
    lists of the query particles near ``i`` only, instead of all within two support radii,
    which in 3D cuts the candidates from about 1e4-1e6 to about 1e3. ``hop_reach <= 0``: all
    three hops in full (the seed's definition).

    The middle hop is ``partner`` (rows) when ``transposed`` is 0, ``partner_csr`` (the exact
    transpose of ``previous``, :func:`transpose_offsets`) when it is 1; the other is not read.
    """
    i = wp.tid()
    if halted(fault):
        return
    p, radius, options = query_row(query, i, planes)
    capacity = out.neighbors.shape[1]
    n = int(0)
    reach2 = hop_reach * hop_reach * query.spacing[i] * query.spacing[i]
    n1 = wp.min(previous.count[i], previous.neighbors.shape[1])
    for k1 in range(n1):
        a = entry_index(previous.neighbors[i, k1])
        if not hop_kept(hop_reach, p, source.positions[a], entry_code(previous.neighbors[i, k1]), planes, reach2):
            continue
        lo = int(0)
        hi = int(0)
        if transposed != 0:
            lo = partner_csr.offsets[a]
            hi = partner_csr.offsets[a + 1]
        else:
            hi = wp.min(partner.count[a], partner.neighbors.shape[1])
        for k2 in range(lo, hi):
            middle = int(0)
            if transposed != 0:
                middle = partner_csr.values[k2]
            else:
                middle = partner.neighbors[a, k2]
            b = entry_index(middle)
            if hop_kept(hop_reach, source.positions[a], query.positions[b], entry_code(middle), planes, reach2):
                n = add_row_candidates(previous, b, p, radius, options, source, planes, out.neighbors, i, n)
    close_row(out.count, overflow, overflow_slot, i, n, capacity)


@wp.kernel
def refresh_add_bridged(owners: Csr, bridge: Rows, query: Points, source: Points, planes: MirrorPlanes, out: Rows,
                        overflow: wp.array(dtype=wp.int32), overflow_slot: int, fault: wp.array(dtype=wp.int32)):
    """Adds to refreshed motion->motion lists the candidates that share a stress particle with
    the query: ``j in bridge[s]`` (the current stress->motion lists) for every ``s`` listing
    ``i`` (their exact transpose ``owners``), with the exact test of :func:`build_neighbor_lists`.

    The three hops of :func:`refresh_lists` over the pair lists alone cannot bring back
    neighbours to a particle whose list held only itself (and its images) in the previous
    step, as the corner particle of a converging flow can for a few steps; the stress lists
    still connect it to the particles around it."""
    i = wp.tid()
    if halted(fault):
        return
    p, radius, options = query_row(query, i, planes)
    capacity = out.neighbors.shape[1]
    n = out.count[i]
    for k1 in range(owners.offsets[i], owners.offsets[i + 1]):
        s = entry_index(owners.values[k1])
        n = add_row_candidates(bridge, s, p, radius, options, source, planes, out.neighbors, i, n)
    close_row(out.count, overflow, overflow_slot, i, n, capacity)


@wp.kernel
def count_neighbors(grid: wp.uint64, positions: wp.array(dtype=wp.vec3d), radius: wp.array(dtype=wp.float64),
                    count: wp.array(dtype=wp.int32)):
    """Benchmark floor: the number of points within ``radius[i]`` [cm] of point ``i`` (itself
    included), from a hash grid over the same points. No lists, no mirror images."""
    i = wp.tid()
    p = positions[i]
    r2 = radius[i] * radius[i]
    query = wp.hash_grid_query(grid, p, radius[i])
    n = int(0)
    j = int(0)
    while wp.hash_grid_query_next(query, j):
        d = positions[j] - p
        if wp.dot(d, d) <= r2:
            n += 1
    count[i] = n

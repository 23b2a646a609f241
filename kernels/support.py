"""A neighbour support that follows the deformation: stretch tracking and elliptical search.

Why: each stress particle's spacing ``h`` follows the in-plane *area* (volume in 3D) of its
neighbourhood, ``h = h0 det(B)^(1/(2 dim))``, and its support is the circle (sphere) of
radius ``radius_scale h``. Under a strongly anisotropic stretch that circle no longer reaches
the neighbours along the stretched direction. At the axis of the copper Taylor bar's face
the material is stretched 2.5 times radially and compressed 8 times axially by 20 us, so
``h`` drops to 0.6 h0 and the support radius (2 h = 1.25 h0) falls short of the next column
of motion particles (1.27 h0 away): the fit keeps two collinear neighbours, the moment
matrix is singular and the time step collapses (docs/taylor_copper.md).

What (the idea of adaptive, tensor-smoothing-length SPH, Owen et al. 1998, ApJS 116, 155,
applied to the search only): every stress particle carries the in-plane left Cauchy-Green
tensor of its neighbourhood, ``B = F F^T``, integrated with the same per-step map
``F = I + dt L`` (used block of the velocity gradient, hoop rates excluded) as the density
and the spacing::

    B^{n+1} = (I + dt L) B^n (I + dt L)^T,    B^0 = I

and a source particle ``j`` is a neighbour of ``i`` when it lies within the circle of
radius ``R = radius_scale h`` *or* within the deformed reference circle, the ellipse

    d^T Bhat^-1 d <= R^2,    Bhat = B / det(B)^(1/dim)   (unit determinant),

whose semi-axes are ``R`` times the principal stretches over their geometric mean, i.e.
``radius_scale h0`` times the stretches: the neighbours a particle had in the reference
lattice stay neighbours however the material is stretched, and the circle keeps every
neighbour the isotropic search finds. ``Bhat`` is used only to select neighbours: the MLS
weights, the spacing, the time step and the viscosity length are unchanged. The ellipse's
long semi-axis is capped at ``stretch_limit R``. A rigid rotation leaves the principal
stretches, and so the selection, unchanged (``B = R U^2 R^T``).
"""

import warp as wp

from .cell_grid import CellGrid, query_cell_count, query_cell_key, query_high, query_low
from .mirror import MirrorPlanes, is_own_image, make_entry, mirror_code, reflect_point, reflect_vector
from .mls import symmetric_eigen
from .neighbors import close_row, insert_sorted
from .views import Points, Rows


@wp.func
def scaled_block(m: wp.mat33d, scale: wp.float64, dim: int) -> wp.mat33d:
    """The identity with its used block (rows and columns ``< dim``) replaced by ``scale m``."""
    out = wp.identity(n=3, dtype=wp.float64)
    for k in range(3):
        for l in range(3):
            if k < dim and l < dim:
                out[k, l] = scale * m[k, l]
    return out


@wp.func
def unit_stretch(b: wp.mat33d, dim: int) -> wp.mat33d:
    """``B / det(B)^(1/dim)`` on the used block (identity elsewhere); identity if det <= 0."""
    det = wp.float64(1.0)
    if dim == 1:
        det = b[0, 0]
    elif dim == 2:
        det = b[0, 0] * b[1, 1] - b[0, 1] * b[1, 0]
    else:
        det = wp.determinant(b)
    if det > wp.float64(1.0e-300):
        return scaled_block(b, wp.float64(1.0) / wp.pow(det, wp.float64(1.0) / wp.float64(dim)), dim)
    return wp.identity(n=3, dtype=wp.float64)


@wp.func
def largest_eigenvalue(a: wp.mat33d, dim: int) -> wp.float64:
    """Largest eigenvalue of the used block of a symmetric matrix."""
    if dim == 1:
        return a[0, 0]
    if dim == 2:
        half_trace = wp.float64(0.5) * (a[0, 0] + a[1, 1])
        det = a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]
        return half_trace + wp.sqrt(wp.max(half_trace * half_trace - det, wp.float64(0.0)))
    values, vectors = symmetric_eigen(a)
    return wp.max(values[0], wp.max(values[1], values[2]))


@wp.func
def reference_offset_map(bhat: wp.mat33d, dim: int) -> wp.mat33d:
    """``Bhat^-1/2`` on the used block (identity elsewhere), scaled to unit determinant there.

    For an affine deformation ``F = V R`` of a particle's neighbourhood, ``Bhat^-1/2 d`` is the
    offset ``d`` with the stretch ``V`` undone (up to the rotation and the volume change), so
    ``mls_weight(Bhat^-1/2 d)`` is the weight the pair had in the reference lattice: the
    neighbours along a stretched direction keep their share of the fit instead of being
    swamped by the close ones along a compressed direction (under a 2.5 : 1/8 stretch the
    1/r^3 weight across the stretched direction falls 20^3 times against the compressed one).
    A uniform scale of the map leaves the MLS coefficients unchanged; the unit determinant
    keeps the weight's distance floor (a fraction of the spacing) comparable."""
    values, vectors = symmetric_eigen(scaled_block(bhat, wp.float64(1.0), dim))
    inv_sqrt = wp.mat33d(0.0)
    log_sum = wp.float64(0.0)
    for k in range(3):
        lam = wp.max(values[k], wp.float64(1.0e-300))
        inv_sqrt[k, k] = wp.float64(1.0) / wp.sqrt(lam)
        log_sum += wp.log(lam)
    out = vectors * inv_sqrt * wp.transpose(vectors)
    # unit determinant over the used block (the unused directions have eigenvalue 1)
    return scaled_block(out, wp.exp(wp.float64(0.5) * log_sum / wp.float64(dim)), dim)


@wp.kernel
def follow_stretch(
    clock: wp.array(dtype=wp.float64),
    velocity_gradient: wp.array(dtype=wp.mat33d),
    dim: int,
    stretch_limit: wp.float64,
    follows: wp.array(dtype=wp.int32),
    weights_follow: int,
    left_stretch: wp.array(dtype=wp.mat33d),
    unit_metric: wp.array(dtype=wp.mat33d),
    reach: wp.array(dtype=wp.float64),
    weight_map: wp.array(dtype=wp.mat33d),
):
    """``B <- F B F^T`` with ``F = I + dt L`` (used block); writes ``Bhat^-1`` (the search
    metric, unit determinant) and ``reach`` = the ellipse's long semi-axis over ``R``
    (the square root of Bhat's largest eigenvalue, capped at ``stretch_limit``; >= 1).
    With dt = 0 (after the end or a fault) nothing changes. Particles with ``follows`` 0
    track B but keep the circle (identity metric, reach 1). Bit k + 1 of ``follows``: the
    particle lies on a reflecting plane of normal axis k, about which the deformation is
    symmetric, so B's k-j shear components (zero in the symmetric continuum, round-off and
    fit error here) are dropped and the ellipse stays symmetric about the plane, like the
    mirror images that complete the particle's neighbourhood. ``weights_follow`` 1 (``support =
    "metric"``): also ``weight_map = Bhat^-1/2`` (used block; the identity where the particle
    keeps the circle), the map the MLS weight applies to an offset (:func:`reference_offset_map`)."""
    s = wp.tid()
    dt = clock[1]
    lg = velocity_gradient[s]
    f = wp.identity(n=3, dtype=wp.float64)
    for i in range(3):
        for j in range(3):
            if i < dim and j < dim:
                f[i, j] = f[i, j] + dt * lg[i, j]
    b = f * left_stretch[s] * wp.transpose(f)
    b = wp.float64(0.5) * (b + wp.transpose(b))  # symmetric to round-off
    planes = follows[s] >> 1
    for k in range(3):
        # on a reflecting plane of normal axis k the deformation is symmetric about it: the
        # plane's normal is a principal direction, so B has no k-j shear component
        if (planes >> k) & 1 == 1:
            for j in range(3):
                if j != k:
                    b[k, j] = wp.float64(0.0)
                    b[j, k] = wp.float64(0.0)
    left_stretch[s] = b
    if follows[s] == 0:  # this particle keeps the circle
        unit_metric[s] = wp.identity(n=3, dtype=wp.float64)
        reach[s] = wp.float64(1.0)
        if weights_follow != 0:
            weight_map[s] = wp.identity(n=3, dtype=wp.float64)
        return
    bhat = unit_stretch(b, dim)
    longest = wp.sqrt(wp.max(largest_eigenvalue(bhat, dim), wp.float64(1.0)))
    if longest > stretch_limit:
        # cap the long semi-axis at stretch_limit R: scale the ellipse down uniformly (its
        # short axes shrink too, inside the circle that is always searched)
        bhat = bhat * (stretch_limit * stretch_limit / (longest * longest))
        longest = stretch_limit
    unit_metric[s] = wp.inverse(bhat)
    reach[s] = longest
    if weights_follow != 0:
        weight_map[s] = reference_offset_map(bhat, dim)


@wp.kernel
def build_neighbor_lists_stretched(grid: CellGrid, query: Points, query_metric: wp.array(dtype=wp.mat33d),
                                   query_reach: wp.array(dtype=wp.float64), source: Points, planes: MirrorPlanes,
                                   out: Rows, overflow: wp.array(dtype=wp.int32), overflow_slot: int):
    """:func:`wsph.kernels.neighbors.build_neighbor_lists` with the support of this module:
    ``j`` is listed when ``|d| <= R`` or ``d^T Bhat^-1 d <= R^2`` (``d`` reflected back into
    the query's frame for a mirror image). Sorted rows, true counts, overflow as there."""
    i = wp.tid()
    capacity = out.neighbors.shape[1]
    p = query.positions[i]
    radius = query.radius_scale[i] * query.spacing[i]
    r2 = radius * radius
    metric = query_metric[i]
    bound = radius * query_reach[i]  # the ellipse lies inside this circle
    b2 = bound * bound
    n = int(0)
    for option in range(27):
        code = mirror_code(p, bound, option, planes)
        if code >= 0:
            image = reflect_point(p, code, planes)
            group = query.body[i]
            lo = query_low(grid, image, bound)
            hi = query_high(grid, image, bound, lo)
            for c in range(query_cell_count(lo, hi)):
                key = query_cell_key(grid, lo, hi, c, group)
                for slot in range(grid.cell_start[key], grid.cell_end[key]):
                    j = grid.sorted_ids[slot]
                    xj = source.positions[j]
                    d = xj - image
                    dd = wp.dot(d, d)
                    inside = dd <= r2
                    if not inside and dd <= b2:
                        e = reflect_vector(d, code)  # the query's own frame
                        inside = wp.dot(e, metric * e) <= r2
                    if inside:
                        if code == 0 or not is_own_image(xj, code, planes, wp.float64(1.0e-9) * source.spacing[j]):
                            insert_sorted(out.neighbors, i, n, make_entry(j, code))
                            n += 1
    close_row(out.count, overflow, overflow_slot, i, n, capacity)

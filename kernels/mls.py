"""Moving-least-squares building blocks shared by the particle sweeps (Warp functions only).

Also the float64 symmetric eigen-decomposition (cyclic Jacobi) used by the tensor viscosity
and by the directional particle spacing.

Every sweep works in 3-vectors and 3x3 matrices, whatever the problem's dimension: the
directions a problem does not use (``k >= dim``) are padded with a unit diagonal in the
moment matrices, so the same code serves 1D, 2D and 3D and the unused derivative
components come out exactly zero.

Weight: ``w = 1 / r^3`` (the seed paper's choice: with radially opposed neighbour pairs it
makes a first-order fit second-order accurate for derivatives, whatever the pair distances).
The distance is floored at a fraction of the local spacing so coincident points cannot
produce an infinite weight.
"""

import warp as wp

# Relative floor of the distance in the weight, as a fraction of the particle spacing h.
WEIGHT_DISTANCE_FLOOR = wp.constant(wp.float64(1.0e-3))
# Above this Frobenius condition number a moment matrix is treated as (near-)singular and
# regularised rather than inverted blindly.
CONDITION_LIMIT = wp.constant(wp.float64(1.0e10))
# Tikhonov shift used for ill-conditioned moment matrices, relative to trace/dim.
REGULARISATION = wp.constant(wp.float64(1.0e-6))


@wp.func
def mls_weight(d: wp.vec3d, h: wp.float64) -> wp.float64:
    """1/r^3 weight for offset ``d`` [cm]; ``h`` [cm] sets the distance floor. Returns [cm^-3]."""
    r = wp.max(wp.length(d), WEIGHT_DISTANCE_FLOOR * h)
    return wp.float64(1.0) / (r * r * r)


@wp.func
def complete_velocity_gradient(lg: wp.mat33d, v: wp.vec3d, r: wp.float64, h: wp.float64, dim: int,
                               n_hoop: int) -> wp.mat33d:
    """``L`` [1/us] of a fit with the unused directions zeroed and the hoop rates set: ``v_r / r``
    for velocity ``v`` [cm/us] at radius ``r`` [cm], and on the axis (``r`` within 1e-9 of the
    spacing ``h`` [cm]) the limit ``dv_r/dr = L_00``."""
    out = lg
    for k in range(3):
        if k >= dim:
            for l in range(3):
                out[k, l] = wp.float64(0.0)
                out[l, k] = wp.float64(0.0)
    for k in range(3):
        if k >= dim and k < dim + n_hoop:
            if r > wp.float64(1.0e-9) * h:
                out[k, k] = v[0] / r
            else:
                out[k, k] = out[0, 0]
    return out


@wp.func
def mask_unused(v: wp.vec3d, dim: int) -> wp.vec3d:
    """Zero the components ``k >= dim`` of a vector."""
    out = v
    for k in range(3):
        if k >= dim:
            out[k] = wp.float64(0.0)
    return out


@wp.func
def mask_unused_matrix(m: wp.mat33d, dim: int) -> wp.mat33d:
    """Zero the rows and columns ``k >= dim`` of a matrix."""
    out = m
    for k in range(3):
        for l in range(3):
            if k >= dim or l >= dim:
                out[k, l] = wp.float64(0.0)
    return out


@wp.func
def pad_unused(m: wp.mat33d, dim: int) -> wp.mat33d:
    """Replace rows/columns ``k >= dim`` of a moment matrix by the identity."""
    out = mask_unused_matrix(m, dim)
    for k in range(3):
        if k >= dim:
            out[k, k] = wp.float64(1.0)
    return out


@wp.func
def frobenius(m: wp.mat33d) -> wp.float64:
    s = wp.float64(0.0)
    for i in range(3):
        for j in range(3):
            s += m[i, j] * m[i, j]
    return wp.sqrt(s)


@wp.func
def moment_condition(m: wp.mat33d, dim: int) -> wp.float64:
    """Frobenius condition number of a padded symmetric moment matrix (inf when singular).

    The scale is removed first (``m / (trace/dim)``) so the number compares shapes of
    neighbourhoods, not their size.
    """
    p = pad_unused(m, dim)
    tr = wp.float64(0.0)
    for k in range(3):
        if k < dim:
            tr += p[k, k]
    if tr <= wp.float64(0.0):
        return wp.float64(1.0e300)
    s = p
    for k in range(3):
        for l in range(3):
            if k < dim and l < dim:
                s[k, l] = p[k, l] * wp.float64(dim) / tr
    det = wp.determinant(s)
    if det <= wp.float64(1.0e-200):
        return wp.float64(1.0e300)
    inv = wp.inverse(s)
    return frobenius(s) * frobenius(inv)


@wp.func
def moment_inverse(m: wp.mat33d, dim: int) -> wp.mat33d:
    """Inverse of a symmetric moment matrix, regularised when ill-conditioned.

    Rows/columns ``k >= dim`` are padded with the identity and come back as identity, so a
    product with a masked vector keeps the unused components zero. When the condition number
    exceeds ``CONDITION_LIMIT`` (for example a boundary particle whose neighbours are all on
    one line), a Tikhonov shift ``REGULARISATION * trace/dim`` is added to the used diagonal:
    the derivative along the missing direction then tends to zero instead of blowing up.
    """
    p = pad_unused(m, dim)
    if moment_condition(m, dim) > CONDITION_LIMIT:
        tr = wp.float64(0.0)
        for k in range(3):
            if k < dim:
                tr += p[k, k]
        shift = REGULARISATION * wp.max(tr, wp.float64(1.0e-300)) / wp.float64(dim)
        for k in range(3):
            if k < dim:
                p[k, k] = p[k, k] + shift
    return wp.inverse(p)


JACOBI_SWEEPS = 12


@wp.func
def jacobi_rotate(a: wp.mat33d, v: wp.mat33d, p: int, q: int):
    """One Jacobi rotation zeroing a[p, q]; returns the rotated matrix and accumulated vectors."""
    apq = a[p, q]
    scale = wp.abs(a[p, p]) + wp.abs(a[q, q]) + wp.abs(apq)
    if wp.abs(apq) <= wp.float64(1.0e-300) + wp.float64(1.0e-18) * scale:
        return a, v
    theta = (a[q, q] - a[p, p]) / (wp.float64(2.0) * apq)
    t = wp.float64(1.0) / (wp.abs(theta) + wp.sqrt(theta * theta + wp.float64(1.0)))
    if theta < wp.float64(0.0):
        t = -t
    c = wp.float64(1.0) / wp.sqrt(t * t + wp.float64(1.0))
    s = t * c
    j = wp.identity(n=3, dtype=wp.float64)
    j[p, p] = c
    j[q, q] = c
    j[p, q] = s
    j[q, p] = -s
    return wp.transpose(j) * a * j, v * j


@wp.func
def symmetric_eigen(a: wp.mat33d):
    """Eigenvalues (vec3d) and eigenvectors (columns of a mat33d) of a symmetric 3x3 matrix."""
    m = a
    v = wp.identity(n=3, dtype=wp.float64)
    for sweep in range(JACOBI_SWEEPS):
        m, v = jacobi_rotate(m, v, 0, 1)
        m, v = jacobi_rotate(m, v, 0, 2)
        m, v = jacobi_rotate(m, v, 1, 2)
    return wp.vec3d(m[0, 0], m[1, 1], m[2, 2]), v


@wp.func
def spacing_tensor(moment: wp.mat33d, h: wp.float64, dim: int) -> wp.mat33d:
    """Directional spacing tensor ``H`` [cm^2] of a neighbourhood: ``H = h^2 M / det(M)^(1/dim)``
    over the used block of the (uncentred) moment matrix ``M = sum w d d^T``, so its
    principal values are the squared spacings along its principal directions and their
    geometric mean is ``h^2``. Under anisotropic compression (a planar shock in 2D or 3D)
    the spacing along the compressed direction is far below the isotropic ``h``, and the
    time step and the viscosity length must use it. Unused rows/columns are zero."""
    p = pad_unused(moment, dim)
    det = wp.determinant(p)
    out = wp.mat33d(0.0)
    if det > wp.float64(1.0e-300):
        scale = h * h / wp.pow(det, wp.float64(1.0) / wp.float64(dim))
        for k in range(3):
            for l in range(3):
                if k < dim and l < dim:
                    out[k, l] = scale * moment[k, l]
    else:
        for k in range(3):
            if k < dim:
                out[k, k] = h * h
    return out


@wp.func
def smallest_spacing(spacing_h: wp.mat33d, dim: int) -> wp.float64:
    """Smallest principal spacing [cm] of a spacing tensor (used directions only)."""
    padded = spacing_h
    big = wp.float64(0.0)
    for k in range(3):
        big = wp.max(big, spacing_h[k, k])
    for k in range(3):
        if k >= dim:
            padded[k, k] = wp.float64(2.0) * big + wp.float64(1.0e-300)
    values, vectors = symmetric_eigen(padded)
    lowest = values[0]
    for k in range(3):
        lowest = wp.min(lowest, values[k])
    return wp.sqrt(wp.max(lowest, wp.float64(0.0)))

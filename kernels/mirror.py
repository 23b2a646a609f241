"""Reflecting planes as mirror images: neighbour-list entries that carry a reflection code.

A reflecting plane (a symmetry plane, the axis r = 0 of an RZ problem, a rigid
frictionless wall) is represented by the mirror images of the particles near it, found on
the fly by the neighbour search: a particle within its support radius of a plane also
queries the hash grid at its mirrored position. Each list entry packs the neighbour index
and which reflections map the neighbour to the image it stands for::

    entry = index << CODE_BITS | code,     code = sum_k m_k << (2 k),  m_k in {0, 1, 2}

(``m_k = 1``: mirrored in the plane ``x_k = lo[k]``, ``2``: in ``x_k = hi[k]``). The image's
position is the reflected position, its velocity the reflected velocity and its stress
``M sigma M`` (``M`` flips component k for every mirrored axis k). Because a particle near a
plane then sees the same neighbourhood as deep inside the body, fields are exactly
symmetric about the plane: the normal velocity interpolated on the plane vanishes, no
particle is pushed through it, and a uniform pressure exerts no force (tested).
"""

import warp as wp

CODE_BITS = 6
CODE_MASK = 63


@wp.struct
class MirrorPlanes:
    """Reflecting planes [cm]: bit 2k of ``flags`` activates ``x_k = lo[k]``, bit 2k+1 ``x_k = hi[k]``."""

    lo: wp.vec3d
    hi: wp.vec3d
    flags: int


@wp.func
def entry_index(entry: int) -> int:
    return entry >> CODE_BITS


@wp.func
def entry_code(entry: int) -> int:
    return entry & CODE_MASK


@wp.func
def make_entry(index: int, code: int) -> int:
    return (index << CODE_BITS) | code


@wp.func
def reflect_point(x: wp.vec3d, code: int, planes: MirrorPlanes) -> wp.vec3d:
    """Image of position ``x`` [cm] under the reflections of ``code``."""
    out = x
    for k in range(3):
        m = (code >> (2 * k)) & 3
        if m == 1:
            out[k] = wp.float64(2.0) * planes.lo[k] - x[k]
        elif m == 2:
            out[k] = wp.float64(2.0) * planes.hi[k] - x[k]
    return out


@wp.func
def reflect_vector(v: wp.vec3d, code: int) -> wp.vec3d:
    """``M v``: the components along mirrored axes change sign."""
    out = v
    for k in range(3):
        if (code >> (2 * k)) & 3 != 0:
            out[k] = -v[k]
    return out


@wp.func
def reflect_tensor(t: wp.mat33d, code: int) -> wp.mat33d:
    """``M t M`` for a tensor (stress, velocity gradient), ``M = diag(reflect_vector(1, code))``:
    entry (k, l) changes sign when exactly one of axes k, l is mirrored."""
    sign = reflect_vector(wp.vec3d(1.0, 1.0, 1.0), code)
    out = t
    for k in range(3):
        for l in range(3):
            out[k, l] = sign[k] * t[k, l] * sign[l]
    return out


@wp.func
def mirror_option(p: wp.vec3d, radius: wp.float64, axis: int, option: int, planes: MirrorPlanes) -> int:
    """Whether reflection ``option`` (0 none, 1 lo plane, 2 hi plane) of ``axis`` can bring a
    neighbour within ``radius`` of ``p``: returns the code bits, or -1 if not."""
    if option == 0:
        return 0
    if option == 1:
        if (planes.flags >> (2 * axis)) & 1 == 1 and p[axis] - planes.lo[axis] <= radius:
            return 1 << (2 * axis)
        return -1
    if (planes.flags >> (2 * axis + 1)) & 1 == 1 and planes.hi[axis] - p[axis] <= radius:
        return 2 << (2 * axis)
    return -1


@wp.func
def mirror_code(p: wp.vec3d, radius: wp.float64, option: int, planes: MirrorPlanes) -> int:
    """The mirror code of reflection combination ``option`` (0..26: ``option % 3``,
    ``(option // 3) % 3``, ``option // 9`` the :func:`mirror_option` of axes 0, 1, 2) when
    every reflection in it can bring a neighbour within ``radius`` [cm] of ``p``, else -1."""
    c0 = mirror_option(p, radius, 0, option % 3, planes)
    c1 = mirror_option(p, radius, 1, (option // 3) % 3, planes)
    c2 = mirror_option(p, radius, 2, option // 9, planes)
    if c0 >= 0 and c1 >= 0 and c2 >= 0:
        return c0 | c1 | c2
    return -1


@wp.func
def is_own_image(x: wp.vec3d, code: int, planes: MirrorPlanes, tolerance: wp.float64) -> bool:
    """True when ``x`` lies on one of the planes of ``code``: that image coincides with the
    image under fewer reflections, which is listed already."""
    for k in range(3):
        m = (code >> (2 * k)) & 3
        if m == 1:
            if wp.abs(x[k] - planes.lo[k]) <= tolerance:
                return True
        elif m == 2:
            if wp.abs(x[k] - planes.hi[k]) <= tolerance:
                return True
    return False


@wp.func
def image_position(entry: int, positions: wp.array(dtype=wp.vec3d), planes: MirrorPlanes) -> wp.vec3d:
    """Position [cm] of the (possibly mirrored) neighbour that a list entry stands for."""
    return reflect_point(positions[entry_index(entry)], entry_code(entry), planes)

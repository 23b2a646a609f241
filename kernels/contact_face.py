"""The contact face: its geometry and the acoustic Riemann state, shared by the contact between
bodies (:mod:`.contact`), the rigid wall (:mod:`.rigid_wall`) and the keep-out (:mod:`.keep_out`).

A face particle ``i`` of body A meets a partner (a segment of body B's polyline in 2D, B's
nearest surface particle in 3D, or a rigid wall) along the unit normal ``n`` from A to B. With
normal velocities ``u = v . n``, normal stresses ``s = n . (sigma + Q) . n`` (tension positive)
and impedances ``z = rho c``, the acoustic Riemann state is::

    u* = (z_A u_A + z_B u_B + s_B - s_A) / (z_A + z_B)
    s* = (z_B s_A + z_A s_B + z_A z_B (u_B - u_A)) / (z_A + z_B)

and against a rigid wall at rest (``z_B`` to infinity) ``u* = 0``, ``s* = s_A - z_A u_A``.
Everything here is a ``wp.func``: the kernels that use it are in the modules named above.
"""

import warp as wp

from .boundary import free_components, segment_normal
from .views import ContactState, StressSet, UnprojectedStress

#: partner code (both ends of the partner "segment") of a particle in contact with a rigid wall
WALL_PARTNER = wp.constant(-2)

@wp.func
def closest_on_segment(y: wp.vec3d, a: wp.vec3d, b: wp.vec3d) -> wp.float64:
    """Parameter t in [0, 1] of the point of segment a -> b closest to y."""
    t = b - a
    tt = wp.dot(t, t)
    if tt <= wp.float64(0.0):
        return wp.float64(0.0)
    return wp.clamp(wp.dot(y - a, t) / tt, wp.float64(0.0), wp.float64(1.0))


@wp.func
def normal_component(sig: wp.mat33d, n: wp.vec3d) -> wp.float64:
    return wp.dot(n, sig * n)


@wp.func
def riemann_stress(z_a: wp.float64, z_b: wp.float64, s_a: wp.float64, s_b: wp.float64, u_a: wp.float64,
                   u_b: wp.float64) -> wp.float64:
    """Contact normal stress s* [Mbar] of the acoustic Riemann problem (tension positive)."""
    return (z_b * s_a + z_a * s_b + z_a * z_b * (u_b - u_a)) / (z_a + z_b)


@wp.func
def riemann_velocity(z_a: wp.float64, z_b: wp.float64, s_a: wp.float64, s_b: wp.float64, u_a: wp.float64,
                     u_b: wp.float64) -> wp.float64:
    """Contact normal velocity u* [cm/us] of the acoustic Riemann problem."""
    return (z_a * u_a + z_b * u_b + s_b - s_a) / (z_a + z_b)



@wp.func
def wall_stress(z_a: wp.float64, s_a: wp.float64, u_a: wp.float64) -> wp.float64:
    """Normal stress s* [Mbar] against a rigid wall at rest: the limit z_B -> infinity."""
    return s_a - z_a * u_a


@wp.func
def own_state(i: int, n: wp.vec3d, stress: StressSet, raw: UnprojectedStress):
    """Impedance ``z = rho c`` [Mbar us/cm] and normal stress ``s = n . (sigma + Q) . n`` [Mbar]
    of stress particle ``i`` (the step's unprojected stresses)."""
    return stress.density[i] * stress.sound_speed[i], normal_component(raw.raw_stress[i] + raw.raw_viscous_stress[i], n)


@wp.func
def segment_state(a: int, b: int, t: wp.float64, n: wp.vec3d, stress: StressSet, raw: UnprojectedStress):
    """Impedance and normal stress of the partner segment ``a -> b`` at parameter ``t``: the
    linear interpolation ``(1 - t) f_a + t f_b`` of its two particles' (see :func:`own_state`)."""
    w0 = wp.float64(1.0) - t
    z_b = w0 * stress.density[a] * stress.sound_speed[a] + t * stress.density[b] * stress.sound_speed[b]
    s_b = w0 * normal_component(raw.raw_stress[a] + raw.raw_viscous_stress[a], n) \
        + t * normal_component(raw.raw_stress[b] + raw.raw_viscous_stress[b], n)
    return z_b, s_b


@wp.func
def reset_contact(i: int, contact: ContactState):
    """Particle ``i`` not in contact: zero normal, speed, tangent and face vector, no partner,
    gap 1e30 cm."""
    contact.normal[i] = wp.vec3d(0.0, 0.0, 0.0)
    contact.speed[i] = wp.float64(0.0)
    contact.tangent[i] = wp.vec3d(0.0, 0.0, 0.0)
    contact.partner[i] = wp.vec2i(-1, -1)
    contact.partner_t[i] = wp.float64(0.0)
    contact.normal_velocities[i] = wp.vec2d(0.0, 0.0)
    contact.gap[i] = wp.float64(1.0e30)
    contact.face_e[i] = wp.vec3d(0.0, 0.0, 0.0)


@wp.func
def facing_segment(i: int, yi: wp.vec3d, towards: wp.vec3d, stress: StressSet, contact: ContactState,
                   rest_lengths: wp.array(dtype=wp.vec2d)):
    """2D: of surface particle ``i``'s two polyline segments, the one whose outward normal
    points more along ``towards`` (the partner's direction) is in contact; at an edge or a
    corner the other belongs to the free surface. Returns (outward normal of the facing
    segment, that of the other, the facing and the other neighbour's positions [cm], whether
    the other segment is a free surface, the facing and the other segment's lengths in the
    body's lattice [cm] (0: not used), from ``rest_lengths[i]`` = (to ``loop_prev``, to ``loop_next``))."""
    y_prev = stress.positions[contact.loop_prev[i]]
    y_next = stress.positions[contact.loop_next[i]]
    na_prev = segment_normal(y_prev, yi)
    na_next = segment_normal(yi, y_next)
    rest = rest_lengths[i]
    if wp.dot(na_next, towards) > wp.dot(na_prev, towards):
        return na_next, na_prev, y_next, y_prev, stress.surface_prev[i] >= 0, rest[1], rest[0]
    return na_prev, na_next, y_prev, y_next, stress.surface_next[i] >= 0, rest[0], rest[1]


@wp.func
def corner_tangent(n: wp.vec3d, n_other: wp.vec3d, other_free: bool, mask: int, dim: int) -> wp.vec3d:
    """At a corner (the particle's other segment, outward normal ``n_other``, is a free surface
    turned more than 45 degrees away from the contact normal ``n``) the in-plane direction
    orthogonal to ``n`` along which the free side stays traction-free (one condition per
    direction of the local frame); zero elsewhere."""
    out = wp.vec3d(0.0, 0.0, 0.0)
    if other_free and wp.dot(n_other, n) < wp.sqrt(wp.float64(0.5)):
        tangent = free_components(wp.vec3d(-n[1], n[0], wp.float64(0.0)), mask, dim)
        lt = wp.length(tangent)
        if lt > wp.float64(0.5):
            out = tangent / lt
    return out


@wp.func
def counted_length(length: wp.float64, rest_length: wp.float64) -> wp.float64:
    """The length [cm] of a face segment that counts towards the face vector: without a lattice
    length (``rest_length`` <= 0) the segment's own ``l``; with one (``l0``, the bound
    ``"lattice"`` of :class:`wsph.scene.Contact` / :class:`wsph.scene.RigidWall`), ``l`` while
    it is no longer than ``l0`` and ``l0 (2 - l0 / l)`` once stretched.

    The stretched branch has the value and the slope of ``l`` at ``l = l0`` (continuous with
    its first derivative) and stays below ``2 l0``. Why the slope: a body at rest has every
    face particle at ``l = l0``, where round-off stretches some segments and shortens others.
    The integration correction's constraint is solvable only while the face's moment equals
    the body's volume, which ``A / V`` satisfies to first order in the change and a bound with
    a kink at the rest state does not (half of the particles on the other branch): with the
    bound ``|e'| <= 2 / h`` (``"cell"``), at exactly the undeformed half cell, round-off grows by
    1.12-1.14 per step, and a hard cap at ``l0`` grew to 24 times the sound speed within 300
    steps (docs/contact.md, "Two bodies in contact at rest"). Why a saturation at all: a face
    stretched far beyond its lattice (the mushroom's rim) would otherwise pass its traction
    through a face vector that grows without end. Compression (``l < l0``) is not limited: a
    compressed face passes its own area.
    """
    if rest_length <= wp.float64(0.0) or length <= rest_length:
        return length
    return rest_length * (wp.float64(2.0) - rest_length / length)


@wp.func
def half_segment_area(y_i: wp.vec3d, y_j: wp.vec3d, rest_length: wp.float64, n_hoop: int) -> wp.float64:
    """Area [cm^2 per unit depth, planar; cm^2 per radian, RZ] of the half of segment i-j next
    to ``y_i``: ``l/2`` planar, ``(l/2)(3 r_i + r_j)/4`` in RZ (the integral of r over it), with
    the counted length of :func:`counted_length` for ``l`` (``rest_length`` [cm]: the segment's
    length in the body's lattice, or 0)."""
    half = wp.float64(0.5) * counted_length(wp.length(y_j - y_i), rest_length)
    if n_hoop > 0:
        return half * (wp.float64(3.0) * y_i[0] + y_j[0]) / wp.float64(4.0)
    return half


@wp.func
def face_gradient_vector(y_i: wp.vec3d, y_facing: wp.vec3d, n_facing: wp.vec3d, rest_facing: wp.float64,
                         y_other: wp.vec3d, n_other: wp.vec3d, rest_other: wp.float64, other_counts: bool,
                         n: wp.vec3d, volume: wp.float64, spacing: wp.float64, n_hoop: int) -> wp.vec3d:
    """The vector ``e' = -(A / V) n`` [1/cm] that replaces the fit's ``e`` for a particle whose
    velocity is prescribed along the contact normal ``n``.

    ``A`` is the particle's share of the contact face, projected on ``n`` (half of the facing
    segment and, unless it is a corner's free side, half of the other one), ``V`` its volume.
    Why: a prescribed ``v_s`` enters the one-sided fit as ``L = sum w v_a (B d)^T - v_s e^T``, so
    the force the particle passes to the body is ``-V sigma e``; with the MLS ``e`` that is
    ``V |e| = 3/4`` of the face area in 1D and about 0.5-0.6 of it on a 2D face, and the face
    particle's stress rises until that smaller force balances the body (1.3-2 times the
    interior's normal stress, yield at 60% of the yield speed). The gradient
    ``L = L_fit - (v_s - v_fit) e'^T`` is just as exact for linear fields (the correction
    vanishes when the prescribed velocity is the fitted one) and passes ``A sigma n``: the
    half-cell identity ``V L = A (v_inside - v_face) n^T`` of a finite volume.

    The bound of a stretched face: with the segments' lattice lengths ``rest_facing`` /
    ``rest_other`` [cm] (> 0, the bound ``"lattice"``), each segment counts as
    :func:`counted_length` says and ``A / V`` is not bounded otherwise (a compressed half cell
    is thinner, and the time step follows the fit's smallest principal spacing). Without them
    (0, the default ``"cell"``), ``|e'| <= 2 / h`` with the particle's ``spacing`` ``h`` [cm]:
    the undeformed half cell's value, where a body at rest sits (docs/contact.md, "Two bodies
    in contact at rest").

    Between two bodies both faces use it, and the acoustic term ``(s_B - s_A) / (z_A + z_B)`` of
    the imposed normal velocity is relaxed: it closes a loop from the face particle's own stress
    back to its prescribed velocity whose gain per step, ``c dt |e'| / 2``, reaches about 1 with
    ``e'`` (in full, the seed's two Taylor rods lost their time step at 15 us, the face rates
    alternating from step to step); left out, nothing makes the two face stresses agree
    (:func:`contact_detect`). For a body meeting its mirror image the term is zero, so a rigid
    wall and two mirrored bodies still move alike.
    """
    area = half_segment_area(y_i, y_facing, rest_facing, n_hoop) * wp.max(wp.dot(n_facing, n), wp.float64(0.0))
    if other_counts:
        area += half_segment_area(y_i, y_other, rest_other, n_hoop) * wp.max(wp.dot(n_other, n), wp.float64(0.0))
    if volume <= wp.float64(0.0):
        return wp.vec3d(0.0, 0.0, 0.0)
    if rest_facing > wp.float64(0.0):
        return -(area / volume) * n
    # at most the undeformed half cell's 2/h: a face stretched far beyond its volume (the
    # mushroom's rim) would otherwise make the face arbitrarily stiff
    return -wp.min(area / volume, wp.float64(2.0) / spacing) * n



@wp.func
def face_tangent_and_vector(y_i: wp.vec3d, n: wp.vec3d, n_facing: wp.vec3d, n_other: wp.vec3d, y_facing: wp.vec3d,
                            y_other: wp.vec3d, other_free: bool, rest_facing: wp.float64, rest_other: wp.float64,
                            mask: int, dim: int, volume: wp.float64, spacing: wp.float64, n_hoop: int):
    """2D face particle in contact along ``n``: the free-side direction of a corner
    (:func:`corner_tangent`) and the face vector ``e'`` (:func:`face_gradient_vector`; the
    other segment counts towards the face unless it is that corner's free side; ``rest_*``
    [cm] the two segments' lengths in the body's lattice, or 0)."""
    tangent = corner_tangent(n, n_other, other_free, mask, dim)
    e_face = face_gradient_vector(y_i, y_facing, n_facing, rest_facing, y_other, n_other, rest_other,
                                  wp.length_sq(tangent) < wp.float64(0.25), n, volume, spacing, n_hoop)
    return tangent, e_face


#: in 3D, a wall particle whose meshless outward normal is turned more than this from the wall's
#: normal [rad] is an edge of the contact face (its averaged normal is about 45 degrees there,
#: 0 in the face): the 2D corner test (the free segment turned more than 45 degrees) on the
#: average of the two sides' normals
WALL_EDGE_ANGLE = wp.constant(wp.float64(0.39269908169872414))  # pi / 8


@wp.func
def wall_edge_tangent_3d(n: wp.vec3d, outward: wp.vec3d, mask: int) -> wp.vec3d:
    """3D: the direction orthogonal to the wall normal ``n`` along which a face-edge particle
    keeps its free side traction-free (zero in the face). ``outward`` is the particle's meshless
    outward normal ``-dbar`` (unnormalised); it counts as an edge where that normal is turned
    more than :data:`WALL_EDGE_ANGLE` from ``n``. The direction is the part of ``outward``
    orthogonal to ``n``, with the components along reflecting planes removed."""
    out = wp.vec3d(0.0, 0.0, 0.0)
    lo = wp.length(outward)
    if lo <= wp.float64(0.0):
        return out
    u = outward / lo
    side = free_components(u - wp.dot(u, n) * n, mask, 3)
    ls = wp.length(side)
    if ls > wp.sin(WALL_EDGE_ANGLE):
        out = side / ls
    return out



@wp.func
def unit_or_zero(v: wp.vec3d) -> wp.vec3d:
    lv = wp.length(v)
    if lv > wp.float64(0.0):
        return v / lv
    return v

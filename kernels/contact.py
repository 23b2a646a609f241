"""Contact between bodies: acoustic Riemann (Hugoniot jump) conditions on surface stress particles.

Neighbour lists never mix bodies, so bodies meet only here. Per step, for each surface
stress particle ``i`` of a contact body A (2D: the bodies' surfaces are ordered polylines,
counter-clockwise, body on the left):

1. **search** (hash grid over all stress particles): the nearest surface stress particle
   ``j`` of another contact body B within ``search_scale * h_i``; of the two segments of B's
   polyline at ``j`` the one nearest to ``y_i`` is the contact segment ``(a, b)``, and ``p`` is
   the closest point on it (parameter ``t``: B's fields there are ``(1 - t) f_a + t f_b``);
2. **normal**: ``n`` is the average of A's outward normal at ``i`` and the reverse of the
   segment's outward normal (both point from A to B), with the components along reflecting
   planes through ``i`` removed (a particle on the axis keeps ``v_r = 0``);
3. **Riemann state** with normal velocities ``u = v . n``, normal stresses
   ``s = n . (sigma + Q) . n`` (tension positive) and impedances ``z = rho c`` (``c`` the
   longitudinal speed)::

       u* = (z_A u_A + z_B u_B + s_B - s_A) / (z_A + z_B)
       s* = (z_B s_A + z_A s_B + z_A z_B (u_B - u_A)) / (z_A + z_B)

4. **active** when the gap ``g = (p - y_i) . n`` is closed or closes within the step
   (``g - dt (u_A - u_B) <= tolerance h``) *and* either ``s* < 0`` or the surfaces still
   approach (``u_A > u_B``: the particles would cross). The imposed traction is
   ``min(s*, 0)``: compressive only, so contact never pulls, and bodies that move apart
   with ``s* >= 0`` separate again;
5. **velocity**: the normal component of the stress particle's velocity becomes
   ``(z_A u_A + z_B u_B + beta (s_B - s_A)) / (z_A + z_B) + g / (2 dt)`` (``u*`` with its stress
   term relaxed by ``beta <= 1``, see :func:`contact_detect` and :func:`face_gradient_vector`)
   (the gap correction: both sides move by half of it, so a gap left at
   first contact just closes at the end of the step), a prescribed velocity along ``n``:
   ``v_s <- v_s + (u_imposed - v_s . n) n`` and, since ``L = sum w v_a (B d)^T - v_s e^T``
   is linear in ``v_s``, ``L <- L - dv_s e^T`` (hoop rate ``v_r / r`` recomputed). The
   compatible force then treats that direction as prescribed (``stress_constraint_normal``
   in :mod:`.momentum`);
6. **stress** (after the constitutive update and the free-surface projection, on the
   unprojected stresses of the step): frictionless contact, ``sigma <- P sigma P + s* n n^T``
   with ``P = I - n n^T`` (zero shear traction, normal traction ``s*``), the viscous stress
   projected with ``P``. Inactive particles keep the free-surface condition.

A rigid wall (:class:`wsph.scene.RigidWall`, :func:`rigid_wall_detect`) is the same
condition against a body at rest with infinite impedance: ``n`` is the wall's normal,
``u* = 0`` and ``s* = s_A - z_A u_A`` (the limits of the formulas above as ``z_B`` grows), the
gap ``g`` is the distance to the wall and the correction closes all of it (the wall does not
move half of it), and touching is judged on ``2 g``, the gap to the body's mirror image, so
that the wall acts as the mirrored body of a symmetric impact would; the partner is marked
``(-2, -2)``.

Every kernel writes only its own particle (gather-style, deterministic, no atomics): the
search reads the other body's velocities and stresses from arrays nobody writes in that
launch, and the velocity and stress updates are separate launches.
"""

import warp as wp

from .boundary import free_components, segment_normal
from .cell_grid import CellGrid, query_high, query_low, row_base, row_key
from .guards import halted
from .mls import complete_velocity_gradient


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
def reset_contact(
    i: int,
    contact_normal: wp.array(dtype=wp.vec3d),
    contact_speed: wp.array(dtype=wp.float64),
    contact_tangent: wp.array(dtype=wp.vec3d),
    partner: wp.array(dtype=wp.vec2i),
    partner_t: wp.array(dtype=wp.float64),
    normal_velocities: wp.array(dtype=wp.vec2d),
    gap: wp.array(dtype=wp.float64),
):
    """Particle ``i`` not in contact: zero normal, speed and tangent, no partner, gap 1e30 cm."""
    contact_normal[i] = wp.vec3d(0.0, 0.0, 0.0)
    contact_speed[i] = wp.float64(0.0)
    contact_tangent[i] = wp.vec3d(0.0, 0.0, 0.0)
    partner[i] = wp.vec2i(-1, -1)
    partner_t[i] = wp.float64(0.0)
    normal_velocities[i] = wp.vec2d(0.0, 0.0)
    gap[i] = wp.float64(1.0e30)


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
def half_segment_area(y_i: wp.vec3d, y_j: wp.vec3d, n_hoop: int) -> wp.float64:
    """Area [cm^2 per unit depth, planar; cm^2 per radian, RZ] of the half of segment i-j next
    to ``y_i``: ``l/2`` planar, ``(l/2)(3 r_i + r_j)/4`` in RZ (the integral of r over it)."""
    half = wp.float64(0.5) * wp.length(y_j - y_i)
    if n_hoop > 0:
        return half * (wp.float64(3.0) * y_i[0] + y_j[0]) / wp.float64(4.0)
    return half


@wp.func
def face_gradient_vector(y_i: wp.vec3d, y_facing: wp.vec3d, n_facing: wp.vec3d, y_other: wp.vec3d,
                         n_other: wp.vec3d, other_counts: bool, n: wp.vec3d, volume: wp.float64,
                         spacing: wp.float64, n_hoop: int) -> wp.vec3d:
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

    Between two bodies both faces use it, and the acoustic term ``(s_B - s_A) / (z_A + z_B)`` of
    the imposed normal velocity is relaxed: it closes a loop from the face particle's own stress
    back to its prescribed velocity whose gain per step, ``c dt |e'| / 2``, reaches about 1 with
    ``e'`` (in full, the seed's two Taylor rods lost their time step at 15 us, the face rates
    alternating from step to step); left out, nothing makes the two face stresses agree
    (:func:`contact_detect`). For a body meeting its mirror image the term is zero, so a rigid
    wall and two mirrored bodies still move alike.
    """
    area = half_segment_area(y_i, y_facing, n_hoop) * wp.max(wp.dot(n_facing, n), wp.float64(0.0))
    if other_counts:
        area += half_segment_area(y_i, y_other, n_hoop) * wp.max(wp.dot(n_other, n), wp.float64(0.0))
    if volume <= wp.float64(0.0):
        return wp.vec3d(0.0, 0.0, 0.0)
    # at most the undeformed half cell's 2/h: a face stretched far beyond its volume (the
    # mushroom's rim) would otherwise make the face arbitrarily stiff
    return -wp.min(area / volume, wp.float64(2.0) / spacing) * n


#: fraction of the difference of the two face particles' normal stresses that the acoustic
#: term of the imposed velocity removes per step (see contact_detect)
STRESS_RELAXATION = wp.constant(wp.float64(0.5))


@wp.func
def nearest_other_surface(grid: CellGrid, yi: wp.vec3d, radius: wp.float64, own_body: int,
                          body: wp.array(dtype=wp.int32), contact_surface: wp.array(dtype=wp.int32),
                          positions: wp.array(dtype=wp.vec3d)) -> int:
    """The nearest contact-surface stress particle of a body other than ``own_body`` within
    ``radius`` [cm] of ``yi`` (-1: none). The grid is grouped by body, so only the other bodies'
    groups are visited; ties go to the smaller index (independent of the grid)."""
    best = int(-1)
    best_d2 = radius * radius
    cell_lo = query_low(grid, yi, radius)
    cell_hi = query_high(grid, yi, radius, cell_lo)
    for group in range(grid.groups):
        if group != own_body:
            for cz in range(cell_lo[2], cell_hi[2] + 1):
                for cy in range(cell_lo[1], cell_hi[1] + 1):
                    base = row_base(grid, cy, cz)
                    for cx in range(cell_lo[0], cell_hi[0] + 1):
                        key = row_key(grid, base, cx, group)
                        for slot in range(grid.cell_start[key], grid.cell_end[key]):
                            j = grid.sorted_ids[slot]
                            if contact_surface[j] != 0 and body[j] != own_body:
                                d = positions[j] - yi
                                d2 = wp.dot(d, d)
                                if d2 < best_d2 or (d2 == best_d2 and best >= 0 and j < best):
                                    best = j
                                    best_d2 = d2
    return best


@wp.kernel
def contact_detect(
    grid: CellGrid,
    clock: wp.array(dtype=wp.float64),
    positions: wp.array(dtype=wp.vec3d),
    spacing: wp.array(dtype=wp.float64),
    body: wp.array(dtype=wp.int32),
    contact_surface: wp.array(dtype=wp.int32),
    loop_prev: wp.array(dtype=wp.int32),
    loop_next: wp.array(dtype=wp.int32),
    free_prev: wp.array(dtype=wp.int32),
    free_next: wp.array(dtype=wp.int32),
    shear_free_mask: wp.array(dtype=wp.int32),
    velocity: wp.array(dtype=wp.vec3d),
    raw_stress: wp.array(dtype=wp.mat33d),
    raw_viscous_stress: wp.array(dtype=wp.mat33d),
    density: wp.array(dtype=wp.float64),
    sound_speed: wp.array(dtype=wp.float64),
    mass: wp.array(dtype=wp.float64),
    search_scale: wp.float64,
    tolerance: wp.float64,
    dim: int,
    n_hoop: int,
    contact_normal: wp.array(dtype=wp.vec3d),
    contact_speed: wp.array(dtype=wp.float64),
    contact_tangent: wp.array(dtype=wp.vec3d),
    partner: wp.array(dtype=wp.vec2i),
    partner_t: wp.array(dtype=wp.float64),
    normal_velocities: wp.array(dtype=wp.vec2d),
    gap: wp.array(dtype=wp.float64),
    face_e: wp.array(dtype=wp.vec3d),
):
    """Partner segment, normal, Riemann state and activity of each contact-surface particle.

    Outputs per stress particle: ``contact_normal`` (unit, A to B; zero when not in
    contact), ``contact_speed`` [cm/us] the normal velocity to impose, ``partner`` (a, b) the
    contact segment (-1, -1: none; -2, -2: a rigid wall, :func:`rigid_wall_detect`), ``partner_t``, ``normal_velocities`` (u_A, u_B) [cm/us]
    of this step before the constraint, ``gap`` [cm] (large when no partner).
    """
    i = wp.tid()
    if halted(grid.fault):
        return  # after a fault: nothing is searched in a blown-up state (the host restores)
    reset_contact(i, contact_normal, contact_speed, contact_tangent, partner, partner_t, normal_velocities, gap)
    face_e[i] = wp.vec3d(0.0, 0.0, 0.0)
    if contact_surface[i] == 0:
        return
    yi = positions[i]
    hi = spacing[i]
    radius = search_scale * hi
    best = nearest_other_surface(grid, yi, radius, body[i], body, contact_surface, positions)
    if best < 0:
        return
    # the nearer of the two segments of B's polyline at the nearest particle
    yj = positions[best]
    pj = loop_prev[best]
    nj = loop_next[best]
    t_prev = closest_on_segment(yi, positions[pj], yj)
    t_next = closest_on_segment(yi, yj, positions[nj])
    q_prev = positions[pj] + t_prev * (yj - positions[pj])
    q_next = yj + t_next * (positions[nj] - yj)
    n_a = segment_normal(positions[loop_prev[i]], yi) + segment_normal(yi, positions[loop_next[i]])
    la = wp.length(n_a)
    if la > wp.float64(0.0):
        n_a = n_a / la
    d_prev = wp.length(q_prev - yi)
    d_next = wp.length(q_next - yi)
    use_next = d_next < d_prev
    if wp.abs(d_next - d_prev) <= wp.float64(0.01) * hi:
        # (nearly) equidistant, e.g. both end at the nearest particle: take the segment that
        # faces i (the choice must not depend on which way B's polyline runs)
        facing_prev = -wp.dot(segment_normal(positions[pj], yj), n_a)
        facing_next = -wp.dot(segment_normal(yj, positions[nj]), n_a)
        use_next = facing_next > facing_prev
    a = pj
    b = best
    t = t_prev
    p = q_prev
    if use_next:
        a = best
        b = nj
        t = t_next
        p = q_next
    n_b = segment_normal(positions[a], positions[b])
    # A's side of the contact: of i's two segments the one that faces B's segment (at an edge
    # or a corner the other one belongs to the free surface, whose normal must not tilt n)
    na_prev = segment_normal(positions[loop_prev[i]], yi)
    na_next = segment_normal(yi, positions[loop_next[i]])
    n_a = na_prev
    n_other = na_next
    y_facing = positions[loop_prev[i]]
    y_other = positions[loop_next[i]]
    other_free = free_next[i] >= 0
    if -wp.dot(na_next, n_b) > -wp.dot(na_prev, n_b):
        n_a = na_next
        n_other = na_prev
        y_facing = positions[loop_next[i]]
        y_other = positions[loop_prev[i]]
        other_free = free_prev[i] >= 0
    mask = shear_free_mask[i]
    n = free_components(n_a - n_b, mask, dim)
    ln = wp.length(n)
    if ln <= wp.float64(1.0e-12):
        return
    n = n / ln
    partner[i] = wp.vec2i(a, b)
    partner_t[i] = t
    w0 = wp.float64(1.0) - t
    u_a = wp.dot(velocity[i], n)
    u_b = wp.dot(w0 * velocity[a] + t * velocity[b], n)
    normal_velocities[i] = wp.vec2d(u_a, u_b)
    g = wp.dot(p - yi, n)
    # the partner point must lie across the gap, not beside i: the offset along n alone would
    # call a point beside i "touching" or even "overlapping" (a folded edge of the mushroomed
    # face, an edge passing another body's edge). An open gap is the distance to it.
    lateral = wp.length(p - yi - g * n)
    g_open = g
    if g > wp.float64(0.0):
        g_open = wp.length(p - yi)
    gap[i] = g_open
    dt = clock[1]
    if g_open - dt * (u_a - u_b) > tolerance * hi or lateral > tolerance * hi:
        return
    z_a = density[i] * sound_speed[i]
    z_b = w0 * density[a] * sound_speed[a] + t * density[b] * sound_speed[b]
    s_a = normal_component(raw_stress[i] + raw_viscous_stress[i], n)
    s_b = w0 * normal_component(raw_stress[a] + raw_viscous_stress[a], n) \
        + t * normal_component(raw_stress[b] + raw_viscous_stress[b], n)
    # compressive contact, or surfaces still approaching (they would cross within the step
    # though the acoustic estimate says they separate: kinematics decides, no traction then)
    if riemann_stress(z_a, z_b, s_a, s_b, u_a, u_b) >= wp.float64(0.0) and u_a <= u_b:
        return
    correction = wp.float64(0.0)
    if dt > wp.float64(0.0):
        # close a gap in this step (half from each side); undo at most tolerance h of overlap
        correction = wp.float64(0.5) * wp.max(g, wp.float64(0.0)) / dt
    contact_normal[i] = n
    tangent = corner_tangent(n, n_other, other_free, mask, dim)
    contact_tangent[i] = tangent
    e_face = face_gradient_vector(yi, y_facing, n_a, y_other, n_other, wp.length_sq(tangent) < wp.float64(0.25),
                                  n, mass[i] / density[i], hi, n_hoop)
    face_e[i] = e_face
    # the acoustic velocity u* = mean + (s_B - s_A) / (z_A + z_B), its stress term relaxed: it is
    # what makes the two face particles' own normal stresses agree (without it nothing does: the
    # imposed traction is their mean, and each face stress drifts, one up, one down, 2.9 times
    # the interior's von Mises stress on an elastic base); in full it closes a loop whose gain
    # per step is c dt |e'| / 2 on each side, about 1 (the seed's Taylor rods lost their time
    # step). Scaled to a gain of STRESS_RELAXATION / 2 per side, the difference s_B - s_A falls by
    # that fraction each step.
    gain = sound_speed[i] * dt * wp.length(e_face)
    relax = wp.float64(1.0)
    if gain > STRESS_RELAXATION:
        relax = STRESS_RELAXATION / gain
    contact_speed[i] = (z_a * u_a + z_b * u_b + relax * (s_b - s_a)) / (z_a + z_b) + correction


# ---------------------------------------------------------------------------------------------
# Keep-out between bodies: no particle of one contact body ends a step inside another.
#
# The contact condition above acts on surface stress particles, through velocities, and only
# where a partner segment is found within the step; nothing held the other particles (the
# motion particles half a spacing behind the face, a surface particle sliding past another
# body's rim), and two copper rods interpenetrated by up to 4.9 spacings. After the drift,
# three gather launches make the two surfaces a kinematic constraint (a symmetric gap
# closure, then a projection onto the other body's surface):
#
# 1. ``keep_out_surface_closure``: a surface stress particle found inside another body moves
#    out by half its depth (both facing surfaces move half of the overlap: a symmetric
#    overlap closes on the middle line);
# 2. ``keep_out_stress`` and ``keep_out_motion_push``: every particle (stress or motion) still
#    inside another body's surface (the surfaces after step 1) is put onto it; a motion
#    particle that still moves into that body relative to the other body's nearest motion
#    particle ``k`` exchanges the normal impulse ``J = -mu w n`` with it (``w`` the relative
#    normal speed, ``mu`` the pair's reduced mass: a perfectly inelastic pair collision along
#    the surface normal ``n``);
# 3. ``keep_out_motion_apply``: each motion particle takes its own push and impulse and, by
#    gathering over the other bodies' motion particles near it, minus the impulses of those
#    that chose it as partner. The impulses cancel in pairs, so momentum is conserved to
#    round-off; the kinetic energy the exchange takes, ``sum m (|v|^2 - |v'|^2) / 2``, is the
#    energy budget's ``contact_absorbed``.
#
# "Inside" is judged against the other body's free surface segments (``surface_prev`` /
# ``surface_next``: segments on reflecting planes such as the RZ axis are not surface): the
# signed distance to the nearest segment, with the pseudo-normal (sum of the two segment
# normals) at a vertex, which is exact for a 2D polygon once the true nearest segment is
# among the candidates (segments at any surface particle within ``radius``).
# ---------------------------------------------------------------------------------------------


@wp.func
def vertex_normal(v: int, positions: wp.array(dtype=wp.vec3d), surface_prev: wp.array(dtype=wp.int32),
                  surface_next: wp.array(dtype=wp.int32)) -> wp.vec3d:
    """Pseudo-normal at surface vertex ``v``: sum of the outward normals of its free segments."""
    n = wp.vec3d(0.0, 0.0, 0.0)
    if surface_prev[v] >= 0:
        n += segment_normal(positions[surface_prev[v]], positions[v])
    if surface_next[v] >= 0:
        n += segment_normal(positions[v], positions[surface_next[v]])
    return n


@wp.func
def segment_candidate(y: wp.vec3d, a: int, b: int, positions: wp.array(dtype=wp.vec3d),
                      surface_prev: wp.array(dtype=wp.int32), surface_next: wp.array(dtype=wp.int32),
                      best: wp.vec4d) -> wp.vec4d:
    """``best`` = (closest point x, y; squared distance; signed side) updated with segment
    a -> b: side < 0 where ``y`` is behind the segment (inside its body)."""
    ya = positions[a]
    yb = positions[b]
    t = closest_on_segment(y, ya, yb)
    p = ya + t * (yb - ya)
    d = y - p
    d2 = wp.dot(d, d)
    if d2 >= best[2]:
        return best
    n = segment_normal(ya, yb)
    if t <= wp.float64(0.0):
        n = vertex_normal(a, positions, surface_prev, surface_next)
    elif t >= wp.float64(1.0):
        n = vertex_normal(b, positions, surface_prev, surface_next)
    side = wp.dot(d, n)
    return wp.vec4d(p[0], p[1], d2, side)


@wp.func
def depth_in_other_body(grid: CellGrid, y: wp.vec3d, own_body: int, radius: wp.float64,
                        positions: wp.array(dtype=wp.vec3d), body: wp.array(dtype=wp.int32),
                        contact_surface: wp.array(dtype=wp.int32), surface_prev: wp.array(dtype=wp.int32),
                        surface_next: wp.array(dtype=wp.int32)) -> wp.vec4d:
    """Nearest surface point of another contact body than ``own_body`` seen from ``y`` [cm]
    (segments at surface stress particles within ``radius``): (x, y of the point, squared
    distance, signed side); side < 0: ``y`` is inside that body. Squared distance 1e300: none."""
    best = wp.vec4d(0.0, 0.0, 1.0e300, 0.0)
    lo = query_low(grid, y, radius)
    hi = query_high(grid, y, radius, lo)
    r2 = radius * radius
    for group in range(grid.groups):
        if group != own_body:
            for cz in range(lo[2], hi[2] + 1):
                for cy in range(lo[1], hi[1] + 1):
                    base = row_base(grid, cy, cz)
                    for cx in range(lo[0], hi[0] + 1):
                        key = row_key(grid, base, cx, group)
                        for slot in range(grid.cell_start[key], grid.cell_end[key]):
                            j = grid.sorted_ids[slot]
                            if contact_surface[j] != 0 and body[j] != own_body:
                                d = positions[j] - y
                                if wp.dot(d, d) <= r2:
                                    if surface_next[j] >= 0:
                                        best = segment_candidate(y, j, surface_next[j], positions, surface_prev,
                                                                 surface_next, best)
                                    if surface_prev[j] >= 0:
                                        best = segment_candidate(y, surface_prev[j], j, positions, surface_prev,
                                                                 surface_next, best)
    return best


@wp.func
def push_out(y: wp.vec3d, found: wp.vec4d, fraction: wp.float64, max_depth: wp.float64, mask: int,
             dim: int) -> wp.vec3d:
    """Displacement [cm] that takes ``fraction`` of the way from ``y`` inside another body to
    its nearest surface point (zero outside; reflecting-plane components removed). A depth
    beyond ``max_depth`` [cm] is not a penetration (the keep-out runs every step, so a real one
    is at most a step's relative travel): it is the sign of a nearest segment that cannot be
    trusted, at a folded surface (a sliver or a spike of the other body's polyline), and is
    left alone."""
    if found[2] >= wp.float64(1.0e299) or found[3] >= wp.float64(0.0) or found[2] > max_depth * max_depth:
        return wp.vec3d(0.0, 0.0, 0.0)
    p = wp.vec3d(found[0], found[1], wp.float64(0.0))
    return free_components(fraction * (p - y), mask, dim)


@wp.kernel
def keep_out_surface_closure(
    grid: CellGrid,
    positions: wp.array(dtype=wp.vec3d),
    body: wp.array(dtype=wp.int32),
    contact_surface: wp.array(dtype=wp.int32),
    surface_prev: wp.array(dtype=wp.int32),
    surface_next: wp.array(dtype=wp.int32),
    shear_free_mask: wp.array(dtype=wp.int32),
    spacing: wp.array(dtype=wp.float64),
    radius: wp.float64,
    max_depth: wp.float64,
    dim: int,
    closed: wp.array(dtype=wp.vec3d),
):
    """Step 1 (stress particles): ``closed[i]`` [cm] is ``positions[i]`` moved out of another
    body by half its depth for a contact-surface particle, ``positions[i]`` elsewhere."""
    i = wp.tid()
    y = positions[i]
    closed[i] = y
    if halted(grid.fault) or contact_surface[i] == 0:
        return
    found = depth_in_other_body(grid, y, body[i], radius, positions, body, contact_surface, surface_prev,
                                surface_next)
    closed[i] = y + push_out(y, found, wp.float64(0.5), max_depth * spacing[i], shear_free_mask[i], dim)


@wp.kernel
def keep_out_stress(
    grid: CellGrid,
    closed: wp.array(dtype=wp.vec3d),
    body: wp.array(dtype=wp.int32),
    keep_out: wp.array(dtype=wp.int32),
    contact_surface: wp.array(dtype=wp.int32),
    surface_prev: wp.array(dtype=wp.int32),
    surface_next: wp.array(dtype=wp.int32),
    shear_free_mask: wp.array(dtype=wp.int32),
    spacing: wp.array(dtype=wp.float64),
    radius: wp.float64,
    max_depth: wp.float64,
    dim: int,
    movers: int,
    positions: wp.array(dtype=wp.vec3d),
):
    """Step 2 (stress particles of the bodies with ``keep_out[i]`` 1): ``positions[i]`` [cm]
    becomes ``closed[i]``, put onto the other body's surface (of ``closed``) if still inside.
    ``movers`` -1: every body's particles move; 0 or 1: only those of the bodies of that
    parity (a sweep in which the other bodies' surfaces hold still)."""
    i = wp.tid()
    if halted(grid.fault):
        return
    y = closed[i]
    if keep_out[i] != 0 and (movers < 0 or body[i] % 2 == movers):
        found = depth_in_other_body(grid, y, body[i], radius, closed, body, contact_surface, surface_prev,
                                    surface_next)
        y = y + push_out(y, found, wp.float64(1.0), max_depth * spacing[i], shear_free_mask[i], dim)
    positions[i] = y


@wp.kernel
def keep_out_motion_push(
    stress_grid: CellGrid,
    motion_grid: CellGrid,
    closed: wp.array(dtype=wp.vec3d),
    stress_body: wp.array(dtype=wp.int32),
    contact_surface: wp.array(dtype=wp.int32),
    surface_prev: wp.array(dtype=wp.int32),
    surface_next: wp.array(dtype=wp.int32),
    positions: wp.array(dtype=wp.vec3d),
    velocity: wp.array(dtype=wp.vec3d),
    mass: wp.array(dtype=wp.float64),
    motion_body: wp.array(dtype=wp.int32),
    keep_out: wp.array(dtype=wp.int32),
    fixed_mask: wp.array(dtype=wp.int32),
    spacing: wp.array(dtype=wp.float64),
    radius: wp.float64,
    max_depth: wp.float64,
    dim: int,
    push: wp.array(dtype=wp.vec3d),
    impulse: wp.array(dtype=wp.vec3d),
    partner: wp.array(dtype=wp.int32),
):
    """Step 2 (motion particles): ``push[i]`` [cm] onto the other body's surface where ``i`` is
    inside it; ``partner[i]`` the nearest free motion particle of that body within ``radius``
    (-1: none) and ``impulse[i]`` [g cm/us per radian in RZ] the inelastic normal impulse on
    ``i`` (its partner takes minus it). Particles with prescribed velocity components are
    left alone (they neither give nor take an impulse)."""
    i = wp.tid()
    push[i] = wp.vec3d(0.0, 0.0, 0.0)
    impulse[i] = wp.vec3d(0.0, 0.0, 0.0)
    partner[i] = -1
    if halted(stress_grid.fault) or keep_out[i] == 0 or fixed_mask[i] != 0:
        return
    y = positions[i]
    found = depth_in_other_body(stress_grid, y, motion_body[i], radius, closed, stress_body, contact_surface,
                                surface_prev, surface_next)
    dy = push_out(y, found, wp.float64(1.0), max_depth * spacing[i], 0, dim)
    ld = wp.length(dy)
    if ld <= wp.float64(0.0):
        return
    push[i] = dy
    n = dy / ld  # out of the other body
    # the other body: the one whose surface point was found (the nearest motion particle of a
    # body other than i's, which at a contact of two bodies is that one)
    best = int(-1)
    best_d2 = radius * radius
    lo = query_low(motion_grid, y, radius)
    hi = query_high(motion_grid, y, radius, lo)
    for group in range(motion_grid.groups):
        if group != motion_body[i]:
            for cz in range(lo[2], hi[2] + 1):
                for cy in range(lo[1], hi[1] + 1):
                    base = row_base(motion_grid, cy, cz)
                    for cx in range(lo[0], hi[0] + 1):
                        key = row_key(motion_grid, base, cx, group)
                        for slot in range(motion_grid.cell_start[key], motion_grid.cell_end[key]):
                            k = motion_grid.sorted_ids[slot]
                            if keep_out[k] != 0 and fixed_mask[k] == 0 and motion_body[k] != motion_body[i]:
                                d = positions[k] - y
                                d2 = wp.dot(d, d)
                                if d2 < best_d2 or (d2 == best_d2 and best >= 0 and k < best):
                                    best = k
                                    best_d2 = d2
    if best < 0:
        return
    w = wp.dot(velocity[i] - velocity[best], n)
    if w >= wp.float64(0.0):
        return  # already separating from the other body
    mu = mass[i] * mass[best] / (mass[i] + mass[best])
    partner[i] = best
    impulse[i] = -mu * w * n


@wp.kernel
def keep_out_motion_apply(
    motion_grid: CellGrid,
    push: wp.array(dtype=wp.vec3d),
    impulse: wp.array(dtype=wp.vec3d),
    partner: wp.array(dtype=wp.int32),
    mass: wp.array(dtype=wp.float64),
    motion_body: wp.array(dtype=wp.int32),
    radius: wp.float64,
    positions: wp.array(dtype=wp.vec3d),
    velocity: wp.array(dtype=wp.vec3d),
    absorbed: wp.array(dtype=wp.float64),
):
    """Step 3 (motion particles): position += push; velocity += (own impulse - the impulses of
    the particles that chose this one as partner) / mass, gathered in the grid's (index)
    order; ``absorbed[i]`` [Mbar cm^3] += the kinetic energy this takes from the particle."""
    i = wp.tid()
    if halted(motion_grid.fault):
        return
    y = positions[i]
    j_total = impulse[i]
    lo = query_low(motion_grid, y, radius)
    hi = query_high(motion_grid, y, radius, lo)
    for group in range(motion_grid.groups):
        if group != motion_body[i]:
            for cz in range(lo[2], hi[2] + 1):
                for cy in range(lo[1], hi[1] + 1):
                    base = row_base(motion_grid, cy, cz)
                    for cx in range(lo[0], hi[0] + 1):
                        key = row_key(motion_grid, base, cx, group)
                        for slot in range(motion_grid.cell_start[key], motion_grid.cell_end[key]):
                            k = motion_grid.sorted_ids[slot]
                            if partner[k] == i:
                                j_total -= impulse[k]
    positions[i] = y + push[i]
    if wp.length_sq(j_total) > wp.float64(0.0):
        v = velocity[i]
        v_new = v + j_total / mass[i]
        absorbed[i] = absorbed[i] + wp.float64(0.5) * mass[i] * (wp.dot(v, v) - wp.dot(v_new, v_new))
        velocity[i] = v_new


WALL_PARTNER = wp.constant(-2)


@wp.func
def wall_stress(z_a: wp.float64, s_a: wp.float64, u_a: wp.float64) -> wp.float64:
    """Normal stress s* [Mbar] against a rigid wall at rest: the limit z_B -> infinity."""
    return s_a - z_a * u_a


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


@wp.kernel
def rigid_wall_detect(
    clock: wp.array(dtype=wp.float64),
    positions: wp.array(dtype=wp.vec3d),
    spacing: wp.array(dtype=wp.float64),
    wall_side: wp.array(dtype=wp.int32),
    axis: int,
    position: wp.float64,
    loop_prev: wp.array(dtype=wp.int32),
    loop_next: wp.array(dtype=wp.int32),
    free_prev: wp.array(dtype=wp.int32),
    free_next: wp.array(dtype=wp.int32),
    shear_free_mask: wp.array(dtype=wp.int32),
    velocity: wp.array(dtype=wp.vec3d),
    raw_stress: wp.array(dtype=wp.mat33d),
    raw_viscous_stress: wp.array(dtype=wp.mat33d),
    density: wp.array(dtype=wp.float64),
    sound_speed: wp.array(dtype=wp.float64),
    mass: wp.array(dtype=wp.float64),
    fit_dbar: wp.array(dtype=wp.vec3d),
    tolerance: wp.float64,
    dim: int,
    n_hoop: int,
    after_pairs: int,
    contact_normal: wp.array(dtype=wp.vec3d),
    contact_speed: wp.array(dtype=wp.float64),
    contact_tangent: wp.array(dtype=wp.vec3d),
    partner: wp.array(dtype=wp.vec2i),
    partner_t: wp.array(dtype=wp.float64),
    normal_velocities: wp.array(dtype=wp.vec2d),
    gap: wp.array(dtype=wp.float64),
    face_e: wp.array(dtype=wp.vec3d),
):
    """Activity, normal and Riemann state of surface particles against one rigid wall
    ``x[axis] = position`` [cm]; ``wall_side[i]`` is +1 or -1 for the side particle ``i``'s body
    lies on, 0 for particles the wall ignores. Same outputs as :func:`contact_detect`.

    ``after_pairs`` 1: :func:`contact_detect` or an earlier wall has already written this
    step's outputs for every particle; a particle in contact there is left alone (a particle
    carries one contact condition: at the corner of two walls the first listed holds). 0: this
    is the step's first contact launch, which resets the outputs of every particle.

    3D (no surface mesh; the 2D polylines ``loop_prev`` / ``loop_next`` are not read): the edge
    of the contact face is told by the meshless outward normal ``-fit_dbar`` (the fit's mean
    neighbour offset [cm], :func:`wall_edge_tangent_3d`), and the face vector is
    ``e' = -(2 / h) n``: the particle's share of the face over its volume, ``A / V``, is
    ``2 / h`` for every node of an undeformed face (a face, edge or corner node owns
    ``h^2 (h/2)``, ``h^2/2 (h/2)``, ``h^2/4 (h/2)`` and ``h^2``, ``h^2/2``, ``h^2/4`` of it), and
    ``2 / h`` is the bound :func:`face_gradient_vector` holds a stretched face to in 2D.
    """
    i = wp.tid()
    if after_pairs == 0:
        reset_contact(i, contact_normal, contact_speed, contact_tangent, partner, partner_t, normal_velocities, gap)
        face_e[i] = wp.vec3d(0.0, 0.0, 0.0)
    side = wall_side[i]
    if side == 0:
        return
    if after_pairs == 1:
        if wp.length_sq(contact_normal[i]) > wp.float64(0.25):
            return
    yi = positions[i]
    hi = spacing[i]
    # the wall's normal, from the body towards the wall
    n = wp.vec3d(0.0, 0.0, 0.0)
    n[axis] = -wp.float64(side)
    mask = shear_free_mask[i]
    n = free_components(n, mask, dim)
    if wp.length(n) <= wp.float64(0.5):
        return  # the wall's normal is a direction the particle may not move in
    g = wp.float64(side) * (yi[axis] - position)
    u_a = wp.dot(velocity[i], n)
    dt = clock[1]
    # the gap output is the smallest over the other bodies and walls
    gap[i] = wp.min(gap[i], g)
    # touching is judged on the gap to the body's mirror image in the wall, 2 g, as two bodies
    # meeting head-on judge the gap between them: the wall then acts as the mirrored body would
    if wp.float64(2.0) * (g - dt * u_a) > tolerance * hi:
        return
    z_a = density[i] * sound_speed[i]
    s_a = normal_component(raw_stress[i] + raw_viscous_stress[i], n)
    if wall_stress(z_a, s_a, u_a) >= wp.float64(0.0) and u_a <= wp.float64(0.0):
        return
    correction = wp.float64(0.0)
    if dt > wp.float64(0.0):
        correction = wp.max(g, wp.float64(0.0)) / dt
    contact_normal[i] = n
    contact_speed[i] = correction
    partner[i] = wp.vec2i(WALL_PARTNER, WALL_PARTNER)
    partner_t[i] = wp.float64(0.0)
    normal_velocities[i] = wp.vec2d(u_a, 0.0)
    if dim == 3:
        contact_tangent[i] = wall_edge_tangent_3d(n, free_components(-fit_dbar[i], mask, dim), mask)
        face_e[i] = -(wp.float64(2.0) / hi) * n
        return
    # a corner: of i's two segments the one that faces the wall is in contact; the other, if
    # free and turned away from the wall, keeps its traction-free direction
    na_prev = segment_normal(positions[loop_prev[i]], yi)
    na_next = segment_normal(yi, positions[loop_next[i]])
    n_facing = na_prev
    n_other = na_next
    y_facing = positions[loop_prev[i]]
    y_other = positions[loop_next[i]]
    other_free = free_next[i] >= 0
    if wp.dot(na_next, n) > wp.dot(na_prev, n):
        n_facing = na_next
        n_other = na_prev
        y_facing = positions[loop_next[i]]
        y_other = positions[loop_prev[i]]
        other_free = free_prev[i] >= 0
    tangent = corner_tangent(n, n_other, other_free, mask, dim)
    contact_tangent[i] = tangent
    face_e[i] = face_gradient_vector(yi, y_facing, n_facing, y_other, n_other, wp.length_sq(tangent) < wp.float64(0.25),
                                     n, mass[i] / density[i], hi, n_hoop)


#: 3D contact: a partner particle counts as across the gap when its offset beside ``i``
#: (perpendicular to the contact normal) is at most this many spacings: on a face lattice the
#: nearest particle of the other face lies within ``h / sqrt(2)`` sideways
CONTACT_LATERAL_3D = wp.constant(wp.float64(0.75))


@wp.func
def unit_or_zero(v: wp.vec3d) -> wp.vec3d:
    lv = wp.length(v)
    if lv > wp.float64(0.0):
        return v / lv
    return v


@wp.kernel
def contact_detect_3d(
    grid: CellGrid,
    clock: wp.array(dtype=wp.float64),
    positions: wp.array(dtype=wp.vec3d),
    spacing: wp.array(dtype=wp.float64),
    body: wp.array(dtype=wp.int32),
    contact_surface: wp.array(dtype=wp.int32),
    shear_free_mask: wp.array(dtype=wp.int32),
    velocity: wp.array(dtype=wp.vec3d),
    raw_stress: wp.array(dtype=wp.mat33d),
    raw_viscous_stress: wp.array(dtype=wp.mat33d),
    density: wp.array(dtype=wp.float64),
    sound_speed: wp.array(dtype=wp.float64),
    fit_dbar: wp.array(dtype=wp.vec3d),
    search_scale: wp.float64,
    tolerance: wp.float64,
    contact_normal: wp.array(dtype=wp.vec3d),
    contact_speed: wp.array(dtype=wp.float64),
    contact_tangent: wp.array(dtype=wp.vec3d),
    partner: wp.array(dtype=wp.vec2i),
    partner_t: wp.array(dtype=wp.float64),
    normal_velocities: wp.array(dtype=wp.vec2d),
    gap: wp.array(dtype=wp.float64),
    face_e: wp.array(dtype=wp.vec3d),
):
    """3D body-body contact (no surface mesh): the outputs of :func:`contact_detect`.

    The partner is the nearest surface stress particle ``j`` of another contact body within
    ``search_scale h_i`` (partner ``(j, j)``, ``t = 0``: B's fields are ``j``'s). The normal is
    ``n = (n_A - n_B) / |n_A - n_B|`` from the two particles' meshless outward normals
    ``-dbar`` (components along reflecting planes removed), the gap ``g = (y_j - y_i) . n``;
    ``j`` must lie across it, within :data:`CONTACT_LATERAL_3D` spacings sideways. Activity,
    the Riemann state, the imposed normal velocity (impedance-weighted mean plus ``g / (2 dt)``)
    and the compressive-only traction are those of 2D; the face edge and the face vector
    ``e' = -(2 / h) n`` are those of :func:`rigid_wall_detect` in 3D. A body meeting its mirror
    image (a lattice and its reflection) then sees its image particle, ``n`` is the mirror's
    normal, ``u_B = -u_A``, ``s_B = s_A``, and the condition is the rigid wall's.
    """
    i = wp.tid()
    if halted(grid.fault):
        return
    reset_contact(i, contact_normal, contact_speed, contact_tangent, partner, partner_t, normal_velocities, gap)
    face_e[i] = wp.vec3d(0.0, 0.0, 0.0)
    if contact_surface[i] == 0:
        return
    yi = positions[i]
    hi = spacing[i]
    radius = search_scale * hi
    best = nearest_other_surface(grid, yi, radius, body[i], body, contact_surface, positions)
    if best < 0:
        return
    mask = shear_free_mask[i]
    outward = free_components(-fit_dbar[i], mask, 3)
    n_a = unit_or_zero(outward)
    n_b = unit_or_zero(free_components(-fit_dbar[best], shear_free_mask[best], 3))
    n = free_components(n_a - n_b, mask, 3)
    ln = wp.length(n)
    if ln <= wp.float64(1.0e-12):
        return
    n = n / ln
    partner[i] = wp.vec2i(best, best)
    partner_t[i] = wp.float64(0.0)
    u_a = wp.dot(velocity[i], n)
    u_b = wp.dot(velocity[best], n)
    normal_velocities[i] = wp.vec2d(u_a, u_b)
    d = positions[best] - yi
    g = wp.dot(d, n)
    lateral = wp.length(d - g * n)
    gap[i] = g
    dt = clock[1]
    if g - dt * (u_a - u_b) > tolerance * hi or lateral > CONTACT_LATERAL_3D * hi:
        return
    z_a = density[i] * sound_speed[i]
    z_b = density[best] * sound_speed[best]
    s_a = normal_component(raw_stress[i] + raw_viscous_stress[i], n)
    s_b = normal_component(raw_stress[best] + raw_viscous_stress[best], n)
    if riemann_stress(z_a, z_b, s_a, s_b, u_a, u_b) >= wp.float64(0.0) and u_a <= u_b:
        return
    correction = wp.float64(0.0)
    if dt > wp.float64(0.0):
        correction = wp.float64(0.5) * wp.max(g, wp.float64(0.0)) / dt
    contact_normal[i] = n
    contact_speed[i] = (z_a * u_a + z_b * u_b) / (z_a + z_b) + correction
    contact_tangent[i] = wall_edge_tangent_3d(n, outward, mask)
    face_e[i] = -(wp.float64(2.0) / hi) * n


@wp.kernel
def contact_velocity(
    positions: wp.array(dtype=wp.vec3d),
    spacing: wp.array(dtype=wp.float64),
    contact_normal: wp.array(dtype=wp.vec3d),
    contact_speed: wp.array(dtype=wp.float64),
    fit_e: wp.array(dtype=wp.vec3d),
    face_e: wp.array(dtype=wp.vec3d),
    dim: int,
    n_hoop: int,
    velocity: wp.array(dtype=wp.vec3d),
    velocity_gradient: wp.array(dtype=wp.mat33d),
):
    """Impose the contact normal velocity [cm/us] on the stress particle and correct L [1/us]:
    ``L <- L - dv_s e'^T`` with the face vector ``e'`` of :func:`face_gradient_vector` (the
    fit's own ``e`` passed too small a force to the body) where it is set (rigid walls), the
    fit's ``e`` where ``face_e`` is zero (contact between bodies)."""
    i = wp.tid()
    n = contact_normal[i]
    if wp.length_sq(n) < wp.float64(0.25):
        return
    vs = velocity[i]
    dv = (contact_speed[i] - wp.dot(vs, n)) * n
    vs = vs + dv
    e_used = face_e[i]
    if wp.length_sq(e_used) == wp.float64(0.0):
        e_used = fit_e[i]
    lg = velocity_gradient[i] - wp.outer(dv, e_used)
    lg = complete_velocity_gradient(lg, vs, positions[i][0], spacing[i], dim, n_hoop)
    velocity[i] = vs
    velocity_gradient[i] = lg


@wp.kernel
def contact_stress(
    contact_normal: wp.array(dtype=wp.vec3d),
    contact_tangent: wp.array(dtype=wp.vec3d),
    partner: wp.array(dtype=wp.vec2i),
    partner_t: wp.array(dtype=wp.float64),
    normal_velocities: wp.array(dtype=wp.vec2d),
    raw_stress: wp.array(dtype=wp.mat33d),
    raw_viscous_stress: wp.array(dtype=wp.mat33d),
    density: wp.array(dtype=wp.float64),
    sound_speed: wp.array(dtype=wp.float64),
    stress: wp.array(dtype=wp.mat33d),
    viscous_stress: wp.array(dtype=wp.mat33d),
    contact_traction: wp.array(dtype=wp.float64),
):
    """Frictionless contact stress [Mbar]: normal traction s* from the step's unprojected
    stresses, zero shear traction. ``contact_traction`` records s* (0 where not in contact)."""
    i = wp.tid()
    contact_traction[i] = wp.float64(0.0)
    n = contact_normal[i]
    if wp.length_sq(n) < wp.float64(0.25):
        return
    ab = partner[i]
    t = partner_t[i]
    w0 = wp.float64(1.0) - t
    a = ab[0]
    b = ab[1]
    u = normal_velocities[i]
    z_a = density[i] * sound_speed[i]
    s_a = normal_component(raw_stress[i] + raw_viscous_stress[i], n)
    s_star = wp.float64(0.0)
    if a == WALL_PARTNER:
        s_star = wp.min(wall_stress(z_a, s_a, u[0]), wp.float64(0.0))
    else:
        z_b = w0 * density[a] * sound_speed[a] + t * density[b] * sound_speed[b]
        s_b = w0 * normal_component(raw_stress[a] + raw_viscous_stress[a], n) \
            + t * normal_component(raw_stress[b] + raw_viscous_stress[b], n)
        s_star = wp.min(riemann_stress(z_a, z_b, s_a, s_b, u[0], u[1]), wp.float64(0.0))
    tangent = contact_tangent[i]
    proj = wp.identity(n=3, dtype=wp.float64) - wp.outer(n, n) - wp.outer(tangent, tangent)
    stress[i] = proj * raw_stress[i] * proj + s_star * wp.outer(n, n)
    viscous_stress[i] = proj * raw_viscous_stress[i] * proj
    contact_traction[i] = s_star


@wp.kernel
def wall_keep_out(
    side: wp.array(dtype=wp.int32),
    axis: int,
    position: wp.float64,
    mass: wp.array(dtype=wp.float64),
    with_velocity: int,
    positions: wp.array(dtype=wp.vec3d),
    velocity: wp.array(dtype=wp.vec3d),
    absorbed: wp.array(dtype=wp.float64),
):
    """No particle of a wall's bodies behind the wall ``x[axis] = position`` [cm] at the end of
    a step: ``side[i]`` (+1/-1, 0 ignored) is the side its body lies on. A particle found behind
    is put back on the wall; a motion particle (``with_velocity`` 1) on it that still moves
    into the wall loses that velocity component (an inelastic hit on the rigid wall), and the
    kinetic energy it loses, ``m u_n^2 / 2`` [Mbar cm^3], is added to ``absorbed[i]`` (the
    energy budget's ``wall_absorbed``). Only particles that reach the wall are touched, so a
    surface held by the contact condition is left as it is. The wall takes the momentum."""
    i = wp.tid()
    sd = side[i]
    if sd == 0:
        return
    p = positions[i]
    g = wp.float64(sd) * (p[axis] - position)
    if g > wp.float64(0.0):
        return
    if g < wp.float64(0.0):
        p[axis] = position
        positions[i] = p
    if with_velocity == 1:
        v = velocity[i]
        u = wp.float64(sd) * v[axis]
        if u < wp.float64(0.0):
            absorbed[i] = absorbed[i] + wp.float64(0.5) * mass[i] * u * u
            v[axis] = wp.float64(0.0)
            velocity[i] = v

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
   term relaxed by ``beta <= 1``, see :func:`contact_detect` and
   :func:`.contact_face.face_gradient_vector`) (the gap correction: both sides move by half of it, so a gap left at
   first contact just closes at the end of the step), a prescribed velocity along ``n``:
   ``v_s <- v_s + (u_imposed - v_s . n) n`` and, since ``L = sum w v_a (B d)^T - v_s e^T``
   is linear in ``v_s``, ``L <- L - dv_s e^T`` (hoop rate ``v_r / r`` recomputed). The
   compatible force then treats that direction as prescribed (``stress_constraint_normal``
   in :mod:`.momentum`);
6. **stress** (after the constitutive update and the free-surface projection, on the
   unprojected stresses of the step): frictionless contact, ``sigma <- P sigma P + s* n n^T``
   with ``P = I - n n^T`` (zero shear traction, normal traction ``s*``), the viscous stress
   projected with ``P``. Inactive particles keep the free-surface condition.

A rigid wall (:class:`wsph.scene.RigidWall`, :func:`.rigid_wall.rigid_wall_detect`) is the same
condition against a body at rest with infinite impedance: ``n`` is the wall's normal,
``u* = 0`` and ``s* = s_A - z_A u_A`` (the limits of the formulas above as ``z_B`` grows), the
gap ``g`` is the distance to the wall and the correction closes all of it (the wall does not
move half of it), and touching is judged on ``2 g``, the gap to the body's mirror image, so
that the wall acts as the mirrored body of a symmetric impact would; the partner is marked
``(-2, -2)``.

The face geometry and the Riemann state are in :mod:`.contact_face`; the rigid wall in
:mod:`.rigid_wall`; the keep-out between bodies after the drift in :mod:`.keep_out`.

Every kernel writes only its own particle (gather-style, deterministic, no atomics): the
search reads the other body's velocities and stresses from arrays nobody writes in that
launch, and the velocity and stress updates are separate launches.
"""

import warp as wp


import warp as wp

from .boundary import free_components, segment_normal
from .cell_grid import CellGrid, query_cell_count, query_cell_key, query_high, query_low
from .contact_face import (WALL_PARTNER, closest_on_segment, face_tangent_and_vector, facing_segment, own_state,
                           reset_contact, riemann_stress, segment_state, unit_or_zero, wall_edge_tangent_3d,
                           wall_stress)
from .guards import halted
from .mls import complete_velocity_gradient
from .views import ContactState, MlsFit, StressSet, UnprojectedStress



#: fraction of the difference of the two face particles' normal stresses that the acoustic
#: term of the imposed velocity removes per step (see contact_detect)
STRESS_RELAXATION = wp.constant(wp.float64(0.5))


@wp.func
def nearest_other_surface(grid: CellGrid, yi: wp.vec3d, radius: wp.float64, own_body: int, stress: StressSet,
                          contact: ContactState) -> int:
    """The nearest contact-surface stress particle of a body other than ``own_body`` within
    ``radius`` [cm] of ``yi`` (-1: none). The grid is grouped by body, so only the other bodies'
    groups are visited; ties go to the smaller index (independent of the grid)."""
    best = int(-1)
    best_d2 = radius * radius
    lo = query_low(grid, yi, radius)
    hi = query_high(grid, yi, radius, lo)
    for group in range(grid.groups):
        if group != own_body:
            for c in range(query_cell_count(lo, hi)):
                key = query_cell_key(grid, lo, hi, c, group)
                for slot in range(grid.cell_start[key], grid.cell_end[key]):
                    j = grid.sorted_ids[slot]
                    if contact.contact_surface[j] != 0 and stress.body[j] != own_body:
                        d = stress.positions[j] - yi
                        d2 = wp.dot(d, d)
                        if d2 < best_d2 or (d2 == best_d2 and best >= 0 and j < best):
                            best = j
                            best_d2 = d2
    return best



@wp.func
def partner_candidate(i: int, grid: CellGrid, stress: StressSet, contact: ContactState, search_scale: wp.float64):
    """Reset particle ``i``'s contact outputs; then (its partner candidate, its position [cm],
    its spacing [cm]): the candidate is the nearest surface particle of another contact body
    within ``search_scale h_i`` (-1: none, or ``i`` is not a contact-surface particle)."""
    reset_contact(i, contact)
    yi = stress.positions[i]
    hi = stress.spacing[i]
    best = int(-1)
    if contact.contact_surface[i] != 0:
        best = nearest_other_surface(grid, yi, search_scale * hi, stress.body[i], stress, contact)
    return best, yi, hi


@wp.kernel
def contact_detect(grid: CellGrid, clock: wp.array(dtype=wp.float64), stress: StressSet, contact: ContactState,
                   raw: UnprojectedStress, rest_lengths: wp.array(dtype=wp.vec2d), search_scale: wp.float64,
                   tolerance: wp.float64, dim: int, n_hoop: int):
    """Partner segment, normal, Riemann state and activity of each contact-surface particle.

    Outputs per stress particle (fields of ``contact``): ``normal`` (unit, A to B; zero when not
    in contact), ``speed`` [cm/us] the normal velocity to impose, ``partner`` (a, b) the
    contact segment (-1, -1: none; -2, -2: a rigid wall, :func:`.rigid_wall.rigid_wall_detect`),
    ``partner_t``, ``normal_velocities`` (u_A, u_B) [cm/us] of this step before the constraint,
    ``gap`` [cm] (large when no partner), ``tangent`` and ``face_e``. ``rest_lengths[i]`` [cm]:
    the lengths of ``i``'s two polyline segments (to ``loop_prev``, to ``loop_next``) in its
    body's lattice where its conditions ask for the face bound ``"lattice"``, else 0
    (:func:`.contact_face.face_gradient_vector`).
    """
    i = wp.tid()
    if halted(grid.fault):
        return  # after a fault: nothing is searched in a blown-up state (the host restores)
    best, yi, hi = partner_candidate(i, grid, stress, contact, search_scale)
    if best < 0:
        return
    # the nearer of the two segments of B's polyline at the nearest particle
    yj = stress.positions[best]
    pj = contact.loop_prev[best]
    nj = contact.loop_next[best]
    t_prev = closest_on_segment(yi, stress.positions[pj], yj)
    t_next = closest_on_segment(yi, yj, stress.positions[nj])
    q_prev = stress.positions[pj] + t_prev * (yj - stress.positions[pj])
    q_next = yj + t_next * (stress.positions[nj] - yj)
    n_a = segment_normal(stress.positions[contact.loop_prev[i]], yi) \
        + segment_normal(yi, stress.positions[contact.loop_next[i]])
    la = wp.length(n_a)
    if la > wp.float64(0.0):
        n_a = n_a / la
    d_prev = wp.length(q_prev - yi)
    d_next = wp.length(q_next - yi)
    use_next = d_next < d_prev
    if wp.abs(d_next - d_prev) <= wp.float64(0.01) * hi:
        # (nearly) equidistant, e.g. both end at the nearest particle: take the segment that
        # faces i (the choice must not depend on which way B's polyline runs)
        facing_prev = -wp.dot(segment_normal(stress.positions[pj], yj), n_a)
        facing_next = -wp.dot(segment_normal(yj, stress.positions[nj]), n_a)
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
    n_b = segment_normal(stress.positions[a], stress.positions[b])
    # A's side of the contact: of i's two segments the one that faces B's segment (at an edge
    # or a corner the other one belongs to the free surface, whose normal must not tilt n)
    n_a, n_other, y_facing, y_other, other_free, rest_facing, rest_other = facing_segment(i, yi, -n_b, stress, contact,
                                                                                          rest_lengths)
    mask = stress.shear_free_mask[i]
    n = free_components(n_a - n_b, mask, dim)
    ln = wp.length(n)
    if ln <= wp.float64(1.0e-12):
        return
    n = n / ln
    contact.partner[i] = wp.vec2i(a, b)
    contact.partner_t[i] = t
    w0 = wp.float64(1.0) - t
    u_a = wp.dot(stress.velocity[i], n)
    u_b = wp.dot(w0 * stress.velocity[a] + t * stress.velocity[b], n)
    contact.normal_velocities[i] = wp.vec2d(u_a, u_b)
    g = wp.dot(p - yi, n)
    # the partner point must lie across the gap, not beside i: the offset along n alone would
    # call a point beside i "touching" or even "overlapping" (a folded edge of the mushroomed
    # face, an edge passing another body's edge). An open gap is the distance to it.
    lateral = wp.length(p - yi - g * n)
    g_open = g
    if g > wp.float64(0.0):
        g_open = wp.length(p - yi)
    contact.gap[i] = g_open
    dt = clock[1]
    if g_open - dt * (u_a - u_b) > tolerance * hi or lateral > tolerance * hi:
        return
    z_a, s_a = own_state(i, n, stress, raw)
    z_b, s_b = segment_state(a, b, t, n, stress, raw)
    # compressive contact, or surfaces still approaching (they would cross within the step
    # though the acoustic estimate says they separate: kinematics decides, no traction then)
    if riemann_stress(z_a, z_b, s_a, s_b, u_a, u_b) >= wp.float64(0.0) and u_a <= u_b:
        return
    correction = wp.float64(0.0)
    if dt > wp.float64(0.0):
        # close a gap in this step (half from each side); undo at most tolerance h of overlap
        correction = wp.float64(0.5) * wp.max(g, wp.float64(0.0)) / dt
    contact.normal[i] = n
    tangent, e_face = face_tangent_and_vector(yi, n, n_a, n_other, y_facing, y_other, other_free, rest_facing,
                                              rest_other, mask, dim, stress.mass[i] / stress.density[i], hi, n_hoop)
    contact.tangent[i] = tangent
    contact.face_e[i] = e_face
    # the acoustic velocity u* = mean + (s_B - s_A) / (z_A + z_B), its stress term relaxed: it is
    # what makes the two face particles' own normal stresses agree (without it nothing does: the
    # imposed traction is their mean, and each face stress drifts, one up, one down, 2.9 times
    # the interior's von Mises stress on an elastic base); in full it closes a loop whose gain
    # per step is c dt |e'| / 2 on each side, about 1 (the seed's Taylor rods lost their time
    # step). Scaled to a gain of STRESS_RELAXATION / 2 per side, the difference s_B - s_A falls by
    # that fraction each step.
    gain = stress.sound_speed[i] * dt * wp.length(e_face)
    relax = wp.float64(1.0)
    if gain > STRESS_RELAXATION:
        relax = STRESS_RELAXATION / gain
    contact.speed[i] = (z_a * u_a + z_b * u_b + relax * (s_b - s_a)) / (z_a + z_b) + correction



#: 3D contact: a partner particle counts as across the gap when its offset beside ``i``
#: (perpendicular to the contact normal) is at most this many spacings: on a face lattice the
#: nearest particle of the other face lies within ``h / sqrt(2)`` sideways
CONTACT_LATERAL_3D = wp.constant(wp.float64(0.75))


@wp.kernel
def contact_detect_3d(grid: CellGrid, clock: wp.array(dtype=wp.float64), stress: StressSet, contact: ContactState,
                      raw: UnprojectedStress, fit: MlsFit, search_scale: wp.float64, tolerance: wp.float64):
    """3D body-body contact (no surface mesh): the outputs of :func:`contact_detect`.

    The partner is the nearest surface stress particle ``j`` of another contact body within
    ``search_scale h_i`` (partner ``(j, j)``, ``t = 0``: B's fields are ``j``'s). The normal is
    ``n = (n_A - n_B) / |n_A - n_B|`` from the two particles' meshless outward normals
    ``-dbar`` (components along reflecting planes removed), the gap ``g = (y_j - y_i) . n``;
    ``j`` must lie across it, within :data:`CONTACT_LATERAL_3D` spacings sideways. Activity,
    the Riemann state, the imposed normal velocity (impedance-weighted mean plus ``g / (2 dt)``)
    and the compressive-only traction are those of 2D; the face edge and the face vector
    ``e' = -(2 / h) n`` are those of :func:`.rigid_wall.rigid_wall_detect` in 3D. A body meeting its mirror
    image (a lattice and its reflection) then sees its image particle, ``n`` is the mirror's
    normal, ``u_B = -u_A``, ``s_B = s_A``, and the condition is the rigid wall's.
    """
    i = wp.tid()
    if halted(grid.fault):
        return
    best, yi, hi = partner_candidate(i, grid, stress, contact, search_scale)
    if best < 0:
        return
    mask = stress.shear_free_mask[i]
    outward = free_components(-fit.dbar[i], mask, 3)
    n_a = unit_or_zero(outward)
    n_b = unit_or_zero(free_components(-fit.dbar[best], stress.shear_free_mask[best], 3))
    n = free_components(n_a - n_b, mask, 3)
    ln = wp.length(n)
    if ln <= wp.float64(1.0e-12):
        return
    n = n / ln
    contact.partner[i] = wp.vec2i(best, best)
    contact.partner_t[i] = wp.float64(0.0)
    u_a = wp.dot(stress.velocity[i], n)
    u_b = wp.dot(stress.velocity[best], n)
    contact.normal_velocities[i] = wp.vec2d(u_a, u_b)
    d = stress.positions[best] - yi
    g = wp.dot(d, n)
    lateral = wp.length(d - g * n)
    contact.gap[i] = g
    dt = clock[1]
    if g - dt * (u_a - u_b) > tolerance * hi or lateral > CONTACT_LATERAL_3D * hi:
        return
    z_a, s_a = own_state(i, n, stress, raw)
    z_b, s_b = own_state(best, n, stress, raw)
    if riemann_stress(z_a, z_b, s_a, s_b, u_a, u_b) >= wp.float64(0.0) and u_a <= u_b:
        return
    correction = wp.float64(0.0)
    if dt > wp.float64(0.0):
        correction = wp.float64(0.5) * wp.max(g, wp.float64(0.0)) / dt
    contact.normal[i] = n
    contact.speed[i] = (z_a * u_a + z_b * u_b) / (z_a + z_b) + correction
    contact.tangent[i] = wall_edge_tangent_3d(n, outward, mask)
    contact.face_e[i] = -(wp.float64(2.0) / hi) * n



@wp.kernel
def contact_velocity(stress: StressSet, contact: ContactState, fit: MlsFit, dim: int, n_hoop: int):
    """Impose the contact normal velocity [cm/us] on the stress particle and correct L [1/us]:
    ``L <- L - dv_s e'^T`` with the face vector ``e'`` of :func:`.contact_face.face_gradient_vector` (the
    fit's own ``e`` passed too small a force to the body), set for faces on rigid walls and
    between bodies alike; the fit's ``e`` where ``face_e`` is zero (a contact without a face
    vector)."""
    i = wp.tid()
    n = contact.normal[i]
    if wp.length_sq(n) < wp.float64(0.25):
        return
    vs = stress.velocity[i]
    dv = (contact.speed[i] - wp.dot(vs, n)) * n
    vs = vs + dv
    e_used = contact.face_e[i]
    if wp.length_sq(e_used) == wp.float64(0.0):
        e_used = fit.e[i]
    lg = stress.velocity_gradient[i] - wp.outer(dv, e_used)
    lg = complete_velocity_gradient(lg, vs, stress.positions[i][0], stress.spacing[i], dim, n_hoop)
    stress.velocity[i] = vs
    stress.velocity_gradient[i] = lg


@wp.kernel
def contact_stress(contact: ContactState, raw: UnprojectedStress, stress: StressSet):
    """Frictionless contact stress [Mbar]: normal traction s* from the step's unprojected
    stresses, zero shear traction. ``contact.traction`` records s* (0 where not in contact)."""
    i = wp.tid()
    contact.traction[i] = wp.float64(0.0)
    n = contact.normal[i]
    if wp.length_sq(n) < wp.float64(0.25):
        return
    ab = contact.partner[i]
    u = contact.normal_velocities[i]
    z_a, s_a = own_state(i, n, stress, raw)
    s_star = wp.float64(0.0)
    if ab[0] == WALL_PARTNER:
        s_star = wp.min(wall_stress(z_a, s_a, u[0]), wp.float64(0.0))
    else:
        z_b, s_b = segment_state(ab[0], ab[1], contact.partner_t[i], n, stress, raw)
        s_star = wp.min(riemann_stress(z_a, z_b, s_a, s_b, u[0], u[1]), wp.float64(0.0))
    tangent = contact.tangent[i]
    proj = wp.identity(n=3, dtype=wp.float64) - wp.outer(n, n) - wp.outer(tangent, tangent)
    stress.stress[i] = proj * raw.raw_stress[i] * proj + s_star * wp.outer(n, n)
    stress.viscous_stress[i] = proj * raw.raw_viscous_stress[i] * proj
    contact.traction[i] = s_star



# the launcher sees the contact condition as one module: its rigid-wall and keep-out kernels
from .keep_out import (keep_out_motion_apply, keep_out_motion_push, keep_out_stress,  # noqa: E402,F401
                       keep_out_surface_closure)
from .rigid_wall import rigid_wall_detect, wall_keep_out  # noqa: E402,F401

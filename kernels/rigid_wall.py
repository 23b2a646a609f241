"""A rigid wall: the contact condition (:mod:`.contact`) against a body at rest with infinite impedance.

The wall is the plane ``x[axis] = position`` [cm] (:class:`wsph.scene.RigidWall`); ``n`` is its
normal, ``u* = 0`` and ``s* = s_A - z_A u_A`` (the limits of the contact formulas as ``z_B``
grows), the gap ``g`` is the distance to the wall and the correction closes all of it (the wall
does not move half of it), and touching is judged on ``2 g``, the gap to the body's mirror
image, so that the wall acts as the mirrored body of a symmetric impact would; the partner is
marked ``(-2, -2)`` (:data:`.contact_face.WALL_PARTNER`). After the drift, :func:`wall_keep_out`
puts back any particle found behind the wall.
"""

import warp as wp

from .boundary import free_components
from .contact_face import (WALL_PARTNER, face_tangent_and_vector, facing_segment, own_state, reset_contact,
                           wall_edge_tangent_3d, wall_stress)
from .views import ContactState, MlsFit, StressSet, UnprojectedStress


@wp.kernel
def rigid_wall_detect(clock: wp.array(dtype=wp.float64), stress: StressSet, wall_side: wp.array(dtype=wp.int32),
                      axis: int, position: wp.float64, contact: ContactState, raw: UnprojectedStress, fit: MlsFit,
                      rest_lengths: wp.array(dtype=wp.vec2d), tolerance: wp.float64, dim: int, n_hoop: int,
                      after_pairs: int):
    """Activity, normal and Riemann state of surface particles against one rigid wall
    ``x[axis] = position`` [cm]; ``wall_side[i]`` is +1 or -1 for the side particle ``i``'s body
    lies on, 0 for particles the wall ignores. Same outputs as :func:`.contact.contact_detect`.

    ``after_pairs`` 1: :func:`.contact.contact_detect` or an earlier wall has already written this
    step's outputs for every particle; a particle in contact there is left alone (a particle
    carries one contact condition: at the corner of two walls the first listed holds). 0: this
    is the step's first contact launch, which resets the outputs of every particle.

    3D (no surface mesh; the 2D polylines ``loop_prev`` / ``loop_next`` are not read): the edge
    of the contact face is told by the meshless outward normal ``-fit_dbar`` (the fit's mean
    neighbour offset [cm], :func:`wall_edge_tangent_3d`), and the face vector is
    ``e' = -(2 / h) n``: the particle's share of the face over its volume, ``A / V``, is
    ``2 / h`` for every node of an undeformed face (a face, edge or corner node owns
    ``h^2 (h/2)``, ``h^2/2 (h/2)``, ``h^2/4 (h/2)`` and ``h^2``, ``h^2/2``, ``h^2/4`` of it), and
    ``2 / h`` is the bound :func:`.contact_face.face_gradient_vector` holds a stretched face to in
    2D by default. ``rest_lengths`` [cm]: 2D, the particle's two polyline segments in its body's
    lattice where the face bound is ``"lattice"``, else 0 (as for :func:`.contact.contact_detect`).
    """
    i = wp.tid()
    if after_pairs == 0:
        reset_contact(i, contact)
    side = wall_side[i]
    if side == 0:
        return
    if after_pairs == 1:
        if wp.length_sq(contact.normal[i]) > wp.float64(0.25):
            return
    yi = stress.positions[i]
    hi = stress.spacing[i]
    # the wall's normal, from the body towards the wall
    n = wp.vec3d(0.0, 0.0, 0.0)
    n[axis] = -wp.float64(side)
    mask = stress.shear_free_mask[i]
    n = free_components(n, mask, dim)
    if wp.length(n) <= wp.float64(0.5):
        return  # the wall's normal is a direction the particle may not move in
    g = wp.float64(side) * (yi[axis] - position)
    u_a = wp.dot(stress.velocity[i], n)
    dt = clock[1]
    # the gap output is the smallest over the other bodies and walls
    contact.gap[i] = wp.min(contact.gap[i], g)
    # touching is judged on the gap to the body's mirror image in the wall, 2 g, as two bodies
    # meeting head-on judge the gap between them: the wall then acts as the mirrored body would
    if wp.float64(2.0) * (g - dt * u_a) > tolerance * hi:
        return
    z_a, s_a = own_state(i, n, stress, raw)
    if wall_stress(z_a, s_a, u_a) >= wp.float64(0.0) and u_a <= wp.float64(0.0):
        return
    correction = wp.float64(0.0)
    if dt > wp.float64(0.0):
        correction = wp.max(g, wp.float64(0.0)) / dt
    contact.normal[i] = n
    contact.speed[i] = correction
    contact.partner[i] = wp.vec2i(WALL_PARTNER, WALL_PARTNER)
    contact.partner_t[i] = wp.float64(0.0)
    contact.normal_velocities[i] = wp.vec2d(u_a, 0.0)
    if dim == 3:
        contact.tangent[i] = wall_edge_tangent_3d(n, free_components(-fit.dbar[i], mask, dim), mask)
        contact.face_e[i] = -(wp.float64(2.0) / hi) * n
        return
    # a corner: of i's two segments the one that faces the wall is in contact; the other, if
    # free and turned away from the wall, keeps its traction-free direction
    n_facing, n_other, y_facing, y_other, other_free, rest_facing, rest_other = facing_segment(i, yi, n, stress,
                                                                                                contact, rest_lengths)
    tangent, e_face = face_tangent_and_vector(yi, n, n_facing, n_other, y_facing, y_other, other_free, rest_facing,
                                              rest_other, mask, dim, stress.mass[i] / stress.density[i], hi, n_hoop)
    contact.tangent[i] = tangent
    contact.face_e[i] = e_face


@wp.kernel
def wall_keep_out(side: wp.array(dtype=wp.int32), axis: int, position: wp.float64, mass: wp.array(dtype=wp.float64),
                  with_velocity: int, positions: wp.array(dtype=wp.vec3d), velocity: wp.array(dtype=wp.vec3d),
                  absorbed: wp.array(dtype=wp.float64)):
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

"""Keep-out between bodies: no particle of one contact body ends a step inside another.

The contact condition (:mod:`.contact`) acts on surface stress particles, through velocities, and only
where a partner segment is found within the step; nothing held the other particles (the
motion particles half a spacing behind the face, a surface particle sliding past another
body's rim), and two copper rods interpenetrated by up to 4.9 spacings. After the drift,
three gather launches make the two surfaces a kinematic constraint (a symmetric gap
closure, then a projection onto the other body's surface):

1. ``keep_out_surface_closure``: a surface stress particle found inside another body moves
   out by half its depth (both facing surfaces move half of the overlap: a symmetric
   overlap closes on the middle line);
2. ``keep_out_stress`` and ``keep_out_motion_push``: every particle (stress or motion) still
   inside another body's surface (the surfaces after step 1) is put onto it; a motion
   particle that still moves into that body relative to the other body's nearest motion
   particle ``k`` exchanges the normal impulse ``J = -mu w n`` with it (``w`` the relative
   normal speed, ``mu`` the pair's reduced mass: a perfectly inelastic pair collision along
   the surface normal ``n``);
3. ``keep_out_motion_apply``: each motion particle takes its own push and impulse and, by
   gathering over the other bodies' motion particles near it, minus the impulses of those
   that chose it as partner. The impulses cancel in pairs, so momentum is conserved to
   round-off; the kinetic energy the exchange takes, ``sum m (|v|^2 - |v'|^2) / 2``, is the
   energy budget's ``contact_absorbed``.

"Inside" is judged against the other body's free surface segments (``surface_prev`` /
``surface_next``: segments on reflecting planes such as the RZ axis are not surface): the
signed distance to the nearest segment, with the pseudo-normal (sum of the two segment
normals) at a vertex, which is exact for a 2D polygon once the true nearest segment is
among the candidates (segments at any surface particle within ``radius``).
"""

import warp as wp

from .boundary import free_components, segment_normal
from .cell_grid import CellGrid, query_cell_count, query_cell_key, query_high, query_low
from .contact_face import closest_on_segment
from .guards import halted
from .views import ContactState, KeepOutState, MotionSet, StressSet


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
                        positions: wp.array(dtype=wp.vec3d), stress: StressSet, contact: ContactState) -> wp.vec4d:
    """Nearest surface point of another contact body than ``own_body`` seen from ``y`` [cm]
    (segments at surface stress particles within ``radius``, with the stress particles at
    ``positions``): (x, y of the point, squared distance, signed side); side < 0: ``y`` is
    inside that body. Squared distance 1e300: none."""
    best = wp.vec4d(0.0, 0.0, 1.0e300, 0.0)
    lo = query_low(grid, y, radius)
    hi = query_high(grid, y, radius, lo)
    r2 = radius * radius
    prev = stress.surface_prev
    nxt = stress.surface_next
    for group in range(grid.groups):
        if group != own_body:
            for c in range(query_cell_count(lo, hi)):
                key = query_cell_key(grid, lo, hi, c, group)
                for slot in range(grid.cell_start[key], grid.cell_end[key]):
                    j = grid.sorted_ids[slot]
                    if contact.contact_surface[j] != 0 and stress.body[j] != own_body:
                        d = positions[j] - y
                        if wp.dot(d, d) <= r2:
                            if nxt[j] >= 0:
                                best = segment_candidate(y, j, nxt[j], positions, prev, nxt, best)
                            if prev[j] >= 0:
                                best = segment_candidate(y, prev[j], j, positions, prev, nxt, best)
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
def keep_out_surface_closure(grid: CellGrid, stress: StressSet, contact: ContactState, radius: wp.float64,
                             max_depth: wp.float64, dim: int, state: KeepOutState):
    """Step 1 (stress particles): ``closed[i]`` [cm] is ``positions[i]`` moved out of another
    body by half its depth for a contact-surface particle, ``positions[i]`` elsewhere."""
    i = wp.tid()
    y = stress.positions[i]
    state.closed[i] = y
    if halted(grid.fault) or contact.contact_surface[i] == 0:
        return
    found = depth_in_other_body(grid, y, stress.body[i], radius, stress.positions, stress, contact)
    state.closed[i] = y + push_out(y, found, wp.float64(0.5), max_depth * stress.spacing[i], stress.shear_free_mask[i],
                                   dim)


@wp.kernel
def keep_out_stress(grid: CellGrid, state: KeepOutState, stress: StressSet, contact: ContactState, radius: wp.float64,
                    max_depth: wp.float64, dim: int, movers: int):
    """Step 2 (stress particles of the bodies with ``keep_out[i]`` 1): ``positions[i]`` [cm]
    becomes ``closed[i]``, put onto the other body's surface (of ``closed``) if still inside.
    ``movers`` -1: every body's particles move; 0 or 1: only those of the bodies of that
    parity (a sweep in which the other bodies' surfaces hold still)."""
    i = wp.tid()
    if halted(grid.fault):
        return
    y = state.closed[i]
    if state.stress_flag[i] != 0 and (movers < 0 or stress.body[i] % 2 == movers):
        found = depth_in_other_body(grid, y, stress.body[i], radius, state.closed, stress, contact)
        y = y + push_out(y, found, wp.float64(1.0), max_depth * stress.spacing[i], stress.shear_free_mask[i], dim)
    stress.positions[i] = y


@wp.kernel
def keep_out_motion_push(stress_grid: CellGrid, motion_grid: CellGrid, state: KeepOutState, stress: StressSet,
                         contact: ContactState, motion: MotionSet, radius: wp.float64, max_depth: wp.float64, dim: int):
    """Step 2 (motion particles): ``push[i]`` [cm] onto the other body's surface where ``i`` is
    inside it; ``partner[i]`` the nearest free motion particle of that body within ``radius``
    (-1: none) and ``impulse[i]`` [g cm/us per radian in RZ] the inelastic normal impulse on
    ``i`` (its partner takes minus it). Particles with prescribed velocity components are
    left alone (they neither give nor take an impulse)."""
    i = wp.tid()
    state.push[i] = wp.vec3d(0.0, 0.0, 0.0)
    state.impulse[i] = wp.vec3d(0.0, 0.0, 0.0)
    state.partner[i] = -1
    if halted(stress_grid.fault) or state.motion_flag[i] == 0 or motion.fixed_mask[i] != 0:
        return
    y = motion.positions[i]
    found = depth_in_other_body(stress_grid, y, motion.body[i], radius, stress.positions, stress, contact)
    dy = push_out(y, found, wp.float64(1.0), max_depth * motion.spacing[i], 0, dim)
    ld = wp.length(dy)
    if ld <= wp.float64(0.0):
        return
    state.push[i] = dy
    n = dy / ld  # out of the other body
    # the other body: the one whose surface point was found (the nearest motion particle of a
    # body other than i's, which at a contact of two bodies is that one)
    best = int(-1)
    best_d2 = radius * radius
    lo = query_low(motion_grid, y, radius)
    hi = query_high(motion_grid, y, radius, lo)
    for group in range(motion_grid.groups):
        if group != motion.body[i]:
            for c in range(query_cell_count(lo, hi)):
                key = query_cell_key(motion_grid, lo, hi, c, group)
                for slot in range(motion_grid.cell_start[key], motion_grid.cell_end[key]):
                    k = motion_grid.sorted_ids[slot]
                    if state.motion_flag[k] != 0 and motion.fixed_mask[k] == 0 and motion.body[k] != motion.body[i]:
                        d = motion.positions[k] - y
                        d2 = wp.dot(d, d)
                        if d2 < best_d2 or (d2 == best_d2 and best >= 0 and k < best):
                            best = k
                            best_d2 = d2
    if best < 0:
        return
    w = wp.dot(motion.velocity[i] - motion.velocity[best], n)
    if w >= wp.float64(0.0):
        return  # already separating from the other body
    mu = motion.mass[i] * motion.mass[best] / (motion.mass[i] + motion.mass[best])
    state.partner[i] = best
    state.impulse[i] = -mu * w * n


@wp.kernel
def keep_out_motion_apply(motion_grid: CellGrid, state: KeepOutState, motion: MotionSet, radius: wp.float64):
    """Step 3 (motion particles): position += push; velocity += (own impulse - the impulses of
    the particles that chose this one as partner) / mass, gathered in the grid's (index)
    order; ``absorbed[i]`` [Mbar cm^3] += the kinetic energy this takes from the particle."""
    i = wp.tid()
    if halted(motion_grid.fault):
        return
    y = motion.positions[i]
    j_total = state.impulse[i]
    lo = query_low(motion_grid, y, radius)
    hi = query_high(motion_grid, y, radius, lo)
    for group in range(motion_grid.groups):
        if group != motion.body[i]:
            for c in range(query_cell_count(lo, hi)):
                key = query_cell_key(motion_grid, lo, hi, c, group)
                for slot in range(motion_grid.cell_start[key], motion_grid.cell_end[key]):
                    k = motion_grid.sorted_ids[slot]
                    if state.partner[k] == i:
                        j_total -= state.impulse[k]
    motion.positions[i] = y + state.push[i]
    if wp.length_sq(j_total) > wp.float64(0.0):
        v = motion.velocity[i]
        v_new = v + j_total / motion.mass[i]
        state.absorbed[i] = state.absorbed[i] + wp.float64(0.5) * motion.mass[i] * (wp.dot(v, v) - wp.dot(v_new, v_new))
        motion.velocity[i] = v_new

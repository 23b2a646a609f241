"""Constraints on the stress of surface particles: free surfaces and reflecting planes.

* Free surface: with ``n`` the outward unit normal, the traction ``sigma n`` must vanish.
  ``P = I - n n^T`` projects onto the tangent plane and ``sigma <- P sigma P`` zeroes the
  normal and the normal-shear components while keeping the tangential ones (the hoop
  component in RZ is always tangential). The same projection applies to the viscous
  stress, which also acts as a traction.
* Reflecting plane / symmetry axis with normal axis ``k``: ``sigma[k, t] = 0`` for
  ``t != k`` (the normal stress stays: the wall pushes back).

Normals are recomputed every step from the current positions. In 2D they are the average
of the outward normals of the two free surface segments that meet at the particle (the
surface is an ordered polyline, body on the left). In 1D and 3D there is no polyline; the
normal is ``-dbar / |dbar|`` with ``dbar`` the 1/r^3-weighted mean offset of the particle's
motion neighbours, which all lie inside the body, so ``-dbar`` points out of it (a
meshless estimate, exact for a flat surface of a regular lattice). On a reflecting plane
the component along the plane's axis is removed, so the normal of a corner lies in the plane.
"""

import warp as wp

from .views import MlsFit, StressSet, UnprojectedStress


@wp.func
def free_components(v: wp.vec3d, mask: int, dim: int) -> wp.vec3d:
    """``v`` with the components the particle may not move in removed: those along
    reflecting planes (bit k of ``mask``) and the unused directions ``k >= dim``."""
    out = v
    for k in range(3):
        if (mask >> k) & 1 == 1 or k >= dim:
            out[k] = wp.float64(0.0)
    return out


@wp.func
def segment_normal(a: wp.vec3d, b: wp.vec3d) -> wp.vec3d:
    """Outward unit normal of the surface segment a -> b (body on the left, 2D)."""
    t = b - a
    n = wp.vec3d(t[1], -t[0], wp.float64(0.0))
    length = wp.length(n)
    if length > wp.float64(0.0):
        return n / length
    return n


@wp.kernel
def surface_normals(stress: StressSet, fit: MlsFit, dim: int):
    """Outward unit normal of every free-surface stress particle (zero elsewhere)."""
    s = wp.tid()
    n = wp.vec3d(0.0, 0.0, 0.0)
    if stress.free_surface[s] != 0:
        if dim == 2:
            p = stress.surface_prev[s]
            q = stress.surface_next[s]
            if p >= 0:
                n += segment_normal(stress.positions[p], stress.positions[s])
            if q >= 0:
                n += segment_normal(stress.positions[s], stress.positions[q])
        else:
            n = free_components(-fit.dbar[s], stress.shear_free_mask[s], dim)
        length = wp.length(n)
        if length > wp.float64(0.0):
            n = n / length
    stress.normal[s] = n


@wp.func
def project_traction_free(sig: wp.mat33d, n: wp.vec3d) -> wp.mat33d:
    """``P sigma P`` with ``P = I - n n^T``: zero traction on the plane with unit normal n."""
    p = wp.identity(n=3, dtype=wp.float64) - wp.outer(n, n)
    return p * sig * p


@wp.func
def zero_normal_shear(sig: wp.mat33d, mask: int) -> wp.mat33d:
    """Zero ``sigma[k, t]`` and ``sigma[t, k]`` (t != k) for each bit k of ``mask``."""
    out = sig
    for k in range(3):
        if (mask >> k) & 1 == 1:
            for t in range(3):
                if t != k:
                    out[k, t] = wp.float64(0.0)
                    out[t, k] = wp.float64(0.0)
    return out


@wp.kernel
def project_surface_stress(stress: StressSet):
    """Apply the free-surface and reflecting-plane constraints to stress and viscous stress [Mbar]."""
    s = wp.tid()
    mask = stress.shear_free_mask[s]
    free = stress.free_surface[s]
    if mask == 0 and free == 0:
        return
    sig = stress.stress[s]
    q = stress.viscous_stress[s]
    if free != 0:
        n = stress.normal[s]
        if wp.length(n) > wp.float64(0.5):
            sig = project_traction_free(sig, n)
            q = project_traction_free(q, n)
    sig = zero_normal_shear(sig, mask)
    q = zero_normal_shear(q, mask)
    stress.stress[s] = sig
    stress.viscous_stress[s] = q


@wp.kernel
def surface_work_correction(clock: wp.array(dtype=wp.float64), stress: StressSet, raw: UnprojectedStress,
                            stress_change: wp.array(dtype=wp.mat33d)):
    """Energy [Mbar cc/g] of constrained surface particles made consistent with the projected stress.

    The constitutive update works with the unprojected stress, so its energy equation counts
    the work of the normal stress on the normal stretching, which the projected stress never
    applies to the motion particles: energy appears from nowhere (3% of the impact energy in
    a coarse Taylor impact). With ``dsig = projected - unprojected`` [Mbar] (``stress_change``
    keeps the previous step's), the step's work is corrected by
    ``dt ((dsig^n + dsig^{n+1})/2 + dQ) : D / rho_mid``, the same time centring as the update.
    Runs after the projection; ``raw_*`` are the stresses before it.
    """
    s = wp.tid()
    if stress.shear_free_mask[s] == 0 and stress.free_surface[s] == 0:
        return
    dt = clock[1]
    change = stress.stress[s] - raw.raw_stress[s]
    lg = stress.velocity_gradient[s]
    dsym = wp.float64(0.5) * (lg + wp.transpose(lg))
    rho_mid = wp.float64(0.5) * (stress.density_old[s] + stress.density[s])
    work = wp.float64(0.5) * (stress_change[s] + change) + (stress.viscous_stress[s] - raw.raw_viscous_stress[s])
    stress.energy[s] = stress.energy[s] + dt * wp.ddot(work, dsym) / rho_mid
    stress_change[s] = change

"""Tensor viscosity with a compression switch, for solids (2D, RZ and 3D).

The tensor von Neumann-Richtmyer viscosity (:mod:`wsph.kernels.viscosity_tensor`) acts on
every compressed principal direction of ``D``. In a solid that flows plastically the flow is
nearly isochoric: one principal rate is compressive, the others expand, ``tr D ~ 0``. The
full tensor viscosity then adds ``rho h C1 c_L |eps|`` to the flow stress (an O(h) error that
can exceed the flow stress itself at 1e5 /s and the seed's spacing), although nothing is
being shocked.

A shock compresses the volume: in uniaxial strain ``tr D`` equals the compressed rate, in
isotropic compression it is the sum of the compressed rates. The switch

    f = clamp(-tr D / sum_{eps_k < 0} |eps_k|, 0, 1)

is the fraction of the compression that changes the volume: 1 in uniaxial strain and in
isotropic compression, 0 in pure shear and in isochoric (plastic) flow, ``(1 - 2 nu)`` in
elastic uniaxial stress. Each compressed principal direction gets
``Q_kk = rho h eps_k (f_1 C1 c - f_2 C2 h eps_k)`` with ``f_1 = f_s`` when the linear term
is switched and 1 otherwise (the same for ``f_2`` and the quadratic term), where
``f_s = floor + (1 - floor) f`` keeps the fraction ``floor`` of the tensor viscosity in
isochoric flow. With no switch (or ``floor = 1``) this is exactly the tensor viscosity.

Measured (Taylor impact, docs/taylor.md): with free surfaces in plane stress
(:attr:`wsph.scene.FreeSurface.plane_stress`) the switched form with ``floor = 0`` runs at
every spacing tried and converges (face radius 0.667-0.675 cm, length to 1.921 cm); it is the
Taylor scene's default. With the projection-only surface it had become unstable at h 0.038
(the free edge of the face, then in spurious tension, tangled the side surface).
"""

import warp as wp

from .mls import symmetric_eigen
from .viscosity_tensor import principal_viscous_stress
from .views import StressSet


@wp.func
def compression_fraction(eps: wp.vec3d) -> wp.float64:
    """``clamp(-tr D / sum of the compressed principal rates' magnitudes, 0, 1)``."""
    trace = eps[0] + eps[1] + eps[2]
    compressed = wp.float64(0.0)
    for k in range(3):
        if eps[k] < wp.float64(0.0):
            compressed -= eps[k]
    f = wp.float64(0.0)
    if compressed > wp.float64(0.0):
        f = wp.clamp(-trace / compressed, wp.float64(0.0), wp.float64(1.0))
    return f


@wp.func
def switched_viscous_stress(lg: wp.mat33d, rho: wp.float64, c: wp.float64, h: wp.float64, c_linear: wp.float64,
                            c_quadratic: wp.float64, switch_linear: int, switch_quadratic: int,
                            floor: wp.float64) -> wp.mat33d:
    """Q [Mbar] for velocity gradient ``lg`` [1/us], density [g/cc], sound speed [cm/us], spacing [cm]."""
    d = wp.float64(0.5) * (lg + wp.transpose(lg))
    eps, r = symmetric_eigen(d)
    f = floor + (wp.float64(1.0) - floor) * compression_fraction(eps)
    f1 = wp.float64(1.0)
    f2 = wp.float64(1.0)
    if switch_linear != 0:
        f1 = f
    if switch_quadratic != 0:
        f2 = f
    return principal_viscous_stress(eps, r, rho, c, h, f1 * c_linear, f2 * c_quadratic)


@wp.kernel
def switched_tensor_viscosity(stress: StressSet, c_linear: wp.float64, c_quadratic: wp.float64, switch_linear: int,
                              switch_quadratic: int, floor: wp.float64, contact_normal: wp.array(dtype=wp.vec3d),
                              contact_tangent: wp.array(dtype=wp.vec3d), surface_floor: wp.float64):
    """Viscous stress Q [Mbar] of every stress particle: ``surface_floor`` on free-surface
    particles that keep a free side (a particle in contact keeps one only at a corner, as a
    particle on a reflecting plane does), ``floor`` elsewhere."""
    s = wp.tid()
    fl = floor
    if stress.free_surface[s] != 0:
        fl = surface_floor
        if wp.length_sq(contact_normal[s]) > wp.float64(0.25) and wp.length_sq(contact_tangent[s]) < wp.float64(0.25):
            fl = floor
    stress.viscous_stress[s] = switched_viscous_stress(stress.velocity_gradient[s], stress.density[s],
                                                       stress.sound_speed[s], stress.spacing[s], c_linear, c_quadratic,
                                                       switch_linear, switch_quadratic, fl)

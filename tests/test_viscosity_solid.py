"""The tensor viscosity with a compression switch (wsph.kernels.viscosity_solid) against the
tensor viscosity (wsph.kernels.viscosity_tensor): the same in a shock (uniaxial strain,
isotropic compression, any orientation), nothing in isochoric flow or pure shear, and the
floor keeps that fraction of it."""

import numpy as np
import pytest
import warp as wp

from wsph.kernels import viscosity_solid, viscosity_tensor
from wsph.kernels.views import StressSet, view_of_arrays

RHO, C, H, C1, C2 = 7.85, 0.59, 0.076, 0.3, 0.25


def _rotation(seed):
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return q


def _tensor(grads, c1=C1, c2=C2):
    n = len(grads)
    lg = wp.array(np.asarray(grads), dtype=wp.mat33d, device="cpu")
    rho = wp.full(n, RHO, dtype=wp.float64, device="cpu")
    c = wp.full(n, C, dtype=wp.float64, device="cpu")
    h = wp.full(n, H, dtype=wp.float64, device="cpu")
    out = wp.zeros(n, dtype=wp.mat33d, device="cpu")
    stress = view_of_arrays(StressSet, velocity_gradient=lg, density=rho, sound_speed=c, spacing=h, viscous_stress=out)
    wp.launch(viscosity_tensor.tensor_viscosity, dim=n, device="cpu", inputs=[stress, c1, c2])
    return out.numpy()


def _switched(grads, linear=1, quadratic=1, floor=0.0, free=None, normal=None, tangent=None, surface_floor=0.0):
    n = len(grads)
    free = wp.array(np.zeros(n) if free is None else free, dtype=wp.int32, device="cpu")
    normal = wp.array(np.zeros((n, 3)) if normal is None else normal, dtype=wp.vec3d, device="cpu")
    tangent = wp.array(np.zeros((n, 3)) if tangent is None else tangent, dtype=wp.vec3d, device="cpu")
    lg = wp.array(np.asarray(grads), dtype=wp.mat33d, device="cpu")
    rho = wp.full(n, RHO, dtype=wp.float64, device="cpu")
    c = wp.full(n, C, dtype=wp.float64, device="cpu")
    h = wp.full(n, H, dtype=wp.float64, device="cpu")
    out = wp.zeros(n, dtype=wp.mat33d, device="cpu")
    stress = view_of_arrays(StressSet, velocity_gradient=lg, density=rho, sound_speed=c, spacing=h, viscous_stress=out,
                            free_surface=free)
    wp.launch(viscosity_solid.switched_tensor_viscosity, dim=n, device="cpu",
              inputs=[stress, C1, C2, linear, quadratic, floor, normal, tangent, surface_floor])
    return out.numpy()


def _rotated(d, seed):
    r = _rotation(seed)
    return r @ np.diag(d) @ r.T


def test_switch_is_the_tensor_viscosity_in_volumetric_compression():
    rate = 0.05  # 1/us
    grads = [np.diag([-rate, 0.0, 0.0]), np.diag([-rate, -rate, -rate]), _rotated([-rate, 0.0, 0.0], 1),
             _rotated([-rate, -0.3 * rate, 0.0], 2)]
    q_tensor = _tensor(grads)
    q_switched = _switched(grads)
    assert np.abs(q_tensor).max() > 1e-3
    np.testing.assert_allclose(q_switched, q_tensor, rtol=0, atol=1e-14 * np.abs(q_tensor).max())


def test_switch_removes_the_viscosity_of_isochoric_flow_and_shear():
    rate = 0.05
    grads = [np.diag([-2 * rate, rate, rate]), _rotated([-rate, rate, 0.0], 3), _rotated([-2 * rate, rate, rate], 4),
             np.array([[0.0, rate, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])]
    assert np.abs(_tensor(grads)).max() > 1e-3
    assert np.abs(_switched(grads)).max() < 1e-16
    # expansion: neither has a viscosity
    assert np.abs(_switched([np.diag([rate, rate, 0.0])])).max() == 0.0


def test_switch_fraction_floor_and_linear_only():
    rate = 0.05
    # elastic uniaxial stress, Poisson ratio 0.29: the switch keeps (1 - 2 nu) of it
    nu = 0.29
    d = _rotated([-rate, nu * rate, nu * rate], 5)
    np.testing.assert_allclose(_switched([d]), (1 - 2 * nu) * _tensor([d]), atol=1e-14)
    # isochoric flow: the floor keeps that fraction of the tensor viscosity
    iso = _rotated([-2 * rate, rate, rate], 6)
    np.testing.assert_allclose(_switched([iso], floor=0.3), 0.3 * _tensor([iso]), atol=1e-14)
    # the linear term switched only: the quadratic term of the tensor viscosity remains
    np.testing.assert_allclose(_switched([iso], quadratic=0), _tensor([iso], c1=0.0), atol=1e-14)


def test_scene_validates_the_floor():
    from wsph.scene import SceneError, SwitchedTensorViscosity

    SwitchedTensorViscosity(0.3, 0.25, floor=0.5).validate("viscosity")
    with pytest.raises(SceneError, match="floor"):
        SwitchedTensorViscosity(0.3, 0.25, floor=1.5).validate("viscosity")


def test_surface_floor_on_free_sides_only():
    """Free-surface particles get the surface floor; a particle in contact counts as free only
    at a corner (its tangent is set), as a particle on a reflecting plane keeps only its free side."""
    rate = 0.05
    iso = [_rotated([-2 * rate, rate, rate], 7)] * 4
    free = [0, 1, 1, 1]
    z, ez, er = [0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]
    normal = [z, z, ez, ez]
    tangent = [z, z, z, er]
    q = _switched(iso, floor=0.0, free=free, normal=normal, tangent=tangent, surface_floor=1.0)
    full = _tensor(iso[:1])[0]
    assert np.abs(full).max() > 1e-3
    np.testing.assert_allclose(q[0], 0.0, atol=1e-16)  # interior
    np.testing.assert_allclose(q[1], full, atol=1e-14)  # free surface
    np.testing.assert_allclose(q[2], 0.0, atol=1e-16)  # in contact, no free side
    np.testing.assert_allclose(q[3], full, atol=1e-14)  # corner in contact

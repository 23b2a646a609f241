"""Tensor viscosity, its eigen-decomposition, and the stress projections of the boundaries."""

import numpy as np
import pytest
import warp as wp

from wsph.kernels import boundary, viscosity, viscosity_tensor
from wsph.kernels.views import StressSet, view_of_arrays


@wp.kernel
def _eigen(a: wp.array(dtype=wp.mat33d), values: wp.array(dtype=wp.vec3d), vectors: wp.array(dtype=wp.mat33d)):
    i = wp.tid()
    e, v = viscosity_tensor.symmetric_eigen(a[i])
    values[i] = e
    vectors[i] = v


@wp.kernel
def _project(sig: wp.array(dtype=wp.mat33d), n: wp.array(dtype=wp.vec3d), out: wp.array(dtype=wp.mat33d)):
    i = wp.tid()
    out[i] = boundary.project_traction_free(sig[i], n[i])


def symmetric(rng, n, scale=1.0):
    a = rng.normal(size=(n, 3, 3)) * scale
    return a + a.transpose(0, 2, 1)


def test_jacobi_eigen_decomposition_is_float64_accurate(device):
    rng = np.random.default_rng(1)
    a = symmetric(rng, 200)
    a[0] = np.diag([1.0, 2.0, 3.0])
    a[1] = 0.0
    a[2] = 1e-9 * np.eye(3)
    a[3] = np.diag([-5.0, -5.0, 2.0])  # repeated eigenvalue
    a[4, :2, :2] = [[0.0, 1e-3], [1e-3, 0.0]]
    values = wp.zeros(len(a), dtype=wp.vec3d, device=device)
    vectors = wp.zeros(len(a), dtype=wp.mat33d, device=device)
    wp.launch(_eigen, dim=len(a), device=device, inputs=[wp.array(a, dtype=wp.mat33d, device=device), values, vectors])
    e, v = values.numpy(), vectors.numpy()
    rebuilt = np.einsum("nij,nj,nkj->nik", v, e, v)
    scale = np.abs(a).max(axis=(1, 2), keepdims=True) + 1e-300
    assert np.abs((rebuilt - a) / scale).max() < 1e-13
    assert np.abs(np.einsum("nji,njk->nik", v, v) - np.eye(3)).max() < 1e-13
    assert np.abs(np.sort(e, axis=1) - np.linalg.eigvalsh(a)).max() < 1e-12 * np.abs(a).max()


def viscous_inputs(device, lg, rho, c, h, q, free=None):
    """The stress-particle arrays a viscosity kernel reads (uniform rho, c, h) and writes (q)."""
    n = len(lg)
    full = lambda v: wp.full(n, v, dtype=wp.float64, device=device)
    return view_of_arrays(StressSet, velocity_gradient=wp.array(lg, dtype=wp.mat33d, device=device), density=full(rho),
                          sound_speed=full(c), spacing=full(h), viscous_stress=q, free_surface=free)


def run_tensor(device, lg, rho=2.0, c=0.3, h=0.05, c1=1.0, c2=0.75, transverse_factor=None, n_used=3):
    n = len(lg)
    q = wp.zeros(n, dtype=wp.mat33d, device=device)
    args = [viscous_inputs(device, lg, rho, c, h, q), c1, c2]
    if transverse_factor is None:
        wp.launch(viscosity_tensor.tensor_viscosity, dim=n, device=device, inputs=args)
    else:
        wp.launch(viscosity_tensor.shock_normal_viscosity, dim=n, device=device,
                  inputs=args + [float(transverse_factor), n_used])
    return q.numpy()


def run_scalar(device, lg, hoop_factor, rho=2.0, c=0.3, h=0.05, c1=1.0, c2=0.75):
    n = len(lg)
    q = wp.zeros(n, dtype=wp.mat33d, device=device)
    wp.launch(viscosity.scalar_viscosity, dim=n, device=device,
              inputs=[viscous_inputs(device, lg, rho, c, h, q), c1, c2, hoop_factor])
    return q.numpy()


def test_tensor_viscosity_vanishes_in_expansion(device):
    rng = np.random.default_rng(2)
    lg = []
    for _ in range(50):
        r, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        lg.append(r @ np.diag(rng.uniform(0.0, 2.0, 3)) @ r.T + 0.3 * (lambda w: w - w.T)(rng.normal(size=(3, 3))))
    q = run_tensor(device, np.array(lg))
    assert np.abs(q).max() == 0.0


def test_tensor_viscosity_equals_scalar_form_in_uniaxial_compression(device):
    rates = np.array([-0.1, -1.0, -7.0])
    lg = np.zeros((3, 3, 3))
    lg[:, 0, 0] = rates
    q_tensor = run_tensor(device, lg, c1=1.0, c2=0.75)
    n = len(rates)
    q_scalar = wp.zeros(n, dtype=wp.mat33d, device=device)
    wp.launch(viscosity.scalar_viscosity, dim=n, device=device,
              inputs=[viscous_inputs(device, lg, 2.0, 0.3, 0.05, q_scalar), 1.0, 0.75, 0.0])
    qs = q_scalar.numpy()
    assert np.allclose(q_tensor[:, 0, 0], qs[:, 0, 0], rtol=1e-14, atol=0)
    assert (q_tensor[:, 0, 0] < 0).all()
    # only the compressed direction is viscous in the tensor form
    q_tensor[:, 0, 0] = 0.0
    assert np.abs(q_tensor).max() == 0.0


@pytest.mark.parametrize("f", [-0.3, 0.0, 0.5])
def test_shock_normal_form_is_the_scalar_form_with_its_hoop_factor(device, f):
    """A converging radial shock in 1D spherical terms, L = diag(L_rr, v/r, v/r) with the radial
    rate the most compressive: the shock-normal form equals the scalar 1D form with
    hoop_factor f, entry by entry; in expansion both vanish."""
    rates = np.array([[-0.5, -0.2], [-3.0, -1.0], [-40.0, -2.5], [0.4, 0.3], [2.0, -0.1]])
    lg = np.zeros((len(rates), 3, 3))
    lg[:, 0, 0] = rates[:, 0]
    lg[:, 1, 1] = lg[:, 2, 2] = rates[:, 1]
    q_normal = run_tensor(device, lg, transverse_factor=f, n_used=3)
    q_scalar = run_scalar(device, lg, f)
    assert np.allclose(q_normal[:3], q_scalar[:3], rtol=1e-13, atol=0)
    assert (q_normal[:3, 0, 0] < 0).all()
    assert np.abs(q_normal[3]).max() == 0.0
    # the last row compresses only along the (tied) hoop directions: one of them is the normal
    # (q from its rate), the other and the expanding radial direction carry f q
    qh = 2.0 * 0.05 * 0.1 * (0.3 + 0.75 * 0.05 * 0.1)
    assert q_normal[4, 0, 0] == pytest.approx(-f * qh, rel=1e-12, abs=0)
    assert sorted([q_normal[4, 1, 1], q_normal[4, 2, 2]]) == pytest.approx(sorted([-qh, -f * qh]), rel=1e-12, abs=0)


def test_shock_normal_form_rotates_and_leaves_unused_directions_alone(device):
    rng = np.random.default_rng(5)
    theta = rng.uniform(0, np.pi, 4)
    lg = []
    for t in theta:
        r = np.eye(3)
        r[:2, :2] = [[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]]
        lg.append(r @ np.diag([-3.0, -0.5, 0.0]) @ r.T)
    lg = np.array(lg)
    f = -0.3
    q = run_tensor(device, lg, transverse_factor=f, n_used=2)  # 2D planar: z unused
    assert np.abs(q[:, 2, :]).max() == 0.0 and np.abs(q[:, :, 2]).max() == 0.0
    qn = 2.0 * 0.05 * 3.0 * (0.3 + 0.75 * 0.05 * 3.0)
    for t, qk in zip(theta, q):
        n = np.array([np.cos(t), np.sin(t), 0.0])
        tdir = np.array([-np.sin(t), np.cos(t), 0.0])
        assert n @ qk @ n == pytest.approx(-qn, rel=1e-12)
        assert tdir @ qk @ tdir == pytest.approx(-f * qn, rel=1e-12)
        assert abs(n @ qk @ tdir) < 1e-13 * qn
    # in 3D (or RZ: the hoop direction is used) the third direction carries f q as well
    q3 = run_tensor(device, lg, transverse_factor=f, n_used=3)
    assert q3[0, 2, 2] == pytest.approx(-f * qn, rel=1e-12)


def test_tensor_viscosity_rotates_with_the_compression_direction(device):
    rng = np.random.default_rng(3)
    r, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    d = np.diag([-2.0, 0.5, -0.25])
    lg = np.stack([d, r @ d @ r.T])
    q = run_tensor(device, lg)
    assert np.allclose(q[1], r @ q[0] @ r.T, rtol=0, atol=1e-13 * np.abs(q[0]).max())


def test_traction_free_projection_zeroes_normal_and_shear_tractions(device):
    rng = np.random.default_rng(4)
    n = 100
    sig = symmetric(rng, n)
    normals = rng.normal(size=(n, 3))
    normals[: n // 2, 2] = 0.0  # 2D-like normals too
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    out = wp.zeros(n, dtype=wp.mat33d, device=device)
    wp.launch(_project, dim=n, device=device, inputs=[wp.array(sig, dtype=wp.mat33d, device=device),
                                                      wp.array(normals, dtype=wp.vec3d, device=device), out])
    proj = out.numpy()
    traction = np.einsum("nij,nj->ni", proj, normals)
    assert np.abs(traction).max() < 1e-14 * np.abs(sig).max()
    # the tangential components are kept: t1 . sigma . t2 unchanged for tangents t1, t2
    t1 = np.cross(normals, rng.normal(size=(n, 3)))
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    t2 = np.cross(normals, t1)
    for a in (t1, t2):
        for b in (t1, t2):
            before = np.einsum("ni,nij,nj->n", a, sig, b)
            after = np.einsum("ni,nij,nj->n", a, proj, b)
            assert np.allclose(before, after, rtol=0, atol=1e-13 * np.abs(sig).max())
    assert np.allclose(proj, proj.transpose(0, 2, 1), atol=1e-15 * np.abs(sig).max())

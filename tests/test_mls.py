"""MLS exactness on linear fields and the conservation identities of the compatible force.

Random jittered staggered arrangements in 1D, 2D and 3D; neighbour lists from a brute-force
search, so these tests exercise the derivative kernels alone.
"""

import numpy as np
import pytest
import warp as wp

from conftest import brute_force_lists, random_cloud
from wsph.kernels import deformation, momentum, neighbors
from wsph.kernels.mirror import CODE_BITS, MirrorPlanes
from wsph.kernels.views import ContactState, Correction, Csr, MlsFit, MotionSet, Rows, StressSet, view_of_arrays


def no_correction(device):
    """The integration-constraint correction, off (placeholder arrays)."""
    return view_of_arrays(Correction, xi=wp.zeros(1, dtype=wp.vec3d, device=device),
                          xi_m=wp.zeros(1, dtype=wp.mat33d, device=device),
                          mean=wp.zeros(1, dtype=wp.vec3d, device=device),
                          slope=wp.zeros(1, dtype=wp.mat33d, device=device), on=0)


def fit_arrays(ns, device) -> dict:
    """Output arrays of the fit geometry (:class:`MlsFit` fields but the weight map)."""
    return dict(b=wp.zeros(ns, dtype=wp.mat33d, device=device), minv=wp.zeros(ns, dtype=wp.mat33d, device=device),
                dbar=wp.zeros(ns, dtype=wp.vec3d, device=device), wsum=wp.zeros(ns, dtype=wp.float64, device=device),
                e=wp.zeros(ns, dtype=wp.vec3d, device=device),
                min_spacing=wp.zeros(ns, dtype=wp.float64, device=device))


def compatible_force(device, dim, n_hoop, out, offsets, values, sig, vol, mask, weight_map=None):
    """Acceleration of unit-mass motion particles under stress ``sig`` of particles of volume
    ``vol`` (the fit ``out`` of :func:`fit`), by the compatible momentum kernel."""
    ys, hs, nb, ct, xm = out["arrays"]
    ns, nm = len(vol), xm.shape[0]
    acc = wp.zeros(nm, dtype=wp.vec3d, device=device)
    motion = view_of_arrays(MotionSet, positions=xm, mass=wp.full(nm, 1.0, dtype=wp.float64, device=device),
                            acceleration=acc)
    stress = view_of_arrays(StressSet, positions=ys, spacing=hs, stress=wp.array(sig, dtype=wp.mat33d, device=device),
                            viscous_stress=wp.zeros(ns, dtype=wp.mat33d, device=device),
                            density=wp.full(ns, 1.0, dtype=wp.float64, device=device),
                            mass=wp.array(vol, dtype=wp.float64, device=device),
                            fixed_mask=wp.array(mask, dtype=wp.int32, device=device))
    fit_view = view_of_arrays(MlsFit, weight_map=out["eye"] if weight_map is None else weight_map, **out["geo"])
    wp.launch(momentum.compatible_acceleration, dim=nm, device=device, inputs=[
        motion, view_of_arrays(Csr, offsets=offsets, values=values), stress, fit_view,
        view_of_arrays(ContactState, normal=wp.zeros(ns, dtype=wp.vec3d, device=device),
                       face_e=wp.zeros(ns, dtype=wp.vec3d, device=device)),
        no_correction(device), 1.0, no_planes(), dim, n_hoop])
    return acc.numpy()


def no_planes():
    return MirrorPlanes()  # flags = 0: no reflecting planes


def ell(lists, capacity=None):
    capacity = capacity or max(len(l) for l in lists)
    out = np.zeros((len(lists), capacity), dtype=np.int32)
    count = np.zeros(len(lists), dtype=np.int32)
    for i, l in enumerate(lists):
        out[i, : len(l)] = np.asarray(l, dtype=np.int32) << CODE_BITS  # entries with mirror code 0
        count[i] = len(l)
    return out, count


def arrangement(dim, seed, n=None):
    rng = np.random.default_rng(seed)
    n = n or {1: 24, 2: 100, 3: 216}[dim]
    stress = random_cloud(rng, n, dim, jitter=0.2)
    motion = stress[:-1].copy() if dim == 1 else stress.copy()
    motion[:, :dim] += 0.5 + rng.uniform(-0.15, 0.15, (len(motion), dim))
    return rng, stress, motion


def fit(device, dim, stress, motion, velocity, n_hoop=0, fixed_mask=None, radius=2.2, maps=None):
    """Fit geometry, velocity and gradient at the stress particles over brute-force lists;
    ``maps`` (Ns, 3, 3): per-particle weight maps (default the identity: isotropic weights)."""
    lists = brute_force_lists(stress, motion, np.full(len(stress), radius))
    nbr, count = ell(lists)
    ns = len(stress)
    arr = lambda a, t: wp.array(a, dtype=t, device=device)
    geo = fit_arrays(ns, device)
    ys, hs = arr(stress, wp.vec3d), wp.full(ns, 1.0, dtype=wp.float64, device=device)
    nb, ct, xm = arr(nbr, wp.int32), arr(count, wp.int32), arr(motion, wp.vec3d)
    eye = wp.array(np.tile(np.eye(3), (ns, 1, 1)) if maps is None else maps, dtype=wp.mat33d, device=device)
    mask = np.zeros(ns, dtype=np.int32) if fixed_mask is None else fixed_mask
    stress_set = view_of_arrays(StressSet, positions=ys, spacing=hs, fixed_mask=arr(mask, wp.int32),
                                fixed_velocity=wp.zeros(ns, dtype=wp.vec3d, device=device))
    motion_set = view_of_arrays(MotionSet, positions=xm, velocity=arr(velocity, wp.vec3d))
    fit_view, rows = view_of_arrays(MlsFit, weight_map=eye, **geo), view_of_arrays(Rows, neighbors=nb, count=ct)
    wp.launch(deformation.stress_fit_geometry, dim=ns, device=device,
              inputs=[stress_set, fit_view, rows, motion_set, no_planes(), dim])
    vs = wp.zeros(ns, dtype=wp.vec3d, device=device)
    lg = wp.zeros(ns, dtype=wp.mat33d, device=device)
    wp.launch(deformation.stress_velocity_gradient, dim=ns, device=device,
              inputs=[stress_set, fit_view, rows, motion_set, no_planes(), no_correction(device), dim, n_hoop, vs, lg])
    return dict(nbr=nbr, count=count, geo=geo, vs=vs.numpy(), L=lg.numpy(), arrays=(ys, hs, nb, ct, xm), eye=eye)


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_velocity_and_gradient_exact_for_linear_fields(device, dim):
    rng, stress, motion = arrangement(dim, 10 + dim)
    A = np.zeros((3, 3))
    A[:dim, :dim] = rng.normal(size=(dim, dim))
    v0 = np.zeros(3)
    v0[:dim] = rng.normal(size=dim)
    velocity = v0 + motion @ A.T
    out = fit(device, dim, stress, motion, velocity)
    np.testing.assert_allclose(out["L"], np.broadcast_to(A, out["L"].shape), rtol=0, atol=1e-12)
    np.testing.assert_allclose(out["vs"], v0 + stress @ A.T, rtol=0, atol=1e-12)


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_direct_divergence_exact_for_linear_stress(device, dim):
    """The seed's eq. (1) at motion particles reproduces the divergence of a linear stress."""
    rng, stress, motion = arrangement(dim, 20 + dim)
    S0 = np.zeros((3, 3))
    S0[:dim, :dim] = rng.normal(size=(dim, dim))
    grads = [np.zeros((3, 3)) for _ in range(3)]
    for k in range(dim):
        g = np.zeros((3, 3))
        g[:dim, :dim] = rng.normal(size=(dim, dim))
        grads[k] = g + g.T
    sigma = np.array([S0 + S0.T + sum(y[k] * grads[k] for k in range(3)) for y in stress])
    exact_div = np.array([sum(grads[b][:, b] for b in range(3))] * len(motion))
    # eq. (1) gathers over the transpose of the stress->motion lists (one neighbour relation)
    lists = brute_force_lists(stress, motion, np.full(len(stress), 2.2))
    nbr, count = ell(lists)
    nm, ns = len(motion), len(stress)
    offsets, values = transpose(device, nbr, count, nm)
    acc = wp.zeros(nm, dtype=wp.vec3d, device=device)
    rho = wp.zeros(nm, dtype=wp.float64, device=device)
    h = wp.full(nm, 1.0, dtype=wp.float64, device=device)
    motion_set = view_of_arrays(MotionSet, positions=wp.array(motion, dtype=wp.vec3d, device=device), spacing=h,
                                acceleration=acc, density=rho)
    stress_set = view_of_arrays(StressSet, positions=wp.array(stress, dtype=wp.vec3d, device=device),
                                stress=wp.array(sigma, dtype=wp.mat33d, device=device),
                                viscous_stress=wp.zeros(ns, dtype=wp.mat33d, device=device),
                                density=wp.full(ns, 2.0, dtype=wp.float64, device=device),
                                spacing=wp.full(ns, 1.0, dtype=wp.float64, device=device))
    wp.launch(momentum.direct_acceleration, dim=nm, device=device, inputs=[
        motion_set, view_of_arrays(Csr, offsets=offsets, values=values), stress_set, no_planes(), dim, 0])
    np.testing.assert_allclose(acc.numpy() * 2.0, exact_div, rtol=0, atol=1e-11)
    np.testing.assert_allclose(rho.numpy(), 2.0, rtol=1e-12)


def transpose(device, nbr, count, n_targets):
    ns, cap = nbr.shape
    keys = wp.zeros(2 * ns * cap, dtype=wp.int32, device=device)
    values = wp.zeros(2 * ns * cap, dtype=wp.int32, device=device)
    offsets = wp.zeros(n_targets + 1, dtype=wp.int32, device=device)
    rows = view_of_arrays(Rows, neighbors=wp.array(nbr, dtype=wp.int32, device=device),
                          count=wp.array(count, dtype=wp.int32, device=device))
    wp.launch(neighbors.transpose_keys, dim=(ns, cap), device=device, inputs=[rows, n_targets, keys, values])
    wp.utils.radix_sort_pairs(keys, values, ns * cap)
    wp.launch(neighbors.transpose_offsets, dim=n_targets + 1, device=device, inputs=[keys, ns * cap, offsets])
    return offsets, values


def test_transpose_matches_lists(device):
    _, stress, motion = arrangement(2, 3)
    lists = brute_force_lists(stress, motion, np.full(len(stress), 2.2))
    nbr, count = ell(lists, capacity=40)
    offsets, values = transpose(device, nbr, count, len(motion))
    off, val = offsets.numpy(), values.numpy()
    for a in range(len(motion)):
        owners = val[off[a]:off[a + 1]] >> CODE_BITS
        expect = [s for s, l in enumerate(lists) if a in l]
        assert owners.tolist() == expect


@pytest.mark.parametrize("dim,n_hoop", [(1, 0), (1, 2), (2, 0), (2, 1), (3, 0)])
def test_compatible_force_is_adjoint_of_gradient(device, dim, n_hoop):
    """sum_a F_a . v_a = -sum_s V_s sigma_s : L_s (energy), and sum_a F_a = 0 in planar (momentum)."""
    rng, stress, motion = arrangement(dim, 40 + dim + n_hoop)
    if n_hoop:  # radial coordinate must be positive, one stress particle on the axis / centre
        stress[:, 0] -= stress[:, 0].min()
        motion[:, 0] = np.abs(motion[:, 0]) + 0.05
    ns, nm = len(stress), len(motion)
    velocity = np.zeros((nm, 3))
    velocity[:, :dim] = rng.normal(size=(nm, dim))
    mask = np.zeros(ns, dtype=np.int32)
    mask[: max(1, ns // 10)] = 1  # some particles with a prescribed radial velocity
    out = fit(device, dim, stress, motion, velocity, n_hoop=n_hoop, fixed_mask=mask)
    sig = rng.normal(size=(ns, 3, 3))
    sig = sig + np.transpose(sig, (0, 2, 1))
    sig[:, dim + n_hoop:, :] = 0
    sig[:, :, dim + n_hoop:] = 0
    for k in range(dim, dim + n_hoop):  # hoop stress is a principal stress
        sig[:, k, :k] = sig[:, :k, k] = 0
    vol = rng.uniform(0.5, 1.5, ns)
    offsets, values = transpose(device, out["nbr"], out["count"], nm)
    force = compatible_force(device, dim, n_hoop, out, offsets, values, sig, vol, mask)
    power = np.sum(vol * np.einsum("sij,sij->s", sig, out["L"]))
    assert np.sum(force * velocity) == pytest.approx(-power, rel=1e-11, abs=1e-11)
    if n_hoop == 0:
        # momentum balance: the only net force is the reaction at prescribed velocities
        free = fit(device, dim, stress, motion, velocity)
        force = compatible_force(device, dim, 0, free, offsets, values, sig, vol, np.zeros(ns, dtype=np.int32))
        np.testing.assert_allclose(force.sum(axis=0), 0.0, atol=1e-10 * np.abs(force).max())

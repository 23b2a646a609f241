"""MLS weights in the deformed metric (``Scene(support="metric")``, kernels/support.py).

Exact checks: the weight map ``G = Bhat^-1/2`` that the stretch tracking writes undoes the
stretch of any affine map ``F = R U`` (``|G F d| = c |d|`` for every offset, one constant
``c``); with arbitrary per-particle maps the fits stay exact for linear velocity fields, and
the compatible force stays the exact adjoint of the gradient (``sum_a F_a . v_a = -sum_s V_s
sigma_s : L_s``) with zero net force (momentum); the particle sets and masses are untouched
(mass). Then the copper bar with the option: captured replay equals eager launches bit for
bit, and a short run on the rigid wall stays finite with its energy budget closed.
"""

import numpy as np
import pytest
import warp as wp

from helpers import scene_args
from test_mls import arrangement, compatible_force, fit, transpose
from wsph.kernels import support as ks
from wsph.scenes import taylor_copper_rz as cu
from wsph.simulation import Simulation


def random_maps(rng, n, dim):
    """(n, 3, 3) symmetric positive maps of unit determinant on the used block, identity
    elsewhere, with principal ratios up to about 20 (the copper bar's face)."""
    out = np.tile(np.eye(3), (n, 1, 1))
    for i in range(n):
        q, _ = np.linalg.qr(rng.normal(size=(dim, dim)))
        values = np.exp(rng.uniform(-1.5, 1.5, dim))
        values /= np.prod(values) ** (1.0 / dim)
        out[i, :dim, :dim] = q @ np.diag(values) @ q.T
    return out


def test_weight_map_undoes_the_stretch_of_an_affine_map():
    angle = 0.6
    rot = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]])
    q = np.array([[np.cos(0.3), -np.sin(0.3), 0], [np.sin(0.3), np.cos(0.3), 0], [0, 0, 1]])
    u = q @ np.diag([2.55, 1.0 / 8.0, 1.0]) @ q.T  # the copper face's stretch, oblique
    f = rot @ u
    b = wp.array((f @ f.T)[None], dtype=wp.mat33d)
    metric, reach, gmap = wp.zeros(1, dtype=wp.mat33d), wp.zeros(1, dtype=wp.float64), wp.zeros(1, dtype=wp.mat33d)
    clock = wp.array([0.0, 0.0, 0.0, 1.0, 0.0], dtype=wp.float64)  # dt = 0: B as set
    wp.launch(ks.follow_stretch, dim=1, inputs=[clock, wp.zeros(1, dtype=wp.mat33d), 2, 100.0,
                                                wp.ones(1, dtype=wp.int32), 1, b, metric, reach, gmap])
    g = gmap.numpy()[0]
    assert np.allclose(g, g.T, atol=1e-14) and np.linalg.det(g[:2, :2]) == pytest.approx(1.0, rel=1e-12)
    assert g[2, 2] == 1.0 and g[0, 2] == g[2, 0] == 0.0
    rng = np.random.default_rng(4)
    d0 = np.zeros((50, 3))
    d0[:, :2] = rng.normal(size=(50, 2))
    ratio = np.linalg.norm(d0 @ f.T @ g.T, axis=1) / np.linalg.norm(d0, axis=1)
    np.testing.assert_allclose(ratio, ratio[0], rtol=1e-12)
    # a particle that keeps the circle gets the identity map
    wp.launch(ks.follow_stretch, dim=1, inputs=[clock, wp.zeros(1, dtype=wp.mat33d), 2, 100.0,
                                                wp.zeros(1, dtype=wp.int32), 1, b, metric, reach, gmap])
    assert np.array_equal(gmap.numpy()[0], np.eye(3))


def metric_fit(device, dim, stress, motion, velocity, maps):
    """test_mls.fit with the per-stress-particle weight maps ``maps``, and the isotropic fit's L."""
    out = fit(device, dim, stress, motion, velocity, maps=maps)
    return dict(out, gmap=out["eye"], isotropic_L=fit(device, dim, stress, motion, velocity)["L"])


@pytest.mark.parametrize("dim", [2, 3])
def test_metric_weights_keep_the_fit_exact_and_the_force_conservative(dim):
    device = "cpu"
    rng, stress, motion = arrangement(dim, 8 + dim)
    ns, nm = len(stress), len(motion)
    maps = random_maps(rng, ns, dim)
    a = np.zeros((3, 3))
    a[:dim, :dim] = rng.normal(size=(dim, dim))
    v0 = np.zeros(3)
    v0[:dim] = rng.normal(size=dim)
    linear = v0 + motion @ a.T
    out = metric_fit(device, dim, stress, motion, linear, maps)
    np.testing.assert_allclose(out["vs"], v0 + stress @ a.T, atol=1e-12)
    np.testing.assert_allclose(out["L"], np.broadcast_to(a, out["L"].shape), atol=1e-11)
    # the weights did change the fit: a non-linear field gives another gradient
    velocity = np.zeros((nm, 3))
    velocity[:, :dim] = rng.normal(size=(nm, dim))
    out = metric_fit(device, dim, stress, motion, velocity, maps)
    assert np.abs(out["L"] - out["isotropic_L"]).max() > 1e-3
    sig = rng.normal(size=(ns, 3, 3))
    sig = sig + np.transpose(sig, (0, 2, 1))
    sig[:, dim:, :] = 0
    sig[:, :, dim:] = 0
    vol = rng.uniform(0.5, 1.5, ns)
    offsets, values = transpose(device, out["nbr"], out["count"], nm)
    force = compatible_force(device, dim, 0, out, offsets, values, sig, vol, np.zeros(ns, dtype=np.int32),
                             weight_map=out["gmap"])
    power = np.sum(vol * np.einsum("sij,sij->s", sig, out["L"]))
    assert np.sum(force * velocity) == pytest.approx(-power, rel=1e-11, abs=1e-11)  # energy
    np.testing.assert_allclose(force.sum(axis=0), 0.0, atol=1e-10 * np.abs(force).max())  # momentum


def copper(*extra):
    return scene_args(cu, "--resolution", "3", "--support", "metric", *extra)


def test_copper_bar_with_metric_weights_captured_equals_eager():
    def run(capture):
        sim = Simulation(cu.build(copper()), device="cpu", capture=capture)
        sim.advance(150)
        return sim.fields(), sim.clock.numpy(), sim.stress_lists.weight_map.numpy()

    a, clock_a, g_a = run(True)
    b, clock_b, g_b = run(False)
    assert clock_a[0] > 0 and np.array_equal(clock_a, clock_b) and np.array_equal(g_a, g_b)
    assert np.abs(g_a - np.eye(3)).max() > 1e-3  # the weights follow the face's stretch
    for group in a:
        for name in a[group]:
            assert np.array_equal(a[group][name], b[group][name]), f"{group}.{name} differs"


def test_copper_bar_with_metric_weights_stays_finite_and_conserves():
    """Rigid wall, 3 cells across the radius, to 20 us (the face at its largest rate of
    deformation): finite, mass untouched, energy budget closed to 0.5% of the impact energy."""
    args = copper("--t-end", "20", "--quiet")
    sim = Simulation(cu.build(args), device="cpu")
    mass0 = sim.stress.mass.numpy().sum(), sim.motion.mass.numpy().sum()
    sim.run()
    f = sim.fields()
    for group in f:
        for name, value in f[group].items():
            assert np.all(np.isfinite(value)), f"{group}.{name}"
    assert (sim.stress.mass.numpy().sum(), sim.motion.mass.numpy().sum()) == mass0
    m = cu.analyse(sim, args)
    assert m["t_reached"] == pytest.approx(20.0)
    assert abs(m["energy_total_rel_change"]) < 0.005, m
    assert m["max_plastic_strain"] > 0.5


def test_metric_support_follows_everywhere_and_stays_symmetric_on_the_axis():
    """With "metric" every stress particle follows the stretch, the free surface (the face on
    the wall, the mantle) and the axis too; a particle on the axis carries the plane's bit, and
    its B keeps no r-z shear (exactly symmetric about the axis) while the bar deforms; with
    "stretch" only the interior follows."""
    def sim_for(support):
        return Simulation(cu.build(scene_args(cu, "--resolution", "3", "--support", support)), device="cpu",
                          capture=False)

    sim = sim_for("metric")
    f = sim.stress_lists.follows.numpy()
    y = sim.stress.positions.numpy()
    on_axis = y[:, 0] == 0.0
    assert on_axis.any()
    assert np.all(f & 1 == 1)
    assert np.all(f[on_axis] == 1 | (1 << 1)) and np.all(f[~on_axis] == 1)
    sim.advance(200)
    b = sim.stress_lists.left_stretch.numpy()
    assert np.abs(b[~on_axis, 0, 1]).max() > 1e-3          # the bar shears off the axis ...
    assert np.all(b[on_axis, 0, 1] == 0.0) and np.all(b[on_axis, 1, 0] == 0.0)   # ... not on it
    assert np.abs(b[on_axis, 0, 0] - 1.0).max() > 1e-3      # and the axis particles do stretch
    sim = sim_for("stretch")
    f, boundary = sim.stress_lists.follows.numpy(), sim.stress.boundary.numpy()
    assert np.array_equal(f, (boundary == 0).astype(np.int32))

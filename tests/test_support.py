"""The support that follows the deformation (``Scene(support="stretch")``, kernels/support.py).

Exact checks: under an affine map ``F`` of the whole lattice the stretched search lists exactly
the motion particles within the reference circle (``|F^-1 d| <= radius_scale h0``) or the
current circle (``|d| <= radius_scale h``); a rigid rotation changes nothing; the tracked
``B`` is the product of the step maps. Then the copper bar with the option: captured replay
equals eager launches bit for bit.
"""

import numpy as np
import pytest
import warp as wp

from helpers import scene_args
from wsph.kernels import support as ks
from wsph.lattice import grid_lattice
from wsph.materials import MATERIALS
from wsph.scene import Body, Scene
from wsph.scenes import taylor_copper_rz as cu
from wsph.simulation import Simulation


def block_sim(support="stretch"):
    lat = grid_lattice([0.0, 0.0], [1.0, 1.0], 0.1, "planar", jitter=0.05, seed=3)
    solid = MATERIALS["copper_taylor_benchmark"]()
    body = Body("block", lat, solid, density=solid.eos.rho0)
    # a wide domain: the mapped lattice stays inside
    scene = Scene(name="block", geometry="planar", bodies=[body], t_end=1.0, support=support,
                  support_stretch_limit=10.0, domain=((-3.0, -3.0, -1.0), (4.0, 4.0, 1.0)))
    return Simulation(scene, device="cpu", capture=False)


def ones(n):
    return wp.ones(n, dtype=wp.int32)


def rows(lists):
    nb, count = lists.neighbors.numpy(), lists.count.numpy()
    return [set((nb[i, :count[i]] >> 6).tolist()) for i in range(len(count))]


@pytest.mark.parametrize("stretch", [(1.0, 1.0), (3.0, 1.0 / 3.0), (4.0, 0.5)])
def test_stretched_support_keeps_the_reference_neighbours_under_an_affine_map(stretch):
    sim = block_sim()
    s, m = sim.stress, sim.motion
    y0, x0 = s.positions.numpy().copy(), m.positions.numpy().copy()
    h0 = s.spacing.numpy().copy()
    scale = s.radius_scale.numpy()
    angle = 0.7
    rot = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]])
    f = rot @ np.diag([stretch[0], stretch[1], 1.0])
    s.positions.assign(y0 @ f.T)
    m.positions.assign(x0 @ f.T)
    h = h0 * np.sqrt(abs(np.linalg.det(f[:2, :2])))
    s.spacing.assign(h)
    search = sim.stress_lists
    search.left_stretch.assign(np.tile(f @ f.T, (s.count, 1, 1)))
    clock = wp.array([0.0, 0.0, 0.0, 1.0, 0.0], dtype=wp.float64, device="cpu")  # dt = 0: B as set
    wp.launch(ks.follow_stretch, dim=s.count, device="cpu",
              inputs=[clock, s.velocity_gradient, 2, 10.0, ones(s.count), 0, search.left_stretch, search.unit_metric,
                      search.reach, search.weight_map])
    search.build_exact()
    got = rows(search)
    y, x = y0 @ f.T, x0 @ f.T
    for i in range(s.count):
        ref = np.linalg.norm(x0[:, :2] - y0[i, :2], axis=1) <= scale[i] * h0[i]
        now = np.linalg.norm(x[:, :2] - y[i, :2], axis=1) <= scale[i] * h[i]
        assert got[i] == set(np.flatnonzero(ref | now).tolist()), i
    if stretch == (1.0, 1.0):  # a rigid rotation: the isotropic lists exactly
        iso = block_sim("isotropic")
        iso.stress.positions.assign(y)
        iso.motion.positions.assign(x)
        iso.stress.spacing.assign(h)
        iso.stress_lists.build_exact()
        assert rows(iso.stress_lists) == got
        np.testing.assert_allclose(search.reach.numpy(), 1.0, rtol=1e-12)


def test_tracked_stretch_is_the_product_of_the_step_maps():
    n, dt = 3, 0.01
    lg = np.zeros((n, 3, 3))
    lg[0, :2, :2] = [[2.0, 0.5], [-1.0, -1.5]]
    lg[1, :2, :2] = [[0.0, 3.0], [-3.0, 0.0]]  # a spin: B stays I to round-off
    lg[2, :3, :3] = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 7.0]]  # hoop rate ignored
    b = wp.array(np.tile(np.eye(3), (n, 1, 1)), dtype=wp.mat33d)
    metric = wp.zeros(n, dtype=wp.mat33d)
    reach = wp.zeros(n, dtype=wp.float64)
    clock = wp.array([0.0, dt, dt, 1.0, dt], dtype=wp.float64)
    exact = np.tile(np.eye(3), (n, 1, 1))
    for _ in range(50):
        wp.launch(ks.follow_stretch, dim=n, inputs=[clock, wp.array(lg, dtype=wp.mat33d), 2, 100.0, ones(n), 0, b,
                                                    metric, reach, wp.zeros(n, dtype=wp.mat33d)])
        f = np.tile(np.eye(3), (n, 1, 1))
        f[:, :2, :2] += dt * lg[:, :2, :2]
        exact = f @ exact @ np.transpose(f, (0, 2, 1))
    np.testing.assert_allclose(b.numpy(), exact, rtol=1e-12, atol=1e-14)
    bhat = exact[0, :2, :2] / np.sqrt(np.linalg.det(exact[0, :2, :2]))
    assert reach.numpy()[0] == pytest.approx(np.sqrt(np.linalg.eigvalsh(bhat).max()), rel=1e-12)
    np.testing.assert_allclose(metric.numpy()[0][:2, :2], np.linalg.inv(bhat), rtol=1e-10)
    # the spin's B departs from I only by the O(dt^2) of the map I + dt W per step
    assert reach.numpy()[1] == pytest.approx(1.0, abs=0.2)
    assert b.numpy()[2][2, 2] == 1.0  # hoop direction untouched


def test_stretch_limit_caps_the_ellipse():
    b = wp.array(np.diag([100.0, 0.01, 1.0])[None], dtype=wp.mat33d)  # stretch ratio 100
    metric, reach = wp.zeros(1, dtype=wp.mat33d), wp.zeros(1, dtype=wp.float64)
    clock = wp.array([0.0, 0.0, 0.0, 1.0, 0.0], dtype=wp.float64)
    wp.launch(ks.follow_stretch, dim=1, inputs=[clock, wp.zeros(1, dtype=wp.mat33d), 2, 4.0, ones(1), 0, b, metric,
                                                reach, wp.zeros(1, dtype=wp.mat33d)])
    assert reach.numpy()[0] == 4.0
    # the long semi-axis of {d: d^T M d <= 1} is 1/sqrt(smallest eigenvalue of M)
    assert 1.0 / np.sqrt(np.linalg.eigvalsh(metric.numpy()[0][:2, :2]).min()) == pytest.approx(4.0, rel=1e-12)


def test_copper_bar_with_stretched_support_captured_equals_eager():
    def run(capture):
        args = scene_args(cu, "--wall", "--resolution", "3", "--support", "stretch")
        sim = Simulation(cu.build(args), device="cpu", capture=capture)
        sim.advance(150)
        return sim.fields(), sim.clock.numpy(), sim.stress_lists.left_stretch.numpy()

    a, clock_a, b_a = run(True)
    b, clock_b, b_b = run(False)
    assert clock_a[0] > 0 and np.array_equal(clock_a, clock_b) and np.array_equal(b_a, b_b)
    assert np.abs(b_a - np.eye(3)).max() > 1e-3  # the face has deformed
    for group in a:
        for name in a[group]:
            assert np.array_equal(a[group][name], b[group][name]), f"{group}.{name} differs"


def test_stretch_support_is_validated():
    from wsph.scene import SceneError

    with pytest.raises(SceneError, match="^support:"):
        cu.build(scene_args(cu, "--support", "isotropic")).__class__  # valid
        block = block_sim().scene
        Scene(name="x", geometry="planar", bodies=block.bodies, t_end=1.0, support="ellipse")
    with pytest.raises(SceneError, match="^support_stretch_limit:"):
        Scene(name="x", geometry="planar", bodies=block_sim().scene.bodies, t_end=1.0, support="stretch",
              support_stretch_limit=0.5)

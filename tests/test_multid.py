"""Two and three dimensions: lattices, mirror planes, rest states, hourglass control, surfaces."""

import numpy as np
import pytest

from wsph.lattice import grid_lattice
from wsph.scene import (Body, FreeSurface, HourglassControl, IdealGas, ReflectingPlane, Scene,
                        SceneError, TensorViscosity)
from wsph.simulation import Simulation

#: physics runs (simulations of many steps): `pytest -m "not slow"` leaves them out
pytestmark = pytest.mark.slow


def test_grid_lattice_volumes_boundary_and_loops():
    for geometry, exact in (("planar", 2.0 * 3.0), ("rz", 0.5 * 2.0**2 * 3.0)):
        lat = grid_lattice([0.0, 0.0], [2.0, 3.0], 0.25, geometry)
        assert lat.n_motion == 8 * 12 and lat.n_stress == 9 * 13
        assert lat.motion_volume.sum() == pytest.approx(exact, rel=1e-13)
        assert lat.stress_volume.sum() == pytest.approx(exact, rel=1e-13)
        assert lat.stress_boundary.sum() == 2 * (8 + 12)
        (loop,) = lat.boundary_loops
        y = lat.stress_positions[loop, :2]
        area = 0.5 * np.sum(y[:, 0] * np.roll(y[:, 1], -1) - np.roll(y[:, 0], -1) * y[:, 1])
        assert area == pytest.approx(6.0)  # counter-clockwise, encloses the body
    ball = grid_lattice([0, 0, 0], [1, 1, 1], 0.1, inside=lambda p: (p**2).sum(axis=1) < 1.0, jitter=0.05, seed=3)
    again = grid_lattice([0, 0, 0], [1, 1, 1], 0.1, inside=lambda p: (p**2).sum(axis=1) < 1.0, jitter=0.05, seed=3)
    assert np.array_equal(ball.stress_positions, again.stress_positions)  # reproducible jitter
    assert ball.motion_volume.sum() == pytest.approx(ball.stress_volume.sum(), rel=1e-13)
    surface = ball.stress_boundary == 1
    lattice_nodes = np.round(ball.stress_positions[surface] / 0.1) * 0.1
    assert np.abs(ball.stress_positions[surface] - lattice_nodes).max() < 1e-12  # surface not jittered
    with pytest.raises(ValueError, match="hi\\[0\\]"):
        grid_lattice([0, 0], [1.03, 1], 0.1)
    with pytest.raises(ValueError, match="jitter"):
        grid_lattice([0, 0], [1, 1], 0.1, jitter=0.3)


def gas_box(dim, geometry="planar", jitter=0.0, n=10, momentum="compatible", velocity=(0.0, 0.0, 0.0), **kw):
    lat = grid_lattice([0.0] * dim, [1.0] * dim, 1.0 / n, geometry, jitter=jitter, seed=1)
    planes = [ReflectingPlane(k, 0.0) for k in range(dim)] + [ReflectingPlane(k, 1.0) for k in range(dim)]
    return Scene("box", geometry, [Body("gas", lat, IdealGas(1.4), density=1.0, energy=2.5, velocity=velocity)],
                 t_end=100.0, boundary_conditions=planes, viscosity=TensorViscosity(1.0, 0.75), momentum=momentum,
                 **kw)


@pytest.mark.parametrize("dim", [2, 3])
def test_gas_at_rest_under_uniform_pressure_stays_at_rest(dim):
    """Closed by reflecting planes (mirror images), a uniform pressure exerts no force on a
    regular lattice: 100 steps stay at rest to round-off. (The discrete divergence theorem
    behind this needs the lattice's translation symmetry, which the mirror images extend to
    the walls; on a jittered layout or with RZ volumes a uniform pressure drives small
    currents, measured in the next test.)"""
    scene = gas_box(dim, n=8 if dim == 3 else 12, hourglass=HourglassControl(0.1))
    sim = Simulation(scene, cadence=25)
    sim.advance(100)
    assert sim.step_count() == 100
    v = sim.motion.velocity.numpy()
    assert np.abs(v).max() < 1e-12
    assert np.abs(sim.stress.density.numpy() - 1.0).max() < 1e-12


@pytest.mark.parametrize("geometry,jitter,bound", [("planar", 0.05, 0.05), ("rz", 0.0, 1e-3)])
def test_uniform_pressure_currents_on_irregular_layouts_stay_small(geometry, jitter, bound):
    """Where the layout is not a regular lattice the compatible force of a uniform pressure is
    not exactly zero; the currents it drives must stay a small fraction of the sound speed."""
    scene = gas_box(2, geometry, jitter, n=12, hourglass=HourglassControl(0.1))
    sim = Simulation(scene, cadence=25)
    sim.advance(100)
    c = float(sim.stress.sound_speed.numpy().max())
    # measured: 2.8% of c with 5% jitter, 2.6e-4 c in RZ (the r-weighted volumes)
    assert np.abs(sim.motion.velocity.numpy()).max() < bound * c


def test_mirror_planes_give_exact_gradients_and_symmetric_fields():
    """A linear velocity field that respects the planes (v_n = 0 on them) is reproduced
    exactly at every stress particle, with the images supplying the missing neighbours."""
    a = np.array([[-0.3, 0.0, 0.0], [0.0, 0.7, 0.0], [0.0, 0.0, 0.0]])  # v_x = -0.3 x, v_y = 0.7 y
    for geometry in ("planar", "rz"):
        lat = grid_lattice([0.0, 0.0], [1.0, 1.0], 0.1, geometry, jitter=0.1, seed=2)
        scene = Scene("linear", geometry, [Body("gas", lat, IdealGas(1.4), density=1.0, energy=1.0,
                                                velocity=lambda x: x @ a.T)],
                      t_end=1.0, boundary_conditions=[ReflectingPlane(0, 0.0), ReflectingPlane(1, 0.0)])
        sim = Simulation(scene, capture=False)
        lg = sim.stress.velocity_gradient.numpy()
        expect = a.copy()
        if geometry == "rz":
            expect[2, 2] = a[0, 0]  # hoop rate v_r / r
        assert np.abs(lg - expect).max() < 1e-11
        vs = sim.stress.velocity.numpy()
        assert np.abs(vs - sim.stress.positions.numpy() @ a.T).max() < 1e-12


def test_reflecting_plane_must_bound_the_bodies():
    lat = grid_lattice([0.0, 0.0], [1.0, 1.0], 0.1)
    with pytest.raises(SceneError, match=r"boundary_conditions\[0\]\.position"):
        Scene("cut", "planar", [Body("gas", lat, IdealGas(1.4))], t_end=1.0,
              boundary_conditions=[ReflectingPlane(0, 0.5)])
    with pytest.raises(SceneError, match=r"boundary_conditions\[0\]\.axis"):
        Scene("axis", "planar", [Body("gas", lat, IdealGas(1.4))], t_end=1.0,
              boundary_conditions=[ReflectingPlane(2, 0.0)])


@pytest.mark.parametrize("dim", [2, 3])
def test_hourglass_force_vanishes_on_linear_fields_and_damps_a_checkerboard(dim):
    rng = np.random.default_rng(5)
    lat = grid_lattice([0.0] * dim, [1.0] * dim, 1.0 / (6 if dim == 3 else 10), jitter=0.1, seed=4)
    scene = Scene("hg", "planar", [Body("gas", lat, IdealGas(1.4), density=1.0, energy=1.0)], t_end=1.0,
                  hourglass=HourglassControl(0.2))
    sim = Simulation(scene, capture=False)
    stage = next(s for s in sim.graph.stages if s.name == "hourglass")
    m, s = sim.motion, sim.stress
    spin = rng.normal(size=(dim, dim))
    fields = {"rigid rotation": spin - spin.T, "uniform strain": spin + spin.T, "general": rng.normal(size=(dim, dim))}
    for name, a_dim in fields.items():
        a = np.zeros((3, 3))
        a[:dim, :dim] = a_dim
        v0 = np.zeros(3)
        v0[:dim] = rng.normal(size=dim)
        m.velocity.assign(v0 + m.positions.numpy() @ a.T)
        s.velocity_gradient.assign(np.broadcast_to(a, (s.count, 3, 3)).copy())
        m.acceleration.zero_()
        stage.launch()
        assert np.abs(m.acceleration.numpy()).max() < 1e-11, name
    # a checkerboard velocity is invisible to a linear fit: the force opposes it
    cells = np.floor(m.positions.numpy()[:, :dim] * (6 if dim == 3 else 10)).astype(int).sum(axis=1)
    v = np.zeros((m.count, 3))
    v[:, 0] = np.where(cells % 2 == 0, 0.1, -0.1)
    m.velocity.assign(v)
    s.velocity_gradient.zero_()
    m.acceleration.zero_()
    stage.launch()
    acc = m.acceleration.numpy()
    mass = m.mass.numpy()
    assert np.sum(mass * np.sum(acc * v, axis=1)) < 0.0  # dissipative
    np.testing.assert_allclose(np.sum(mass[:, None] * acc, axis=0), 0.0, atol=1e-12 * np.abs(mass[:, None] * acc).max())


def test_free_surface_normals_and_zero_traction():
    lat = grid_lattice([0.0, 0.0], [1.0, 1.0], 0.1)
    scene = Scene("free", "planar", [Body("gas", lat, IdealGas(1.4), density=1.0, energy=1.0)], t_end=1.0,
                  boundary_conditions=[FreeSurface(0), ReflectingPlane(0, 0.0)])
    sim = Simulation(scene, capture=False)
    y = sim.stress.positions.numpy()
    n = sim.stress.normal.numpy()
    sig = sim.stress.stress.numpy()
    on_right = (np.abs(y[:, 0] - 1.0) < 1e-12) & (y[:, 1] > 1e-12) & (y[:, 1] < 1 - 1e-12)
    assert np.allclose(n[on_right], [1.0, 0.0, 0.0])
    top_corner = np.flatnonzero((np.abs(y[:, 0] - 1) < 1e-12) & (np.abs(y[:, 1] - 1) < 1e-12))
    assert np.allclose(n[top_corner], [np.sqrt(0.5), np.sqrt(0.5), 0.0])
    on_axis_top = np.flatnonzero((np.abs(y[:, 0]) < 1e-12) & (np.abs(y[:, 1] - 1) < 1e-12))
    assert np.allclose(n[on_axis_top], [0.0, 1.0, 0.0])  # the plane's segment is not free
    free = sim.stress.free_surface.numpy() == 1
    assert not free[np.abs(y[:, 0]) < 1e-12][1:-1].any()  # the symmetry plane is not a free surface
    traction = np.einsum("nij,nj->ni", sig[free], n[free])
    assert np.abs(traction).max() < 1e-14
    interior = sim.stress.boundary.numpy() == 0
    assert np.allclose(sig[interior][:, 0, 0], -0.4)  # p = (gamma - 1) rho e


def test_noh_2d_small_runs_stable_with_shock_in_place():
    from helpers import scene_args
    import wsph.scenes.noh_2d as noh

    args = scene_args(noh, "--resolution", "30", "--t-end", "0.45")
    sim = Simulation(noh.build(args), cadence=25)
    sim.run()
    metrics = noh.analyse(sim, args)
    assert metrics["finite"] and metrics["min_density"] > 0
    h = args.size / args.resolution
    for ray in ("x", "y", "diagonal"):
        assert abs(metrics[f"shock_radius_{ray}"] - metrics["shock_radius_exact"]) < 1.5 * h
    energy = sim.energy_budget()
    assert energy["total"] > 0


def test_hourglass_work_returns_as_heat():
    """A checkerboard velocity in a closed box is damped by the hourglass force; the kinetic
    energy it removes reappears as internal energy (total kept to the time-step error)."""
    n = 12
    lat = grid_lattice([0.0, 0.0], [1.0, 1.0], 1.0 / n)

    def checkerboard(x):
        cells = np.floor(x[:, :2] * n).astype(int).sum(axis=1)
        v = np.zeros_like(x)
        v[:, 0] = np.where(cells % 2 == 0, 0.05, -0.05)
        return v

    planes = [ReflectingPlane(k, c) for k in (0, 1) for c in (0.0, 1.0)]
    scene = Scene("hg_heat", "planar", [Body("gas", lat, IdealGas(1.4), density=1.0, energy=1.0,
                                             velocity=checkerboard)],
                  t_end=100.0, boundary_conditions=planes, hourglass=HourglassControl(0.3), cfl=0.05)
    sim = Simulation(scene, cadence=100)
    e0 = sim.energy_budget()
    sim.advance(800)
    e1 = sim.energy_budget()
    dissipated = e0["kinetic"] - e1["kinetic"]
    assert e1["kinetic"] < 0.01 * e0["kinetic"]  # the mode is damped
    # without the heating all of it would be missing; what is left is the leapfrog error of
    # so rough a field (first order in dt: 21% of it at CFL 0.2, 6% at 0.05)
    assert abs(e1["total"] - e0["total"]) < 0.1 * dissipated


def test_time_step_length_follows_anisotropic_compression():
    """A lattice squeezed 4x along x (as behind a planar shock) has spacings h0/4 and h0. The
    time step's length, the smallest principal spacing of the weighted moment matrix, must
    fall below the isotropic (geometric-mean) h0/2; on a regular lattice it equals h.

    The 1/r^3-weighted moments see only part of the anisotropy (0.47 h0 here, not 0.25 h0):
    the estimate errs on the side of the isotropic spacing."""
    h0 = 0.1
    lat = grid_lattice([0.0, 0.0], [2.0, 1.0], h0)
    for pos in (lat.stress_positions, lat.motion_positions):
        pos[:, 0] *= 0.25
    lat.stress_volume *= 0.25
    lat.motion_volume *= 0.25
    lat.stress_spacing = np.full(lat.n_stress, 0.5 * h0)
    lat.motion_spacing = np.full(lat.n_motion, 0.5 * h0)
    scene = Scene("squeezed", "planar", [Body("gas", lat, IdealGas(1.4), density=4.0, energy=1.0)], t_end=1.0,
                  boundary_conditions=[ReflectingPlane(k, c) for k, c in ((0, 0.0), (1, 0.0), (0, 0.5), (1, 1.0))],
                  support_scale=2.5, boundary_support_scale=3.5)
    sim = Simulation(scene, capture=False)
    interior = sim.stress.boundary.numpy() == 0
    h_min = sim.fit.min_spacing.numpy()[interior]
    assert (h_min > 0.2 * h0).all() and (h_min < 0.48 * h0).all()
    regular = Simulation(gas_box(2, n=10), capture=False)
    assert np.allclose(regular.fit.min_spacing.numpy(), 0.1, rtol=1e-12)


def test_free_surface_projection_keeps_total_energy():
    """The projected stress does work the constitutive update does not see; its owed work is
    added back. A stirred iron square with free surfaces then keeps its energy to about 1%
    over 6 us (+7.7% without the correction; +0.9% with no surface condition at all)."""
    from wsph.materials import MATERIALS
    from wsph.scene import TensorViscosity

    rng = np.random.default_rng(7)
    lat = grid_lattice([0.0, 0.0], [1.0, 1.0], 0.05)
    v = np.zeros((lat.n_motion, 3))
    v[:, :2] = rng.normal(scale=0.005, size=(lat.n_motion, 2))
    scene = Scene("stirred", "planar", [Body("iron", lat, MATERIALS["armco_iron"](), density=7.85, energy=0.0,
                                             velocity=v)],
                  t_end=6.0, boundary_conditions=[FreeSurface(0)], cfl=0.3, viscosity=TensorViscosity(0.3, 0.25),
                  hourglass=HourglassControl(0.1))
    sim = Simulation(scene, cadence=50)
    e0 = sim.energy_budget()["total"]
    sim.run()
    assert abs(sim.energy_budget()["total"] / e0 - 1.0) < 0.03


def test_noh_rz_shock_normal_viscosity_against_the_seed_form():
    """RZ Noh at 40 cells per side (h = 0.125 cm), t = 3 us: the seed's per-direction tensor
    viscosity heats the converging inflow and the shocked gas through the transverse (tangential
    and hoop) rates; the shock-normal form (transverse factor -0.3, the scenes' default) keeps
    the shock within 0.08 cm of R = 1 and the shocked gas denser on every ray. The geometric
    density (mass over the Voronoi volume) is reported beside the continuity density, which
    (with the motion particles' gradient, used here) stays below it."""
    from helpers import scene_args
    import wsph.scenes.noh_rz as noh

    metrics = {}
    for form in ("-0.3", "none"):
        args = scene_args(noh, "--resolution", "40", "--transverse-factor", form, "--density-update", "gradient")
        sim = Simulation(noh.build(args), cadence=100)
        sim.run()
        metrics[form] = noh.analyse(sim, args)
        assert metrics[form]["finite"] and metrics[form]["min_density"] > 0
    new, seed = metrics["-0.3"], metrics["none"]
    for ray in ("x", "y", "diagonal"):
        assert abs(new[f"shock_radius_{ray}"] - 1.0) < 0.08
        assert seed[f"shock_radius_{ray}"] > new[f"shock_radius_{ray}"]
        assert new[f"density_mean_{ray}"] > 47.0
        assert new[f"density_mean_{ray}"] > seed[f"density_mean_{ray}"] + 8.0
        geometric = new.get(f"density_geometric_mean_{ray}")
        if geometric is not None:  # needs scipy
            assert geometric > new[f"density_mean_{ray}"]


def test_stress_lattice_density_changes_the_density_field_not_the_motion():
    """``Scene.density_update``: ``"stress_lattice"`` (the multi-D gas scenes' default) takes the
    density from the divergence of the stress particles' own velocity, ``"gradient"`` from the
    motion particles' MLS gradient. For an ideal gas with the compatible force the motion does
    not depend on the density field (p V = (gamma - 1) m e; V Q is rescaled to the gradient's
    volume ratio), so on RZ Noh at 30 cells both runs take the same steps, move the particles
    to the same places (to round-off amplified over 500 steps) and keep the same energy; the
    shocked gas is denser with the lattice density on every ray, and (with scipy) closer to
    the geometric density. It refuses solids and the direct momentum form."""
    from helpers import scene_args
    import wsph.scenes.noh_rz as noh

    runs = {}
    for mode in ("gradient", "stress_lattice"):
        args = scene_args(noh, "--resolution", "30", "--density-update", mode)
        sim = Simulation(noh.build(args), cadence=100)
        sim.run()
        runs[mode] = (noh.analyse(sim, args), sim.energy_budget()["total"], sim.step_count(), sim.fields())
    (grad, e_grad, n_grad, f_grad), (lat, e_lat, n_lat, f_lat) = runs["gradient"], runs["stress_lattice"]
    assert lat["finite"] and lat["min_density"] > 0
    assert n_lat == n_grad
    assert abs(e_lat / e_grad - 1.0) < 1e-9
    assert np.abs(f_lat["motion"]["positions"] - f_grad["motion"]["positions"]).max() < 1e-6
    assert np.abs(f_lat["stress"]["energy"] - f_grad["stress"]["energy"]).max() < 1e-6
    for ray in ("x", "y", "diagonal"):
        assert lat[f"density_mean_{ray}"] > grad[f"density_mean_{ray}"] + 1.0
        geometric = lat.get(f"density_geometric_mean_{ray}")
        if geometric is not None and np.isfinite(geometric):
            assert abs(lat[f"density_mean_{ray}"] - geometric) < abs(grad[f"density_mean_{ray}"] - geometric)
    args = scene_args(noh, "--resolution", "6", "--momentum", "direct", "--density-update", "stress_lattice")
    with pytest.raises(SceneError, match="density_update"):
        noh.build(args)


def test_linear_hourglass_force_does_not_heat_the_shock_like_a_viscosity():
    """The hourglass force scaled by the sound speed only (the default) against the earlier
    ``c + |delta|`` form: across a shock ``delta`` is the velocity jump, so the quadratic form
    adds viscous heat there. RZ Noh at 40 cells: without it the shocked gas is denser and the
    shock closer to R = 1 on every ray, with total energy kept as well."""
    from helpers import scene_args
    import wsph.scenes.noh_rz as noh

    out = {}
    for flag in ((), ("--hourglass-quadratic",)):
        args = scene_args(noh, "--resolution", "40", *flag)
        sim = Simulation(noh.build(args), cadence=100)
        e0 = sim.energy_budget()["total"]
        sim.run()
        out[bool(flag)] = noh.analyse(sim, args)
        assert abs(sim.energy_budget()["total"] / e0 - 1.0) < 0.01
    linear, quadratic = out[False], out[True]
    for ray in ("x", "y", "diagonal"):
        assert linear[f"density_mean_{ray}"] > quadratic[f"density_mean_{ray}"] + 0.3
        assert linear[f"shock_radius_{ray}"] < quadratic[f"shock_radius_{ray}"]


def test_closest_pair_diagnostic_matches_brute_force():
    """``min_stress_distance`` / ``min_motion_distance`` of the gas scenes: the smallest distance
    between two particles of a set, against all pairs (needs scipy; NaN without)."""
    from wsph.scenes._noh_multid import closest_pair

    pytest.importorskip("scipy")
    rng = np.random.default_rng(3)
    points = rng.uniform(0.0, 1.0, (300, 3))
    points[:, 2] = 0.0
    d = np.linalg.norm(points[:, None, :] - points[None, :, :], axis=2)
    np.fill_diagonal(d, np.inf)
    assert closest_pair(points) == pytest.approx(d.min(), rel=1e-12)


def test_plane_stress_surface_of_a_stirred_iron_cube():
    """3D, meshless surface normals: a stirred iron cube (h 0.05 cm, 2 us). With the surface
    particles in plane stress their density stays within 0.5% of rho0 and the energy within
    0.5%; with the projection alone the surface densities spread by 2.6% (a one-sided
    divergence; the interior stays within 0.4%) and the energy error is 2.5 times larger."""
    from wsph.materials import MATERIALS
    from wsph.scene import TensorViscosity

    out = {}
    for plane_stress in (True, False):
        rng = np.random.default_rng(7)
        lat = grid_lattice([0.0, 0.0, 0.0], [0.5, 0.5, 0.5], 0.05)
        v = rng.normal(scale=0.005, size=(lat.n_motion, 3))
        scene = Scene("stirred3d", "planar",
                      [Body("iron", lat, MATERIALS["armco_iron"](), density=7.85, energy=0.0, velocity=v)],
                      t_end=2.0, boundary_conditions=[FreeSurface(0, plane_stress=plane_stress)], cfl=0.3,
                      viscosity=TensorViscosity(0.3, 0.25), hourglass=HourglassControl(0.1))
        sim = Simulation(scene, cadence=50)
        e0 = sim.energy_budget()["total"]
        sim.run()
        rho = sim.stress.density.numpy() / 7.85
        surface = sim.stress.free_surface.numpy() > 0
        out[plane_stress] = (np.abs(rho[surface] - 1.0).max(), abs(sim.energy_budget()["total"] / e0 - 1.0))
    assert out[True][0] < 0.005 and out[True][1] < 0.005  # measured 0.0022, 0.0029
    assert out[False][0] > 0.01 and out[False][1] > out[True][1]  # measured 0.026, 0.0071

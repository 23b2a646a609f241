"""Solid materials: Mie-Grueneisen EOS, Jaumann-rate elasticity, radial return, Johnson-Cook, bars.

The kernels are launched directly on small hand-made states and compared with closed-form
results (Hugoniot, isentropic sound speed, rigid rotation, the yield surface), then the
elastic bar is run at reduced size against linear elasticity.
"""

import numpy as np
import pytest
import warp as wp

from helpers import scene_args
from wsph.kernels import eos_mie_gruneisen as mgk
from wsph.kernels import strength as sk
from wsph.kernels.views import MaterialState, view_of_arrays
from wsph.lattice import line_lattice
from wsph.materials import MATERIALS, ElasticPerfectlyPlastic, JohnsonCook, MieGruneisen, Solid
from wsph.scene import Body, IdealGas, Scene, SceneError
from wsph.scenes import elastic_bars
from wsph.simulation import Simulation

IRON = MieGruneisen(rho0=7.85, c0=0.4569, s=1.49, gamma0=2.17)


# ---------------------------------------------------------------------------------------- helpers
def mg_state(eos, rho, e, device, shear_modulus=0.0):
    """Pressure and signal speed from the Warp initialisation kernel."""
    n = len(rho)
    p = wp.zeros(n, dtype=wp.float64, device=device)
    c = wp.zeros(n, dtype=wp.float64, device=device)
    sigma = wp.zeros(n, dtype=wp.mat33d, device=device)
    body = view_of_arrays(MaterialState, density=wp.array(rho, dtype=wp.float64, device=device),
                          energy=wp.array(e, dtype=wp.float64, device=device), pressure=p, sound_speed=c, stress=sigma)
    wp.launch(mgk.mie_gruneisen_state, dim=n, device=device,
              inputs=[body, mgk.solid_eos(eos, shear_modulus, 1.0e-12, False)])
    return p.numpy(), c.numpy(), sigma.numpy()


def strength_step(dev, lg, dt, device, model, plastic_strain=0.0, plastic_work=0.0, rho=7.85):
    """One strength_update on a single particle; returns S, eps_p, W_p, deviatoric work."""
    if isinstance(model, JohnsonCook):
        params = [model.A, model.B, model.n, model.C, model.m, model.T_room, model.T_melt, model.eps_dot_ref,
                  model.taylor_quinney / model.specific_heat]
    else:
        params = [model.yield_stress, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0]
    arr = lambda x, t: wp.array(np.asarray(x, dtype=np.float64).reshape((1,) + np.shape(x)), dtype=t, device=device)
    clock = wp.array([0.0, dt, dt, 1.0, dt], dtype=wp.float64, device=device)
    s_arr = arr(dev, wp.mat33d)
    eps = arr(plastic_strain, wp.float64)
    work = arr(plastic_work, wp.float64)
    dwork = wp.zeros(1, dtype=wp.float64, device=device)
    body = view_of_arrays(MaterialState, velocity_gradient=arr(lg, wp.mat33d), density=arr(rho, wp.float64),
                          density_old=arr(rho, wp.float64), deviatoric_stress=s_arr, plastic_strain=eps,
                          plastic_work=work, deviatoric_work=dwork)
    wp.launch(sk.strength_update, dim=1, device=device,
              inputs=[clock, body, sk.flow_model(model.shear_modulus, params + [0.0])])
    return s_arr.numpy()[0], eps.numpy()[0], work.numpy()[0], dwork.numpy()[0]


def von_mises(dev):
    return np.sqrt(1.5 * np.sum(dev * dev))


def deviator(a):
    return a - np.trace(a) / 3.0 * np.eye(3)


# ---------------------------------------------------------------------------------------- EOS
def test_mie_gruneisen_on_its_hugoniot(device):
    """p(rho, e_H(rho)) = p_H(rho) with e_H = p_H (1/rho0 - 1/rho)/2, in compression and tension."""
    rho = IRON.rho0 * np.array([0.9, 0.97, 1.0, 1.05, 1.2, 1.5])
    eta = 1.0 - IRON.rho0 / rho
    k = IRON.rho0 * IRON.c0 ** 2
    p_h = np.where(eta > 0, k * eta / (1.0 - IRON.s * eta) ** 2, k * eta)  # independent of wsph.materials
    e_h = 0.5 * p_h * (1.0 / IRON.rho0 - 1.0 / rho)
    p, _, sigma = mg_state(IRON, rho, e_h, device)
    np.testing.assert_allclose(p, p_h, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(sigma[:, 0, 0], -p_h, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(IRON.pressure(rho, e_h), p_h, rtol=1e-12, atol=1e-15)  # the host formula too
    assert p_h[-1] > 0.5  # 50% compression is well into the nonlinear (s) part of the curve


def test_mie_gruneisen_sound_speed_is_the_isentropic_derivative(device):
    """c^2 = dp/drho along de = p/rho^2 drho (central difference, step 1e-5 rho).

    (Points stay off rho0 itself, where the curvature of p_H jumps between the tension and
    compression branches and a central difference is only first-order accurate.)"""
    rho = IRON.rho0 * np.array([0.95, 1.02, 1.1, 1.3])
    e = np.array([0.0, 0.01, 0.02, 0.05])
    p, c, _ = mg_state(IRON, rho, e, device)
    d = 1e-5 * rho
    p_plus, _, _ = mg_state(IRON, rho + d, e + p / rho ** 2 * d, device)
    p_minus, _, _ = mg_state(IRON, rho - d, e - p / rho ** 2 * d, device)
    c2_fd = (p_plus - p_minus) / (2 * d)
    np.testing.assert_allclose(c ** 2, c2_fd, rtol=1e-6)
    _, c_ref, _ = mg_state(IRON, np.array([IRON.rho0]), np.array([0.0]), device)
    assert c_ref[0] == pytest.approx(IRON.c0, rel=1e-14)  # the bulk speed at the reference state
    np.testing.assert_allclose(c ** 2, IRON.sound_speed_squared(rho, e), rtol=1e-12)


def test_plane_stress_surface_zeroes_the_normal_stress_through_the_pressure(device):
    """A free-surface particle of a solid: the kernel sets p = n.S.n, so sigma = S - p I has zero
    normal traction while the deviator (on the yield surface after the radial return) is kept,
    and the density is the one the EOS gives for that pressure at the particle's energy (also in
    tension). A particle in contact, one with no normal and one not on the surface are untouched."""
    rng = np.random.default_rng(3)
    n_cases = 6
    normals = rng.normal(size=(n_cases, 3))
    normals[:, 2] = 0.0  # in-plane normals, as in 2D / RZ
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    normals[4] = 0.0  # no normal
    dev = np.stack([deviator(a + a.T) for a in 0.004 * rng.normal(size=(n_cases, 3, 3))])
    dev[0] *= np.sign(normals[0] @ dev[0] @ normals[0])  # p = n.S.n > 0 at zero energy: compression branch
    energy = np.array([0.0, 1e-4, 5e-4, 2e-3, 1e-4, 1e-4])
    rho_in = IRON.rho0 * np.array([0.98, 1.0, 1.01, 0.99, 0.97, 0.97])
    free = np.array([1, 1, 1, 1, 1, 0], dtype=np.int32)
    contact = np.zeros((n_cases, 3))
    contact[3] = normals[3]  # in contact: the contact condition sets its normal stress
    arr = lambda a, t: wp.array(a, dtype=t, device=device)
    rho, p, c = arr(rho_in, wp.float64), wp.zeros(n_cases, dtype=wp.float64, device=device), \
        wp.zeros(n_cases, dtype=wp.float64, device=device)
    sigma_in = dev - np.eye(3)[None] * 0.01
    sigma = arr(sigma_in, wp.mat33d)
    wp.launch(mgk.mie_gruneisen_plane_stress_surface, dim=n_cases, device=device,
              inputs=[arr(normals, wp.vec3d), arr(free, wp.int32), arr(contact, wp.vec3d),
                      arr(np.zeros((n_cases, 3)), wp.vec3d), arr(dev, wp.mat33d),
                      arr(energy, wp.float64), IRON.rho0, IRON.c0, IRON.s, IRON.gamma0, 0.8, 1e-12, rho, p, c, sigma])
    rho, p, sigma = rho.numpy(), p.numpy(), sigma.numpy()
    done = np.array([0, 1, 2])
    for i in done:
        nn = normals[i]
        assert abs(nn @ sigma[i] @ nn) < 1e-15
        np.testing.assert_allclose(deviator(sigma[i]), dev[i], atol=1e-15)
        assert p[i] == pytest.approx(nn @ dev[i] @ nn, abs=1e-16)
        np.testing.assert_allclose(IRON.pressure(rho[i], energy[i]), p[i], rtol=1e-10, atol=1e-13)
    assert np.any(rho[done] < IRON.rho0) and np.any(rho[done] > IRON.rho0)  # both EOS branches
    for i in (3, 4, 5):  # in contact, no normal, not free: unchanged
        assert rho[i] == rho_in[i]
        np.testing.assert_array_equal(sigma[i], sigma_in[i])


def test_signal_speed_with_strength_is_longitudinal(device):
    g = 0.8
    _, c, _ = mg_state(IRON, np.array([IRON.rho0]), np.array([0.0]), device, shear_modulus=g)
    solid = Solid(IRON, ElasticPerfectlyPlastic(g, 0.01))
    assert c[0] == pytest.approx(np.sqrt((IRON.rho0 * IRON.c0 ** 2 + 4 * g / 3) / IRON.rho0), rel=1e-14)
    assert c[0] == pytest.approx(solid.longitudinal_speed(), rel=1e-14)


# ---------------------------------------------------------------------------------------- strength
def test_radial_return_lands_on_the_yield_surface(device):
    model = ElasticPerfectlyPlastic(shear_modulus=0.8, yield_stress=0.01)
    rng = np.random.default_rng(3)
    lg = deviator(rng.normal(size=(3, 3)) * 0.1)
    lg = 0.5 * (lg + lg.T)  # pure straining, no spin
    dev0 = deviator(rng.normal(size=(3, 3)))
    dev0 = 0.5 * (dev0 + dev0.T)
    dev0 *= 0.009 / von_mises(dev0)  # just inside the surface
    dt = 0.05
    s1, eps, work, _ = strength_step(dev0, lg, dt, device, model)
    trial = dev0 + 2 * model.shear_modulus * dt * deviator(lg)
    assert von_mises(trial) > 2 * model.yield_stress  # a real plastic step
    assert von_mises(s1) == pytest.approx(model.yield_stress, rel=1e-12)
    np.testing.assert_allclose(s1, trial * model.yield_stress / von_mises(trial), rtol=1e-12, atol=1e-16)
    assert eps == pytest.approx((von_mises(trial) - model.yield_stress) / (3 * model.shear_modulus), rel=1e-12)
    assert work == pytest.approx(model.yield_stress * eps / 7.85, rel=1e-12)
    assert abs(np.trace(s1)) < 1e-16


def test_elastic_states_are_left_alone(device):
    model = ElasticPerfectlyPlastic(shear_modulus=0.8, yield_stress=0.01)
    lg = np.diag([-1e-3, 2e-4, 3e-4])
    dev0 = np.diag([-0.002, 0.001, 0.001])
    s1, eps, work, dwork = strength_step(dev0, lg, 0.01, device, model)
    expected = dev0 + 2 * 0.8 * 0.01 * deviator(lg)
    np.testing.assert_allclose(s1, expected, rtol=1e-13, atol=1e-18)
    assert eps == 0.0 and work == 0.0
    # deviatoric work per unit mass: dt (S0 + S1)/2 : D / rho
    assert dwork == pytest.approx(0.01 * np.sum(0.5 * (dev0 + expected) * lg) / 7.85, rel=1e-12)


def rotation(axis, angle):
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k, k


def test_jaumann_rate_is_objective_under_rigid_spin(device):
    """L = pure spin: S rotates with the material, to O(dt^2), and nothing else changes."""
    model = ElasticPerfectlyPlastic(shear_modulus=0.8, yield_stress=0.01)
    dev0 = np.array([[0.004, 0.002, 0.0], [0.002, -0.001, 0.001], [0.0, 0.001, -0.003]])
    omega = 2.0  # rad/us
    errors = []
    for dt in (0.02, 0.01, 0.005):
        r, k = rotation([0.3, -0.5, 0.8], omega * dt)
        spin = omega * k  # dR/dt = W R
        s1, eps, work, dwork = strength_step(dev0, spin, dt, device, model)
        exact = r @ dev0 @ r.T
        errors.append(np.abs(s1 - exact).max() / np.abs(dev0).max())
        assert eps == 0.0 and work == 0.0 and dwork == 0.0  # no straining, no work
        assert von_mises(s1) == pytest.approx(von_mises(dev0), rel=1e-13)  # invariants kept exactly
        assert np.linalg.eigvalsh(s1) == pytest.approx(np.linalg.eigvalsh(dev0), rel=1e-12)
        assert errors[-1] < (omega * dt) ** 2
    # local error falls at least like dt^2 (Hughes-Winget: dt^3)
    assert errors[0] / errors[1] > 4.0 and errors[1] / errors[2] > 4.0


def test_johnson_cook_flow_stress_in_the_kernel(device):
    """The flow stress the kernel returns to equals the host formula (hardening, rate, heat)."""
    iron = MATERIALS["armco_iron"]().strength
    eps_p, work = 0.2, 2.0e-3  # W_p 2e-3 Mbar cc/g heats Armco iron by about 400 K
    rate = 0.05  # 1/us = 5e4 /s
    lg = np.diag([-rate, 0.5 * rate, 0.5 * rate])  # deviatoric, equivalent rate = rate
    dev0 = np.diag([-0.01, 0.005, 0.005])  # far outside the surface: the step returns to Y
    s1, eps1, _, _ = strength_step(dev0, lg, 1e-3, device, iron, plastic_strain=eps_p, plastic_work=work)
    temperature = iron.temperature(work)
    assert 600 < temperature < 800
    y = iron.flow_stress(eps_p, rate, temperature)
    y_by_hand = ((175 + 380 * 0.2 ** 0.32) * 1e-5 * (1 + 0.06 * np.log(5e4))
                 * (1 - ((temperature - 294) / (1811 - 294)) ** 0.55))
    assert y == pytest.approx(y_by_hand, rel=1e-12)
    assert von_mises(s1) == pytest.approx(y, rel=1e-12)
    assert eps1 > eps_p
    # melted: no strength at all
    hot = iron.specific_heat * (iron.T_melt - iron.T_room) / iron.taylor_quinney * 1.01
    s2, _, _, _ = strength_step(dev0, lg, 1e-3, device, iron, plastic_strain=eps_p, plastic_work=hot)
    assert np.abs(s2).max() == 0.0


# ---------------------------------------------------------------------------------------- validation
def body_with(material):
    return Body("bar", line_lattice(1.0, 10), material, density=7.85)


@pytest.mark.parametrize("material,field", [
    (Solid(MieGruneisen(-7.85, 0.45, 1.5, 2.0)), "bodies[0].material.eos.rho0: must be > 0"),
    (Solid(MieGruneisen(7.85, 0.45, -1.0, 2.0)), "bodies[0].material.eos.s: must be >= 0"),
    (Solid(IRON, ElasticPerfectlyPlastic(0.0, 0.01)), "bodies[0].material.strength.shear_modulus: must be > 0"),
    (Solid(IRON, ElasticPerfectlyPlastic(0.8, float("nan"))), "bodies[0].material.strength.yield_stress: must be"),
    (Solid(IRON, JohnsonCook(0.8, 1e-3, 1e-3, 0.3, 0.01, 1.0, 300.0, 250.0, 4.5e-6)),
     "bodies[0].material.strength.T_melt: must be > T_room"),
    (Solid(IdealGas(1.4)), "bodies[0].material.eos: must be a MieGruneisen"),
    (Solid(IRON, IdealGas(1.4)), "bodies[0].material.strength: must be ElasticPerfectlyPlastic"),
    ("iron", "bodies[0].material: must be a material of wsph.materials: IdealGas or Solid"),
])
def test_material_validation_names_the_field(material, field):
    with pytest.raises(SceneError) as info:
        Scene("s", "planar", [body_with(material)], t_end=1.0)
    assert str(info.value).startswith(field), str(info.value)


def test_material_table_is_valid_and_sourced():
    from wsph.materials import MATERIAL_SOURCES

    for name, make in MATERIALS.items():
        solid = make()
        solid.validate(name)
        keys = set(MATERIAL_SOURCES[name])  # every model and constant has its source
        assert "shear_modulus" in keys or "elastic" in keys
        assert keys & {"johnson_cook", "linear_hardening"} and keys & {"mie_gruneisen", "elastic"}
        assert 0.3 < solid.longitudinal_speed() < 0.7  # metals: 3-7 km/s
    iron = MATERIALS["armco_iron"]().strength
    assert (iron.A, iron.B, iron.n, iron.C, iron.m, iron.T_melt) == pytest.approx((175e-5, 380e-5, 0.32, 0.06, 0.55, 1811.0))


# ---------------------------------------------------------------------------------------- runs
def test_elastic_bar_pulse_height_and_duration():
    args = scene_args(elastic_bars, "--resolution", "80", "--quiet", "--no-capture")
    sim = Simulation(elastic_bars.build(args), device="cpu")
    sim.run()
    m = elastic_bars.analyse(sim, args)
    assert abs(m["wall_plateau_relative_error"]) < 0.02, m
    assert abs(m["wall_duration_relative_error"]) < 0.05, m
    assert abs(m["middle_plateau_relative_error"]) < 0.02, m
    assert m["max_plastic_strain"] == 0.0
    assert abs(m["energy_drift_relative"]) < 1e-2
    assert {"deviatoric_stress", "plastic_strain", "plastic_work"} <= set(sim.fields()["stress"])


def test_plastic_bar_conserves_energy_and_records_plastic_work():
    """A fast impact on a soft bar yields: plastic work appears and total energy is kept."""
    args = scene_args(elastic_bars, "--resolution", "60", "--quiet", "--speed", "0.02", "--yield-stress", "0.002",
                      "--periods", "0.8")
    sim = Simulation(elastic_bars.build(args), device="cpu")
    e0 = sim.energy_budget()
    assert e0["plastic_work"] == 0.0
    sim.run()
    e1 = sim.energy_budget()
    eps = sim.stress.plastic_strain.numpy()
    dev = sim.stress.deviatoric_stress.numpy()
    assert eps.max() > 1e-3
    assert 0.0 < e1["plastic_work"] < e1["internal"]
    assert abs(e1["total"] / e0["total"] - 1.0) < 5e-3
    q = np.sqrt(1.5 * np.einsum("nij,nij->n", dev, dev))
    assert q.max() <= 0.002 * (1 + 1e-12)  # never outside the yield surface


def test_strength_step_captured_equals_eager_and_is_written_with_units(device, tmp_path):
    from wsph.io.hdf5 import read_state, write_state

    args = scene_args(elastic_bars, "--resolution", "40", "--speed", "0.02", "--yield-stress", "0.002")
    runs = []
    for capture in (True, False):
        sim = Simulation(elastic_bars.build(args), device=device, capture=capture)
        sim.advance(120)
        runs.append(sim.fields()["stress"])
    assert runs[0]["plastic_strain"].max() > 0  # the plastic branch ran
    for name in runs[0]:
        assert np.array_equal(runs[0][name], runs[1][name]), name
    path = write_state(str(tmp_path / "bar.h5"), sim)
    state = read_state(path)
    assert np.array_equal(state["stress"]["deviatoric_stress"], runs[1]["deviatoric_stress"])
    import h5py

    with h5py.File(path) as f:
        assert f["stress/plastic_work"].attrs["unit"].startswith("Mbar*cm^3/g")
        assert f["stress/deviatoric_stress"].attrs["unit"].startswith("Mbar")


@pytest.mark.parametrize("geometry", ["cylindrical", "spherical"])
def test_converging_iron_ball_with_hoop_strength(geometry):
    """Armco iron (Mie-Grueneisen + Johnson-Cook) imploding at 200 m/s on its centre, then
    rebounding: it yields through the hoop rates, S stays symmetric and traceless (in the
    sphere S_tt = S_pp by symmetry), and total energy is kept."""
    from wsph.scene import FixedVelocity, ScalarViscosity

    iron = MATERIALS["armco_iron"]()
    body = Body("ball", line_lattice(1.0, 100, geometry), iron, density=iron.eos.rho0, velocity=lambda x: -0.02 * x)
    scene = Scene("ball", geometry, [body], t_end=3.0, viscosity=ScalarViscosity(0.3, 0.25),
                  boundary_conditions=[FixedVelocity(0, "stress", [0], (0.0, 0.0, 0.0), "x")])
    sim = Simulation(scene, device="cpu")
    e0 = sim.energy_budget()
    sim.run()
    e1 = sim.energy_budget()
    dev = sim.stress.deviatoric_stress.numpy()
    assert sim.stress.plastic_strain.numpy().max() > 0.01 and e1["plastic_work"] > 0
    assert abs(e1["total"] / e0["total"] - 1.0) < 1e-3
    scale = np.abs(dev).max()
    assert np.abs(np.trace(dev, axis1=1, axis2=2)).max() < 1e-12 * scale
    assert np.abs(dev - np.transpose(dev, (0, 2, 1))).max() == 0.0
    if geometry == "spherical":
        np.testing.assert_allclose(dev[:, 1, 1], dev[:, 2, 2], rtol=0, atol=1e-12 * scale)


def test_elastic_bar_exact_solution_is_the_held_bar():
    args = scene_args(elastic_bars)
    ex = elastic_bars.exact_pulse(args)
    period = args.length / ex["longitudinal_speed"]  # L/c_L
    wall = elastic_bars.exact_stress(0.0, np.array([0.1, 1.9, 2.1, 3.9, 4.1]) * period, args)
    np.testing.assert_array_equal(wall / ex["stress"], [1, 1, -1, -1, 1])
    mid = elastic_bars.exact_stress(0.5, np.array([0.4, 0.6, 1.4, 1.6, 2.4, 2.6, 3.4, 3.6]) * period, args)
    np.testing.assert_array_equal(mid / ex["stress"], [0, 1, 1, 0, 0, -1, -1, 0])
    # the wall's impulse over the compression reverses the bar's momentum: -m v/2 -> +m v/2
    assert ex["stress"] * ex["duration"] == pytest.approx(7.85 * args.length * args.speed, rel=1e-12)

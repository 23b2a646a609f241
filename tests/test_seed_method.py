"""The seed preset (wsph.methods): every choice it names, set on each seed scene; each seed problem
runs past its first 200 steps with it; the energy defect of the paper's eq. (1) measured against
the compatible form; the ablation command's table."""

import numpy as np
import pytest

from helpers import scene_args
from wsph import stages as st
from wsph.lattice import Lattice
from wsph.materials import ElasticPerfectlyPlastic, JohnsonCook, Solid
from wsph.methods import METHODS, SEED_VISCOSITY, SEED_YIELD_STRESS, apply_method
from wsph.scene import (Body, FixedVelocity, FreeSurface, HourglassControl, IdealGas, ScalarViscosity, Scene,
                        SceneError, TensorViscosity)
from wsph.scenes import noh_1d, noh_rz, sedov_1d, taylor_impact_rz
from wsph.simulation import Simulation

#: physics runs (simulations of many steps): `pytest -m "not slow"` leaves them out
pytestmark = pytest.mark.slow

#: small versions of the four seed problems (module, flags)
SMALL = {
    "noh_1d": (noh_1d, ["--resolution", "100"]),
    "sedov_1d": (sedov_1d, ["--resolution", "151"]),
    "noh_rz": (noh_rz, ["--resolution", "12", "--size", "1.2"]),
    "taylor_impact_rz": (taylor_impact_rz, ["--resolution", "3"]),
}


def seed_scene(name):
    module, flags = SMALL[name]
    return module, apply_method(module.build(scene_args(module, *flags)), "seed")


@pytest.mark.parametrize("name", sorted(SMALL))
def test_seed_preset_sets_every_choice(name):
    module, flags = SMALL[name]
    default = module.build(scene_args(module, *flags))
    scene = apply_method(default, "seed")
    assert default.method == "default" and scene.method == "seed"  # the scene passed in is not changed
    assert scene.momentum == "compatible" and scene.density_update == "gradient"
    assert (scene.support_scale, scene.boundary_support_scale) == ((1.2, 2.2) if scene.dim == 1 else (2.0, 3.0))
    c1, c2 = SEED_VISCOSITY[name]
    assert (scene.viscosity.c_linear, scene.viscosity.c_quadratic) == (c1, c2)
    if scene.dim == 1:
        assert type(scene.viscosity) is ScalarViscosity and scene.viscosity.hoop_factor == 1.0
        assert scene.hourglass is None
    else:
        assert type(scene.viscosity) is TensorViscosity and scene.viscosity.transverse_factor is None
        assert isinstance(scene.hourglass, HourglassControl)
    for body in scene.bodies:
        if isinstance(body.material, Solid):
            assert isinstance(body.material.strength, ElasticPerfectlyPlastic)
            assert body.material.strength.yield_stress == SEED_YIELD_STRESS
            assert body.material.strength.shear_modulus == default.bodies[0].material.shear_modulus
    surfaces = [bc for bc in scene.boundary_conditions if isinstance(bc, FreeSurface)]
    assert all(not bc.plane_stress for bc in surfaces)
    if name == "taylor_impact_rz":
        assert len(surfaces) == 2 and isinstance(default.bodies[0].material.strength, JohnsonCook)
    # the search: the refresh with all three hops, read back from a built simulation
    sim = Simulation(scene, capture=False)
    assert isinstance(sim.stress_lists, st.NeighborRefresh) and sim.stress_lists.hop_reach <= 0.0
    assert sim.motion_lists is None  # eq. (1) and eq. (2) share one relation (the transpose)
    assert isinstance(Simulation(default, capture=False).stress_lists, st.NeighborSearch)


def test_preset_is_the_same_object_on_construction_and_on_the_command_line():
    module, flags = SMALL["noh_1d"]
    lattice_scene = module.build(scene_args(module, *flags))
    built = Scene(name="x", geometry=lattice_scene.geometry, bodies=lattice_scene.bodies, t_end=0.6,
                  boundary_conditions=lattice_scene.boundary_conditions,
                  viscosity=ScalarViscosity(0.5, 0.5, hoop_factor=-0.3), method="seed")
    assert built.viscosity.hoop_factor == 1.0 and (built.viscosity.c_linear, built.viscosity.c_quadratic) == (0.5, 0.5)
    args = scene_args(module, *flags, "--method", "seed")
    assert args.method == "seed" and "seed" in METHODS
    with pytest.raises(SceneError, match="^method:"):
        Scene(name="x", geometry="spherical", bodies=lattice_scene.bodies, t_end=0.6, method="paper")


@pytest.mark.parametrize("name", sorted(SMALL))
def test_seed_preset_runs_past_200_steps(name):
    _, scene = seed_scene(name)
    sim = Simulation(scene, cadence=50)
    for _ in range(4):
        sim.advance(50)
        assert sim.fault.numpy()[0] == 0, f"{name}: guard fault in the first 200 steps"
    assert sim.step_count() == 200 and sim.time_now() > 0.0
    fields = sim.fields()
    assert np.isfinite(fields["stress"]["density"]).all() and (fields["stress"]["density"] > 0).all()


def graded_planar_scene(momentum, support, n=41, grading=0.6):
    """A planar gas on a graded lattice (spacing varies by ``1 + grading`` across it), with
    volumes consistent with the positions (each particle's dual cell)."""
    u = np.linspace(0.0, 1.0, n)
    nodes = u + 0.5 * grading * u * u
    centres = 0.5 * (nodes[1:] + nodes[:-1])
    ys = np.zeros((n, 3))
    ys[:, 0] = nodes
    xm = np.zeros((n - 1, 3))
    xm[:, 0] = centres
    edges = np.concatenate([[nodes[0]], centres, [nodes[-1]]])
    boundary = np.zeros(n, dtype=np.int32)
    boundary[[0, -1]] = 1
    lattice = Lattice(dim=1, motion_positions=xm, motion_volume=np.diff(nodes), stress_positions=ys,
                      stress_volume=np.diff(edges), stress_boundary=boundary, spacing=float(np.diff(nodes).min()))
    gas = Body("gas", lattice, IdealGas(1.4), density=1.0, energy=1.0)
    return Scene(name="graded", geometry="planar", bodies=[gas], t_end=1.0, momentum=momentum,
                 support_scale=support, boundary_support_scale=support + 1.0,
                 boundary_conditions=[FixedVelocity(0, "stress", [0, -1], (0.0, 0.0, 0.0), "x")])


def power_defect(momentum, support, grading):
    """``(sum_a m_a v_a . a_a + sum_s V_s sigma_s : L_s) / sum_s V_s |sigma_s : L_s|`` for a smooth
    velocity and a smooth stress on the graded lattice: zero when the force is the adjoint of
    the stress particles' velocity gradient (the discrete work balance)."""
    sim = Simulation(graded_planar_scene(momentum, support, grading=grading), capture=False)
    m, s = sim.motion, sim.stress
    x = m.positions.numpy()[:, 0]
    y = s.positions.numpy()[:, 0]
    v = np.zeros((m.count, 3))
    v[:, 0] = np.sin(2.0 * np.pi * x) * x * (1.0 - x)
    sig = np.zeros((s.count, 3, 3))
    sig[:, 0, 0] = -(1.0 + 0.5 * np.cos(3.0 * y))
    m.velocity.assign(v)
    s.stress.assign(sig)
    for stage in sim.graph.stages:
        if isinstance(stage, (st.FitGeometry, st.DirectMomentum, st.CompatibleMomentum, st.Deformation)):
            stage.launch()
    work_motion = float(np.sum(m.mass.numpy() * np.sum(v * m.acceleration.numpy(), axis=1)))
    volume = s.mass.numpy() / s.density.numpy()
    stress_power = volume * np.einsum("sij,sij->s", sig, s.velocity_gradient.numpy())
    return (work_motion + stress_power.sum()) / np.abs(stress_power).sum()


def test_direct_eq1_is_not_the_adjoint_of_the_gradient():
    """The paper's eq. (1) and eq. (2) are not a summation-by-parts pair (docs/seed_method.md):
    the work of the force differs from the stress power. The compatible force closes the
    balance to round-off on the same lattices. With two shells of neighbours eq. (1) misses it
    by 3% of the stress power on a lattice graded by 60%; with the closest shell (the seed
    preset's relation) the miss is 30 times smaller, and what remains comes from the ends and
    the interpolated density of the motion particles, on a uniform lattice as on the graded one."""
    for support in (1.2, 2.0):
        for grading in (0.0, 0.6):
            assert abs(power_defect("compatible", support, grading)) < 1e-12
    wide = power_defect("direct", 2.0, 0.6)
    close = power_defect("direct", 1.2, 0.6)
    assert abs(wide) > 1e-2
    assert 1e-5 < abs(close) < abs(wide) / 10
    assert abs(power_defect("direct", 2.0, 0.0)) < abs(wide) / 5  # the grading is what the wide stencil misses


def test_ablation_table_tiny(tmp_path):
    from wsph.ablate import ablate, markdown

    table = ablate("noh_1d", ["--resolution", "60", "--t-end", "0.3"], output=str(tmp_path), echo=False,
                   skip=("two-shell",))
    labels = [r["variant"] for r in table["rows"]]
    assert labels[0] == "seed" and labels[-1].startswith("default")
    assert any("eq. (1)" in l for l in labels) and any("hoop factor" in l for l in labels)
    assert not any("Johnson-Cook" in l or "plane-stress" in l for l in labels)  # a gas: no solid rows
    assert [r["status"] for r in table["rows"] if "two-shell" in r["variant"]] == ["not run (--skip)"]
    assert all(r["status"] == "ok" for r in table["rows"] if "two-shell" not in r["variant"])
    text = markdown(table, "wsph ablate noh_1d --resolution 60 --t-end 0.3")
    assert text.count("\n| ") == len(labels) + 1 and "plateau (64)" in text


def test_seed_tensor_viscosity_heats_the_noh_inflow_as_derived():
    """The seed's per-direction tensor viscosity, eq. (4), acts on the two compressive
    transverse rates (-1/R, in-plane tangential and hoop) of the cold RZ Noh inflow: the
    inflow's internal energy follows methods.seed_inflow_heating (docs/seed_method.md), which
    grows like h0^2, at two spacings (0.1 and 0.15 cm, the same particle count). The measured
    energies sit 3-10% below the prediction (the MLS rates of the jittered lattice, and the
    first steps of the time integration)."""
    from wsph.methods import seed_inflow_heating

    medians = []
    for size in (1.2, 1.8):
        args = scene_args(noh_rz, "--resolution", "12", "--size", str(size), "--t-end", "0.3")
        scene = apply_method(noh_rz.build(args), "seed")
        sim = Simulation(scene, neighbor_search="hash_grid", capture=False)
        sim.run()
        s = sim.fields()["stress"]
        radius = np.linalg.norm(s["positions"][:, :2], axis=1)
        h0, t = size / 12, sim.time_now()
        # interior particles ahead of the shock (t / 3) that started inside the held outer faces
        ahead = (s["boundary"] == 0) & (radius > t / 3 + 3 * h0) & (radius + t < size - 1.5 * h0)
        assert ahead.sum() >= 10
        predicted = np.array([seed_inflow_heating(r, r + t, h0, *SEED_VISCOSITY["noh_rz"]) for r in radius[ahead]])
        ratio = s["energy"][ahead] / predicted
        assert 0.85 < ratio.min() and ratio.max() < 1.05, (size, ratio.min(), ratio.max())
        medians.append(np.median(ratio))
    assert abs(medians[0] - medians[1]) < 0.05  # the same fraction of the prediction: e ~ h0^2
    # the closure's limits: no heating gives Noh's 64; the heating lowers the plateau
    from wsph.methods import seed_noh_plateau

    assert abs(seed_noh_plateau(0.5, 0.0, 1.0, 0.75) - 64.0) < 1e-9
    assert seed_noh_plateau(0.5, 0.1, 1.0, 0.75) < seed_noh_plateau(0.5, 0.05, 1.0, 0.75) < 64.0


def test_seed_scalar_viscosity_leaves_the_1d_inflow_cold():
    """The 1D standard scalar form is switched on by the radial rate alone, which the uniform
    Noh inflow does not have: its inflow stays at zero internal energy (its plateau deficit
    comes from the shock, docs/seed_method.md), unlike the multi-dimensional tensor form."""
    _, scene = seed_scene("noh_1d")
    sim = Simulation(scene, capture=False)
    sim.advance(200)
    s = sim.fields()["stress"]
    r = s["positions"][:, 0]
    ahead = r > sim.time_now() / 3 + 5 * (1.0 / 99)
    assert ahead.sum() > 20 and np.abs(s["energy"][ahead]).max() < 1e-12


def test_ablation_runs_on_the_requested_device(tmp_path, capsys):
    """``wsph ablate SCENE --device D`` hands D to every row: with CUDA present a tiny table is
    written for cuda:0 and says so; without it the command stops with an error naming the
    device (exit status 2), not a traceback."""
    import json

    import warp as wp

    from wsph.cli import main

    argv = ["ablate", "noh_1d", "--resolution", "20", "--t-end", "0.02", "--device", "cuda:0", "--output",
            str(tmp_path), "--skip", "two-shell", "eq. (1)", "hoop", "cell-grid"]
    status = main(argv)
    if wp.get_cuda_device_count() > 0:
        assert status == 0
        table = json.load(open(tmp_path / "ablation_noh_1d.json"))
        assert table["device"] == "cuda:0" and all(r["status"] in ("ok", "not run (--skip)") for r in table["rows"])
        assert "device cuda:0" in (tmp_path / "ablation_noh_1d.md").read_text()
    else:
        assert status == 2 and "device" in capsys.readouterr().err


def test_seed_1d_noh_plateau_deficit_is_first_order_in_the_spacing():
    """The isotropic 1D q heats the hoop directions inside the shock, by a share (shock width) /
    r_s: the plateau deficit of the seed preset is first order in the spacing (docs/seed_method.md:
    26.3% at 100 stress particles, 14.4% at 200, 7.4% at the seed's 400). Doubling the resolution
    must halve it to within 20%; a second-order error would quarter it."""
    deficits = []
    for n in (100, 200):
        args = scene_args(noh_1d, "--resolution", str(n))
        sim = Simulation(apply_method(noh_1d.build(args), "seed"), capture=False)
        sim.run()
        deficits.append(1.0 - noh_1d.analyse(sim, args)["post_shock_density_mean"] / 64.0)
    assert deficits[0] > 0.1
    assert 0.8 * 2 < deficits[0] / deficits[1] < 1.2 * 2, deficits

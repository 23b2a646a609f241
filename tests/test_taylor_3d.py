"""Solids in 3D: the rigid wall, the conforming cylinder lattice and the 3D Taylor bar.

* ``quarter_cylinder_lattice``: both particle sets add up to the volume of the inscribed
  polygonal prism, which converges to the cylinder's as ``cells^-2``; the outer nodes lie on
  the circle, the nodes of the symmetry planes on them.
* Free-surface flags in 3D: a node inside a symmetry plane is not on the free surface (its
  meshless normal would be round-off).
* :class:`wsph.scene.RigidWall` in 3D: a column between four mirror planes is the 1D elastic
  impact, i.e. one of two bars meeting head-on (the face at rest, the acoustic stress
  ``-rho c_L v``, the bar leaving at its impact speed after ``2 H / c_L``); a cube driven into
  the wall at 1 km/s never leaks, sampled every step, and the energy closes with what the
  keep-out took.
* :class:`wsph.scene.Contact` in 3D: momentum kept between two cubes; the two quarter rods of
  the seed's symmetric problem move as the rod on the rigid wall.
* ``scenes/taylor_impact_3d.py``: a coarse quarter bar on the rigid wall and on the mirror
  runs, its face stays on the wall's side every step, and its length follows the RZ run at the
  same spacing; the captured step equals the eager one bit for bit (wall, mirror, rods).
"""

import numpy as np
import pytest

from helpers import scene_args
from wsph.lattice import grid_lattice, quarter_cylinder_lattice
from wsph.materials import ElasticPerfectlyPlastic, MieGruneisen, Solid
from wsph.scene import Body, Contact, FreeSurface, ReflectingPlane, RigidWall, Scene, SceneError, TensorViscosity
from wsph.scenes import taylor_impact_3d as t3
from wsph.scenes import taylor_impact_rz as rz
from wsph.simulation import Simulation
from wsph.state import surface_constraints

#: physics runs (simulations of many steps): `pytest -m "not slow"` leaves them out
pytestmark = pytest.mark.slow

H = 0.1  # cm


def iron(yield_stress=0.1):
    return Solid(MieGruneisen(rho0=7.85, c0=0.4569, s=1.49, gamma0=2.17), ElasticPerfectlyPlastic(0.80, yield_stress))


def test_quarter_cylinder_lattice_conforms_and_adds_up():
    radius, length = 0.38, 1.0
    deficits = []
    for cells in (2, 4, 8):
        lat = quarter_cylinder_lattice(radius, length, cells)
        y = lat.stress_positions
        r = np.hypot(y[:, 0], y[:, 1])
        assert r.max() == pytest.approx(radius, rel=1e-14)
        assert y[:, 2].min() == 0.0 and y[:, 2].max() == pytest.approx(length, rel=1e-14)
        # every motion particle inside the cylinder, both sets add up to the same volume
        rm = np.hypot(lat.motion_positions[:, 0], lat.motion_positions[:, 1])
        assert (rm < radius).all() and (lat.motion_positions[:, :2] > 0).all()
        assert lat.stress_volume.sum() == pytest.approx(lat.motion_volume.sum(), rel=1e-13)
        assert np.allclose(lat.motion_corner_volume.sum(axis=1), lat.motion_volume, rtol=1e-13)
        # the motion masses of a uniform density are the stress masses
        rho = np.full(lat.n_stress, 7.85)
        assert lat.motion_masses(rho).sum() == pytest.approx((rho * lat.stress_volume).sum(), rel=1e-13)
        deficits.append(1.0 - lat.motion_volume.sum() / (0.25 * np.pi * radius**2 * length))
        # surface nodes: the curved side (on the circle), the two ends, and the planes' nodes
        on_side = np.abs(r - radius) < 1e-12
        ends = (np.abs(y[:, 2]) < 1e-12) | (np.abs(y[:, 2] - length) < 1e-12)
        on_plane = (np.abs(y[:, 0]) < 1e-15) | (np.abs(y[:, 1]) < 1e-15)
        assert np.array_equal(lat.stress_boundary == 1, on_side | ends | on_plane)
    # the inscribed prism's deficit falls as cells^-2 (measured 2.6e-2, 6.4e-3, 1.6e-3)
    assert 0 < deficits[2] < deficits[1] < deficits[0] < 0.03
    assert deficits[0] / deficits[1] == pytest.approx(4.0, rel=0.1)
    assert deficits[1] / deficits[2] == pytest.approx(4.0, rel=0.1)


def test_nodes_inside_a_symmetry_plane_are_not_free_surface_in_3d():
    lat = quarter_cylinder_lattice(0.38, 1.0, 4)
    body = Body("rod", lat, iron(), density=7.85)
    scene = Scene("flags", "planar", [body], t_end=1.0,
                  boundary_conditions=[ReflectingPlane(0, 0.0), ReflectingPlane(1, 0.0), FreeSurface(0)])
    shear, free, _, _ = surface_constraints(scene, lat.n_stress, [(0, lat.n_stress)])
    y = lat.stress_positions
    r = np.hypot(y[:, 0], y[:, 1])
    outside = (np.abs(r - 0.38) < 1e-12) | (np.abs(y[:, 2]) < 1e-12) | (np.abs(y[:, 2] - 1.0) < 1e-12)
    assert np.array_equal(free == 1, outside)  # the planes' inner nodes are not free
    assert ((shear & 1) != 0).sum() == (np.abs(y[:, 0]) < 1e-15).sum()
    # without the planes every boundary node is free
    alone = Scene("flags", "planar", [Body("rod", lat, iron(), density=7.85)], t_end=1.0,
                  boundary_conditions=[FreeSurface(0)])
    assert np.array_equal(surface_constraints(alone, lat.n_stress, [(0, lat.n_stress)])[1], lat.stress_boundary)


def column_on_wall(speed, height=0.8, width=0.2, t_end=3.5):
    """A 3D column ``width^2 x height`` between four mirror planes striking the rigid wall y = 0:
    uniaxial strain, the 1D elastic impact."""
    lat = grid_lattice([0.0, 0.0, 0.0], [width, height, width], H)
    planes = [ReflectingPlane(0, 0.0), ReflectingPlane(0, width), ReflectingPlane(2, 0.0), ReflectingPlane(2, width)]
    return Scene("column3d", "planar", [Body("column", lat, iron(), density=7.85, velocity=(0.0, -speed, 0.0))],
                 t_end=t_end, boundary_conditions=planes + [FreeSurface(0), RigidWall(axis=1, position=0.0)],
                 viscosity=TensorViscosity(0.3, 0.25), cfl=0.5, domain=((-1.0, -1.5, -1.0), (1.5, 2.5, 1.5)))


def column_pair_2d(speed, height=0.8, width=0.2, t_end=3.5):
    """Two 2D columns between the mirror planes x = 0 and x = width meeting head-on at y = 0
    (each at ``speed``), joined by :class:`Contact`: the reference the wall must reproduce."""
    planes = [ReflectingPlane(0, 0.0), ReflectingPlane(0, width)]
    bodies = [Body("top", grid_lattice([0.0, 0.0], [width, height], H), iron(), density=7.85,
                   velocity=(0.0, -speed, 0.0)),
              Body("bottom", grid_lattice([0.0, -height], [width, 0.0], H), iron(), density=7.85,
                   velocity=(0.0, speed, 0.0))]
    return Scene("column_pair", "planar", bodies, t_end=t_end,
                 boundary_conditions=planes + [FreeSurface(0), FreeSurface(1), Contact(bodies=(0, 1))],
                 viscosity=TensorViscosity(0.3, 0.25), cfl=0.5, domain=((-1.0, -1.5, -1.0), (1.5, 2.5, 1.5)))


def upper_body(sim):
    """(centre-of-mass velocity along y [cm/us], top y [cm]) of body 0."""
    a, b = sim.motion.ranges[0]
    m = sim.motion.mass.numpy()[a:b]
    v = np.sum(m * sim.motion.velocity.numpy()[a:b, 1]) / m.sum()
    s0, s1 = sim.stress.ranges[0]
    return v, sim.stress.positions.numpy()[s0:s1, 1].max()


def test_rigid_wall_3d_is_one_of_two_bars_meeting_head_on():
    """A column in uniaxial strain (four mirror planes) on the 3D rigid wall moves as each of
    two columns meeting head-on (2D, joined by Contact): the same centre-of-mass velocity and
    top position all along (sampled every 0.25 us); the face carries the acoustic stress
    -rho c_L v and lets go after the wave's round trip 2 H / c_L; nothing passes the wall and
    the traction is never tensile."""
    speed = 0.01  # cm/us
    sim = Simulation(column_on_wall(speed), device="cpu")
    pair = Simulation(column_pair_2d(speed), device="cpu")
    assert sim.contact.grid is None
    solid = iron()
    rho0 = 7.85
    c_l = np.sqrt((rho0 * solid.eos.c0**2 + 4.0 / 3.0 * solid.shear_modulus) / rho0)
    tractions, left_at, deepest, worst_v, worst_y = [], None, 0.0, 0.0, 0.0
    for t in np.arange(0.25, 3.5 + 1e-9, 0.25):
        sim.run(until=t)
        pair.run(until=t)
        deepest = max(deepest, -sim.motion.positions.numpy()[:, 1].min(), -sim.stress.positions.numpy()[:, 1].min())
        traction = sim.contact.traction.numpy()
        assert traction.max() <= 0.0  # never tensile
        touching = np.linalg.norm(sim.contact.normal.numpy(), axis=1) > 0.5
        if 0.4 < t < 2.2:  # between the first rise and the returning release
            assert touching.sum() == 9  # the whole face (3 x 3 nodes)
            tractions.append(traction[touching].mean())
        if t > 1.0 and left_at is None and not touching.any():
            left_at = t
        (v3, y3), (v2, y2) = upper_body(sim), upper_body(pair)
        worst_v, worst_y = max(worst_v, abs(v3 - v2)), max(worst_y, abs(y3 - y2))
    assert deepest <= 1e-3 * H
    # measured: velocities within 0.006 v, tops within 1.1e-3 spacings (the 3D and 2D fits
    # weigh the neighbours differently), mean face traction 4% above the acoustic value (the
    # viscous stress and the EOS's curvature count too; the 2D pair's is the same),
    # let go between 2.75 and 3.0 us (2 H / c_L = 2.72 us); both leave at 0.83 v (the rest went to the
    # viscosity and rings in the columns)
    assert worst_v < 0.01 * speed and worst_y < 3e-3 * H
    assert np.mean(tractions) == pytest.approx(-rho0 * c_l * speed, rel=0.06)
    assert 2 * 0.8 / c_l < left_at <= 2 * 0.8 / c_l + 0.3  # the first sample with no contact: 3.0 us
    assert 0.75 * speed < upper_body(sim)[0] <= speed


def test_cube_driven_into_a_rigid_wall_at_1_km_s_never_leaks_in_3d():
    """1 km/s (0.1 cm/us), a free cube (faces, edges and corners on the wall), perfect
    plasticity, yield 0.01 Mbar: sampled every step, no particle behind the wall by more than
    1e-3 spacings, the traction never tensile, and the energy closes with wall_absorbed."""
    lat = grid_lattice([0.0, 0.0, 0.0], [0.4, 0.4, 0.4], H)
    scene = Scene("cube_on_wall", "planar", [Body("cube", lat, iron(0.01), density=7.85, velocity=(0.0, -0.1, 0.0))],
                  t_end=1.0, boundary_conditions=[FreeSurface(0), RigidWall(axis=1, position=0.0)],
                  viscosity=TensorViscosity(0.3, 0.25), cfl=0.5, domain=((-2.0, -2.0, -2.0), (3.0, 3.0, 3.0)))
    sim = Simulation(scene, device="cpu", cadence=1)
    e0 = sim.energy_budget()["total"]
    deepest, edges = 0.0, 0
    while sim.time_now() < 1.0 - 1e-12:
        sim.advance(1)
        assert sim.fault.numpy()[0] == 0, "the run stopped on a guard"
        deepest = max(deepest, -sim.motion.positions.numpy()[:, 1].min(), -sim.stress.positions.numpy()[:, 1].min())
        assert sim.contact.traction.numpy().max() <= 0.0
        edges = max(edges, int((np.linalg.norm(sim.contact.tangent.numpy(), axis=1) > 0.5).sum()))
    assert sim.step_count() > 20
    assert deepest <= 1e-3 * H
    assert edges >= 16  # the face's edge nodes keep their free side (5 x 5 face: 16 on its rim)
    e = sim.energy_budget()
    assert e["wall_absorbed"] >= 0.0
    assert abs(e["total"] + e["wall_absorbed"] - e0) < 0.02 * e0
    assert abs(e["relative_residual"]) < 1e-10, e  # the wall's share is a named term


def test_rigid_wall_validation_in_3d():
    lat = grid_lattice([0.0, 0.0, 0.0], [0.2, 0.2, 0.2], H)
    body = [Body("a", lat, iron(), density=7.85)]
    Scene(name="x", geometry="planar", bodies=body, t_end=1.0, boundary_conditions=[FreeSurface(0), RigidWall(axis=2)])
    with pytest.raises(SceneError, match=r"boundary_conditions\[1\]\.axis"):
        Scene(name="x", geometry="planar", bodies=body, t_end=1.0,
              boundary_conditions=[FreeSurface(0), RigidWall(axis=3)])
    two = body + [Body("b", grid_lattice([0.0, 0.0, 0.3], [0.2, 0.2, 0.5], H), iron(), density=7.85)]
    Scene(name="x", geometry="planar", bodies=two, t_end=1.0,
          boundary_conditions=[FreeSurface(0), FreeSurface(1), Contact(bodies=(0, 1))])
    with pytest.raises(SceneError, match=r"boundary_conditions\[1\]\.bodies.*FreeSurface"):
        Scene(name="x", geometry="planar", bodies=two, t_end=1.0,
              boundary_conditions=[FreeSurface(0), Contact(bodies=(0, 1))])


def test_contact_3d_conserves_momentum_between_the_bodies():
    """3D contact (meshless normals): a cube striking a cube at rest keeps the total momentum to
    round-off while a quarter of it passes to the struck cube, and the faces never overlap."""
    top = grid_lattice([0.0, 0.0, 0.0], [0.4, 0.4, 0.4], H)
    bottom = grid_lattice([0.0, -0.4, 0.0], [0.4, 0.0, 0.4], H)
    scene = Scene("pair3d", "planar", [Body("top", top, iron(), density=7.85, velocity=(0.0, -0.01, 0.0)),
                                       Body("bottom", bottom, iron(), density=7.85)],
                  t_end=0.5, boundary_conditions=[FreeSurface(0), FreeSurface(1), Contact(bodies=(0, 1))],
                  viscosity=TensorViscosity(0.3, 0.25), cfl=0.5, domain=((-1.0, -1.5, -1.0), (1.5, 1.5, 1.5)))
    sim = Simulation(scene, device="cpu")
    m = sim.motion.mass.numpy()

    def momenta():
        v = sim.motion.velocity.numpy()
        return [np.sum(m[a:b, None] * v[a:b], axis=0) for a, b in sim.motion.ranges]

    p0 = momenta()[0]
    n_top = sim.stress.ranges[0][1]
    for t in np.arange(0.1, 0.5 + 1e-9, 0.1):
        sim.run(until=t)
        p = momenta()
        assert np.abs(p[0] + p[1] - p0).max() < 1e-13 * abs(p0[1])  # measured 1.5e-15
        y = sim.stress.positions.numpy()
        assert y[n_top:, 1].max() - y[:n_top, 1].min() < 1e-12 * H  # measured 2e-18 cm
    assert p[1][1] / p0[1] > 0.2  # measured 0.29


def test_two_quarter_rods_move_as_the_rod_on_the_rigid_wall():
    """The seed's symmetric problem in 3D (two quarter rods head-on, 3D contact): each rod
    moves as the rod on the rigid wall (the wall is the mirrored body), and the lower rod is
    the exact mirror image of the upper one."""
    runs = {}
    for flag in ("--rods", None):
        flags = ["--resolution", "2", "--no-rz-reference"] + ([flag] if flag else [])
        runs[flag] = Simulation(t3.build(scene_args(t3, *flags)), device="cpu")
    n = runs[None].stress.count
    for t in (1.0, 2.0, 3.0):
        for sim in runs.values():
            sim.run(until=t)
        pair = runs["--rods"].stress.positions.numpy()
        lower = pair[n:] * np.array([1.0, 1.0, -1.0])
        assert np.array_equal(lower, pair[:n])
        assert np.abs(pair[:n] - runs[None].stress.positions.numpy()).max() < 1e-12  # measured 5e-16 cm
    assert runs["--rods"].step_count() == runs[None].step_count()


@pytest.mark.parametrize("wall", [False, True])
def test_taylor_3d_bar_runs_and_its_face_stays_on_the_wall_side(wall):
    """3 cells across the radius, 3 us: every step no particle behind the wall, the energy
    kept, and the length within 0.2% of the RZ run at the same spacing (measured 1e-6)."""
    flags = ["--resolution", "3", "--t-end", "3", "--no-rz-reference"] + (["--wall"] if wall else [])
    args = scene_args(t3, *flags)
    sim = Simulation(t3.build(args), device="cpu", cadence=1)
    while sim.time_now() < 3.0 - 1e-12:
        sim.advance(1)
        assert sim.fault.numpy()[0] == 0
        assert sim.stress.positions.numpy()[:, 2].min() >= 0.0 and sim.motion.positions.numpy()[:, 2].min() >= 0.0
    m = t3.analyse(sim, args)
    assert m["finite"] and m["behind_wall_spacings"] == 0.0
    assert abs(m["energy_total_rel_change"]) < 0.01
    assert m["final_length"] < 2.54 - 0.03  # it has been shortened
    rz_args = scene_args(rz, "--resolution", "3", "--t-end", "3", "--wall" if wall else "--rigid-wall")
    ref = Simulation(rz.build(rz_args), device="cpu")
    ref.run()
    assert m["final_length"] == pytest.approx(rz.analyse(ref, rz_args)["final_length"], rel=2e-3)


@pytest.mark.parametrize("flag", ["--wall", "--rods", None])
def test_taylor_3d_captured_step_equals_eager_bit_for_bit(flag):
    args = scene_args(t3, "--resolution", "2", "--no-rz-reference", *([flag] if flag else []))
    runs = []
    for capture in (True, False):
        sim = Simulation(t3.build(args), device="cpu", capture=capture)
        sim.advance(30)
        runs.append(sim.fields())
    for group in runs[0]:
        for name in runs[0][group]:
            assert np.array_equal(runs[0][group][name], runs[1][group][name]), f"{group}.{name} differs"

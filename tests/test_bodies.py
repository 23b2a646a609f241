"""Bodies as a user builds them: 1D graded and equal-mass lattices, masses from per-particle
densities, and the rule that a 1D scene holds one body."""

import numpy as np
import pytest

from wsph.lattice import (Lattice, equal_mass_line_lattice, graded_line_lattice, grid_lattice, line_cell_bounds,
                          line_lattice, line_lattice_from_nodes, radial_volume)
from wsph.scene import Body, IdealGas, ReflectingPlane, Scene, SceneError
from wsph.state import motion_masses


def _volumes_add_up(lat, total):
    assert lat.motion_volume.sum() == pytest.approx(total, rel=1e-13)
    assert lat.stress_volume.sum() == pytest.approx(total, rel=1e-13)
    assert np.allclose(lat.motion_corner_volume.sum(axis=1), lat.motion_volume, rtol=1e-13)


def test_graded_lattice_spacing_jump():
    lat = graded_line_lattice([0.0, 0.5, 1.0], spacings=[0.01, 0.005])
    x = lat.stress_positions[:, 0]
    assert lat.n_motion == 50 + 100 and lat.n_stress == 151
    assert np.any(x == 0.5)
    width = np.diff(x)
    assert np.allclose(width[:50], 0.01, rtol=1e-12) and np.allclose(width[50:], 0.005, rtol=1e-12)
    assert np.allclose(lat.motion_positions[:, 0], 0.5 * (x[1:] + x[:-1]))
    assert np.allclose(lat.motion_spacing, width)
    assert lat.stress_spacing[50] == pytest.approx(0.0075)  # mean of the two cells at the jump
    assert lat.spacing == pytest.approx(0.005)
    assert list(np.flatnonzero(lat.stress_boundary)) == [0, 150]
    _volumes_add_up(lat, 1.0)
    # the dual cell of the jump node reaches half a cell to either side
    s_lo, s_hi, _, _ = line_cell_bounds(lat)
    assert (s_lo[50], s_hi[50]) == pytest.approx((0.495, 0.5025))


def test_graded_lattice_cells_and_curvilinear_volumes():
    lat = graded_line_lattice([0.0, 1.0, 3.0], cells=[10, 5], geometry="spherical")
    _volumes_add_up(lat, 4.0 * np.pi / 3.0 * 27.0)
    # a uniform graded lattice is the uniform lattice
    a = graded_line_lattice([0.0, 1.0], cells=[20], geometry="cylindrical")
    b = line_lattice(1.0, 21, "cylindrical")
    for name in ("stress_positions", "motion_positions", "stress_volume", "motion_volume"):
        assert np.allclose(getattr(a, name), getattr(b, name), rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize("kwargs, field", [
    (dict(spacings=[0.03, 0.005]), "spacings[0]"),
    (dict(spacings=[0.01]), None),
    (dict(cells=[10, 0]), "cells"),
    (dict(), "spacings, cells"),
    (dict(spacings=[0.01, 0.01], cells=[1, 1]), "spacings, cells"),
])
def test_graded_lattice_rejects_bad_regions(kwargs, field):
    if field is None:  # one spacing for every region is allowed
        assert graded_line_lattice([0.0, 0.5, 1.0], **kwargs).n_motion == 100
        return
    with pytest.raises(ValueError, match=field.replace("[", r"\[").replace("]", r"\]")):
        graded_line_lattice([0.0, 0.5, 1.0], **kwargs)


def test_nodes_lattice_rejects_unordered_nodes():
    with pytest.raises(ValueError, match="nodes"):
        line_lattice_from_nodes([0.0, 0.2, 0.1, 0.3])


def test_equal_mass_lattice_sod():
    rho = lambda x: np.where(x < 0.5, 1.0, 0.125)
    lat = equal_mass_line_lattice(0.0, 1.0, 400, rho, breaks=[0.5])
    x = lat.stress_positions[:, 0]
    assert np.any(x == 0.5) and lat.n_motion == 400
    cell_mass = rho(lat.motion_positions[:, 0]) * lat.motion_volume
    left = lat.motion_positions[:, 0] < 0.5
    assert left.sum() == 356  # 400 * 0.5 / 0.5625 = 355.6, rounded
    for side in (left, ~left):
        assert np.ptp(cell_mass[side]) <= 1e-12 * cell_mass[side].max()
    assert cell_mass.sum() == pytest.approx(0.5625, rel=1e-13)
    # equal masses: the spacing jumps by the density ratio (up to the rounding of the counts)
    ratio = lat.motion_volume[~left].mean() / lat.motion_volume[left].mean()
    assert ratio == pytest.approx(8.0 * cell_mass[~left][0] / cell_mass[left][0], rel=1e-12)
    assert abs(cell_mass[~left][0] / cell_mass[left][0] - 1.0) < 0.02


@pytest.mark.parametrize("geometry", ["planar", "spherical"])
def test_equal_mass_lattice_smooth_profile(geometry):
    lat = equal_mass_line_lattice(0.1, 1.0, 60, lambda x: 1.0 + 3.0 * x, geometry=geometry)
    x = lat.stress_positions[:, 0]
    # exact mass of each cell: integral of (1 + 3 r) dV
    if geometry == "planar":
        mass = np.diff(x + 1.5 * x**2)
    else:
        mass = np.diff(4.0 * np.pi * (x**3 / 3.0 + 0.75 * x**4))
    assert np.ptp(mass) <= 2e-7 * mass.mean()
    assert x[0] == 0.1 and x[-1] == 1.0


def test_motion_masses_from_per_particle_density():
    """Each motion particle gets the mass of its cell; both sets carry the same mass."""
    lat = line_lattice(1.0, 11)
    rho = np.where(lat.stress_positions[:, 0] < 0.45, 1.0, 0.125)
    body = Body("gas", lat, IdealGas(1.4), density=rho)
    m = motion_masses(body, "bodies[0]")
    h = 0.1
    # the cell [0.4, 0.5] has its left half in the dense dual cell, its right half in the light one
    assert m[4] == pytest.approx(0.5 * h * 1.0 + 0.5 * h * 0.125, rel=1e-14)
    assert m[:4] == pytest.approx(np.full(4, h), rel=1e-14)
    assert m[5:] == pytest.approx(np.full(5, 0.125 * h), rel=1e-14)
    assert m.sum() == pytest.approx(np.sum(lat.stress_volume * rho), rel=1e-14)
    # a uniform array gives exactly what the scalar gives
    same = Body("gas", lat, IdealGas(1.4), density=np.full(lat.n_stress, 7.85))
    assert np.array_equal(motion_masses(same, "b"), motion_masses(Body("gas", lat, IdealGas(1.4), density=7.85), "b"))


@pytest.mark.parametrize("geometry", ["planar", "rz"])
def test_motion_masses_2d_add_up(geometry):
    lat = grid_lattice([0.0, 0.0], [1.0, 0.5], 0.1, geometry)
    _volumes_add_up(lat, lat.motion_volume.sum())
    y = lat.stress_positions
    rho = 1.0 + 2.0 * (y[:, 0] > 0.55) + y[:, 1]
    m = motion_masses(Body("gas", lat, IdealGas(1.4), density=rho), "bodies[0]")
    assert m.sum() == pytest.approx(np.sum(lat.stress_volume * rho), rel=1e-13)
    # a linear density is reproduced at the cell centre (planar: the sub-cells are equal)
    if geometry == "planar":
        lin = 1.0 + y[:, 0] + 2.0 * y[:, 1]
        m_lin = motion_masses(Body("gas", lat, IdealGas(1.4), density=lin), "bodies[0]")
        c = lat.motion_positions
        assert np.allclose(m_lin / lat.motion_volume, 1.0 + c[:, 0] + 2.0 * c[:, 1], rtol=1e-13)


def test_per_particle_density_needs_corners():
    lat = line_lattice(1.0, 11)
    bare = Lattice(dim=1, motion_positions=lat.motion_positions, motion_volume=lat.motion_volume,
                   stress_positions=lat.stress_positions, stress_volume=lat.stress_volume,
                   stress_boundary=lat.stress_boundary, spacing=lat.spacing)
    rho = np.linspace(1.0, 2.0, lat.n_stress)
    with pytest.raises(SceneError, match=r"bodies\[0\]\.density: a per-particle density needs"):
        Scene(name="x", geometry="planar", bodies=[Body("gas", bare, IdealGas(1.4), density=rho)], t_end=1.0)
    # a scalar density needs no corners
    Scene(name="x", geometry="planar", bodies=[Body("gas", bare, IdealGas(1.4), density=1.0)], t_end=1.0)


def test_two_1d_bodies_are_rejected():
    left = line_lattice(0.5, 11)
    right = line_lattice(0.5, 11, origin=0.5)
    bodies = [Body("left", left, IdealGas(1.4), velocity=(1.0, 0.0, 0.0)),
              Body("right", right, IdealGas(1.4), density=0.5, velocity=(-1.0, 0.0, 0.0))]
    with pytest.raises(SceneError, match=r"^bodies: a 1D scene takes one body \(got 2\)"):
        Scene(name="x", geometry="planar", bodies=bodies, t_end=1.0,
              boundary_conditions=[ReflectingPlane(0, 0.0), ReflectingPlane(0, 1.0)])


def test_equal_mass_lattice_uniform_sphere_is_exact():
    """Constant density in a sphere: equal masses to round-off (exact inverse of r^3)."""
    lat = equal_mass_line_lattice(0.0, 1.0, 30, 2.0, geometry="spherical")
    mass = 2.0 * lat.motion_volume
    assert np.ptp(mass) <= 1e-12 * mass.mean()
    assert mass.sum() == pytest.approx(2.0 * 4.0 * np.pi / 3.0, rel=1e-13)

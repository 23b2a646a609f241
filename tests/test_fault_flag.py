"""After a guard trips inside a captured step, the replayed steps index nothing out of bounds.

The host reads the fault record only every ``cadence`` steps. Before the device-side fault
flag, the steps replayed after a blow-up rebuilt the cell grid and the neighbour lists from
the blown-up state: a spacing of 1e9 cm made every source a candidate of every visited cell,
the int32 count wrapped negative and the list build wrote before its row (a segmentation
fault in the 12-cell copper Taylor bar at cadence 20), or the query looped over 2^31 cells
(a hang). Now every build kernel returns once ``fault[0]`` is set, cell coordinates cannot
overflow, and the count saturates.
"""

import os

import numpy as np
import pytest
import warp as wp

from wsph.kernels import neighbors
from wsph.kernels.mirror import CODE_BITS, MirrorPlanes
from wsph.kernels.views import Points, Rows, view_of_arrays
from wsph.lattice import grid_lattice
from wsph.scene import Body, IdealGas, Scene
from wsph.simulation import Simulation, SimulationFault
from wsph.stages import CellGridBuilder


def lists_of(device, query, radius, source, capacity, fault=None, prefill=-7):
    """Lists of ``query`` points (radius [cm] each) over ``source`` points, one body, through a
    small wrapped grid; the rows start filled with ``prefill`` so untouched slots show."""
    grid = CellGridBuilder((4, 4, 1), 0.5, len(source), 1, device, fault)
    src = wp.array(source, dtype=wp.vec3d, device=device)
    grid.build(src, wp.zeros(len(source), dtype=wp.int32, device=device))
    n = len(query)
    nbr = wp.array(np.full((n, capacity), prefill, dtype=np.int32), dtype=wp.int32, device=device)
    count = wp.array(np.full(n, -3, dtype=np.int32), dtype=wp.int32, device=device)
    overflow = wp.zeros(2, dtype=wp.int32, device=device)
    query_points = view_of_arrays(Points, positions=wp.array(query, dtype=wp.vec3d, device=device),
                                  spacing=wp.array(radius, dtype=wp.float64, device=device),
                                  radius_scale=wp.full(n, 1.0, dtype=wp.float64, device=device),
                                  body=wp.zeros(n, dtype=wp.int32, device=device))
    source_points = view_of_arrays(Points, positions=src, spacing=wp.full(len(source), 0.1, dtype=wp.float64,
                                                                          device=device))
    wp.launch(neighbors.build_neighbor_lists, dim=n, device=device, inputs=[
        grid.grid, query_points, source_points, MirrorPlanes(), view_of_arrays(Rows, neighbors=nbr, count=count),
        overflow, 1])
    return nbr.numpy(), count.numpy(), overflow.numpy()


def cloud(n=40, seed=2):
    pts = np.zeros((n, 3))
    pts[:, :2] = np.random.default_rng(seed).uniform(0.0, 2.0, (n, 2))
    return pts


@pytest.mark.parametrize("radius", [1.0e12, 1.0e300, np.inf])
def test_blown_up_support_is_counted_never_written_past(radius):
    """A support radius of 1e12 cm, 1e300 cm or inf covers every source: the count is the
    true one, the overflow is recorded, the row holds the smallest entries and nothing else;
    the next row (a normal query) is exact."""
    source = cloud()
    query = np.array([[1.0, 1.0, 0.0], [1.0, 1.0, 0.0]])
    nbr, count, overflow = lists_of("cpu", query, np.array([radius, 0.3]), source, capacity=5)
    assert count[0] == len(source)
    assert overflow[1] == len(source)
    row = nbr[0] >> CODE_BITS
    assert (np.diff(row) > 0).all() and row.min() >= 0 and row.max() < len(source)
    near = np.flatnonzero(np.linalg.norm(source - query[1], axis=1) <= 0.3)
    assert count[1] == len(near)
    stored = nbr[1][: min(len(near), 5)] >> CODE_BITS
    np.testing.assert_array_equal(stored, near[:5])


def test_far_away_and_non_finite_queries_stay_in_bounds():
    """Queries at 1e25 cm, at NaN and with a NaN radius find nothing and write nothing."""
    source = cloud()
    query = np.array([[1.0e25, -1.0e25, 0.0], [np.nan, 1.0, 0.0], [1.0, 1.0, 0.0]])
    nbr, count, overflow = lists_of("cpu", query, np.array([0.3, 0.3, np.nan]), source, capacity=5)
    np.testing.assert_array_equal(count, [0, 0, 0])
    assert (nbr == -7).all() and overflow[1] == 0


def test_fault_flag_stops_the_builds():
    """With fault[0] set, the grid build and the list build leave every array as it was."""
    fault = wp.array(np.array([1, 0, 0, 0, 0, 0, 0, 0], dtype=np.int32), dtype=wp.int32, device="cpu")
    nbr, count, overflow = lists_of("cpu", np.array([[1.0, 1.0, 0.0]]), np.array([1.0e12]), cloud(), 5, fault)
    assert (nbr == -7).all() and (count == -3).all() and overflow[1] == 0


def unstable_gas(fixed_dt):
    """A 2D gas square (10 x 10 cells, stirred) stepped at ``fixed_dt`` [us], far above its
    CFL limit (about 0.03 us): it blows up within the first steps."""
    lat = grid_lattice([0.0, 0.0], [1.0, 1.0], 0.1)
    v = np.random.default_rng(3).normal(0.0, 0.01, (lat.n_motion, 3))
    v[:, 2] = 0.0
    gas = Body("gas", lat, IdealGas(1.4), density=1.0, energy=2.5, velocity=v)
    return Scene(name="blowup", geometry="planar", bodies=[gas], t_end=50.0, fixed_dt=fixed_dt,
                 domain=((-20.0, -20.0, -1.0), (21.0, 21.0, 1.0)))


@pytest.mark.parametrize("capture", [True, False])
def test_a_run_that_blows_up_ends_with_the_clear_error(tmp_path, capture):
    """The run blows up at its first steps but the host looks only after 400 (captured or
    eager): it reaches the check, stops with the guard's message and writes the last good
    state (finite, at t = 0)."""
    from wsph.io.hdf5 import read_state

    path = str(tmp_path / "blowup_last_good.h5")
    sim = Simulation(unstable_gas(0.2), device="cpu", cadence=400, capture=capture, failure_path=path)
    with pytest.raises(SimulationFault) as err:
        sim.run()
    info = err.value.info
    assert info["step"] is not None and info["step"] < 10
    assert info["last_good_time"] == 0.0 and os.path.exists(path)
    state = read_state(path)
    for group in ("motion", "stress"):
        for name, values in state[group].items():
            assert np.isfinite(values).all(), f"{group}.{name} in the last good state is not finite"

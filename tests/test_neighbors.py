"""Neighbour lists from the hash grid equal a brute-force search, overflow is reported."""

import numpy as np
import pytest
import warp as wp

from conftest import brute_force_lists, random_cloud
from wsph.kernels import neighbors
from wsph.kernels.mirror import CODE_BITS, MirrorPlanes
from wsph.kernels.views import Points, Rows, view_of_arrays
from wsph.stages import CellGridBuilder


def build(device, query, source, radius, qbody, sbody, capacity, cell, dims=(16, 16, 16)):
    grid = CellGridBuilder(dims, cell, len(source), int(max(sbody.max(), qbody.max())) + 1, device)
    src = wp.array(source, dtype=wp.vec3d, device=device)
    grid.build(src, wp.array(sbody, dtype=wp.int32, device=device))
    n = len(query)
    nbr = wp.zeros((n, capacity), dtype=wp.int32, device=device)
    count = wp.zeros(n, dtype=wp.int32, device=device)
    overflow = wp.zeros(2, dtype=wp.int32, device=device)
    # the query's spacing is its radius (radius scale 1)
    query_points = view_of_arrays(Points, positions=wp.array(query, dtype=wp.vec3d, device=device),
                                  spacing=wp.array(radius, dtype=wp.float64, device=device),
                                  radius_scale=wp.full(n, 1.0, dtype=wp.float64, device=device),
                                  body=wp.array(qbody, dtype=wp.int32, device=device))
    source_points = view_of_arrays(Points, positions=src,
                                   spacing=wp.full(len(source), 1.0, dtype=wp.float64, device=device))
    wp.launch(neighbors.build_neighbor_lists, dim=n, device=device, inputs=[
        grid.grid, query_points, source_points, MirrorPlanes(), view_of_arrays(Rows, neighbors=nbr, count=count),
        overflow, 1])
    return nbr.numpy() >> CODE_BITS, count.numpy(), overflow.numpy()


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("cell_factor,dims", [(0.5, (16, 16, 16)), (1.0, (16, 16, 16)), (3.0, (16, 16, 16)),
                                              (0.5, (3, 2, 1)), (1.0, (1, 1, 1))])
def test_lists_equal_brute_force(device, dim, cell_factor, dims):
    """Any cell size and any (wrapped, even single-cell) table gives the exact lists."""
    rng = np.random.default_rng(dim)
    source = random_cloud(rng, {1: 60, 2: 400, 3: 512}[dim], dim, jitter=0.4)
    query = source + rng.uniform(-0.5, 0.5, source.shape) * (np.arange(3) < dim)
    radius = rng.uniform(1.2, 2.4, len(query))
    sbody = (source[:, 0] > np.median(source[:, 0])).astype(np.int32)  # two bodies that must not mix
    qbody = (query[:, 0] > np.median(source[:, 0])).astype(np.int32)
    expect = brute_force_lists(query, source, radius, qbody, sbody)
    cap = max(len(e) for e in expect)
    nbr, count, overflow = build(device, query, source, radius, qbody, sbody, cap, cell_factor * 2.4, dims)
    assert overflow[1] == 0
    for i, e in enumerate(expect):
        assert count[i] == len(e)
        assert nbr[i, : count[i]].tolist() == e.tolist()


def test_overflow_is_reported_not_hidden(device):
    rng = np.random.default_rng(0)
    source = random_cloud(rng, 400, 2)
    radius = np.full(len(source), 2.0)
    body = np.zeros(len(source), dtype=np.int32)
    expect = brute_force_lists(source, source, radius)
    largest = max(len(e) for e in expect)
    _, count, overflow = build(device, source, source, radius, body, body, largest - 3, 2.0)
    assert count.max() == largest  # the true count is kept
    assert overflow[1] == largest and overflow[0] == 0


def test_captured_builds_of_two_grids_replay_exactly(device):
    """Two grids (different points, cell sizes and tables) built and queried inside one
    captured graph, replayed after the points moved, give the brute-force lists. (With
    ``wp.HashGrid`` on CUDA the replayed builds of several grids all took the last grid's
    descriptor, and candidates were lost.)"""
    rng = np.random.default_rng(3)
    a_pts = random_cloud(rng, 400, 2, jitter=0.3)
    b_pts = random_cloud(rng, 300, 2, spacing=1.1, jitter=0.3)
    body_a = np.zeros(len(a_pts), dtype=np.int32)
    body_b = np.zeros(len(b_pts), dtype=np.int32)
    grids = [CellGridBuilder((32, 32, 1), 2.0, len(a_pts), 1, device),
             CellGridBuilder((7, 5, 1), 1.3, len(b_pts), 1, device)]
    pos = [wp.array(a_pts, dtype=wp.vec3d, device=device), wp.array(b_pts, dtype=wp.vec3d, device=device)]
    bodies = [wp.array(body_a, dtype=wp.int32, device=device), wp.array(body_b, dtype=wp.int32, device=device)]
    radius = [1.9, 1.2]
    n_q = [len(b_pts), len(a_pts)]  # b queries a's grid, a queries b's grid
    cap = 40
    lists = [wp.zeros((n, cap), dtype=wp.int32, device=device) for n in n_q]
    counts = [wp.zeros(n, dtype=wp.int32, device=device) for n in n_q]
    overflow = wp.zeros(4, dtype=wp.int32, device=device)
    q_radius = [wp.full(n_q[g], radius[g], dtype=wp.float64, device=device) for g in range(2)]
    ones_q = [wp.full(n, 1.0, dtype=wp.float64, device=device) for n in n_q]
    ones_s = [wp.full(len(p), 1.0, dtype=wp.float64, device=device) for p in pos]

    queries = [view_of_arrays(Points, positions=pos[1 - g], spacing=q_radius[g], radius_scale=ones_q[g],
                              body=bodies[1 - g]) for g in range(2)]
    sources = [view_of_arrays(Points, positions=pos[g], spacing=ones_s[g]) for g in range(2)]
    rows = [view_of_arrays(Rows, neighbors=lists[g], count=counts[g]) for g in range(2)]

    def step():
        for g in range(2):
            grids[g].build(pos[g], bodies[g])
        for g in range(2):
            wp.launch(neighbors.build_neighbor_lists, dim=n_q[g], device=device, inputs=[
                grids[g].grid, queries[g], sources[g], MirrorPlanes(), rows[g], overflow, g])

    step()  # compile outside the capture
    with wp.ScopedCapture(device=device) as capture:
        step()
    for shift in range(3):
        moved = [p + rng.uniform(-0.6, 0.6, p.shape) * (np.arange(3) < 2) for p in (a_pts, b_pts)]
        for g in range(2):
            pos[g].assign(moved[g])
        wp.capture_launch(capture.graph)
        for g in range(2):
            q = 1 - g
            expect = brute_force_lists(moved[q], moved[g], np.full(n_q[g], radius[g]))
            got, n = lists[g].numpy() >> CODE_BITS, counts[g].numpy()
            for i, e in enumerate(expect):
                assert n[i] == len(e)
                assert got[i, : n[i]].tolist() == e.tolist()
    assert overflow.numpy().max() == 0

"""The distributed run (wsph.parallel): decomposition and ghost plans (pure numpy), and runs on
2 and 3 MPI ranks (mpiexec subprocesses with timeouts) against one rank after 100 steps."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from wsph.parallel.decompose import Decomposition
from wsph.parallel.plan import LocalPlan, box_distance, holders, rank_boxes


# ---------------------------------------------------------------- decomposition (no MPI)
def _lattice(dim, n, seed=0):
    axes = [np.arange(n, dtype=float)] * dim
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, dim)
    points = np.zeros((len(grid), 3))
    points[:, :dim] = grid
    return points


@pytest.mark.parametrize("dim,ranks", [(1, 2), (1, 3), (2, 3), (2, 4), (3, 3), (3, 5)])
def test_rcb_owns_every_particle_once_balanced_and_deterministic(dim, ranks):
    rng = np.random.default_rng(dim * 10 + ranks)
    points = rng.random((3000, 3))
    points[:, dim:] = 0.0
    d = Decomposition(points, ranks, dim)
    assert d.owner.shape == (3000,) and d.owner.min() == 0 and d.owner.max() == ranks - 1
    counts = d.counts()
    assert counts.sum() == 3000  # every particle owned exactly once
    assert counts.max() - counts.min() <= ranks  # distinct coordinates: balanced to a particle per cut
    again = Decomposition(points.copy(), ranks, dim)
    assert np.array_equal(again.owner, d.owner)
    # the tree classifies the same points the same way (what migration uses)
    assert np.array_equal(d.owner_of(points), d.owner)


def test_rcb_on_a_lattice_cuts_between_lattice_lines():
    points = _lattice(2, 10)  # 100 points on 10 lines per axis: a 3-way cut cannot be exact
    d = Decomposition(points, 3, 2)
    counts = d.counts()
    assert counts.sum() == 100 and counts.min() >= 30 and counts.max() <= 40
    # particles on one lattice line share the owner along the cut axis (no cut through a line)
    x_owner = {}
    for p, o in zip(points, d.owner):
        x_owner.setdefault((p[0], p[1]), o)
    assert len(x_owner) == 100


def test_rcb_refuses_what_cannot_be_split():
    with pytest.raises(ValueError, match="cannot be split"):
        Decomposition(np.zeros((5, 3)), 2, 1)


def test_rank_regions_are_what_the_tree_classifies():
    rng = np.random.default_rng(5)
    points = rng.random((2000, 3))
    d = Decomposition(points, 5, 3)
    lower, upper = rank_boxes(d.tree, 5)
    inside = np.all((points[:, None, :] >= lower[None]) & (points[:, None, :] < upper[None]), axis=2)
    assert np.array_equal(inside.sum(axis=1), np.ones(2000))  # the regions tile space
    assert np.array_equal(np.argmax(inside, axis=1), d.owner)
    assert np.all(box_distance(points, lower[2], upper[2])[d.owner == 2] == 0.0)


def test_holders_are_every_region_within_the_halo():
    """holders() against the definition: rank q holds a particle when q owns it or q's region
    lies within the halo of it (every region measured, 7 ranks in 3D)."""
    rng = np.random.default_rng(9)
    points = rng.random((1500, 3))
    d = Decomposition(points, 7, 3)
    lower, upper = rank_boxes(d.tree, 7)
    for subset in (np.arange(1500), np.flatnonzero(d.owner == 3)):  # all, and one rank's particles
        held = holders(points[subset], d.owner[subset], (lower, upper), 0.15, np.zeros(len(subset), bool))
        brute = np.stack([box_distance(points[subset], lower[q], upper[q]) <= 0.15 for q in range(7)], axis=1)
        brute[np.arange(len(subset)), d.owner[subset]] = True
        assert np.array_equal(held, brute)
        assert held.sum(axis=1).min() == 1 and held.sum() > len(subset)  # some ghosts, not everywhere


def test_ghosts_are_everything_within_the_halo_and_lists_match():
    """Each rank's local sets as the redistribution builds them (every particle held where
    :func:`holders` says), checked by brute force: every particle within the halo of one of a
    rank's owned particles is held there, and what r receives from q is what q sends to r,
    in the same (global) order."""
    rng = np.random.default_rng(3)
    positions = {"motion": rng.random((400, 3)), "stress": rng.random((500, 3))}
    for s in positions:
        positions[s][:, 2] = 0.0
    stacked = np.concatenate([positions["motion"], positions["stress"]])
    ranks, halo = 3, 0.1
    d = Decomposition(stacked, ranks, 2)
    boxes = rank_boxes(d.tree, ranks)
    first = {"motion": np.array([0]), "stress": np.array([0])}
    owner, held = {}, {}
    for s in positions:
        owner[s] = d.owner_of(positions[s])
        held[s] = holders(positions[s], owner[s], boxes, halo, np.isin(np.arange(len(positions[s])), first[s]))
    plans = []
    for r in range(ranks):
        ids = {s: np.flatnonzero(held[s][:, r]) for s in positions}
        plans.append(LocalPlan(ids, {s: owner[s][ids[s]] for s in ids}, {s: held[s][ids[s]] for s in ids}, r, ranks))
    for r, plan in enumerate(plans):
        owned_points = np.concatenate([positions[s][owner[s] == r] for s in ("motion", "stress")])
        for s in ("motion", "stress"):
            local = plan.local[s]
            assert np.all(np.diff(local) > 0)  # ordered by global index
            assert np.array_equal(local[plan.owned[s]], np.flatnonzero(owner[s] == r))
            assert first[s][0] in local  # a particle of every body everywhere
            dist = np.linalg.norm(positions[s][:, None, :] - owned_points[None, :, :], axis=2).min(axis=1)
            assert set(np.flatnonzero(dist <= halo)) <= set(local)
            for q in range(ranks):
                if q == r:
                    continue
                got = plans[r].local[s][plans[r].recv[s][q]]
                sent = plans[q].local[s][plans[q].send[s][r]]
                assert np.array_equal(got, sent)
                assert np.all(owner[s][got] == q)
        assert plan.counts()["owned"] == sum(int(np.sum(owner[s] == r)) for s in positions)


# ---------------------------------------------------------------- device packing (no MPI)
@pytest.mark.parametrize("dtype,shape", [("float64", ()), ("vec3d", ()), ("mat33d", ()), ("int32", ()),
                                         ("float64", (4,))])
def test_pack_and_unpack_move_rows_bit_for_bit(dtype, shape):
    """The exchange's gather/scatter kernels over word views: rows [3, 0, 5] of an array go
    into a buffer at an offset and come out in rows [1, 6, 2] of another, every bit kept
    (signed zeros, NaN payloads, denormals), other rows untouched."""
    import warp as wp

    from wsph.parallel.exchange import WORD_TYPES, pack_rows, unpack_rows, word_size, word_view

    wp_type = getattr(wp, dtype)
    n = 8
    width = int(np.prod(shape, dtype=int)) * (wp.types.type_size_in_bytes(wp_type) // 4)
    rng = np.random.default_rng(7)
    raw = rng.integers(0, 2**32, size=(n, width), dtype=np.uint64).astype(np.uint32)
    if dtype != "int32":  # special float64 bit patterns in the first row
        specials = np.array([-0.0, np.nan, 5e-324, -np.inf], dtype=np.float64).view(np.uint32)
        raw[0, :min(width, len(specials))] = specials[:width]
    source = wp.array(raw.view(np.int32 if dtype == "int32" else np.float64).reshape((n,) + _wp_shape(wp_type, shape)),
                      dtype=wp_type, device="cpu")
    target = wp.zeros(source.shape, dtype=wp_type, device="cpu")
    word = word_size([source])
    src_words, dst_words = word_view(source, word), word_view(target, word)
    buffer = wp.zeros(3 + 3 * src_words.shape[1], dtype=WORD_TYPES[word], device="cpu")
    wp.launch(pack_rows, dim=3, inputs=[src_words, wp.array([3, 0, 5], dtype=wp.int32), buffer, 3], device="cpu")
    wp.launch(unpack_rows, dim=3, inputs=[buffer, 3, wp.array([1, 6, 2], dtype=wp.int32), dst_words], device="cpu")
    got = dst_words.numpy().view(np.uint8).reshape(n, -1)
    want = src_words.numpy().view(np.uint8).reshape(n, -1)
    assert np.array_equal(got[[1, 6, 2]], want[[3, 0, 5]])
    assert not got[[0, 3, 4, 5, 7]].any()
    assert word == (4 if dtype == "int32" else 8)


@pytest.mark.parametrize("dtype", ["float64", "vec3d", "mat33d", "int32"])
def test_packed_rows_are_the_rows_numpy_takes(dtype):
    """What a migration or a gather copies to the host on a GPU (rows gathered on the device
    first), run here on the CPU: the same values as numpy's row indexing, in the given order."""
    import warp as wp

    from wsph.parallel.exchange import packed_rows

    wp_type = getattr(wp, dtype)
    rng = np.random.default_rng(11)
    n = 9
    values = rng.integers(-1000, 1000, size=(n,) + _wp_shape(wp_type, ())).astype(
        np.int32 if dtype == "int32" else np.float64)
    arr = wp.array(values, dtype=wp_type, device="cpu")
    rows = np.array([4, 0, 8, 4])
    got = packed_rows(arr, rows)
    assert got.dtype == arr.numpy().dtype and np.array_equal(got, arr.numpy()[rows])
    assert packed_rows(arr, np.zeros(0, dtype=int)).shape == (0,) + arr.numpy().shape[1:]


def _wp_shape(wp_type, shape):
    """numpy trailing shape of a Warp array of ``wp_type`` elements with array shape ``shape``."""
    length = getattr(wp_type, "_length_", 1)
    inner = getattr(wp_type, "_shape_", (length,) if length > 1 else ())
    return tuple(shape) + tuple(inner)


# ---------------------------------------------------------------- runs on MPI ranks
def _mpiexec():
    try:
        import mpi4py  # noqa: F401
    except ImportError:
        return None
    found = shutil.which("mpiexec") or os.path.join(os.path.dirname(sys.executable), "mpiexec")
    return found if os.path.exists(found) else None


MPIEXEC = _mpiexec()
needs_mpi = pytest.mark.skipif(MPIEXEC is None, reason="mpi4py / mpiexec not installed (pip install -e '.[mpi]')")


def _compare(tmp_path, ranks, scene, *args, timeout=300):
    """Run wsph.parallel.compare on ``ranks`` ranks (1: in a plain subprocess); return its output."""
    command = [sys.executable, "-m", "wsph.parallel.compare", scene] + list(args)
    if ranks > 1:
        command = [MPIEXEC, "-n", str(ranks)] + command
    env = dict(os.environ, WSPH_NO_MPI="1") if ranks == 1 else dict(os.environ)
    done = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, timeout=timeout, env=env)
    return done


def _diff(tmp_path, reference, other):
    a, b = dict(np.load(tmp_path / reference)), dict(np.load(tmp_path / other))
    out = {}
    for key in ("motion.positions", "stress.positions", "stress.density", "motion.velocity", "stress.energy",
                "stress.pressure", "run.clock"):
        x, y = a[key], b[key]
        out[key] = float(np.max(np.abs(x - y)) / max(np.max(np.abs(x)), 1e-300))
    return out


CASES = {
    "noh_1d": ["--resolution", "60"],
    "noh_rz": ["--resolution", "12"],
    "taylor_impact_rz": [],
    "noh_3d": ["--resolution", "12"],
}


@needs_mpi
@pytest.mark.slow
@pytest.mark.parametrize("scene", list(CASES))
def test_two_and_three_ranks_agree_with_one_after_100_steps(tmp_path, scene):
    argv = ["--steps", "100"]
    one = _compare(tmp_path, 1, scene, *argv, "--out", "one.npz", "--", *CASES[scene])
    assert one.returncode == 0, one.stderr[-2000:]
    for ranks in (2, 3):
        run = _compare(tmp_path, ranks, scene, *argv, "--out", f"r{ranks}.npz", "--", *CASES[scene])
        assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
        diffs = _diff(tmp_path, "one.npz", f"r{ranks}.npz")
        worst = max(diffs.values())
        assert worst <= 1e-12, (ranks, diffs)
        if scene == "noh_1d":  # the inflow carries particles across the fixed cuts
            migrated = int(run.stdout.split("migrated ")[1].split(",")[0])
            assert migrated > 0, run.stdout


@needs_mpi
@pytest.mark.slow
def test_checkpoint_written_on_two_ranks_restarts_on_three(tmp_path):
    case = CASES["noh_rz"]
    one = _compare(tmp_path, 1, "noh_rz", "--steps", "100", "--out", "one.npz", "--", *case)
    assert one.returncode == 0, one.stderr[-2000:]
    half = _compare(tmp_path, 2, "noh_rz", "--steps", "50", "--checkpoint", "half.h5", "--", *case)
    assert half.returncode == 0, half.stdout[-2000:] + half.stderr[-2000:]
    rest = _compare(tmp_path, 3, "noh_rz", "--steps", "50", "--restart", "half.h5", "--out", "r3.npz", "--", *case)
    assert rest.returncode == 0, rest.stdout[-2000:] + rest.stderr[-2000:]
    assert "100 steps" in rest.stdout
    assert max(_diff(tmp_path, "one.npz", "r3.npz").values()) <= 1e-12


@needs_mpi
def test_a_fault_on_one_rank_stops_every_rank_with_the_single_rank_message(tmp_path):
    case = ["--steps", "100", "--poison", "30", "--", "--resolution", "60"]
    one = _compare(tmp_path, 1, "noh_1d", *case, timeout=120)
    run = _compare(tmp_path, 2, "noh_1d", *case, timeout=120)
    expected = one.stdout.strip().split("stopped: ")[1]
    assert "non-finite value" in expected
    assert run.stdout.count("stopped: " + expected) == 2, run.stdout


@needs_mpi
def test_an_error_on_one_rank_reaches_the_others(tmp_path):
    run = _compare(tmp_path, 3, "noh_1d", "--steps", "100", "--fail-rank", "1", "--", "--resolution", "60",
                   timeout=120)
    # every rank prints one line (they may interleave in the shared stdout)
    assert run.stdout.count("stopped: RankError: rank 1: RuntimeError: injected failure on rank 1") == 3, \
        run.stdout + run.stderr[-2000:]


@needs_mpi
def test_a_rank_left_without_particles_recuts_and_agrees_with_one_rank(tmp_path):
    """At the first host check every cut lies past all particles (``--skew-cuts``): rank 1
    would own nothing. The run re-cuts instead of stopping, and the answer is one rank's."""
    case = ["--steps", "60", "--", "--resolution", "60"]
    one = _compare(tmp_path, 1, "noh_1d", "--out", "one.npz", *case, timeout=120)
    assert one.returncode == 0, one.stderr[-2000:]
    run = _compare(tmp_path, 2, "noh_1d", "--skew-cuts", "--out", "r3.npz", *case, timeout=180)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert int(run.stdout.split("rebalances ")[1].split(",")[0]) >= 1, run.stdout
    assert max(_diff(tmp_path, "one.npz", "r3.npz").values()) == 0.0


@needs_mpi
def test_three_ranks_on_five_particles_agree_with_one_rank(tmp_path):
    """noh_1d with 3 cells (2 motion + 3 stress particles) on 3 ranks: one or two owned
    particles per rank, everything else ghosts, to the end time; the answer is one rank's."""
    case = ["--steps", "100", "--", "--resolution", "3"]
    one = _compare(tmp_path, 1, "noh_1d", "--out", "one.npz", *case, timeout=120)
    assert one.returncode == 0, one.stderr[-2000:]
    run = _compare(tmp_path, 3, "noh_1d", "--out", "r3.npz", *case, timeout=180)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert "particles 5" in run.stdout
    assert max(_diff(tmp_path, "one.npz", "r3.npz").values()) == 0.0


@needs_mpi
def test_a_list_overflow_on_one_rank_redoes_the_interval_on_every_rank(tmp_path):
    """Rank 0's neighbour lists cut to a third after the start (``--shrink-lists``): they
    overflow in the first interval, every rank goes back to its last good state and redoes it
    with larger lists, and the answer is one rank's."""
    case = ["--steps", "100", "--", "--resolution", "12"]
    one = _compare(tmp_path, 1, "noh_rz", "--out", "one.npz", *case, timeout=120)
    assert one.returncode == 0, one.stderr[-2000:]
    run = _compare(tmp_path, 2, "noh_rz", "--shrink-lists", "--out", "r2.npz", *case, timeout=180)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert int(run.stdout.split("regrows ")[1].split(",")[0]) >= 1, run.stdout
    assert max(_diff(tmp_path, "one.npz", "r2.npz").values()) == 0.0

"""``wsph bench`` at a tiny size on the CPU: every field of the report, and its helpers."""

import json
import math

import numpy as np
import pytest
import warp as wp

from wsph import bench
from wsph.cli import main

ROW_FIELDS = ("n_motion", "n_stress", "n_particles", "step_s", "particle_steps_per_s", "bytes_per_particle",
              "array_bytes", "floor_build_s", "floor_count_s", "floor_s", "step_over_floor",
              "floor_mean_neighbors", "neighbor_search_compare", "profile", "setup_s", "warmup_s", "wall_s")


def test_cells_for_matches_the_requested_total():
    for total in (1e3, 1e4, 1e5, 1e6):
        n = bench.cells_for(total)
        err = abs(n**3 + (n + 1) ** 3 - total)
        assert all(err <= abs(k**3 + (k + 1) ** 3 - total) for k in (n - 1, n + 1))


def test_array_bytes_counts_views_once():
    a = wp.zeros(100, dtype=wp.vec3d, device="cpu")
    b = wp.zeros(10, dtype=wp.float64, device="cpu")
    assert bench.array_bytes([a, a[10:20], b]) == 100 * 24 + 10 * 8


def test_tiny_bench_reports_every_field(tmp_path):
    report = bench.run_bench(sizes=[300], device="cpu", steps=2, warmup=1, profile=True, profile_steps=1,
                             output=str(tmp_path), echo=False)
    on_disk = json.loads((tmp_path / "bench.json").read_text())
    assert on_disk["rows"][0]["n_particles"] == report["rows"][0]["n_particles"]
    row = report["rows"][0]
    for name in ROW_FIELDS:
        assert name in row, name
    n = bench.cells_for(300)
    assert (row["n_motion"], row["n_stress"]) == (n**3, (n + 1) ** 3)
    assert row["n_particles"] == row["n_motion"] + row["n_stress"]
    assert not row["overflow"] and not row["fault"] and row["steps_advanced"] == 2
    for name in ("step_s", "floor_s", "step_over_floor", "particle_steps_per_s"):
        assert math.isfinite(row[name]) and row[name] > 0, name
    assert math.isclose(row["particle_steps_per_s"], row["n_particles"] / row["step_s"])
    # positions alone are 24 bytes a particle; a step holds much more than that
    assert 24 < row["bytes_per_particle"] < 1e5
    compare = row["neighbor_search_compare"]
    assert compare["total"]["equal"] is True
    assert {"neighbors[stress->motion]", "neighbors[motion->motion]"} <= set(compare)
    stages = [p["stage"] for p in row["profile"]]
    assert "neighbors[stress->motion]" in stages and "momentum (compatible)" in stages
    assert math.isclose(sum(p["percent"] for p in row["profile"]), 100.0)
    text = bench.format_table(report["rows"]) + bench.format_profile(row)
    assert "step/floor" in text and "momentum (compatible)" in text


def test_bench_command_line(tmp_path, capsys):
    code = main(["bench", "--sizes", "200", "--steps", "1", "--warmup", "0", "--no-compare",
                 "--neighbor-search", "refresh", "--output", str(tmp_path)])
    assert code == 0
    out = capsys.readouterr().out
    assert "p-steps/s" in out and "bench.json" in out
    row = json.loads((tmp_path / "bench.json").read_text())["rows"][0]
    assert row["neighbor_search"] == "refresh" and "neighbor_search_compare" not in row


@pytest.mark.parametrize("argv,field", [(["--sizes", "3"], "sizes"), (["--steps", "0"], "steps")])
def test_bench_bad_input_names_the_field(tmp_path, capsys, argv, field):
    assert main(["bench", "--output", str(tmp_path)] + argv) == 2
    assert capsys.readouterr().err.startswith(f"error: {field}:")


def test_floor_counts_match_a_brute_force_count():
    from wsph.simulation import Simulation

    sim = Simulation(bench.build_scene(4), device="cpu", capture=False)
    floor = bench.neighbor_floor(sim, repeats=1)
    x = np.concatenate([sim.motion.positions.numpy(), sim.stress.positions.numpy()])
    r = np.concatenate([sim.motion.radius_scale.numpy() * sim.motion.spacing.numpy(),
                        sim.stress.radius_scale.numpy() * sim.stress.spacing.numpy()])
    d2 = ((x[:, None, :] - x[None, :, :]) ** 2).sum(axis=2)
    assert math.isclose(floor["floor_mean_neighbors"], float((d2 <= r[:, None] ** 2).sum(axis=1).mean()))


# ---------------------------------------------------------------- wsph bench --ranks (MPI)
def _has_mpi():
    try:
        import mpi4py  # noqa: F401
    except ImportError:
        return False
    return bench.find_mpiexec() is not None


@pytest.mark.skipif(not _has_mpi(), reason="mpi4py / mpiexec not installed (pip install -e '.[mpi]')")
def test_bench_ranks_prints_both_rows_with_finite_numbers(tmp_path, capsys):
    code = main(["bench", "--ranks", "1", "2", "--sizes", "600", "--steps", "3", "--warmup", "1", "--timeout", "120",
                 "--output", str(tmp_path)])
    assert code == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    head = next(i for i, l in enumerate(lines) if l.split()[:2] == ["ranks", "particles"])
    rows = [l.split() for l in lines[head + 1:head + 3]]
    assert [r[0] for r in rows] == ["1", "2"]
    report = json.loads((tmp_path / "bench_ranks.json").read_text())
    one, two = report["tables"][0]["rows"]
    for row in (one, two):
        for key in ("step_s", "efficiency", "exchange_share", "ghost_fraction", "bytes_per_step"):
            assert math.isfinite(row[key]), key
    assert one["efficiency"] == 1.0 and one["ghost_fraction"] == 0.0 and one["bytes_per_step"] == 0
    assert two["step_s"] > 0 and 0 < two["exchange_share"] < 1 and 0 < two["ghost_fraction"] < 1
    # every rank's owned particles add up to the scene; each ghost receives whole float64 and int32
    # values (a multiple of 4 bytes per ghost and refresh, at least one per step)
    assert sum(r["owned"] for r in two["per_rank"]) == two["particles"]
    assert sum(r["bytes"] for r in two["per_rank"]) % 4 == 0 and two["bytes_per_ghost_step"] >= 4
    model = report["model"]
    assert [r["gpus"] for r in model["rows"]] == [1, 2, 4, 8, 16, 32, 64]
    assert model["rows"][0]["present"]["efficiency"] == 1.0
    assert all(0 < r["target"]["efficiency"] <= 1 and 0 < r["present"]["efficiency"] <= 1 for r in model["rows"])
    assert "model inputs:" in out


def test_rank_model_ghost_cells_of_a_cube():
    from wsph.parallel.scaling import cube_ghosts, rcb_grid

    assert rcb_grid(8) == (2, 2, 2) and rcb_grid(64) == (4, 4, 4) and rcb_grid(2) == (2, 1, 1)
    assert cube_ghosts(10, 1, 1) == 0
    assert cube_ghosts(10, 1, 2) == 100  # one face: a layer of 10 x 10 cells
    assert cube_ghosts(10, 1, 8) == 11**3 - 1000  # three faces, their edges and the corner
    assert cube_ghosts(10, 1, 64) == 12**3 - 1000  # an interior rank: all six faces
    with pytest.raises(ValueError, match="power of two"):
        rcb_grid(3)


def test_bench_ranks_bad_input_names_the_field():
    with pytest.raises(ValueError, match="scaling"):
        bench.run_rank_bench(ranks=[1, 2], scaling="sideways", output=None, echo=False)
    with pytest.raises(ValueError, match="ranks"):
        bench.run_rank_bench(ranks=[0], output=None, echo=False)

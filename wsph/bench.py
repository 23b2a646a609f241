"""``wsph bench``: throughput of a full 3D step against the cost of one neighbour pass.

The benchmark problem is the 3D Noh implosion in the octant (``scenes/noh_3d.py``: both
particle sets, mirror-image reflecting planes, tensor viscosity, hourglass control,
compatible momentum), at a list of approximate total particle counts (motion + stress).
For each size:

* set-up (compilation or kernel-cache load included) and a warm-up of a few captured steps
  are excluded from the timing;
* ``steps`` captured steps are timed between two ``wp.synchronize_device`` calls: the step
  time [s], particle-steps/s (motion + stress particles times steps per second);
* memory: bytes per particle of every device array the simulation holds (stage arrays
  included, views not counted twice); on CUDA also Warp's memory-pool use of the set-up;
* the floor: one bare ``wp.HashGrid.build`` over all particles plus one kernel that counts,
  for every particle, the particles within its own search radius (no lists, no images),
  and the ratio step / floor;
* the neighbour lists built both ways, hash grid and the seed's refresh (one build of every
  list of the step each), with a check that they are equal;
* with ``profile``: each stage launched eagerly with ``wp.synchronize_device`` around it
  for a few steps: ms per step and share of the step, by stage name.

Times are wall-clock seconds (or ms where the name says so); sizes are particle counts.
"""

from __future__ import annotations

import json
import math
import os
import platform
import time

import numpy as np
import warp as wp

CPU_SIZES = (1e4, 3e4, 1e5)
CUDA_SIZES = (1e5, 3e5, 1e6, 4e6, 8e6)


def cells_for(total: float) -> int:
    """Cells per side ``n`` of the octant lattice with ``n^3`` motion and ``(n+1)^3`` stress
    particles closest to ``total`` particles."""
    n = max(int(round((total / 2.0) ** (1.0 / 3.0) - 0.5)), 2)
    best = min((abs(k**3 + (k + 1) ** 3 - total), k) for k in range(max(n - 2, 2), n + 3))
    return best[1]


def build_scene(cells: int, scene_values: dict | None = None):
    """The benchmark scene: ``scenes/noh_3d.py`` with ``cells`` per side and ``scene_values``
    (other fields of ``noh_3d.Params``; its defaults otherwise)."""
    from .scenes import noh_3d

    return noh_3d.build(noh_3d.Params(**{**(scene_values or {}), "resolution": int(cells)}))


def device_arrays(sim) -> list:
    """Every ``wp.array`` the simulation holds (:func:`wsph.memory.device_arrays`)."""
    from .memory import device_arrays as held

    return list(held(sim).values())


def array_bytes(arrays) -> int:
    """Bytes of device memory behind ``arrays``: the union of their address ranges, so a view
    and the array it views count once."""
    spans = sorted((a.ptr, a.ptr + a.capacity) for a in arrays if a.ptr and a.capacity)
    total, end = 0, 0
    for lo, hi in spans:
        if hi <= end:
            continue
        total += hi - max(lo, end)
        end = hi
    return int(total)


def _timed(fn, device, repeats: int) -> float:
    """Smallest wall time [s] of ``fn()`` over ``repeats`` calls, synchronised around each."""
    best = math.inf
    for _ in range(max(repeats, 1)):
        wp.synchronize_device(device)
        start = time.perf_counter()
        fn()
        wp.synchronize_device(device)
        best = min(best, time.perf_counter() - start)
    return best


def neighbor_floor(sim, repeats: int = 3) -> dict:
    """One bare hash-grid build over all particles plus one neighbour-count sweep, each particle
    with its own search radius (``radius_scale * spacing``) and the grid cell of the lists."""
    from .kernels import neighbors as k

    device = sim.device
    m, s = sim.motion, sim.stress
    positions = wp.array(np.concatenate([m.positions.numpy(), s.positions.numpy()]), dtype=wp.vec3d, device=device)
    radius = np.concatenate([m.radius_scale.numpy() * m.spacing.numpy(), s.radius_scale.numpy() * s.spacing.numpy()])
    cell = float(radius.max())
    radius = wp.array(radius, dtype=wp.float64, device=device)
    lo, hi = sim.domain
    dims = [int(min(max(math.ceil((hi[a] - lo[a]) / cell), 1), 256)) if a < sim.scene.dim else 1 for a in range(3)]
    grid = wp.HashGrid(*dims, device=device, dtype=wp.float64)
    grid.reserve(positions.shape[0])
    count = wp.zeros(positions.shape[0], dtype=wp.int32, device=device)
    wp.load_module(k.count_neighbors.module, device=device)

    def build():
        grid.build(positions, cell)

    def sweep():
        wp.launch(k.count_neighbors, dim=positions.shape[0], device=device, inputs=[grid.id, positions, radius, count])

    build()
    sweep()
    t_build = _timed(build, device, repeats)
    t_sweep = _timed(sweep, device, repeats)
    return {"floor_build_s": t_build, "floor_count_s": t_sweep, "floor_s": t_build + t_sweep,
            "floor_mean_neighbors": float(count.numpy().mean())}


def compare_neighbor_searches(sim, repeats: int = 1, hop_reach: float | None = None) -> dict:
    """Build every neighbour list of ``sim`` for the next step both ways and compare: the
    seed's refresh from the lists the last step left (with the same partner relation) into
    arrays of its own, then the hash grid into the simulation's lists.

    Returns ``{relation: {"hash_grid_s", "refresh_s", "equal"}, "total": {...}}``; the
    simulation is left with exact lists (and transpose) at the current positions.
    """
    from . import stages as st

    out = {}
    total_grid = total_refresh = 0.0
    all_equal = True
    for lst in sim._all_lists():
        twin = _refresh_twin(sim, lst, hop_reach)
        t_refresh = _timed(lambda: twin.refresh(lst.neighbors, lst.count, twin.neighbors, twin.count),
                           sim.device, repeats)
        t_grid = _timed(lst.build_exact, sim.device, repeats)
        equal = _same_lists(lst, twin)
        all_equal &= equal
        total_grid += t_grid
        total_refresh += t_refresh
        out[lst.name] = {"hash_grid_s": t_grid, "refresh_s": t_refresh, "equal": bool(equal)}
    if sim.transpose is not None:
        sim.transpose.launch()
    wp.synchronize_device(sim.device)
    out["total"] = {"hash_grid_s": total_grid, "refresh_s": total_refresh, "equal": bool(all_equal),
                    "hop_reach": float(st.NeighborRefresh.hop_reach if hop_reach is None else hop_reach)}
    return out


def _refresh_twin(sim, lists, hop_reach):
    """A refresh stage for the relation of ``lists`` with arrays of its own (same capacity)."""
    from . import stages as st

    twin = st.NeighborRefresh(sim.ctx, lists.name, lists.query, lists.source, lists.capacity, lists.overflow_slot,
                              partner=st.refresh_partner(sim, lists), bridge=st.refresh_bridge(sim, lists))
    if hop_reach is not None:
        twin.hop_reach = float(hop_reach)
    for kernel in twin.kernels:
        wp.load_module(kernel.module, device=sim.device)
    return twin


def _same_lists(lists, twin) -> bool:
    ca, cb = lists.count.numpy(), twin.count.numpy()
    if not np.array_equal(ca, cb) or ca.max(initial=0) > lists.capacity:
        return False
    na, nb = lists.neighbors.numpy(), twin.neighbors.numpy()
    cols = np.arange(na.shape[1])[None, :] < ca[:, None]
    return bool(np.array_equal(na[cols], nb[cols]))


def profile_stages(sim, steps: int = 3) -> list[dict]:
    """Each stage launched eagerly with ``wp.synchronize_device`` around it for ``steps`` steps;
    ``[{"stage", "ms", "percent"}]`` (ms per step), largest first. Advances the simulation."""
    totals = {}
    order = []
    for _ in range(steps):
        for stage in sim.graph.stages:
            if stage.name not in totals:
                totals[stage.name] = 0.0
                order.append(stage.name)
            wp.synchronize_device(sim.device)
            start = time.perf_counter()
            stage.launch()
            wp.synchronize_device(sim.device)
            totals[stage.name] += time.perf_counter() - start
    whole = sum(totals.values()) or 1.0
    rows = [{"stage": name, "ms": 1e3 * totals[name] / steps, "percent": 100.0 * totals[name] / whole} for name in order]
    return sorted(rows, key=lambda r: -r["ms"])


def bench_size(total: float, device, steps: int, warmup: int, neighbor_search: str = "hash_grid",
               profile: bool = False, profile_steps: int = 3, compare: bool = True, floor_repeats: int = 3,
               hop_reach: float | None = None, scene_values: dict | None = None) -> dict:
    """Benchmark one size (see the module docstring); returns one row of the report."""
    from .simulation import Simulation

    cells = cells_for(total)
    scene = build_scene(cells, scene_values)
    cuda = wp.get_device(device).is_cuda
    pool_before = wp.get_mempool_used_mem_current(device) if cuda and wp.is_mempool_enabled(device) else None
    start = time.perf_counter()
    sim = Simulation(scene, device=device, capture=True, neighbor_search=neighbor_search)
    wp.synchronize_device(sim.device)
    setup = time.perf_counter() - start
    n = sim.motion.count + sim.stress.count
    start = time.perf_counter()
    sim.advance(warmup)
    wp.synchronize_device(sim.device)
    warm = time.perf_counter() - start
    steps_before = sim.step_count()
    wp.synchronize_device(sim.device)
    start = time.perf_counter()
    sim.advance(steps)
    wp.synchronize_device(sim.device)
    wall = time.perf_counter() - start
    step = wall / max(steps, 1)
    overflow = bool(sim.overflow.numpy().any())
    fault = bool(sim.fault.numpy()[0])
    arrays = device_arrays(sim)
    row = {
        "requested": float(total), "cells": cells, "n_motion": sim.motion.count, "n_stress": sim.stress.count,
        "n_particles": n, "neighbor_search": neighbor_search, "setup_s": setup, "compile_s": sim.wall_compile,
        "warmup_steps": warmup, "warmup_s": warm, "steps": steps, "wall_s": wall, "step_s": step,
        "particle_steps_per_s": n / step if step > 0 else math.inf,
        "steps_advanced": sim.step_count() - steps_before, "time_us": sim.time_now(),
        "overflow": overflow, "fault": fault,
        "device_arrays": len(arrays), "array_bytes": array_bytes(arrays),
        "neighbor_capacity": sim.neighbor_capacities(),
    }
    row["bytes_per_particle"] = row["array_bytes"] / n
    if pool_before is not None:
        used = wp.get_mempool_used_mem_current(device) - pool_before
        row["mempool_bytes"] = int(used)
        row["mempool_bytes_per_particle"] = used / n
    row.update(neighbor_floor(sim, floor_repeats))
    row["step_over_floor"] = step / row["floor_s"]
    if compare:
        row["neighbor_search_compare"] = compare_neighbor_searches(sim, repeats=1, hop_reach=hop_reach)
    if profile:
        row["profile"] = profile_stages(sim, profile_steps)
    return row


def machine_description(device) -> str:
    d = wp.get_device(device)
    if d.is_cuda:
        return f"{d.name} ({d.alias})"
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"CPU: {cpu}, {os.cpu_count()} cores (Warp runs a CPU launch on one thread)"


def format_table(rows: list[dict]) -> str:
    head = (f"{'particles':>10} {'motion':>8} {'stress':>8} {'step [ms]':>10} {'p-steps/s':>10} {'B/particle':>10} "
            f"{'floor [ms]':>10} {'step/floor':>10} {'grid [ms]':>10} {'refresh [ms]':>12} {'equal':>6}")
    lines = [head]
    for r in rows:
        cmp_ = r.get("neighbor_search_compare", {}).get("total")
        grid = f"{1e3 * cmp_['hash_grid_s']:10.2f}" if cmp_ else f"{'-':>10}"
        refresh = f"{1e3 * cmp_['refresh_s']:12.2f}" if cmp_ else f"{'-':>12}"
        equal = f"{str(cmp_['equal']):>6}" if cmp_ else f"{'-':>6}"
        lines.append(f"{r['n_particles']:10d} {r['n_motion']:8d} {r['n_stress']:8d} {1e3 * r['step_s']:10.2f} "
                     f"{r['particle_steps_per_s']:10.3g} {r['bytes_per_particle']:10.0f} {1e3 * r['floor_s']:10.2f} "
                     f"{r['step_over_floor']:10.1f} {grid} {refresh} {equal}")
    return "\n".join(lines)


def format_profile(row: dict) -> str:
    lines = [f"profile at {row['n_particles']} particles (eager, synchronised around each stage):"]
    for p in row["profile"]:
        lines.append(f"  {p['stage']:34s} {p['ms']:10.3f} ms {p['percent']:6.1f} %")
    return "\n".join(lines)


def run_bench(sizes=None, device="cpu", steps=None, warmup=3, neighbor_search="hash_grid", profile=False,
              profile_steps=3, compare=True, hop_reach=None, output=os.path.join("runs", "bench"),
              scene_values=None, echo=True) -> dict:
    """Benchmark every size, print the table (and profiles), write ``output/bench.json``."""
    from .simulation import resolve_device

    for total in sizes or ():
        if not (16 <= total < float("inf")):
            raise ValueError(f"sizes: each size must be at least 16 particles (got {total:g})")
    if steps is not None and steps < 1:
        raise ValueError(f"steps: expected an integer >= 1 (got {steps})")
    if warmup < 0:
        raise ValueError(f"warmup: expected an integer >= 0 (got {warmup})")
    if profile_steps < 1:
        raise ValueError(f"profile-steps: expected an integer >= 1 (got {profile_steps})")
    if hop_reach is not None and not math.isfinite(hop_reach):
        raise ValueError(f"hop-reach: expected a finite number of spacings (got {hop_reach})")
    dev = resolve_device(device)
    if sizes is None:
        sizes = CUDA_SIZES if dev.is_cuda else CPU_SIZES
    if steps is None:
        steps = 100 if dev.is_cuda else 10
    report = {"benchmark": "noh_3d octant, motion + stress particles, captured steps", "device": str(dev),
              "machine": machine_description(dev), "warp": wp.__version__, "steps": steps, "warmup": warmup,
              "neighbor_search": neighbor_search, "rows": []}
    if echo:
        print(f"wsph bench on {report['machine']}, warp {wp.__version__}: {steps} timed steps after {warmup} "
              f"warm-up steps, lists by {neighbor_search}", flush=True)
    for total in sizes:
        row = bench_size(total, dev, steps, warmup, neighbor_search=neighbor_search, profile=profile,
                         profile_steps=profile_steps, compare=compare, hop_reach=hop_reach,
                         scene_values=scene_values)
        report["rows"].append(row)
        if echo:
            print(format_table([row]).splitlines()[-1] if len(report["rows"]) > 1 else format_table([row]), flush=True)
        if output:
            _write(output, report)
    if echo:
        for row in report["rows"]:
            if "profile" in row:
                print(format_profile(row))
        if output:
            print(f"wrote {os.path.join(output, 'bench.json')}")
    return report


def _write(output: str, report: dict):
    os.makedirs(output, exist_ok=True)
    path = os.path.join(output, "bench.json")
    with open(path + ".tmp", "w") as f:
        json.dump(report, f, indent=2, default=float)
    os.replace(path + ".tmp", path)


# --------------------------------------------------------------------------- wsph bench --ranks
def find_mpiexec() -> str | None:
    """``mpiexec`` beside this Python (the MPICH wheel of the ``mpi`` extra), else on PATH."""
    import shutil
    import sys

    beside = os.path.join(os.path.dirname(sys.executable), "mpiexec")
    return beside if os.access(beside, os.X_OK) else shutil.which("mpiexec")


def resolution_for(scene: str, total: float, scene_args=()) -> tuple[int, int]:
    """The ``--resolution`` of ``scene`` whose motion + stress count is closest to ``total``;
    returns (resolution, particles). Builds the scene (no kernels) at a few resolutions."""
    from .parallel.scaling import scene_particles
    from .runner import make_parser, scene_module

    module = scene_module(scene)

    def count(res):
        return scene_particles(module.build(make_parser(module).parse_args([*scene_args, "--resolution", str(res)])))

    r0 = 8
    dim = module.build(make_parser(module).parse_args([*scene_args, "--resolution", str(r0)])).dim
    guess = max(int(round(r0 * (total / count(r0)) ** (1.0 / dim))), 2)
    best = min((abs(count(r) - total), r) for r in range(max(guess - 1, 2), guess + 2))
    return best[1], count(best[1])


def rank_row(result: dict, ranks: int) -> dict:
    """One table row from a worker's JSON: the slowest rank's step, mean and max over ranks."""
    per = result["per_rank"]
    ghosts = sum(r["ghosts"] for r in per)
    slow = max(per, key=lambda r: r["step_s"])
    return {"ranks": ranks, "particles": result["particles"], "particles_per_rank": result["particles"] / ranks,
            "step_s": result["step_s"], "captured_step_s": result.get("captured_step_s"),
            "exchange_share": slow["exchange_s"] / slow["step_s"] if slow["step_s"] > 0 else 0.0, "pack_s": slow.get("pack_s"),
            "max_exchange_share": max(r["exchange_s"] / r["step_s"] for r in per),
            "ghost_fraction": ghosts / (ghosts + result["particles"]),
            "max_ghost_fraction": max(r["ghost_fraction"] for r in per),
            "bytes_per_step": max(r["bytes"] for r in per),
            "staged_bytes_per_step": max(r.get("staged", 0) for r in per),
            "bytes_per_ghost_step": sum(r["bytes"] for r in per) / ghosts if ghosts else 0.0,
            "refreshes_per_step": max(r["refreshes"] for r in per),
            "gather_share": slow["gather_s"] / slow["step_s"] if slow["step_s"] > 0 else 0.0,
            "halo_cells": result["halo_cm"] / result["spacing_cm"] if "halo_cm" in result else None,
            "dynamic_bytes_per_particle": result.get("dynamic_bytes_per_particle"),
            "per_rank": per}


def format_rank_table(rows: list[dict], scaling: str) -> str:
    head = (f"{'ranks':>5} {'particles':>9} {'per rank':>9} {'step [ms]':>10} {'efficiency':>10} "
            f"{'exchange':>8} {'ghosts':>7} {'kB/step':>8} {'B/ghost/step':>12} {'refreshes':>9}")
    lines = [head]
    for r in rows:
        eff = f"{100 * r['efficiency']:9.0f}%" if r.get("efficiency") is not None else f"{'-':>10}"
        lines.append(f"{r['ranks']:5d} {r['particles']:9d} {r['particles_per_rank']:9.0f} {1e3 * r['step_s']:10.2f} {eff} "
                     f"{100 * r['exchange_share']:7.0f}% {100 * r['ghost_fraction']:6.0f}% "
                     f"{r['bytes_per_step'] / 1e3:8.0f} {r['bytes_per_ghost_step']:12.0f} {r['refreshes_per_step']:9.0f}")
    return "\n".join(lines)


def run_rank_bench(ranks=(1, 2), scene="noh_3d", sizes=None, scaling="weak", steps=20, warmup=5,
                   timeout=600.0, scene_args=(), depth=3.0, captured=False, model_step_ms=45.88,
                   output=os.path.join("runs", "bench"), echo=True) -> dict:
    """``wsph bench --ranks``: for each size and rank count, ``mpiexec -n N python -m
    wsph.parallel.scaling`` (a subprocess with ``timeout`` [s]); a table per size and the
    weak-scaling model from the measured exchange volume. ``sizes``: particles per rank
    (weak) or in all (strong). Writes ``output/bench_ranks.json``."""
    from .parallel.scaling import format_model, format_rank_memory, weak_model

    ranks, sizes = _checked_rank_bench(ranks, scaling, steps, warmup, sizes)
    mpiexec = find_mpiexec()
    if mpiexec is None:
        raise ValueError("ranks: no mpiexec found (pip install -e '.[mpi]')")
    report = {"benchmark": f"{scene} on 1..{max(ranks)} MPI ranks, CPU", "scaling": scaling, "steps": steps,
              "warmup": warmup, "scene_args": list(scene_args), "machine": machine_description("cpu"),
              "tables": []}
    if echo:
        print(f"wsph bench --ranks {' '.join(map(str, ranks))}: {scene}, {scaling} scaling, {steps} timed steps "
              f"after {warmup}, {report['machine']}", flush=True)
    env = dict(os.environ)
    env.pop("WSPH_NO_MPI", None)
    for size in sizes:
        rows = []
        for n in ranks:
            total = size * n if scaling == "weak" else size
            resolution, count = resolution_for(scene, total, scene_args)
            start = time.perf_counter()
            options = ["--steps", str(steps), "--warmup", str(warmup), "--depth", str(depth)]
            options += ["--captured"] if captured and n == 1 else []
            result = _run_ranks(mpiexec, n, scene, options, [*scene_args, "--resolution", str(resolution)],
                                timeout, env)
            row = rank_row(result, n)
            row.update(resolution=resolution, wall_s=time.perf_counter() - start)
            rows.append(row)
        base = rows[0] if rows[0]["ranks"] == 1 else None
        for r in rows:  # weak: t1 / tN; strong: t1 / (N tN)
            r["efficiency"] = None if base is None else \
                base["step_s"] / (r["step_s"] * (1 if scaling == "weak" else r["ranks"]))
        table = {"size": size, "rows": rows}
        report["tables"].append(table)
        if echo:
            print(f"{scaling} scaling, {size:g} particles {'per rank' if scaling == 'weak' else 'in all'}:")
            print(format_rank_table(rows, scaling), flush=True)
            print(format_rank_memory(rows), flush=True)
            if base is not None and base.get("captured_step_s"):
                print(f"  (one rank, captured graph: {1e3 * base['captured_step_s']:.2f} ms per step)")
    measured = [r for t in report["tables"] for r in t["rows"] if r["ranks"] > 1 and r["bytes_per_ghost_step"] > 0]
    if measured:
        src = max(measured, key=lambda r: (r["ranks"], r["particles"]))
        report["model"] = weak_model(src["bytes_per_ghost_step"], src["refreshes_per_step"], src["halo_cells"],
                                     src["dynamic_bytes_per_particle"], step_s=1e-3 * model_step_ms)
        report["model"]["inputs"]["measured_on"] = {"ranks": src["ranks"], "particles": src["particles"]}
        if echo:
            print(f"weak-scaling model (inputs from {src['ranks']} ranks, {src['particles']} particles):")
            print(format_model(report["model"]))
    if output:
        os.makedirs(output, exist_ok=True)
        path = os.path.join(output, "bench_ranks.json")
        with open(path, "w") as f:
            json.dump(report, f, indent=2, default=float)
        if echo:
            print(f"wrote {path}")
    return report


def _checked_rank_bench(ranks, scaling, steps, warmup, sizes):
    """The rank counts and sizes of ``wsph bench --ranks``; ValueError naming a bad argument."""
    ranks = [int(n) for n in ranks]
    if not ranks or min(ranks) < 1:
        raise ValueError(f"ranks: expected rank counts >= 1 (got {ranks})")
    if scaling not in ("weak", "strong"):
        raise ValueError(f"scaling: expected 'weak' or 'strong' (got {scaling!r})")
    if steps < 1:
        raise ValueError(f"steps: expected an integer >= 1 (got {steps})")
    if warmup < 0:
        raise ValueError(f"warmup: expected an integer >= 0 (got {warmup})")
    sizes = list(sizes or ([1e4] if scaling == "weak" else [2e4]))
    for s in sizes:
        if not (16 <= s < float("inf")):
            raise ValueError(f"sizes: each size must be at least 16 particles (got {s:g})")
    return ranks, sizes


def _run_ranks(mpiexec, n, scene, options, scene_words, timeout, env) -> dict:
    """One ``mpiexec -n N python -m wsph.parallel.scaling`` run (``timeout`` [s]): its JSON result."""
    import subprocess
    import sys
    import tempfile

    what = f"ranks: {n} ranks of {scene} {' '.join(scene_words)}"
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "r.json")
        cmd = [mpiexec, "-n", str(n), sys.executable, "-m", "wsph.parallel.scaling", scene, *options,
               "--json", path, "--", *scene_words]
        try:
            done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
        except subprocess.TimeoutExpired:
            raise RuntimeError(f"{what} ran past {timeout:g} s") from None
        if done.returncode != 0 or not os.path.exists(path):
            raise RuntimeError(f"{what} failed (exit {done.returncode}): {(done.stderr or done.stdout)[-2000:]}")
        with open(path) as f:
            return json.load(f)

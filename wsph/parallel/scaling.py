"""One scaling measurement on the ranks of ``mpiexec`` (``wsph bench --ranks`` starts it), and
the weak-scaling model built on the measured exchange volume.

    mpiexec -n 2 python -m wsph.parallel.scaling noh_3d --steps 20 --warmup 5 --json out.json -- --resolution 16

One rank runs a plain :class:`wsph.simulation.Simulation`, eager (the distributed run launches
its local stages eagerly too, so the two step times compare the same launches; ``--captured``
also times one rank with the captured graph). Several ranks run a
:class:`wsph.parallel.DistributedRun`. After ``warmup`` untimed steps, ``steps`` steps are timed
(with the host check at their end: fault records, migration, the gather to rank 0). Rank 0 writes
the JSON: the step time [s] (the slowest rank's), and per rank the owned and ghost particle
counts, the seconds in ghost refreshes, in the dt reduction and in the gather, and the bytes,
messages and refreshes sent during the timed steps.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np

# --------------------------------------------------------------------------- the model
#: Link figures of the model (bandwidth per direction [B/s], latency per message [s]) and their sources.
LINKS = {
    "nvlink": {"bandwidth": 450e9, "latency": 5e-6,
               "source": "NVIDIA H100 datasheet: NVLink 4, 900 GB/s per GPU both directions (SXM); "
                         "latency assumed 5 us per GPU-aware MPI message"},
    "infiniband": {"bandwidth": 50e9, "latency": 3e-6,
                   "source": "NVIDIA ConnectX-7 / Quantum-2 NDR: 400 Gb/s = 50 GB/s per port, one port per GPU "
                             "(DGX H100); latency assumed 3 us per MPI message"},
    "pcie_pinned": {"bandwidth": 50e9, "latency": 10e-6,
                    "source": "H100 PCIe Gen5 x16: 64 GB/s per direction peak (NVIDIA datasheet); 50 GB/s assumed for "
                              "copies between device and pinned host buffers, 10 us per copy call"},
    "pcie": {"bandwidth": 25e9, "latency": 10e-6,
             "source": "H100 PCIe Gen5 x16: 64 GB/s per direction peak (NVIDIA datasheet); 25 GB/s assumed for "
                       "copies of pageable numpy buffers, 10 us per copy call"},
}

GPUS = (1, 2, 4, 8, 16, 32, 64)


def rcb_grid(ranks: int) -> tuple:
    """Ranks per axis of recursive coordinate bisection of a box made of ``ranks`` equal cubes
    (each cut halves the longest axis): 2 -> (2,1,1), 8 -> (2,2,2), 64 -> (4,4,4)."""
    grid = [1, 1, 1]
    k, axis = ranks, 0
    while k > 1:
        if k % 2:
            raise ValueError(f"model: ranks must be a power of two (got {ranks})")
        grid[axis] *= 2
        k //= 2
        axis = (axis + 1) % 3
    return tuple(grid)


def cube_ghosts(side_cells: float, halo_cells: float, ranks: int) -> float:
    """Ghost cells of the most surrounded rank: a cube of ``side_cells`` per side whose faces
    toward neighbour ranks (both on an axis with 3 ranks or more, one with 2) gain a layer of
    ``halo_cells`` (edges and corners included)."""
    faces = [min(n - 1, 2) for n in rcb_grid(ranks)]
    return float(np.prod([side_cells + f * halo_cells for f in faces]) - side_cells**3)


def weak_model(bytes_per_ghost_step: float, refreshes_per_step: float, halo_cells: float,
               dynamic_bytes_per_particle: float, step_s: float = 45.88e-3, particles_per_gpu: float = 4e6,
               cadence: int = 50, gpus_per_node: int = 8, target_halo_cells: float = 4.0,
               template_bytes_per_particle: float = 2300.0) -> dict:
    """Weak scaling of ``particles_per_gpu`` (motion + stress, one of each per lattice cell) per GPU,
    each GPU a cube of the lattice, for the present version and for a target version.

    Inputs: the measured ``bytes_per_ghost_step`` (refreshed bytes per ghost particle and step),
    ``refreshes_per_step``, the halo thickness ``halo_cells`` in lattice spacings,
    ``dynamic_bytes_per_particle`` (a particle's row, what a migration sends), the one-GPU step
    ``step_s`` [s] at that size. Returns ``{"inputs", "rows"}``; each row: GPUs, ghost fraction,
    times [s] per step and the efficiency t1 / tP of both versions.

    Present version (as built): every local stage runs over owned and ghost particles; each
    refresh packs the ghost rows on the device and copies the packed buffer device -> host ->
    device over PCIe through pinned host buffers (twice the ghost bytes per step), and sends host buffers (NVLink-speed
    peer copies are not used: host MPI within a node is taken at the PCIe figure, InfiniBand
    across nodes); at most every ``cadence`` steps a migration rebuilds the local runs, which
    sends every ghost's row again (``dynamic_bytes_per_particle`` each, at the InfiniBand
    figure). No rank gathers the global state between outputs (rank 0 does for a state file).
    Target version: halo of ``target_halo_cells``, ghost values packed on the device and sent
    by GPU-aware MPI (NVLink within a node, InfiniBand across), stages over owned particles
    only, migration of the crossing particles alone (only the dt reduction, a log2(P)-deep
    allreduce, besides the ghost sends).
    """
    cells = particles_per_gpu / 2.0
    side = cells ** (1.0 / 3.0)
    pcie, nvl, ib = LINKS["pcie"], LINKS["nvlink"], LINKS["infiniband"]
    rows = []
    for p in GPUS:
        net = nvl if p <= gpus_per_node else ib
        ghosts = 2.0 * cube_ghosts(side, halo_cells, p)
        ghosts_t = 2.0 * cube_ghosts(side, target_halo_cells, p)
        # neighbour ranks of the most surrounded rank (faces, edges and corners)
        neighbours = int(np.prod([1 + min(n - 1, 2) for n in rcb_grid(p)])) - 1
        bytes_step = ghosts * bytes_per_ghost_step
        # present
        compute = step_s * (particles_per_gpu + ghosts) / particles_per_gpu
        host_net = pcie if p <= gpus_per_node else ib  # host buffers: within a node no faster than PCIe
        pinned = LINKS["pcie_pinned"]  # the packed buffers are staged through pinned host memory
        copies = (2.0 * bytes_step / pinned["bandwidth"] + 2.0 * refreshes_per_step * pinned["latency"]) if p > 1 else 0.0
        send = (bytes_step / host_net["bandwidth"] + refreshes_per_step * neighbours * host_net["latency"]) if p > 1 else 0.0
        rebuild = (ghosts * dynamic_bytes_per_particle / ib["bandwidth"] / cadence) if p > 1 else 0.0
        reduce = math.log2(p) * net["latency"] if p > 1 else 0.0
        present = compute + copies + send + rebuild + reduce
        # target
        send_t = (ghosts_t * bytes_per_ghost_step / net["bandwidth"]
                  + refreshes_per_step * neighbours * net["latency"]) if p > 1 else 0.0
        target = step_s + send_t + reduce
        rows.append({"gpus": p, "ghost_fraction": ghosts / (ghosts + particles_per_gpu),
                     "target_ghost_fraction": ghosts_t / (ghosts_t + particles_per_gpu),
                     "neighbour_ranks": neighbours, "exchange_bytes_per_step": bytes_step,
                     "present": {"compute_s": compute, "pcie_copies_s": copies, "send_s": send, "rebuild_s": rebuild,
                                 "reduce_s": reduce, "step_s": present, "efficiency": step_s / present},
                     "target": {"send_s": send_t, "reduce_s": reduce, "step_s": target,
                                "efficiency": step_s / target},
                     "rank0_output_host_bytes": p * particles_per_gpu * template_bytes_per_particle})
    budget = step_s * (1.0 / 0.85 - 1.0)
    inputs = {"bytes_per_ghost_step": bytes_per_ghost_step, "refreshes_per_step": refreshes_per_step,
              "halo_cells": halo_cells, "target_halo_cells": target_halo_cells,
              "dynamic_bytes_per_particle": dynamic_bytes_per_particle, "step_s": step_s,
              "particles_per_gpu": particles_per_gpu, "cube_side_cells": side, "cadence": cadence,
              "gpus_per_node": gpus_per_node, "links": LINKS, "overhead_budget_85_percent_s": budget}
    return {"inputs": inputs, "rows": rows}


def format_model(model: dict) -> str:
    i = model["inputs"]
    lines = [
        f"model inputs: {i['bytes_per_ghost_step']:.0f} B per ghost and step (measured), "
        f"{i['refreshes_per_step']:.1f} refreshes per step (measured), halo {i['halo_cells']:.1f} spacings "
        f"(target {i['target_halo_cells']:.1f}), {i['dynamic_bytes_per_particle']:.0f} B per ghost sent again at a "
        f"rebuild, at most every {i['cadence']} steps, one-GPU step {1e3 * i['step_s']:.2f} ms at "
        f"{i['particles_per_gpu']:.3g} particles per GPU (a cube of {i['cube_side_cells']:.0f} cells a side), "
        f"{i['gpus_per_node']} GPUs per node",
        "links: " + "; ".join(f"{k} {v['bandwidth'] / 1e9:.0f} GB/s, {1e6 * v['latency']:.0f} us" for k, v in i["links"].items()),
        f"85% needs at most {1e3 * i['overhead_budget_85_percent_s']:.2f} ms per step of exchange and ghost work",
        f"{'GPUs':>5} {'ghosts':>7} {'MB/step':>8} | {'present: ghost work':>19} {'pcie':>7} {'send':>7} "
        f"{'rebuild':>7} {'step':>7} {'eff':>5} | {'target: ghosts':>14} {'send':>7} {'step':>7} {'eff':>5}",
    ]
    for r in model["rows"]:
        a, b = r["present"], r["target"]
        lines.append(
            f"{r['gpus']:5d} {100 * r['ghost_fraction']:6.1f}% {r['exchange_bytes_per_step'] / 1e6:8.0f} | "
            f"{1e3 * (a['compute_s'] - i['step_s']):16.2f} ms {1e3 * a['pcie_copies_s']:7.2f} {1e3 * a['send_s']:7.2f} "
            f"{1e3 * a['rebuild_s']:7.2f} {1e3 * a['step_s']:7.2f} {100 * a['efficiency']:4.0f}% | "
            f"{100 * r['target_ghost_fraction']:13.1f}% {1e3 * b['send_s']:7.2f} {1e3 * b['step_s']:7.2f} "
            f"{100 * b['efficiency']:4.0f}%")
    last = model["rows"][-1]
    lines.append(f"at {last['gpus']} GPUs rank 0 gathers {last['rank0_output_host_bytes'] / 1e9:.0f} GB on its host "
                 f"for a state file (the other ranks hold only their own particles)")
    return "\n".join(lines)


# --------------------------------------------------------------------------- the measurement
def format_rank_memory(rows: list[dict]) -> str:
    """Per rank of each row: owned + ghost particles, the local run's arrays, the global
    template and the peak resident set [MB]."""
    lines = ["memory per rank [MB]: owned+ghosts: local run / template / peak RSS"]
    for r in rows:
        parts = [f"{p['owned']}+{p['ghosts']}: {p['memory']['local_run'] / 1e6:.1f} / "
                 f"{p['memory']['template'] / 1e6:.1f} / {p['memory']['peak_rss'] / 1e6:.0f}"
                 for p in r["per_rank"] if "memory" in p]
        lines.append(f"  {r['ranks']} ranks: " + "; ".join(parts))
    return "\n".join(lines)


def scene_particles(scene) -> int:
    """Motion + stress particles of a built scene (all bodies)."""
    return int(sum(b.lattice.n_motion + b.lattice.n_stress for b in scene.bodies))


def dynamic_bytes_per_particle(run) -> float:
    """Bytes per particle of the per-particle arrays that move with a particle (the state a
    migration or a gather sends; a DistributedRun, any rank)."""
    from .local import resolve

    total = 0
    for path, s in run.dynamic:
        arr = resolve(run.local, path)
        total += arr.numpy().nbytes
    return total / max(run.local.motion.count + run.local.stress.count, 1)


def _time_one_rank(scene, name: str, steps: int, warmup: int, captured_too: bool) -> dict:
    """Step time of one rank (eager, and captured with ``captured_too``), in the per-rank layout."""
    import resource

    import warp as wp

    from ..memory import device_array_bytes
    from ..simulation import Simulation

    timings = {}
    for captured in ([False, True] if captured_too else [False]):
        sim = Simulation(scene, device="cpu", capture=captured, cadence=max(steps, warmup, 1))
        sim.advance(warmup)
        wp.synchronize_device(sim.device)
        start = time.perf_counter()
        sim.advance(steps)
        wp.synchronize_device(sim.device)
        timings["captured" if captured else "eager"] = (time.perf_counter() - start) / steps
        if sim.fault.numpy()[0] or sim.overflow.numpy().any():
            raise RuntimeError(f"{name}: fault or list overflow in the timed steps")
    n = sim.motion.count + sim.stress.count
    memory = {"local_run": device_array_bytes(sim), "template": 0, "exchange_buffers": 0,
              "peak_rss": int(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss) * 1024}
    return dict(step_s=timings["eager"], captured_step_s=timings.get("captured"), particles=n,
                per_rank=[{"rank": 0, "owned": n, "ghosts": 0, "ghost_fraction": 0.0, "step_s": timings["eager"],
                           "exchange_s": 0.0, "reduce_s": 0.0, "gather_s": 0.0, "bytes": 0, "staged": 0,
                           "messages": 0, "refreshes": 0, "memory": memory}])


def _time_ranks(scene, comm, steps: int, warmup: int, depth: float):
    """Step time and exchange figures per rank of a distributed run (every rank returns the
    gathered table; rank 0 writes it)."""
    from .run import DistributedRun

    run = DistributedRun(scene, comm, device="cpu", depth=depth, cadence=max(steps, warmup, 1))
    if warmup:
        run.run_steps(warmup)
    before = dict(run.exchange_totals(), **{k: run.seconds[k] for k in ("reduce", "gather")})
    comm.Barrier()
    start = time.perf_counter()
    run.run_steps(steps)
    wall = time.perf_counter() - start
    after = dict(run.exchange_totals(), **{k: run.seconds[k] for k in ("reduce", "gather")})
    counts = run.plan.counts()

    def rate(key):
        return (after[key] - before[key]) / steps

    mine = {"rank": run.rank, "owned": counts["owned"], "ghosts": counts["ghosts"],
            "ghost_fraction": counts["ghost_fraction"], "step_s": wall / steps,
            "exchange_s": rate("seconds"), "pack_s": rate("pack_seconds"), "reduce_s": rate("reduce"),
            "gather_s": rate("gather"), "bytes": rate("bytes"), "staged": rate("staged"),
            "messages": rate("messages"), "refreshes": rate("refreshes"),
            "rebuilds": run.rebuilds, "neighbour_ranks": len(run.plan.neighbours), "memory": run.memory()}
    per_rank = comm.allgather(mine)
    return run, dict(step_s=max(r["step_s"] for r in per_rank), particles=sum(run.counts.values()),
                     per_rank=per_rank, halo_cm=run.halo, depth=run.depth, reach_cm=run.reach,
                     spacing_cm=run.facts["spacing"], dynamic_bytes_per_particle=dynamic_bytes_per_particle(run))


def main(argv=None) -> int:
    from .compare import split_scene_flags

    argv, scene_argv = split_scene_flags(argv)
    parser = argparse.ArgumentParser(prog="python -m wsph.parallel.scaling")
    parser.add_argument("scene")
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--warmup", type=int, default=5)
    parser.add_argument("--depth", type=float, default=3.0)
    parser.add_argument("--captured", action="store_true", help="one rank: also time the captured graph")
    parser.add_argument("--json", required=True)
    args = parser.parse_args(argv)

    from ..runner import make_parser, scene_module, with_method_flags
    from .run import world

    module = scene_module(args.scene)
    scene_args = make_parser(module).parse_args(scene_argv)
    scene = with_method_flags(module.build(scene_args), scene_args)
    comm = world()
    steps, warmup = int(args.steps), int(args.warmup)
    out = {"scene": args.scene, "flags": scene_argv, "steps": steps, "warmup": warmup,
           "ranks": 1 if comm is None else comm.Get_size()}
    if comm is None:
        out.update(_time_one_rank(scene, args.scene, steps, warmup, args.captured))
    else:
        run, table = _time_ranks(scene, comm, steps, warmup, args.depth)
        out.update(table)
        if run.rank != 0:
            return 0
    with open(args.json, "w") as f:
        json.dump(out, f, indent=2, default=float)
    return 0


if __name__ == "__main__":
    sys.exit(main())

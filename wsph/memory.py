"""Memory before allocation: how many bytes a run will hold on its device, and how many are free.

The estimate is the scene's own stages measured on a *probe*: the same scene (same flags, so
the same stages, materials and boundary conditions) at a small resolution, built on the CPU.
Every device array of the probe is sorted by what it scales with:

* per-particle arrays (first dimension = motion or stress count): bytes per motion particle
  and bytes per stress particle;
* neighbour lists (query count x capacity int32, with their copies): bytes per list entry,
  with the probe's capacity (the capacity depends on the lattice and the support radius, not
  on the resolution);
* the rest (transposed lists, whose length is the number of list entries; a few fixed-size
  arrays): scaled with the particle count.

``estimate = B_m n_m + B_s n_s + sum_lists 4 C_l n_l (copies) + rest * n / n_probe``, with
the target's particle counts from the scene's ``particle_counts(args)`` (no lattice built).
Warp's hash grids live outside ``wp.array`` and are not counted (they hold a few ints per
grid cell).
"""

from __future__ import annotations

import argparse
import copy
import math
import os
import time

#: probe sizes by the scene's ``--resolution`` (cells per side in 2D/3D, particles in 1D)
PROBE_RESOLUTION = {1: 100, 2: 12, 3: 6}


def named_device_arrays(sim) -> dict:
    """Every device array ``sim`` holds, by name: the registered fields by their registry name
    (:meth:`wsph.simulation.Simulation.named_arrays`; a neighbour relation as ``NAME[0]``,
    ``NAME[1]``), then the stages' own work arrays (partial sums, sort keys, grid cells), which
    are not fields, as ``"<index>:<stage name>.<attribute>"``. Each array once."""
    out, seen = {}, set()
    for name, value in sim.named_arrays().items():
        parts = value if isinstance(value, tuple) else (value,)
        for k, arr in enumerate(parts):
            if hasattr(arr, "ptr") and id(arr) not in seen:
                seen.add(id(arr))
                out[name if len(parts) == 1 else f"{name}[{k}]"] = arr
    for index, stage in enumerate(sim.graph.stages):
        _walk(stage, f"{index}:{stage.name}", out, seen, 0)
    return out


def _walk(obj, path: str, out: dict, seen: set, depth: int):
    """Arrays under ``obj`` (wsph objects, dicts, lists) into ``out`` by attribute path; other
    stages and the particle sets are not entered (their arrays are named where they live)."""
    import warp as wp

    from .stages import Stage
    from .state import ParticleSet

    if depth > 0 and isinstance(obj, (Stage, ParticleSet)):
        return
    if isinstance(obj, wp.array):
        if id(obj) not in seen:
            seen.add(id(obj))
            out[path] = obj
        return
    if depth > 8 or id(obj) in seen:
        return
    seen.add(id(obj))
    if isinstance(obj, dict):
        items = [(str(k), v) for k, v in obj.items()]
    elif isinstance(obj, (list, tuple)):
        items = [(str(i), v) for i, v in enumerate(obj)]
    elif hasattr(obj, "__dict__") and type(obj).__module__.startswith("wsph"):
        items = list(vars(obj).items())
    else:
        return
    for key, value in items:
        _walk(value, f"{path}.{key}", out, seen, depth + 1)


def device_arrays(sim) -> dict:
    """Every ``wp.array`` reachable from ``sim`` through wsph objects, dicts, lists: {id: array}."""
    import warp as wp

    out, seen = {}, set()

    def walk(obj, depth):
        if id(obj) in seen or depth > 8:
            return
        seen.add(id(obj))
        if isinstance(obj, wp.array):
            out[id(obj)] = obj
        elif isinstance(obj, dict):
            for v in obj.values():
                walk(v, depth + 1)
        elif isinstance(obj, (list, tuple)):
            for v in obj:
                walk(v, depth + 1)
        elif hasattr(obj, "__dict__") and type(obj).__module__.startswith("wsph"):
            for v in vars(obj).values():
                walk(v, depth + 1)

    walk(sim, 0)
    return out


def device_array_bytes(sim) -> int:
    """Bytes of every device array the run holds (the measured side of the estimate)."""
    return int(sum(a.capacity for a in device_arrays(sim).values()))


def particle_counts(module, args) -> tuple[int, int]:
    """(motion, stress) particle counts of the scene for ``args``: the scene's own
    ``particle_counts(args)`` when it has one (nothing built), else from its lattices."""
    if hasattr(module, "particle_counts"):
        return tuple(int(n) for n in module.particle_counts(args))
    scene = module.build(copy.copy(args))
    return (sum(len(b.lattice.motion_positions) for b in scene.bodies),
            sum(len(b.lattice.stress_positions) for b in scene.bodies))


#: a scene this small is its own probe
PROBE_PARTICLES = 5000


def probe_args(module, args):
    """``args`` at the probe resolution (or ``args`` itself when the scene is already small)."""
    probe = copy.copy(args)
    dim = getattr(module, "DIM", 1)
    size = getattr(module, "PROBE_RESOLUTION", PROBE_RESOLUTION.get(dim, 100))
    if hasattr(probe, "resolution") and sum(particle_counts(module, args)) > PROBE_PARTICLES:
        probe.resolution = size
    probe.t_end = None
    probe.snapshots = ()
    probe.restart = None
    return probe


class Probe:
    """Bytes per particle and per list entry of one scene's stages, measured on a small copy."""

    def __init__(self, module, args, steps: int = 0):
        from .simulation import Simulation

        pa = probe_args(module, args)
        scene = module.build(pa)
        sim = Simulation(scene, device="cpu", capture=bool(steps), cadence=1, progress=False)
        self.n_motion, self.n_stress = sim.motion.count, sim.stress.count
        self.stages = sim.graph.names()
        self.modules = len(sim.graph.modules())
        lists = {id(l.neighbors): l for l in sim._all_lists()}
        list_arrays = {}
        for l in sim._all_lists():  # every array shaped like the list (the refresh keeps a copy)
            list_arrays[l.name] = [a for a in device_arrays(l).values() if a.ndim == 2 and a.shape == l.neighbors.shape]
        in_lists = {id(a) for arrs in list_arrays.values() for a in arrs}
        self.motion_bytes = self.stress_bytes = self.rest_bytes = 0
        for key, a in device_arrays(sim).items():
            if key in in_lists or key in lists:
                continue
            if a.shape[0] == self.n_motion and self.n_motion != self.n_stress:
                self.motion_bytes += a.capacity
            elif a.shape[0] == self.n_stress:
                self.stress_bytes += a.capacity
            else:
                self.rest_bytes += a.capacity
        self.lists = {}  # name -> (query set "motion"/"stress", capacity, copies)
        for l in sim._all_lists():
            query = "stress" if l.query.count == self.n_stress else "motion"
            self.lists[l.name] = (query, l.capacity, len(list_arrays[l.name]))
        self.measured = device_array_bytes(sim)
        self.step_wall = self.dt = None
        if steps:
            t0 = time.perf_counter()
            sim.advance(steps)
            self.step_wall = (time.perf_counter() - t0) / steps
            self.dt = sim.time_now() / steps
            self.probe_t_end = scene.t_end
        self.dim = scene.dim

    def bytes_for(self, n_motion: int, n_stress: int) -> int:
        total = self.motion_bytes / self.n_motion * n_motion + self.stress_bytes / self.n_stress * n_stress
        for query, capacity, copies in self.lists.values():
            total += 4 * capacity * copies * (n_stress if query == "stress" else n_motion)
        total += self.rest_bytes * (n_motion + n_stress) / (self.n_motion + self.n_stress)
        return int(total)


def free_bytes(device: str) -> tuple[int | None, str]:
    """(free bytes, where the number comes from) for a Warp device name; None if unknown."""
    if str(device).startswith("cuda"):
        import warp as wp

        try:
            d = wp.get_device("cuda:0" if device == "cuda" else device)
            return int(d.free_memory), f"free memory of {d.alias}"
        except Exception:  # an absent device is reported by the run itself
            return None, "unknown"
    limits = []
    try:
        with open("/proc/meminfo") as f:
            info = {line.split(":")[0]: int(line.split()[1]) * 1024 for line in f}
        limits.append((info["MemAvailable"], "available host memory"))
    except (OSError, KeyError, ValueError):
        pass
    try:
        with open("/sys/fs/cgroup/memory.max") as f:
            cap = f.read().strip()
        if cap != "max":
            with open("/sys/fs/cgroup/memory.current") as f:
                used = int(f.read().strip())
            limits.append((int(cap) - used, "memory left under the cgroup limit"))
    except (OSError, ValueError):
        pass
    try:
        import resource

        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
        if soft != resource.RLIM_INFINITY:
            with open("/proc/self/statm") as f:
                used = int(f.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
            limits.append((soft - used, "address space left under the process limit (ulimit -v)"))
    except (OSError, ValueError, ImportError):
        pass
    if not limits:
        return None, "unknown"
    return min(limits)


def largest_resolution(module, args, probe: Probe, budget: int) -> int | None:
    """The largest ``--resolution`` whose estimate fits ``budget`` bytes (None: no such flag)."""
    if not hasattr(args, "resolution") or not hasattr(module, "particle_counts"):
        return None

    def fits(n):
        a = copy.copy(args)
        a.resolution = n
        return probe.bytes_for(*module.particle_counts(a)) <= budget

    lo = 1
    hi = max(int(getattr(args, "resolution", None) or 2), 2)
    if not fits(lo):
        return None
    while fits(hi):
        lo, hi = hi, hi * 2
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if fits(mid) else (lo, mid)
    return lo


def human(n: float) -> str:
    for unit in ("B", "KB", "MB", "GB", "TB", "PB"):
        if abs(n) < 1024 or unit == "PB":
            return f"{n:.3g} {unit}" if unit != "B" else f"{int(n)} B"
        n /= 1024.0
    return f"{n:.3g} PB"  # pragma: no cover


#: without a probe, a bound no scene exceeds (bytes per particle, measured up to ~2.7 kB in 3D)
UPPER_BYTES_PER_PARTICLE = 16384


class OutOfMemory(ValueError):
    """The estimate does not fit the free memory; the message gives both and the largest
    resolution that fits."""


def check_fits(module, args, device: str, say=None) -> dict | None:
    """Raise :class:`OutOfMemory` when the run's estimate exceeds the device's free memory.

    Cheap for ordinary runs: the probe is built only when the particle count times
    :data:`UPPER_BYTES_PER_PARTICLE` comes within half the free memory.
    """
    n_motion, n_stress = particle_counts(module, args)
    free, source = free_bytes(device)
    if free is None or (n_motion + n_stress) * UPPER_BYTES_PER_PARTICLE < 0.5 * free:
        return None
    probe = Probe(module, args)
    need = probe.bytes_for(n_motion, n_stress)
    if need <= free:
        return {"estimate_bytes": need, "free_bytes": free}
    largest = largest_resolution(module, args, probe, free)
    hint = f"; the largest --resolution that fits is {largest}" if largest else ""
    raise OutOfMemory(f"memory: {n_motion + n_stress} particles need about {human(need)} on {device}, "
                      f"{human(free)} free ({source}){hint}")


def dry_run(module, args, device: str) -> dict:
    """Particle counts, stages, memory and an estimated run time, without running."""
    n_motion, n_stress = particle_counts(module, args)
    probe = Probe(module, args, steps=5)
    need = probe.bytes_for(n_motion, n_stress)
    free, source = free_bytes(device)
    n, n_probe = n_motion + n_stress, probe.n_motion + probe.n_stress
    # dt scales with the spacing: (n_probe / n)^(1/dim); the wall time of a step with n
    refine = (n / n_probe) ** (1.0 / probe.dim)
    t_end = args.t_end if getattr(args, "t_end", None) is not None else probe.probe_t_end
    steps = t_end / max(probe.dt, 1e-300) * refine if probe.dt else math.nan
    # the probe replays captured steps, as the run does; a step costs about n times the probe
    seconds = steps * probe.step_wall * n / n_probe
    return {"n_motion": n_motion, "n_stress": n_stress, "stages": probe.stages, "modules": probe.modules,
            "estimate_bytes": need, "free_bytes": free, "free_source": source, "steps_estimate": steps,
            "run_seconds_estimate": seconds, "probe_particles": n_probe, "t_end": t_end}

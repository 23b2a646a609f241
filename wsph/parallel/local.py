"""One rank's Simulation on its owned + ghost particles, and the per-particle arrays it holds.

Every per-particle array of a run (particle sets, stage-owned arrays, the energy budget) is
found by walking the same paths in every run (:func:`catalogue`: computed once, on rank 0's
Simulation of the whole scene), so a particle's state is its *row* of every such array and
moves between ranks by index: :func:`rows_of` reads rows, :func:`build_from_rows` builds a
local run from them.

Index-valued arrays (a particle's partner along the surface or the contact ring) travel in
global numbering and are renumbered into the local set (:data:`INDEX_VALUED`); a partner that
is not held locally becomes -1 (surface polylines: "no partner") or the particle itself
(contact rings). Such particles sit at the outer edge of the halo, where no owned particle
reads them.
"""

from __future__ import annotations

import copy

import numpy as np
import warp as wp

#: per-particle arrays holding particle indices of the same set: name -> value for "not held"
INDEX_VALUED = {"surface_prev": "none", "surface_next": "none", "loop_prev": "self", "loop_next": "self",
                "partner": None}
#: arrays that no stage writes (set-up data): copied once into a local run, never exchanged
STATIC = {"body", "fixed_mask", "fixed_velocity", "shear_free_mask", "free_surface", "boundary", "radius_scale",
          "contact_surface", "stress_open", "motion_flag", "stress_flag", "rest_lengths"}


def _is_array(value) -> bool:
    return isinstance(value, wp.array)


def _walk(obj, path, counts, out, seen, depth=0):
    """Collect (path, set) of the per-particle arrays under ``obj`` (see :func:`catalogue`)."""
    from ..state import MotionParticles, StressParticles

    for name, value in list(vars(obj).items()):
        if name in ("ctx", "sim") or isinstance(value, (MotionParticles, StressParticles)):
            continue
        _visit(value, path + (name,), counts, out, seen, depth)


def _visit(value, path, counts, out, seen, depth):
    if _is_array(value):
        # contact partners are rewritten every step, in local numbering: never moved between runs
        if id(value) in seen or value.ndim < 1 or path[-1] == "partner":
            return
        n = value.shape[0]
        sets = [s for s, c in counts.items() if c == n]
        if len(sets) == 2:
            raise NotImplementedError("the distributed run needs different motion and stress particle counts "
                                      f"(both are {n}): it tells the arrays of the two sets apart by length")
        if sets:
            seen.add(id(value))
            out.append((path, sets[0]))
    elif isinstance(value, (list, tuple)) and depth < 3:
        for i, item in enumerate(value):
            _visit(item, path + (i,), counts, out, seen, depth + 1)
    elif type(value).__name__ == "PairQuery":
        _walk(value, path, counts, out, seen, depth + 1)


def catalogue(sim) -> list[tuple[tuple, str]]:
    """Every per-particle array of ``sim``: a list of (path, set) with set "motion" or "stress".

    Paths start at ``("motion",)``, ``("stress",)``, ``("budget",)`` or ``("stage", i)`` (the
    i-th stage of the step graph) and continue with attribute names and list indices. The
    neighbour lists and their transposes are left out: they are rebuilt every step.
    """
    from .. import stages as st

    counts = {"motion": sim.motion.count, "stress": sim.stress.count}
    out, seen = [], set()
    for s in ("motion", "stress"):
        for name, value in vars(getattr(sim, s)).items():
            if _is_array(value) and value.shape[0] == counts[s] and id(value) not in seen:
                seen.add(id(value))
                out.append(((s, name), s))
    _walk(sim.budget, ("budget",), counts, out, seen)
    skip = tuple(c for c in (getattr(st, "NeighborSearch", None), getattr(st, "TransposeLists", None),
                             getattr(st, "CellGridBuilder", None)) if c is not None)
    for i, stage in enumerate(sim.graph.stages):
        if isinstance(stage, skip):
            continue
        _walk(stage, ("stage", i), counts, out, seen)
    return out


def resolve(sim, path):
    """The array at ``path`` (from :func:`catalogue`) in ``sim``."""
    head = path[0]
    if head == "stage":
        obj, rest = sim.graph.stages[path[1]], path[2:]
    else:
        obj, rest = getattr(sim, head), path[1:]
    for key in rest:
        obj = obj[key] if isinstance(key, int) else getattr(obj, key)
    return obj


def _local_scene(scene, stress_local: np.ndarray, stress_ranges_global):
    """A shallow copy of ``scene`` whose lattices' ``boundary_loops`` (body-relative stress
    indices) are renumbered into the local set, so stage constructors that walk the loops
    (contact rings) index the local arrays. Loop members not held locally are dropped."""
    local_scene = copy.copy(scene)
    bodies = []
    for b, body in enumerate(scene.bodies):
        loops = getattr(body.lattice, "boundary_loops", None)
        if not loops:
            bodies.append(body)
            continue
        start, end = stress_ranges_global[b]
        held = stress_local[(stress_local >= start) & (stress_local < end)] - start
        local_of = np.full(end - start, -1, dtype=np.int64)
        local_of[held] = np.arange(len(held))
        new_loops = []
        for loop in loops:
            mapped = local_of[np.asarray(loop, dtype=np.int64)]
            new_loops.append(mapped[mapped >= 0])
        lattice = copy.copy(body.lattice)
        try:
            lattice.boundary_loops = new_loops
        except AttributeError:  # pragma: no cover - a property without a setter
            object.__setattr__(lattice, "boundary_loops", new_loops)
        body = copy.copy(body)
        body.lattice = lattice
        bodies.append(body)
    local_scene.bodies = bodies
    return local_scene


_CATALOGUES = {}


def template_catalogue(template):
    key = id(template)
    if key not in _CATALOGUES:
        _CATALOGUES.clear()
        _CATALOGUES[key] = catalogue(template)
    return _CATALOGUES[key]


# --------------------------------------------------------------------------- local runs from rows
def global_facts(template) -> dict:
    """What every rank needs of the whole scene to build its local run, small and picklable
    (rank 0 computes it from its template and broadcasts it): the per-particle arrays
    (catalogue paths with their Warp dtype and trailing shape), the particle counts, body
    ranges, allocated fields and flags of both sets, and the body keep-out radius."""
    from .plan import search_reach

    entries = template_catalogue(template)
    layout = {}
    for path, s in entries:
        arr = resolve(template, path)
        layout[path] = (arr.dtype, tuple(arr.shape[1:]))
    sets = {}
    for s in ("motion", "stress"):
        ps = getattr(template, s)
        sets[s] = {"type": type(ps), "count": ps.count, "ranges": [tuple(r) for r in ps.ranges],
                   "allocated": list(getattr(ps, "allocated", [])),
                   "flags": {k: v for k, v in vars(ps).items() if isinstance(v, bool)}}
    keep_out = getattr(template, "body_keep_out", None)
    return {"entries": entries, "layout": layout, "sets": sets,
            "keep_out_radius": None if keep_out is None else float(keep_out.radius),
            "reach": search_reach(template), "spacing": float(np.max(template.stress.spacing.numpy())),
            "cadence": template.cadence, "neighbor_search": template.neighbor_search,
            "integration_correction": bool(template.scene.integration_correction)}


def to_global(values: np.ndarray, name: str, ids: np.ndarray) -> np.ndarray:
    """Local partner indices (into the rows ``ids``) -> global ones; -1 stays -1."""
    return np.where(values >= 0, ids[np.clip(values, 0, None)], -1).astype(values.dtype)


def to_local(values: np.ndarray, name: str, ids: np.ndarray) -> np.ndarray:
    """Global partner indices -> indices into the sorted rows ``ids``; a partner not held
    becomes -1 or the particle itself (:data:`INDEX_VALUED`)."""
    if len(ids):
        at = np.clip(np.searchsorted(ids, values), 0, len(ids) - 1)
        found = (values >= 0) & (ids[at] == values)
    else:
        at, found = np.zeros(values.shape, dtype=np.int64), np.zeros(values.shape, dtype=bool)
    out = np.where(found, at, -1).astype(values.dtype)
    if INDEX_VALUED[name] == "self":
        missing = out < 0
        out[missing] = np.flatnonzero(missing).astype(values.dtype)
    return out


def rows_of(sim, entries, rows: dict, ids: dict, names=None) -> dict:
    """Host copies of the rows ``rows[s]`` (local indices of ``sim``'s sets) of the arrays
    ``entries`` (catalogue paths; with ``names``, only those whose name is in it), partner
    indices made global through ``ids[s]`` (the global index of each local particle)."""
    from .exchange import packed_rows

    out = {}
    for path, s in entries:
        name = _name(path)
        if names is not None and name not in names:
            continue
        arr = resolve(sim, path)
        # on a GPU only the rows cross to the host (gathered on the device first)
        values = arr.numpy()[rows[s]] if arr.device.is_cpu else packed_rows(arr, rows[s])
        if name in INDEX_VALUED:
            values = to_global(values, name, ids[s])
        out[path] = values
    return out


def _name(path) -> str:
    for key in reversed(path):
        if isinstance(key, str):
            return key
    return ""


def particles_from_rows(facts: dict, s: str, ids: np.ndarray, rows: dict, device):
    """A particle set of kind ``s`` holding the particles ``ids`` (sorted global indices) with
    the values ``rows`` (path -> array in the order of ``ids``, partners in global numbering)
    on ``device``; ``count``, body ``ranges`` recomputed, the flags the global set's."""
    info = facts["sets"][s]
    out = info["type"].__new__(info["type"])
    out.count = len(ids)
    out.allocated = list(info["allocated"])
    for path, set_ in facts["entries"]:
        if path[0] != s or len(path) != 2:
            continue
        name = path[1]
        dtype = facts["layout"][path][0]
        values = rows[path]
        if name in INDEX_VALUED:
            values = to_local(values, name, ids)
        setattr(out, name, wp.array(values, dtype=dtype, device=device))
    body = rows[(s, "body")]
    out.ranges = []
    for b in range(len(info["ranges"])):
        where = np.flatnonzero(body == b)
        start = int(where[0]) if len(where) else (out.ranges[-1][1] if out.ranges else 0)
        out.ranges.append((start, start + len(where)))
    if hasattr(out, "_flags"):
        out._flags()
    for key, value in info["flags"].items():  # the global flags: the same stages on every rank
        setattr(out, key, value)
    return out


def build_from_rows(scene, facts: dict, ids: dict, rows: dict, clock: np.ndarray, steps: np.ndarray, device,
                    neighbor_capacity=None):
    """The local Simulation of the particles ``ids`` ({set: sorted global indices}) with the
    values ``rows`` (every catalogue path -> rows in the order of ``ids``, partners global),
    at ``clock`` and ``steps`` (host copies of the run's clock and step counter). Built eagerly;
    every per-particle array (particle sets, stage arrays, energy budget) is set from ``rows``
    after construction, so the local run continues the global one."""
    from .. import simulation as simmod
    from ..context import FAULT_START

    if facts["integration_correction"]:
        raise NotImplementedError("integration_correction: its conjugate-gradient solve reduces over all "
                                  "particles inside the step; not yet distributed")
    motion = particles_from_rows(facts, "motion", ids["motion"], rows, device)
    stress = particles_from_rows(facts, "stress", ids["stress"], rows, device)
    local_scene = _local_scene(scene, ids["stress"], facts["sets"]["stress"]["ranges"])
    sim = simmod.Simulation(local_scene, particles=(motion, stress), device=device, capture=False,
                            cadence=facts["cadence"], neighbor_search=facts["neighbor_search"],
                            neighbor_capacity=neighbor_capacity)
    sim.scene = scene  # reports and file attributes name the real scene
    keep_out = getattr(sim, "body_keep_out", None)
    if keep_out is not None:  # its radius is set from the largest spacing: the global one
        keep_out.radius = facts["keep_out_radius"]
    for path, s in facts["entries"]:
        values = rows[path]
        if _name(path) in INDEX_VALUED:
            values = to_local(values, _name(path), ids[s])
        resolve(sim, path).assign(values)
    sim.clock.assign(clock)
    sim.steps.assign(steps)
    sim.fault.assign(np.array(FAULT_START, dtype=np.int32))
    sim.fault_time.zero_()
    sim.overflow.zero_()
    sim._rebuild_lists()
    sim._keep_good_state()
    return sim

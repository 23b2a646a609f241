"""Which arrays each stage launches on: a dry run of the stages with Warp's launch calls
recorded instead of executed.

A stage only enqueues work (no host reads, no allocation), so calling its ``launch`` with
``wp.launch``, ``wp.copy``, ``wp.utils.radix_sort_pairs`` and the arrays' ``zero_``/``fill_``
replaced by recorders lists every array it reads or writes, without changing any value. The
distributed run refreshes a ghost array before a stage only when that stage touches it and
some stage touched it since its last refresh (a read and a write look alike here, so this is
conservative: it never misses a refresh, it may send one that a write-only use did not need).
Where stages declare ``reads`` / ``writes`` (the declared step), those can replace it.
"""

from __future__ import annotations

import contextlib

import warp as wp


def _arrays_in(values, found: set, depth: int = 0):
    for value in values:
        if isinstance(value, wp.array):
            found.add(id(value))
        elif isinstance(value, (list, tuple)):
            _arrays_in(value, found, depth)
        # Warp struct instances are not entered: a struct view of a particle set carries all of
        # its arrays whatever the kernel reads, so there the declarations alone decide


@contextlib.contextmanager
def _recording(found: set):
    saved = (wp.launch, wp.copy, wp.utils.radix_sort_pairs, wp.array.zero_, wp.array.fill_)

    def launch(kernel, dim=None, inputs=(), outputs=(), *args, **kwargs):
        _arrays_in(list(inputs or ()) + list(outputs or ()), found)

    def copy(dest, src, *args, **kwargs):
        _arrays_in([dest, src], found)

    def sort(keys, values, *args, **kwargs):
        _arrays_in([keys, values], found)

    def zero_(self):
        found.add(id(self))

    def fill_(self, value):
        found.add(id(self))

    wp.launch, wp.copy, wp.utils.radix_sort_pairs = launch, copy, sort
    wp.array.zero_, wp.array.fill_ = zero_, fill_
    try:
        yield
    finally:
        wp.launch, wp.copy, wp.utils.radix_sort_pairs, wp.array.zero_, wp.array.fill_ = saved


def touched_by_stage(stages) -> list[set]:
    """For each stage, the ``id`` of every array its ``launch`` passes to Warp (a dry run)."""
    out = []
    for stage in stages:
        found = set()
        with _recording(found):
            stage.launch()
        out.append(found)
    return out


def _named_arrays(sim) -> dict:
    """Field name -> ids of the arrays behind it (particle sets, energy budget, and what each
    stage publishes through ``fields()``)."""
    names = {}
    for group in ("motion", "stress", "budget"):
        for attr, value in vars(getattr(sim, group)).items():
            if isinstance(value, wp.array):
                names[f"{group}.{attr}"] = {id(value)}
    for stage in sim.graph.stages:
        published = getattr(stage, "fields", None)
        if published is None:
            continue
        for name, value in published().items():
            found = set()
            _arrays_in([value], found)
            names.setdefault(name, set()).update(found)
    return names


def _own_arrays(stage) -> set:
    found = set()
    _arrays_in([v for v in vars(stage).values() if isinstance(v, (wp.array, list, tuple))], found)
    return found


def stage_access(sim, tracked_ids: set) -> tuple[list[set], list[set], int]:
    """Per stage of ``sim``: (ids read, ids written) among ``tracked_ids``, from the declared
    ``reads`` / ``writes`` (wsph.stages.base.Stage). A stage that passes Warp a tracked array
    its declarations do not name (the dry run of :func:`touched_by_stage` says), other than
    its own unpublished scratch arrays, counts every array it touches as read and written.
    Returns (reads, writes, number of stages that fell back)."""
    names = _named_arrays(sim)
    published = set().union(*names.values()) if names else set()
    touched = touched_by_stage(sim.graph.stages)
    reads, writes, fallbacks = [], [], 0
    for stage, found in zip(sim.graph.stages, touched):
        declared_r = set().union(*(names.get(n, set()) for n in getattr(stage, "reads", ()))) & tracked_ids
        declared_w = set().union(*(names.get(n, set()) for n in getattr(stage, "writes", ()))) & tracked_ids
        # a stage's own arrays that no field name publishes are its scratch (written before
        # they are read within its launch); nobody else reads them
        used = (found - (_own_arrays(stage) - published)) & tracked_ids
        if used - (declared_r | declared_w):
            fallbacks += 1
            declared_r = declared_w = used
        reads.append(declared_r)
        writes.append(declared_w)
    return reads, writes, fallbacks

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


def _arrays_in(values, found: set):
    for value in values:
        if isinstance(value, wp.array):
            found.add(id(value))
        elif isinstance(value, (list, tuple)):
            _arrays_in(value, found)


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

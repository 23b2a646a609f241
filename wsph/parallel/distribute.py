"""Moving particles between ranks without a global state: every particle's row goes from the
rank that owns it now to every rank that will hold it (its new owner and the ranks whose
region lies within the halo), in one all-to-all exchange; the receiver sorts what it gets
by global index and builds its local run from it.

A rank sends only what it owns, so only owners' current values travel; what a rank receives
is its whole new local set (owned and ghosts). The first build is the same exchange with
rank 0 (which read or built the scene) owning everything.
"""

from __future__ import annotations

import numpy as np

from .plan import SETS, holders


def first_of_bodies(facts: dict) -> dict:
    """{set: global indices of the first particle of each body} (held by every rank)."""
    return {s: np.array(sorted({int(a) for a, b in facts["sets"][s]["ranges"] if b > a}), dtype=np.int64)
            for s in SETS}


class Placement:
    """Where particles go under one decomposition: the RCB tree, each rank's region, the halo
    [cm] and the particles every rank holds. ``place(points, ids, s)`` -> (owner, held)."""

    def __init__(self, decomposition, boxes, halo: float, first: dict):
        self.decomposition, self.boxes, self.halo, self.first = decomposition, boxes, float(halo), first

    def place(self, points: np.ndarray, ids: np.ndarray, s: str):
        owner = self.decomposition.owner_of(points)
        return owner, holders(points, owner, self.boxes, self.halo, np.isin(ids, self.first[s]))


def redistribute(comm, entries, ids: dict, rows: dict, placement: Placement):
    """Send each particle this rank owns now (``ids[s]`` global indices; ``rows``: catalogue
    path -> values in that order, partners global; ``entries``: the catalogue's (path, set))
    to every rank that will hold it. Returns what this rank receives, sorted by global index:
    ``(ids, rows, owner, held, sent)``, with the owner and holders of every received particle (the
    same on every rank that holds it) and the bytes this rank sent to other ranks. Collective."""
    size = comm.Get_size()
    held = {s: placement.place(rows[(s, "positions")], ids[s], s)[1] for s in SETS}
    outgoing, sent = [], 0
    for q in range(size):
        pick = {s: np.flatnonzero(held[s][:, q]) for s in SETS}
        if not any(len(pick[s]) for s in SETS):
            outgoing.append(None)
            continue
        message = ({s: ids[s][pick[s]] for s in SETS}, {path: rows[path][pick[s]] for path, s in entries})
        if q != comm.Get_rank():
            sent += sum(v.nbytes for v in message[1].values())
        outgoing.append(message)
    incoming = [m for m in comm.alltoall(outgoing) if m is not None]
    got_ids, got_rows = {}, {}
    order = {}
    for s in SETS:
        joined = np.concatenate([m[0][s] for m in incoming]) if incoming else np.zeros(0, dtype=np.int64)
        order[s] = np.argsort(joined, kind="stable")
        got_ids[s] = joined[order[s]]
        if len(np.unique(got_ids[s])) != len(got_ids[s]):
            raise RuntimeError(f"redistribute: a {s} particle arrived from two ranks")
    for path, s in entries:
        joined = np.concatenate([m[1][path] for m in incoming]) if incoming else rows[path][:0]
        got_rows[path] = joined[order[s]]
    owner, held_here = {}, {}
    for s in SETS:
        owner[s], held_here[s] = placement.place(got_rows[(s, "positions")], got_ids[s], s)
    return got_ids, got_rows, owner, held_here, sent

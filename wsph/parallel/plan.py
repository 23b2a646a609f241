"""Which particles each rank holds: its owned particles plus the ghosts within a halo.

Each rank owns the particles inside its region of the recursive coordinate bisection
(:mod:`wsph.parallel.decompose`). A particle is held, as a ghost, by every other rank whose
region lies within ``halo`` [cm] of it (:func:`holders`): a pure function of its position, so
the rank that owns it (which sends it) and the ranks that hold it (which receive it) agree
without a handshake, and no rank needs any other rank's particles to know what to send.
Local sets are ordered by global index: the neighbour lists of an owned particle, which are
sorted by index, list the same particles in the same order as on one rank, and every sum
over them is done in the same order (bit for bit).
"""

from __future__ import annotations

import numpy as np

SETS = ("motion", "stress")


def search_reach(sim) -> float:
    """The largest distance [cm] at which any stage of ``sim`` looks for a partner: the stress
    particles' search radii (the boundary layer's wider one counts), the hourglass pairs',
    the contact search and the body keep-out radius."""
    s, m = sim.stress, sim.motion
    reach = float(np.max(s.radius_scale.numpy() * s.spacing.numpy())) if s.count else 0.0
    pair = getattr(sim, "pair_lists", None)
    if pair is not None:
        q = pair.query
        reach = max(reach, float(np.max(q.radius_scale.numpy() * q.spacing.numpy())))
    contact = getattr(sim, "contact", None)
    if contact is not None and getattr(contact, "grid", None) is not None:
        reach = max(reach, float(contact.search_scale * s.spacing.numpy().max()))
    keep_out = getattr(sim, "body_keep_out", None)
    if keep_out is not None:
        reach = max(reach, float(keep_out.radius))
    reach = max(reach, float(np.max(m.spacing.numpy())) if m.count else 0.0)
    return reach


# --------------------------------------------------------------------------- plans without global state
def rank_boxes(tree, n_ranks: int) -> tuple[np.ndarray, np.ndarray]:
    """The region of each rank under an RCB tree (:class:`~wsph.parallel.decompose.Decomposition`'s
    ``tree``): ``(lower, upper)``, each (n_ranks, 3) [cm], infinite where no cut bounds it.
    A rank owns exactly the positions x with lower <= x < upper on every axis."""
    from .decompose import _Cut

    lower = np.full((n_ranks, 3), -np.inf)
    upper = np.full((n_ranks, 3), np.inf)
    stack = [(tree, np.full(3, -np.inf), np.full(3, np.inf))]
    while stack:
        node, lo, hi = stack.pop()
        if isinstance(node, _Cut):
            below_hi, above_lo = hi.copy(), lo.copy()
            below_hi[node.axis] = min(hi[node.axis], node.value)
            above_lo[node.axis] = max(lo[node.axis], node.value)
            stack.append((node.lower, lo, below_hi))
            stack.append((node.upper, above_lo, hi))
        else:
            lower[node], upper[node] = lo, hi
    return lower, upper


def box_distance(points: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Euclidean distance [cm] of each of ``points`` ((n, 3)) to the box [lower, upper] (0 inside)."""
    gap = np.maximum(np.maximum(lower - points, points - upper), 0.0)
    gap[~np.isfinite(gap)] = 0.0  # an unbounded side is never far
    return np.sqrt(np.sum(gap * gap, axis=1))


def box_gap(low: np.ndarray, high: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Distance [cm] between the box [low, high] ((3,)) and each of the boxes [lower, upper]
    ((n, 3)): 0 where they touch or overlap."""
    gap = np.maximum(np.maximum(lower - high, low - upper), 0.0)
    gap[~np.isfinite(gap)] = 0.0
    return np.sqrt(np.sum(gap * gap, axis=1))


def holders(points: np.ndarray, owner: np.ndarray, boxes, halo: float, everywhere: np.ndarray) -> np.ndarray:
    """Which ranks hold each particle: (n, n_ranks) booleans. A particle is held by its owner,
    by every rank whose region lies within ``halo`` [cm] of it (a ghost there: the region holds
    every particle that rank owns) and, where ``everywhere`` is set (the first particle of each
    body and set), by every rank, so each rank holds a particle of every body (stages view each
    body's range; no owned particle reads such a far ghost). A pure function of the particle's
    position and index: its old owner, its new owner and every other rank agree on it."""
    lower, upper = boxes
    n_ranks = len(lower)
    held = np.zeros((len(points), n_ranks), dtype=bool)
    if len(points):
        # a region farther than the halo from the points' bounding box holds none of them:
        # only the regions near these points are measured point by point (the same answer)
        near = box_gap(points.min(axis=0), points.max(axis=0), lower, upper) <= halo
        for q in np.flatnonzero(near):
            held[:, q] = box_distance(points, lower[q], upper[q]) <= halo
    held[np.arange(len(points)), owner] = True
    held[everywhere] = True
    return held


class LocalPlan:
    """One rank's sets and exchange lists, from what it holds (no other rank's particles).

    Args:
        ids: {"motion": (n,), "stress": (n,)} sorted global indices of the particles held here.
        owner: {set: (n,)} owning rank of each held particle.
        held: {set: (n, n_ranks)} :func:`holders` of each held particle (only the rows of the
            owned ones are used: which ranks hold them as ghosts).
        rank, n_ranks.

    ``send[s][q]`` / ``recv[s][q]``: local indices whose values go to / come from rank ``q``,
    in global-index order on both sides (q's ``recv[s][rank]`` lists the same particles as
    this rank's ``send[s][q]``, since both follow from :func:`holders`).
    """

    def __init__(self, ids: dict, owner: dict, held: dict, rank: int, n_ranks: int):
        self.rank, self.n_ranks = int(rank), int(n_ranks)
        self.local = {s: np.asarray(ids[s]) for s in SETS}
        self.owned = {s: owner[s] == self.rank for s in SETS}
        self.send = {s: {} for s in SETS}
        self.recv = {s: {} for s in SETS}
        for q in range(self.n_ranks):
            if q == self.rank:
                continue
            for s in SETS:
                self.send[s][q] = np.flatnonzero(self.owned[s] & held[s][:, q])
                self.recv[s][q] = np.flatnonzero(owner[s] == q)
        self.neighbours = [q for q in range(self.n_ranks) if q != self.rank
                           and any(len(self.send[s][q]) or len(self.recv[s][q]) for s in SETS)]

    def counts(self) -> dict:
        """This rank's owned and ghost particles (both sets) and the ghost fraction."""
        owned = int(sum(int(self.owned[s].sum()) for s in SETS))
        ghosts = int(sum(len(self.local[s]) for s in SETS)) - owned
        return {"rank": self.rank, "owned": owned, "ghosts": ghosts, "ghost_fraction": ghosts / max(owned + ghosts, 1)}

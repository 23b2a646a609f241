"""Which particles each rank holds: its owned particles plus the ghosts within a halo.

A rank's local set of each particle kind is the union of the particles it owns and the
ghosts: particles of other ranks within ``halo`` [cm] of any of its owned particles (motion
and stress particles together). Local sets are ordered by global index, so the neighbour
lists of an owned particle, which are sorted by index, list the same particles in the same
order as on one rank, and every sum over them is done in the same order (bit for bit).

Every rank computes the plan of every rank from the same global positions (deterministic),
so the send and receive lists of a pair of ranks agree without a handshake.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

SETS = ("motion", "stress")


def _near(owned_points: np.ndarray, points: np.ndarray, radius: float) -> np.ndarray:
    """Boolean mask: which of ``points`` lie within ``radius`` of some of ``owned_points``."""
    if len(owned_points) == 0 or len(points) == 0:
        return np.zeros(len(points), dtype=bool)
    try:
        from scipy.spatial import cKDTree
    except ImportError as exc:  # pragma: no cover - scipy comes with the [mpi] extra
        raise ImportError("the distributed run needs scipy (pip install -e '.[mpi]')") from exc
    distance, _ = cKDTree(owned_points).query(points, k=1, distance_upper_bound=radius)
    return distance <= radius


def nearest_foreign_distance(owned_points: np.ndarray, foreign_points: np.ndarray) -> float:
    """Smallest distance [cm] from an owned particle to a particle not held locally (inf: none)."""
    if len(owned_points) == 0 or len(foreign_points) == 0:
        return float("inf")
    from scipy.spatial import cKDTree

    distance, _ = cKDTree(owned_points).query(foreign_points, k=1)
    return float(distance.min())


def _hold_every_body(held, mine, points, body: dict, offset: dict):
    """Give a rank at least one particle of each set of every body (the nearest to its own),
    so a body's particle range is never empty there: stages take views of each body's range.
    Such a far ghost is refreshed like any other and no owned particle reads it."""
    owned_points = points[mine]
    for s in SETS:
        ids = body[s]
        start = offset[s]
        for b in np.unique(ids):
            members = start + np.flatnonzero(ids == b)
            if held[members].any():
                continue
            if len(owned_points):
                from scipy.spatial import cKDTree

                distance, _ = cKDTree(owned_points).query(points[members], k=1)
                held[members[int(np.argmin(distance))]] = True
            else:
                held[members[0]] = True


@dataclass
class RankSets:
    """One rank's particles: ``local[s]`` global indices (sorted) of set ``s`` held here,
    ``owned[s]`` a boolean mask over ``local[s]``."""

    local: dict = field(default_factory=dict)
    owned: dict = field(default_factory=dict)

    def ghost_count(self) -> int:
        return int(sum(len(self.local[s]) - int(self.owned[s].sum()) for s in SETS))

    def owned_count(self) -> int:
        return int(sum(int(self.owned[s].sum()) for s in SETS))


class Plan:
    """Owned + ghost sets of all ranks and the exchange lists of ``rank``.

    Args:
        positions: {"motion": (Nm, 3), "stress": (Ns, 3)} global positions [cm].
        owner: {"motion": (Nm,), "stress": (Ns,)} owning rank of each particle.
        n_ranks, rank: the communicator's size and this rank.
        halo: ghost distance [cm].

    ``send[s][q]`` / ``recv[s][q]``: local indices (on ``rank``) whose values go to rank ``q``
    / come from rank ``q``, both in global-index order, so the two sides match element by element.
    """

    def __init__(self, positions: dict, owner: dict, n_ranks: int, rank: int, halo: float, body: dict | None = None):
        self.n_ranks, self.rank, self.halo = int(n_ranks), int(rank), float(halo)
        points = np.concatenate([positions[s] for s in SETS])
        owners = np.concatenate([owner[s] for s in SETS])
        offset = {"motion": 0, "stress": len(positions["motion"])}
        self.ranks = []
        for r in range(self.n_ranks):
            mine = owners == r
            held = mine | _near(points[mine], points, self.halo)
            if body is not None:
                _hold_every_body(held, mine, points, body, offset)
            sets = RankSets()
            for s in SETS:
                n = len(positions[s])
                held_s = held[offset[s]:offset[s] + n]
                sets.local[s] = np.flatnonzero(held_s)
                sets.owned[s] = owner[s][sets.local[s]] == r
            self.ranks.append(sets)
        me = self.ranks[self.rank]
        self.send = {s: {} for s in SETS}
        self.recv = {s: {} for s in SETS}
        for q in range(self.n_ranks):
            if q == self.rank:
                continue
            other = self.ranks[q]
            for s in SETS:
                # my ghosts that q owns
                ghost_of_q = owner[s][me.local[s]] == q
                self.recv[s][q] = np.flatnonzero(ghost_of_q & ~me.owned[s])
                # my owned particles that q holds as ghosts
                wanted = np.isin(me.local[s], other.local[s][~other.owned[s]], assume_unique=True)
                self.send[s][q] = np.flatnonzero(wanted & me.owned[s])
        self.neighbours = [q for q in range(self.n_ranks) if q != self.rank
                           and any(len(self.send[s][q]) or len(self.recv[s][q]) for s in SETS)]

    def summary(self) -> list[dict]:
        """Per rank: owned and ghost particles (both sets) and the ghost fraction."""
        out = []
        for r, sets in enumerate(self.ranks):
            owned, ghosts = sets.owned_count(), sets.ghost_count()
            out.append({"rank": r, "owned": owned, "ghosts": ghosts,
                        "ghost_fraction": ghosts / max(owned + ghosts, 1)})
        return out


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
    for q in range(n_ranks):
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

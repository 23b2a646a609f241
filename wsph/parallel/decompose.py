"""Recursive coordinate bisection (RCB) of the particles over ranks, pure numpy.

Both particle sets are decomposed together: the caller passes the motion and the stress
positions stacked into one (n, 3) array [cm]. Each bisection splits the current group of
ranks into two halves (``k // 2`` and ``k - k // 2`` ranks, so any number of ranks works,
3 included) along the used axis of largest extent, at the cut that gives each half a share of
the particles proportional to its number of ranks. The cut is placed half way between two
distinct coordinates (never on a particle), so the resulting tree classifies any later
position without ties: :meth:`Decomposition.owner_of` is what migration uses.

Lattices put many particles on one coordinate; the cut then moves to the nearest gap between
distinct values, so the counts are balanced to within one lattice line (tested).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class _Cut:
    axis: int          # which coordinate is cut
    value: float       # the cut position [cm]: x[axis] < value goes to the lower half
    lower: object      # _Cut or int (a rank)
    upper: object


class Decomposition:
    """The RCB tree over ``n_ranks`` ranks of ``points`` ((n, 3) [cm]) in ``dim`` used axes.

    ``owner`` is the rank of each point (int32, shape (n,)); ``owner_of(x)`` classifies new
    positions with the same cuts.
    """

    def __init__(self, points: np.ndarray, n_ranks: int, dim: int, weights: np.ndarray | None = None):
        points = np.asarray(points, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] < dim:
            raise ValueError(f"points: expected an (n, >= {dim}) array, got shape {points.shape}")
        if int(n_ranks) < 1:
            raise ValueError(f"n_ranks: expected >= 1, got {n_ranks!r}")
        if not 1 <= int(dim) <= 3:
            raise ValueError(f"dim: expected 1, 2 or 3, got {dim!r}")
        self.n_ranks = int(n_ranks)
        self.dim = int(dim)
        w = np.ones(len(points)) if weights is None else np.asarray(weights, dtype=np.float64)
        if w.shape != (len(points),) or np.any(w < 0):
            raise ValueError("weights: expected one non-negative weight per point")
        self.tree = self._split(points, w, np.arange(len(points)), 0, self.n_ranks)
        self.owner = self.owner_of(points)

    def _split(self, points, weights, idx, first_rank, k):
        if k == 1:
            return first_rank
        lower_ranks = k // 2
        sub = points[idx, :self.dim]
        extent = sub.max(axis=0) - sub.min(axis=0) if len(idx) else np.zeros(self.dim)
        # the longest axis first; an axis whose points all share one value cannot be cut
        for axis in sorted(range(self.dim), key=lambda a: (-extent[a], a)):
            x = sub[:, axis]
            order = np.argsort(x, kind="stable")
            xs = x[order]
            gaps = np.flatnonzero(xs[1:] > xs[:-1]) + 1  # split positions between distinct values
            if len(gaps) == 0:
                continue
            cumulative = np.concatenate([[0.0], np.cumsum(weights[idx][order])])
            target = cumulative[-1] * lower_ranks / k
            best = gaps[np.argmin(np.abs(cumulative[gaps] - target))]
            value = 0.5 * (xs[best - 1] + xs[best])
            below = x < value
            return _Cut(axis, float(value), self._split(points, weights, idx[below], first_rank, lower_ranks),
                        self._split(points, weights, idx[~below], first_rank + lower_ranks, k - lower_ranks))
        raise ValueError(f"decomposition: {len(idx)} particles (all at one position) cannot be split over "
                         f"{k} ranks; use fewer ranks")

    def owner_of(self, points: np.ndarray) -> np.ndarray:
        """Rank of each position ((n, 3) [cm]) under this tree's cuts."""
        points = np.asarray(points, dtype=np.float64)
        owner = np.empty(len(points), dtype=np.int32)
        stack = [(self.tree, np.arange(len(points)))]
        while stack:
            node, idx = stack.pop()
            if isinstance(node, _Cut):
                below = points[idx, node.axis] < node.value
                stack.append((node.lower, idx[below]))
                stack.append((node.upper, idx[~below]))
            else:
                owner[idx] = node
        return owner

    def counts(self) -> np.ndarray:
        """Points owned by each rank."""
        return np.bincount(self.owner, minlength=self.n_ranks)

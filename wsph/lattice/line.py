"""1D staggered lattices: uniform, from given nodes, graded by region, of equal cell mass.

Every builder records each motion cell's corner stress particles and the part of the cell each
corner owns (``Lattice.motion_corners``); :func:`line_cell_bounds` gives the cells' bounds.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from .base import GEOMETRIES_1D, Lattice, radial_volume


def line_lattice(length: float, n_stress: int, geometry: str = "planar", origin: float = 0.0) -> Lattice:
    """1D staggered lattice on [origin, origin + length] [cm].

    ``n_stress`` stress particles on the nodes (both ends included, marked boundary) and
    ``n_stress - 1`` motion particles at the cell centres.
    """
    if not length > 0:
        raise ValueError(f"length: must be > 0 cm (got {length})")
    if int(n_stress) < 3:
        raise ValueError(f"n_stress: need at least 3 stress particles (got {n_stress})")
    n_stress = int(n_stress)
    nodes = origin + np.linspace(0.0, length, n_stress)
    h = length / (n_stress - 1)
    centres = 0.5 * (nodes[1:] + nodes[:-1])
    lo = np.maximum(nodes - 0.5 * h, origin)
    hi = np.minimum(nodes + 0.5 * h, origin + length)
    stress_positions = np.zeros((n_stress, 3))
    stress_positions[:, 0] = nodes
    motion_positions = np.zeros((n_stress - 1, 3))
    motion_positions[:, 0] = centres
    boundary = np.zeros(n_stress, dtype=np.int32)
    boundary[[0, -1]] = 1
    corners, corner_volume = _line_corners(nodes, centres, geometry)
    return Lattice(
        dim=1,
        motion_positions=motion_positions,
        motion_volume=radial_volume(nodes[:-1], nodes[1:], geometry),
        stress_positions=stress_positions,
        stress_volume=radial_volume(lo, hi, geometry),
        stress_boundary=boundary,
        spacing=h,
        motion_corners=corners,
        motion_corner_volume=corner_volume,
    )


def _line_corners(nodes: np.ndarray, centres: np.ndarray, geometry: str):
    """Corner stress particles (i, i+1) of each 1D cell and the halves of the cell either side of
    its centre (the parts that lie in each node's dual cell)."""
    n_cells = len(nodes) - 1
    corners = np.stack([np.arange(n_cells), np.arange(1, n_cells + 1)], axis=1).astype(np.int64)
    volume = np.stack([radial_volume(nodes[:-1], centres, geometry), radial_volume(centres, nodes[1:], geometry)],
                      axis=1)
    return corners, volume


def line_lattice_from_nodes(nodes, geometry: str = "planar") -> Lattice:
    """1D staggered lattice on any strictly increasing node positions ``nodes`` (K,) [cm].

    Stress particles sit on the nodes (the two ends are the surface), motion particles at the
    cell centres (midpoints of neighbouring nodes). Volumes (module table): a motion particle
    owns its cell ``[x_i, x_{i+1}]``, a stress particle its dual cell between the neighbouring
    cell centres (clipped to the body at the ends), so both sets add up to the body's volume.
    Spacings: a motion particle's is its cell width, a stress particle's the mean width of the
    cells it touches (one cell at the ends); ``Lattice.spacing`` is the smallest cell width.
    """
    if geometry not in GEOMETRIES_1D:
        raise ValueError(f"geometry: unknown 1D geometry {geometry!r}; expected one of {GEOMETRIES_1D}")
    x = np.asarray(nodes, dtype=np.float64).ravel()
    if x.size < 3:
        raise ValueError(f"nodes: need at least 3 nodes (got {x.size})")
    if not np.isfinite(x).all():
        raise ValueError("nodes: must be finite")
    width = np.diff(x)
    if not (width > 0).all():
        k = int(np.argmax(width <= 0))
        raise ValueError(f"nodes: must increase strictly (node {k + 1} at {x[k + 1]!r} cm follows {x[k]!r} cm)")
    if geometry != "planar" and x[0] < 0:
        raise ValueError(f"nodes: a {geometry} lattice needs radii >= 0 (first node {x[0]!r} cm)")
    centres = 0.5 * (x[1:] + x[:-1])
    lo = np.concatenate([[x[0]], centres])
    hi = np.concatenate([centres, [x[-1]]])
    stress_spacing = np.concatenate([[width[0]], 0.5 * (width[1:] + width[:-1]), [width[-1]]])
    stress_positions = np.zeros((x.size, 3))
    stress_positions[:, 0] = x
    motion_positions = np.zeros((x.size - 1, 3))
    motion_positions[:, 0] = centres
    boundary = np.zeros(x.size, dtype=np.int32)
    boundary[[0, -1]] = 1
    corners, corner_volume = _line_corners(x, centres, geometry)
    return Lattice(dim=1, motion_positions=motion_positions, motion_volume=radial_volume(x[:-1], x[1:], geometry),
                   stress_positions=stress_positions, stress_volume=radial_volume(lo, hi, geometry),
                   stress_boundary=boundary, spacing=float(width.min()), motion_spacing=width.copy(),
                   stress_spacing=stress_spacing, motion_corners=corners, motion_corner_volume=corner_volume)


def _region_edges(edges, name: str = "edges") -> np.ndarray:
    e = np.asarray(edges, dtype=np.float64).ravel()
    if e.size < 2 or not np.isfinite(e).all() or not (np.diff(e) > 0).all():
        raise ValueError(f"{name}: need at least two strictly increasing, finite positions [cm] (got {e.tolist()})")
    return e


def graded_line_lattice(edges, spacings=None, cells=None, geometry: str = "planar") -> Lattice:
    """1D staggered lattice whose spacing is uniform within each region
    ``[edges[k], edges[k+1]]`` [cm] and may jump from one region to the next.

    Give either ``spacings`` (one cell width [cm] per region; each region must be a whole
    number of them, to 1e-6 of a spacing) or ``cells`` (number of cells per region). The region
    edges are nodes, so a jump in spacing sits on a stress particle. Volumes and spacings as in
    :func:`line_lattice_from_nodes`.

    Example: ``graded_line_lattice([0, 0.5, 1], spacings=[0.01, 0.005])`` halves the spacing at
    x = 0.5 cm (50 + 100 cells).
    """
    e = _region_edges(edges)
    n_regions = e.size - 1
    if (spacings is None) == (cells is None):
        raise ValueError("spacings, cells: give exactly one of them (one entry per region)")
    if spacings is not None:
        h = np.broadcast_to(np.asarray(spacings, dtype=np.float64).ravel(), (n_regions,)) \
            if np.size(spacings) in (1, n_regions) else None
        if h is None:
            raise ValueError(f"spacings: need one spacing per region ({n_regions}), got {np.size(spacings)}")
        if not (np.isfinite(h) & (h > 0)).all():
            raise ValueError(f"spacings: must be > 0 cm and finite (got {h.tolist()})")
        counts = np.rint(np.diff(e) / h).astype(np.int64)
        for k in range(n_regions):
            if counts[k] < 1 or abs(counts[k] * h[k] - (e[k + 1] - e[k])) > 1e-6 * h[k] * max(counts[k], 1):
                raise ValueError(f"spacings[{k}]: the region [{e[k]:g}, {e[k + 1]:g}] cm is not a whole number of "
                                 f"spacings {h[k]:g} cm")
    else:
        c = np.asarray(cells).ravel()
        if c.size not in (1, n_regions):
            raise ValueError(f"cells: need one count per region ({n_regions}), got {c.size}")
        counts = np.broadcast_to(c, (n_regions,))
        if not all(float(n).is_integer() and n >= 1 for n in counts):
            raise ValueError(f"cells: must be whole numbers >= 1 (got {counts.tolist()})")
        counts = counts.astype(np.int64)
    nodes = [e[:1]]
    for k in range(n_regions):
        nodes.append(np.linspace(e[k], e[k + 1], int(counts[k]) + 1)[1:])
    return line_lattice_from_nodes(np.concatenate(nodes), geometry)


def _cumulative_mass(x: np.ndarray, density: Callable, geometry: str, name: str) -> np.ndarray:
    """Mass [g, geometry-weighted] between x[0] and each x (midpoint rule on the samples)."""
    mid = 0.5 * (x[1:] + x[:-1])
    rho = np.broadcast_to(np.asarray(density(mid), dtype=np.float64), mid.shape)
    if not (np.isfinite(rho) & (rho > 0)).all():
        k = int(np.argmax(~(np.isfinite(rho) & (rho > 0))))
        raise ValueError(f"{name}: must be > 0 and finite (got {rho[k]!r} at x = {mid[k]:g} cm)")
    return np.concatenate([[0.0], np.cumsum(rho * radial_volume(x[:-1], x[1:], geometry))])


def equal_mass_line_lattice(lo: float, hi: float, n_cells: int, density, geometry: str = "planar",
                            breaks=(), samples_per_cell: int = 256) -> Lattice:
    """1D staggered lattice on [lo, hi] [cm] whose ``n_cells`` motion cells hold equal masses
    of the density profile ``density`` [g/cc].

    Args:
        density: a number or a callable mapping positions (N,) [cm] to densities (N,) [g/cc].
        breaks: positions [cm] inside (lo, hi) where the profile jumps (a diaphragm). Each break
            becomes a node, the cells are shared among the regions between breaks in
            proportion to their masses (at least one each), and the cells of one region hold
            equal masses; across a break the cell masses then differ only by the rounding of
            the counts (a Sod tube, 1 / 0.125 at 0.5: 356 + 44 cells of 400, whose masses
            differ by 1.1%).
        samples_per_cell: quadrature intervals per cell for the cumulative mass (midpoint rule
            between the breaks, exact for a density that is constant between breaks; for a
            smooth profile the cell masses agree to about 1e-7 relative with the default).

    Nodes are placed where the cumulative mass crosses multiples of the cell mass; volumes
    and spacings as in :func:`line_lattice_from_nodes`.
    """
    edges = _region_edges(np.concatenate([[lo], np.sort(np.asarray(breaks, dtype=np.float64).ravel()), [hi]]),
                          "breaks")
    if int(n_cells) != n_cells or n_cells < len(edges) - 1 or n_cells < 2:
        raise ValueError(f"n_cells: need a whole number >= 2 and >= the number of regions ({len(edges) - 1}) "
                         f"(got {n_cells})")
    n_cells = int(n_cells)
    rho = density if callable(density) else (lambda x, value=float(density): np.full(np.shape(x), value))
    fine = [np.linspace(edges[k], edges[k + 1], max(2, samples_per_cell * n_cells) + 1) for k in range(len(edges) - 1)]
    cumulative = [_cumulative_mass(x, rho, geometry, "density") for x in fine]
    masses = np.array([c[-1] for c in cumulative])
    # cells per region: proportional to mass, at least one, summing to n_cells (largest remainders)
    share = masses / masses.sum() * n_cells
    counts = np.maximum(np.floor(share).astype(np.int64), 1)
    while counts.sum() < n_cells:
        counts[np.argmax(share - counts)] += 1
    while counts.sum() > n_cells:
        counts[np.argmax(np.where(counts > 1, counts - share, -np.inf))] -= 1
    nodes = [edges[:1]]
    for x, c, n in zip(fine, cumulative, counts):
        targets = c[-1] * np.arange(1, n) / n
        # the sample interval holding each target, then the exact inverse of the geometry's
        # volume within it (the density is constant there in the quadrature)
        k = np.clip(np.searchsorted(c, targets, side="right") - 1, 0, len(x) - 2)
        rho_k = (c[k + 1] - c[k]) / radial_volume(x[k], x[k + 1], geometry)
        inner = _radius_after_volume(x[k], (targets - c[k]) / rho_k, geometry)
        nodes.append(np.concatenate([np.clip(inner, x[k], x[k + 1]), x[-1:]]))
    return line_lattice_from_nodes(np.concatenate(nodes), geometry)


def _radius_after_volume(a: np.ndarray, volume: np.ndarray, geometry: str) -> np.ndarray:
    """The radius b >= a [cm] with ``radial_volume(a, b, geometry) = volume``."""
    if geometry == "planar":
        return a + volume
    if geometry == "cylindrical":
        return np.sqrt(a * a + volume / np.pi)
    return np.cbrt(a**3 + volume * 3.0 / (4.0 * np.pi))


def line_cell_bounds(lattice: Lattice) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Bounds [cm] of the cells of a 1D lattice built by this module:
    ``(stress_lo, stress_hi, motion_lo, motion_hi)``: a motion particle's cell runs between its
    corner nodes, a stress particle's dual cell between the neighbouring cell centres (the
    body's ends at the surface). With :func:`radial_volume` they give each particle's share of
    any profile (cell averages of initial data)."""
    if lattice.dim != 1 or lattice.motion_corners is None:
        raise ValueError("lattice: needs a 1D lattice from wsph.lattice (with motion_corners)")
    x = lattice.stress_positions[:, 0]
    c = lattice.motion_positions[:, 0]
    order = np.argsort(x)
    if not np.array_equal(order, np.arange(x.size)):
        raise ValueError("lattice: the stress particles of a 1D lattice must be in increasing order")
    m_lo = x[lattice.motion_corners[:, 0]]
    m_hi = x[lattice.motion_corners[:, 1]]
    s_lo = np.concatenate([[x[0]], c])
    s_hi = np.concatenate([c, [x[-1]]])
    return s_lo, s_hi, m_lo, m_hi

"""Staggered (dual) lattices: stress particles on lattice nodes, motion particles at cell centres.

The surface of a body is made of stress particles (boundary nodes are marked), so boundary
conditions act where the stress lives. Volumes are the measure the geometry integrates with
(docs/method.md section 8), used for masses and energy budgets:

==============  ===================================  =====================
geometry        volume of a radial interval [a, b]   unit
==============  ===================================  =====================
planar          b - a                                cm^3 per cm^2
cylindrical     pi (b^2 - a^2)                       cm^3 per cm of length
spherical       4 pi / 3 (b^3 - a^3)                 cm^3
rz (2D)         (b^2 - a^2)/2 * dz                   cm^3 per radian
planar 2D / 3D  dx dy / dx dy dz                     cm^2 (per cm) / cm^3
==============  ===================================  =====================

:func:`grid_lattice` builds 2D and 3D bodies from a Cartesian grid of cells: a cell is kept
when its centre is inside the body's shape, motion particles sit at the kept cell centres,
stress particles on every node of a kept cell, and a node is a surface node when fewer than
``2^dim`` kept cells share it. Each stress particle's (dual) volume is the sum of the
``2^dim`` sub-cells it owns, so the volumes of both sets add up to the body's volume.
In 2D the surface nodes are also ordered into closed polylines (counter-clockwise, the body
on the left), which the stress-free boundary uses for its normals.

1D bodies: :func:`line_lattice` (uniform), :func:`line_lattice_from_nodes` (any increasing
nodes), :func:`graded_line_lattice` (uniform spacing per region, jumps at region edges) and
:func:`equal_mass_line_lattice` (cells of equal mass for a density profile, e.g. a shock tube
whose particles all weigh the same). Every builder records each motion cell's corner stress
particles and the part of the cell each corner owns (``Lattice.motion_corners``), from which
motion-particle masses follow for any per-particle density (:meth:`Lattice.motion_masses`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

GEOMETRIES_1D = ("planar", "cylindrical", "spherical")


def radial_volume(a: np.ndarray, b: np.ndarray, geometry: str) -> np.ndarray:
    """Volume between radii ``a`` and ``b`` [cm] in 1D ``geometry`` (see module table)."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if geometry == "planar":
        return b - a
    if geometry == "cylindrical":
        return np.pi * (b * b - a * a)
    if geometry == "spherical":
        return 4.0 * np.pi / 3.0 * (b**3 - a**3)
    raise ValueError(f"geometry: unknown 1D geometry {geometry!r}; expected one of {GEOMETRIES_1D}")


@dataclass
class Lattice:
    """Particle positions and volumes of one body, before any physics is attached.

    Attributes:
        dim: number of spatial dimensions actually used (1, 2 or 3).
        motion_positions: (Nm, 3) float64 [cm]; unused components are 0.
        motion_volume: (Nm,) float64, geometry-weighted volume of each motion cell.
        stress_positions: (Ns, 3) float64 [cm].
        stress_volume: (Ns,) float64, geometry-weighted volume of each stress (dual) cell.
        stress_boundary: (Ns,) int32, 1 on surface stress particles.
        spacing: initial lattice spacing [cm].
        motion_spacing / stress_spacing: (N,) float64 [cm], per-particle spacing.
        boundary_loops: 2D only: list of (K,) int arrays, surface stress particles in
            counter-clockwise order around the body (closed: the last connects to the first).
        stress_cell_share: (Ns,) int32 or None, number of the body's cells sharing each node
            (``2^dim`` inside); with reflecting planes it tells which surface particles still
            lack neighbours once their mirror images are counted.
        motion_corners: (Nm, 2^dim) int64 or None, the stress particles on the corners of each
            motion particle's cell.
        motion_corner_volume: (Nm, 2^dim) float64 or None, the part of each motion cell that
            belongs to each corner's dual cell (same units as ``motion_volume``; a row sums to
            the cell's volume). A motion particle's mass is the mass of its cell,
            ``sum_k rho[corner_k] * motion_corner_volume[k]``, so that both particle sets carry
            the same total mass whatever the density field (:mod:`wsph.state`).
    """

    dim: int
    motion_positions: np.ndarray
    motion_volume: np.ndarray
    stress_positions: np.ndarray
    stress_volume: np.ndarray
    stress_boundary: np.ndarray
    spacing: float
    motion_spacing: np.ndarray = field(default=None)
    stress_spacing: np.ndarray = field(default=None)
    boundary_loops: list = field(default_factory=list)
    stress_cell_share: np.ndarray = field(default=None)
    motion_corners: np.ndarray = field(default=None)
    motion_corner_volume: np.ndarray = field(default=None)

    def __post_init__(self):
        if self.motion_spacing is None:
            self.motion_spacing = np.full(len(self.motion_positions), self.spacing)
        if self.stress_spacing is None:
            self.stress_spacing = np.full(len(self.stress_positions), self.spacing)

    @property
    def n_motion(self) -> int:
        return len(self.motion_positions)

    @property
    def n_stress(self) -> int:
        return len(self.stress_positions)

    def motion_masses(self, stress_density: np.ndarray) -> np.ndarray:
        """(Nm,) mass [g, geometry-weighted] of every motion particle for the stress particles'
        densities ``stress_density`` (Ns,) [g/cc]: ``motion_volume`` times the mean of the
        corners' densities weighted by the part of the cell each corner owns, i.e. the mass of
        the cell when the density is that of the dual cell it lies in. The motion masses then
        add up to the stress masses ``stress_volume * stress_density`` (to round-off, on an
        unmodified builder lattice). Needs ``motion_corners``."""
        rho = np.asarray(stress_density, dtype=np.float64)
        if self.motion_corners is None or self.motion_corner_volume is None:
            raise ValueError("motion_corners: this lattice does not say which stress particles bound each motion "
                             "cell; build it with wsph.lattice.line_lattice, line_lattice_from_nodes, "
                             "graded_line_lattice, equal_mass_line_lattice or grid_lattice")
        w = self.motion_corner_volume
        return self.motion_volume * np.sum(rho[self.motion_corners] * w, axis=1) / np.sum(w, axis=1)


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


def _axis_nodes(lo: float, hi: float, spacing: float, name: str) -> np.ndarray:
    n = int(round((hi - lo) / spacing))
    if n < 1 or abs(n * spacing - (hi - lo)) > 1e-6 * spacing * max(n, 1):
        raise ValueError(f"{name}: the extent {hi - lo:g} cm is not a whole number of spacings {spacing:g} cm")
    return lo + spacing * np.arange(n + 1)


def grid_lattice(lo: Sequence[float], hi: Sequence[float], spacing: float, geometry: str = "planar",
                 inside: Callable[[np.ndarray], np.ndarray] | None = None, jitter: float = 0.0,
                 seed: int = 0) -> Lattice:
    """Staggered lattice of a 2D or 3D body on the box ``[lo, hi]`` [cm] (``len(lo)`` = dim).

    Args:
        lo, hi: box corners [cm]; each extent must be a whole number of ``spacing``.
        spacing: cell size h [cm].
        geometry: ``"planar"`` (2D or 3D) or ``"rz"`` (2D: x = r >= 0, y = z; volumes per radian).
        inside: optional shape test, ``inside(points (N, dim)) -> bool (N,)``, applied to cell
            centres (a cylinder, a sphere, ...); default: the whole box.
        jitter: random displacement of interior particles (motion particles and interior
            stress particles), uniform in ``[-jitter h, jitter h]`` per component; surface
            particles stay on the surface. Reproducible through ``seed``.
    """
    lo = np.asarray(lo, dtype=np.float64).ravel()
    hi = np.asarray(hi, dtype=np.float64).ravel()
    dim = lo.size
    if dim not in (2, 3) or hi.size != dim:
        raise ValueError(f"lo, hi: need two corners of the same dimension 2 or 3 (got {lo.size} and {hi.size})")
    if not spacing > 0:
        raise ValueError(f"spacing: must be > 0 cm (got {spacing})")
    if not (hi > lo).all():
        raise ValueError(f"hi: must exceed lo in every component (got lo {lo.tolist()}, hi {hi.tolist()})")
    if geometry not in ("planar", "rz"):
        raise ValueError(f"geometry: grid lattices are 'planar' or 'rz' (got {geometry!r})")
    if geometry == "rz" and (dim != 2 or lo[0] < 0):
        raise ValueError("geometry: 'rz' needs a 2D box with r = x >= 0")
    if not 0 <= jitter < 0.25:
        raise ValueError(f"jitter: must be in [0, 0.25) spacings (got {jitter})")
    axes = [_axis_nodes(lo[k], hi[k], spacing, f"hi[{k}]") for k in range(dim)]
    ncell = [len(a) - 1 for a in axes]
    centres_axes = [0.5 * (a[1:] + a[:-1]) for a in axes]
    centres = np.stack(np.meshgrid(*centres_axes, indexing="ij"), axis=-1).reshape(-1, dim)
    keep = np.ones(len(centres), dtype=bool) if inside is None else np.asarray(inside(centres), dtype=bool)
    if keep.shape != (len(centres),) or not keep.any():
        raise ValueError("inside: the shape test kept no cell (or returned the wrong shape)")
    keep = keep.reshape(ncell)
    # how many kept cells share each node; sub-cell volumes owned by each node
    nnode = [n + 1 for n in ncell]
    share = np.zeros(nnode, dtype=np.int32)
    node_volume = np.zeros(nnode)
    cell_index = np.argwhere(keep)
    half = 0.5 * spacing
    corner_nodes, corner_volume = [], []
    for corner in np.ndindex(*([2] * dim)):
        idx = tuple(cell_index[:, k] + corner[k] for k in range(dim))
        np.add.at(share, idx, 1)
        if geometry == "rz":
            r_node = axes[0][idx[0]]
            r_mid = centres_axes[0][cell_index[:, 0]]
            sub = 0.5 * np.abs(r_mid**2 - r_node**2) * half
        else:
            sub = np.full(len(cell_index), half**dim)
        np.add.at(node_volume, idx, sub)
        corner_nodes.append(idx)
        corner_volume.append(sub)
    node_used = share > 0
    node_ids = -np.ones(nnode, dtype=np.int64)
    node_ids[node_used] = np.arange(int(node_used.sum()))
    # each motion cell's corner stress particles and the sub-cell each of them owns
    motion_corners = np.stack([node_ids[idx] for idx in corner_nodes], axis=1)
    motion_corner_volume = np.stack(corner_volume, axis=1)
    node_grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    stress_xy = node_grid[node_used]
    boundary = (share[node_used] < 2**dim).astype(np.int32)
    stress_volume = node_volume[node_used]
    motion_xy = centres[keep.ravel()]
    if geometry == "rz":
        r_lo = axes[0][cell_index[:, 0]]
        motion_volume = 0.5 * ((r_lo + spacing) ** 2 - r_lo**2) * spacing
    else:
        motion_volume = np.full(len(motion_xy), spacing**dim)
    if jitter > 0:
        rng = np.random.default_rng(seed)
        interior = boundary == 0
        stress_xy = stress_xy.copy()
        stress_xy[interior] += rng.uniform(-jitter, jitter, (int(interior.sum()), dim)) * spacing
        motion_xy = motion_xy + rng.uniform(-jitter, jitter, motion_xy.shape) * spacing
    stress_positions = np.zeros((len(stress_xy), 3))
    stress_positions[:, :dim] = stress_xy
    motion_positions = np.zeros((len(motion_xy), 3))
    motion_positions[:, :dim] = motion_xy
    loops = _boundary_loops(keep, node_ids) if dim == 2 else []
    return Lattice(dim=dim, motion_positions=motion_positions, motion_volume=motion_volume,
                   stress_positions=stress_positions, stress_volume=stress_volume, stress_boundary=boundary,
                   spacing=float(spacing), boundary_loops=loops, stress_cell_share=share[node_used].astype(np.int32),
                   motion_corners=motion_corners, motion_corner_volume=motion_corner_volume)


def _boundary_loops(keep: np.ndarray, node_ids: np.ndarray) -> list:
    """Closed counter-clockwise polylines of surface nodes of a 2D cell mask."""
    nx, ny = keep.shape
    kept = lambda i, j: 0 <= i < nx and 0 <= j < ny and keep[i, j]
    successor = {}
    for i, j in np.argwhere(keep):
        # edges of the cell, counter-clockwise; an edge is on the surface when the cell across is empty
        for (a, b), across in ((((i, j), (i + 1, j)), (i, j - 1)), (((i + 1, j), (i + 1, j + 1)), (i + 1, j)),
                               (((i + 1, j + 1), (i, j + 1)), (i, j + 1)), (((i, j + 1), (i, j)), (i - 1, j))):
            if not kept(*across):
                start, end = int(node_ids[a]), int(node_ids[b])
                if start in successor:
                    raise ValueError("inside: the shape's surface touches itself at a node; refine or smooth it")
                successor[start] = end
    loops = []
    while successor:
        start = min(successor)
        loop = [start]
        node = successor.pop(start)
        while node != start:
            loop.append(node)
            node = successor.pop(node)
        loops.append(np.asarray(loop, dtype=np.int64))
    return loops


def _quarter_disc_map(a: np.ndarray, b: np.ndarray, cells: int, radius: float) -> np.ndarray:
    """Map the index square ``[0, cells]^2`` (node indices ``a``, ``b``, any shape) onto the
    quarter disc of ``radius`` [cm]: (K, 2) positions.

    The square ring ``max(a, b) = m`` goes to a curve between the square of side ``m h``
    (``h = radius / cells``) and the circle of radius ``m h``, blended linearly in
    ``s = m / cells``: ``x = q + s (c - q)`` with ``q = (a, b) h`` and ``c`` the point of the
    circle at the angle ``(pi/4) min(a, b) / max(a, b)`` from the nearer axis (the ring's
    nodes equally spaced in angle). The outer ring (s = 1) lies on the circle, the axes
    ``a = 0`` and ``b = 0`` stay on the planes x = 0 and y = 0, the centre is the square
    lattice."""
    a = np.asarray(a, dtype=np.float64).ravel()
    b = np.asarray(b, dtype=np.float64).ravel()
    h = radius / cells
    m = np.maximum(a, b)
    ratio = np.where(m > 0, np.minimum(a, b) / np.where(m > 0, m, 1.0), 0.0)
    phi = np.where(a >= b, 0.25 * np.pi * ratio, 0.5 * np.pi - 0.25 * np.pi * ratio)
    q = np.stack([a, b], axis=1) * h
    c = (m * h)[:, None] * np.stack([np.cos(phi), np.sin(phi)], axis=1)
    return q + (m / cells)[:, None] * (c - q)


def quarter_cylinder_lattice(radius: float, length: float, cells: int, z0: float = 0.0,
                             direction: int = +1) -> Lattice:
    """3D staggered lattice of the quarter cylinder ``x, y >= 0, x^2 + y^2 <= radius^2``,
    ``z`` from ``z0`` to ``z0 + direction * length`` [cm], conforming to the curved surface.

    ``cells`` cells across the radius (spacing ``h = radius / cells``), ``round(length / h)``
    cells along z (stretched so the length is exact). The cross-section is the index square
    ``[0, cells]^2`` mapped onto the quarter disc (:func:`_quarter_disc_map`): the outer nodes
    lie on the circle (``2 cells`` arcs of ``pi h / 4`` over the quarter), the
    nodes with ``a = 0`` / ``b = 0`` on the symmetry planes x = 0 / y = 0, so the body meets
    reflecting planes there. Each mapped cell is the bilinear quadrilateral through its four
    nodes, extruded along z: a motion particle sits at its centroid (the mean of the corner
    nodes), and each corner's share of it (the sub-cell between the corner, the edge
    midpoints and the centre, in the cell's parameters; 2x2 Gauss points, exact for a
    bilinear map) goes to that corner's stress particle, so both sets add up to the volume of
    the inscribed polygonal prism (``1 - O(cells^-2)`` of the cylinder's). Surface nodes are
    those shared by fewer than 8 cells, as in :func:`grid_lattice` (with ``stress_cell_share``,
    so that nodes inside a symmetry plane are not taken for free surface); the particle
    spacing is ``h``. Motion corners are in ``np.ndindex(2, 2, 2)`` order, as there.
    """
    if int(cells) != cells or cells < 2:
        raise ValueError(f"cells: need a whole number >= 2 across the radius (got {cells})")
    if not (radius > 0 and length > 0):
        raise ValueError(f"radius, length: must be > 0 cm (got {radius}, {length})")
    if direction not in (1, -1):
        raise ValueError(f"direction: must be +1 or -1 (got {direction})")
    n = int(cells)
    h = radius / n
    n_z = max(int(round(length / h)), 1)
    dz = length / n_z
    ia, ib = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
    xy = _quarter_disc_map(ia, ib, n, radius).reshape(n + 1, n + 1, 2)
    # per cell: the bilinear map x(u, v) = sum_k N_k(u, v) X_k of its corners (u, v in [0, 1])
    corners2 = [(0, 0), (0, 1), (1, 0), (1, 1)]
    xc = np.stack([xy[ca:ca + n, cb:cb + n] for ca, cb in corners2], axis=2)  # (n, n, 4, 2)
    gauss = 0.5 + np.array([-0.5, 0.5]) / np.sqrt(3.0)  # 2-point Gauss on [0, 1]

    def jacobian(u, v):
        # d x / d u and d x / d v of the bilinear map at (u, v): (n, n, 2) each
        du = (1 - v) * (xc[:, :, 2] - xc[:, :, 0]) + v * (xc[:, :, 3] - xc[:, :, 1])
        dv = (1 - u) * (xc[:, :, 1] - xc[:, :, 0]) + u * (xc[:, :, 3] - xc[:, :, 2])
        return du[..., 0] * dv[..., 1] - du[..., 1] * dv[..., 0]

    # the area of each corner's sub-quadrilateral [0, 1/2]^2 shifted to the corner
    sub_area = np.zeros((n, n, 4))
    for k, (ca, cb) in enumerate(corners2):
        for gu in gauss:
            for gv in gauss:
                sub_area[:, :, k] += 0.25 * 0.25 * jacobian(0.5 * ca + 0.5 * gu, 0.5 * cb + 0.5 * gv)
    if not (sub_area > 0).all():  # pragma: no cover - the map is valid for every cells >= 2
        raise ValueError(f"cells: the mapped cross-section folds over at {cells} cells")
    centre = xc.mean(axis=2)  # (n, n, 2)
    # nodes (a, b, c) and cells (i, j, k), flattened in C order
    node_id = np.arange((n + 1) * (n + 1) * (n_z + 1)).reshape(n + 1, n + 1, n_z + 1)
    z_nodes = z0 + direction * dz * np.arange(n_z + 1)
    stress = np.zeros(((n + 1), (n + 1), (n_z + 1), 3))
    stress[..., :2] = xy[:, :, None, :]
    stress[..., 2] = z_nodes[None, None, :]
    motion = np.zeros((n, n, n_z, 3))
    motion[..., :2] = centre[:, :, None, :]
    motion[..., 2] = 0.5 * (z_nodes[1:] + z_nodes[:-1])[None, None, :]
    area = sub_area.sum(axis=2)  # (n, n)
    motion_volume = np.broadcast_to((area * dz)[:, :, None], (n, n, n_z)).ravel().copy()
    corner_ids, corner_volume = [], []
    stress_volume = np.zeros((n + 1, n + 1, n_z + 1))
    share = np.zeros((n + 1, n + 1, n_z + 1), dtype=np.int32)
    for ca, cb, cc in np.ndindex(2, 2, 2):
        k2 = corners2.index((ca, cb))
        sub = np.broadcast_to((sub_area[:, :, k2] * 0.5 * dz)[:, :, None], (n, n, n_z))
        stress_volume[ca:ca + n, cb:cb + n, cc:cc + n_z] += sub
        share[ca:ca + n, cb:cb + n, cc:cc + n_z] += 1
        corner_ids.append(node_id[ca:ca + n, cb:cb + n, cc:cc + n_z].ravel())
        corner_volume.append(sub.ravel())
    return Lattice(dim=3, motion_positions=motion.reshape(-1, 3), motion_volume=motion_volume,
                   stress_positions=stress.reshape(-1, 3), stress_volume=stress_volume.ravel(),
                   stress_boundary=(share.ravel() < 8).astype(np.int32), spacing=float(h),
                   stress_cell_share=share.ravel(), motion_corners=np.stack(corner_ids, axis=1),
                   motion_corner_volume=np.stack(corner_volume, axis=1))

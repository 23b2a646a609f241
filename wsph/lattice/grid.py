"""2D and 3D staggered lattices: a Cartesian grid of cells cut by a shape, and the quarter
cylinder that conforms to its curved surface (see :mod:`wsph.lattice`)."""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from .base import Lattice


def _axis_nodes(lo: float, hi: float, spacing: float, name: str) -> np.ndarray:
    n = int(round((hi - lo) / spacing))
    if n < 1 or abs(n * spacing - (hi - lo)) > 1e-6 * spacing * max(n, 1):
        raise ValueError(f"{name}: the extent {hi - lo:g} cm is not a whole number of spacings {spacing:g} cm")
    return lo + spacing * np.arange(n + 1)


def _checked_box(lo, hi, spacing: float, geometry: str, jitter: float) -> tuple[np.ndarray, np.ndarray]:
    """The box corners of :func:`grid_lattice` as float arrays, after checking its arguments."""
    lo = np.asarray(lo, dtype=np.float64).ravel()
    hi = np.asarray(hi, dtype=np.float64).ravel()
    if lo.size not in (2, 3) or hi.size != lo.size:
        raise ValueError(f"lo, hi: need two corners of the same dimension 2 or 3 (got {lo.size} and {hi.size})")
    if not spacing > 0:
        raise ValueError(f"spacing: must be > 0 cm (got {spacing})")
    if not (hi > lo).all():
        raise ValueError(f"hi: must exceed lo in every component (got lo {lo.tolist()}, hi {hi.tolist()})")
    if geometry not in ("planar", "rz"):
        raise ValueError(f"geometry: grid lattices are 'planar' or 'rz' (got {geometry!r})")
    if geometry == "rz" and (lo.size != 2 or lo[0] < 0):
        raise ValueError("geometry: 'rz' needs a 2D box with r = x >= 0")
    if not 0 <= jitter < 0.25:
        raise ValueError(f"jitter: must be in [0, 0.25) spacings (got {jitter})")
    return lo, hi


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
    lo, hi = _checked_box(lo, hi, spacing, geometry, jitter)
    dim = lo.size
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

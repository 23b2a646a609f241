"""The lattice of one body (:class:`Lattice`) and the volume of a 1D radial interval.

Volumes are the measure the geometry integrates with (docs/method.md section 8); the table of
units is in :mod:`wsph.lattice`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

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

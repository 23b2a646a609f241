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

The builders live in :mod:`.line` (1D) and :mod:`.grid` (2D, 3D), the class in :mod:`.base`.
"""

from .base import GEOMETRIES_1D, Lattice, radial_volume
from .grid import grid_lattice, quarter_cylinder_lattice
from .line import (equal_mass_line_lattice, graded_line_lattice, line_cell_bounds, line_lattice,
                   line_lattice_from_nodes)

__all__ = ["GEOMETRIES_1D", "Lattice", "radial_volume", "line_lattice", "line_lattice_from_nodes",
           "graded_line_lattice", "equal_mass_line_lattice", "line_cell_bounds", "grid_lattice",
           "quarter_cylinder_lattice"]

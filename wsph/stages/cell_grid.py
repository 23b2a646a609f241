"""Host side of :mod:`wsph.kernels.cell_grid`: the arrays and launches of a cell-grid build."""

from __future__ import annotations

import numpy as np
import warp as wp


class CellGridBuilder:
    """Host side of a :mod:`wsph.kernels.cell_grid` grid: its arrays and the launches of a build.

    ``dims`` (3 ints) cells of ``cell_width`` [cm] per axis (wrapped beyond), ``n_points``
    points of ``n_groups`` groups (bodies). A build is four launches and a radix sort with
    no host synchronisation, so it is captured and replayed like any other stage; ``grid``
    is the :class:`~wsph.kernels.cell_grid.CellGrid` the query kernels take.
    """

    def __init__(self, dims, cell_width: float, n_points: int, n_groups: int, device, fault=None):
        from ..kernels import cell_grid as k

        self.k = k
        self.kernels = (k.cell_grid_clear_keys, k.cell_grid_keys, k.cell_grid_ranges)
        self.device = device
        self.count = int(n_points)
        groups = max(int(n_groups), 1)
        entries = int(np.prod(dims)) * groups
        if entries >= 2**31:
            raise ValueError(f"cell grid of {dims} cells x {groups} groups does not fit int32 keys")
        # twice the points: the radix sort's double buffer
        self.keys = wp.zeros(2 * max(self.count, 1), dtype=wp.int32, device=device)
        self.ids = wp.zeros(2 * max(self.count, 1), dtype=wp.int32, device=device)
        self.end_bit = max(int(entries - 1).bit_length(), 1)
        grid = k.CellGrid()
        grid.inv_width = 1.0 / float(cell_width)
        grid.dims = wp.vec3i(*[int(x) for x in dims])
        grid.groups = groups
        grid.cell_start = wp.zeros(entries, dtype=wp.int32, device=device)
        grid.cell_end = wp.zeros(entries, dtype=wp.int32, device=device)
        grid.sorted_ids = self.ids
        # the simulation's fault record (builds and queries stop once a guard trips); a grid
        # of its own (tests) gets a record that never trips
        grid.fault = fault if fault is not None else wp.zeros(8, dtype=wp.int32, device=device)
        self.grid = grid

    #: most cells per used axis, by dimension (the table wraps beyond: bounded memory)
    MAX_CELLS = {1: 1 << 22, 2: 4096, 3: 256}

    @classmethod
    def over_domain(cls, domain, dim: int, cell_width: float, n_points: int, n_groups: int, device, fault=None):
        """A grid whose cells of ``cell_width`` [cm] cover ``domain`` (lo, hi) [cm] along the
        ``dim`` used axes (at most ``MAX_CELLS[dim]`` per axis), one cell along the others."""
        lo, hi = domain
        dims = [int(min(max(np.ceil((hi[k] - lo[k]) / cell_width), 1), cls.MAX_CELLS[dim])) if k < dim else 1
                for k in range(3)]
        return cls(dims, cell_width, n_points, n_groups, device, fault)

    def build(self, positions, groups):
        """Sort ``positions`` (vec3d [cm]) with their ``groups`` (int32) into the grid."""
        k, n, g = self.k, self.count, self.grid
        if n == 0:
            return
        # empty the entries the previous build filled (O(n), not O(cells); several threads may
        # clear one entry, all writing the same zero)
        wp.launch(k.cell_grid_clear_keys, dim=n, device=self.device, inputs=[self.keys, g])
        wp.launch(k.cell_grid_keys, dim=n, device=self.device, inputs=[positions, groups, g, self.keys, self.ids])
        wp.utils.radix_sort_pairs(self.keys, self.ids, n, 0, self.end_bit)
        wp.launch(k.cell_grid_ranges, dim=n, device=self.device, inputs=[self.keys, n, g])

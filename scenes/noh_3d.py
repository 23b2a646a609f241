"""Noh implosion in 3D: spherical convergence on the octant [0, L]^3, post-shock density 64
(set-up and analysis in scenes/_noh_multid.py). Default: 24 cells per side of L = 1.2 cm, no
jitter, to t = 0.6 us.
"""

from __future__ import annotations

from dataclasses import dataclass

from wsph.scenes import _noh_multid as noh

DESCRIPTION = "Noh implosion in 3D (an octant, spherical convergence, post-shock density 64)"
DIM, GEOMETRY = 3, "planar"

ERROR_LABEL = noh.ERROR_LABEL


@dataclass
class Params(noh.NohParams):
    """The defaults of this scene (see ``NohParams``)."""

    resolution: int = noh.cells_param(24)
    size: float = noh.size_param(1.2)


particle_counts, build, analyse, plot = noh.scene_functions("noh_3d", DIM, GEOMETRY)


if __name__ == "__main__":
    from wsph.runner import main_script

    raise SystemExit(main_script())

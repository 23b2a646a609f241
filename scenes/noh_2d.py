"""Noh implosion in 2D planar: cylindrical convergence on the quadrant [0, L]^2, post-shock
density 16 (set-up and analysis in scenes/_noh_multid.py). Default: 100 cells per side of
L = 1.0 cm, no jitter, to t = 0.6 us.
"""

from __future__ import annotations

from dataclasses import dataclass

from wsph.scenes import _noh_multid as noh

DESCRIPTION = "Noh implosion in 2D planar (cylindrical convergence, post-shock density 16)"
DIM, GEOMETRY = 2, "planar"

ERROR_LABEL = noh.ERROR_LABEL


@dataclass
class Params(noh.NohParams):
    """The 2D planar Noh problem: ``NohParams`` as it is."""


particle_counts, build, analyse, plot = noh.scene_functions("noh_2d", DIM, GEOMETRY)


if __name__ == "__main__":
    from wsph.runner import main_script

    raise SystemExit(main_script())

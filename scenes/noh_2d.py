"""Noh implosion in 2D planar (cylindrical convergence, post-shock density 16).

Quadrant/octant [0, L]^2 with reflecting planes through the centre and the outer faces
held at the inflow velocity (see scenes/_noh_multid.py); gamma 5/3, rho0 = 1 g/cc, cold gas,
unit inflow speed, tensor viscosity C1 = 1.0, C2 = 0.75, hourglass control. Default:
100 cells per side of L = 1.0 cm, jitter 0.0 spacings, t = 0.6 us.
"""

from __future__ import annotations

from dataclasses import dataclass

from wsph.scenes import _noh_multid as noh

DESCRIPTION = "Noh implosion in 2D planar (cylindrical convergence, post-shock density 16)"
DIM, GEOMETRY = 2, "planar"

#: what the headline error of ``wsph study`` is (the study plot's y axis)
ERROR_LABEL = 'L1 density error on [r_s/4, 7 r_s/4] [g/cc],\nmean of the three rays'

@dataclass
class Params(noh.NohParams):
    """The 2D planar Noh problem: ``NohParams`` as it is."""


def particle_counts(params) -> tuple[int, int]:
    return noh.particle_counts(DIM, params)


def build(params):
    return noh.build("noh_2d", DIM, GEOMETRY, params)


def analyse(sim, params) -> dict:
    return noh.analyse(sim, params, DIM, GEOMETRY)


def plot(sim, params, path):
    noh.plot(sim, params, path, DIM, GEOMETRY, "noh_2d")


if __name__ == "__main__":
    import sys

    from wsph.runner import main

    sys.exit(main(sys.modules[__name__]))

"""Noh implosion in axisymmetric RZ (the seed's quarter plane), against the exact solution.

Quadrant/octant [0, L]^2 with reflecting planes through the centre and the outer faces
held at the inflow velocity (see scenes/_noh_multid.py); gamma 5/3, rho0 = 1 g/cc, cold gas,
unit inflow speed, tensor viscosity C1 = 1.0, C2 = 0.75, hourglass control. Default:
100 cells per side of L = 5.0 cm, jitter 0.02 spacings, t = 3.0 us.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from wsph.scenes import _noh_multid as noh

DESCRIPTION = "Noh implosion in axisymmetric RZ (the seed's quarter plane), against the exact solution"
DIM, GEOMETRY = 2, "rz"

#: what the headline error of ``wsph study`` is (the study plot's y axis)
ERROR_LABEL = 'L1 density error on [r_s/4, 7 r_s/4] [g/cc],\nmean of the three rays'

@dataclass
class Params(noh.NohParams):
    """The defaults of this scene (see ``NohParams``)."""

    T_END: ClassVar[float] = 3.0  # us
    size: float = noh.size_param(5.0)
    jitter: float = noh.jitter_param(0.02)


def particle_counts(params) -> tuple[int, int]:
    return noh.particle_counts(DIM, params)


def build(params):
    return noh.build("noh_rz", DIM, GEOMETRY, params)


def analyse(sim, params) -> dict:
    return noh.analyse(sim, params, DIM, GEOMETRY)


def checks(metrics, params):
    """The seed problem's targets: mean density for R in [0.2, 0.8] cm within 5% of the exact
    post-shock value along z = 0 and the axis, 10% along the diagonal; the shock (half the
    post-shock density) within 0.05 cm of its exact radius on all three rays."""
    rays = (("x", "z = 0", 0.05), ("y", "axis", 0.05), ("diagonal", "diagonal", 0.10))
    out = []
    for ray, label, allowed in rays:
        err = metrics[f"density_rel_error_{ray}"]
        out.append((f"mean density on the {label} ray within {100 * allowed:.0f}% of "
                    f"{metrics['post_shock_density_exact']:g}", abs(err) <= allowed,
                    f"{metrics[f'density_mean_{ray}']:.2f} ({100 * err:+.1f}%)"))
    for ray, label, _ in rays:
        off = metrics[f"shock_radius_{ray}"] - metrics["shock_radius_exact"]
        out.append((f"shock on the {label} ray within 0.05 cm", abs(off) <= 0.05, f"{off:+.3f} cm"))
    return out


def plot(sim, params, path):
    noh.plot(sim, params, path, DIM, GEOMETRY, "noh_rz")


if __name__ == "__main__":
    import sys

    from wsph.runner import main

    sys.exit(main(sys.modules[__name__]))

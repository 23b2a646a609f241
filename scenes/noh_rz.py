"""Noh implosion in axisymmetric RZ, the seed's quarter plane: spherical convergence, post-shock
density 64 (set-up and analysis in scenes/_noh_multid.py). Default: 100 cells per side of
L = 5.0 cm with 2% jitter, to t = 3.0 us, the seed's acceptance checks.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from wsph.scenes import _noh_multid as noh

DESCRIPTION = "Noh implosion in axisymmetric RZ (the seed's quarter plane), against the exact solution"
DIM, GEOMETRY = 2, "rz"

ERROR_LABEL = noh.ERROR_LABEL


@dataclass
class Params(noh.NohParams):
    """The defaults of this scene (see ``NohParams``)."""

    T_END: ClassVar[float] = 3.0  # us
    size: float = noh.size_param(5.0)
    jitter: float = noh.fields.jitter(0.02)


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


particle_counts, build, analyse, plot = noh.scene_functions("noh_rz", DIM, GEOMETRY)


if __name__ == "__main__":
    from wsph.runner import main_script

    raise SystemExit(main_script())

"""Parameter fields that several scenes declare alike: the same flag, range and help text, each
scene with its own default (``c1: float = fields.c1(1.0)``). See :func:`wsph.params.param`."""

from __future__ import annotations

from wsph.params import param

GEOMETRIES_1D = ("planar", "cylindrical", "spherical")


def geometry_1d(default: str = "spherical"):
    """``--geometry`` of a 1D scene: planar, cylindrical or spherical symmetry."""
    return param(default, choices=GEOMETRIES_1D, help="planar | cylindrical | spherical")


def gamma(default: float):
    """``--gamma``: the ideal gas's ratio of specific heats."""
    return param(default, gt=1.0, help="ratio of specific heats")


def c1(default: float):
    """``--c1``: the linear artificial-viscosity coefficient."""
    return param(default, ge=0.0, help="linear viscosity coefficient")


def c2(default: float):
    """``--c2``: the quadratic artificial-viscosity coefficient."""
    return param(default, ge=0.0, help="quadratic viscosity coefficient")


def cfl(default: float):
    """``--cfl``: the Courant number of the time step."""
    return param(default, gt=0.0, le=1.0, help="Courant number")


def hourglass(default: float = 0.1):
    """``--hourglass``: the hourglass-control coefficient (0 switches it off)."""
    return param(default, ge=0.0, help="hourglass coefficient (0: off)")


def jitter(default: float = 0.0):
    """``--jitter``: random displacement of the interior particles, in spacings."""
    return param(default, ge=0.0, lt=0.25, unit="spacings", help="interior jitter")


def seed():
    """``--seed``: the random seed of the jitter."""
    return param(0, min=0, help="jitter random seed")


def support(default: float = 2.0):
    """``--support`` of the 1D gas scenes: the neighbour search radius in spacings."""
    return param(default, gt=1.0, le=8.0, help="search radius / spacing")

"""Shared set-up and analysis of the multi-dimensional Noh scenes (RZ, 2D planar, 3D).

The domain is the first quadrant / octant ``[0, L]^dim`` of the implosion: reflecting
planes (the symmetry axis r = 0 in RZ) on the coordinate planes through the centre, and the
outer faces held at the inflow velocity ``v = -x/|x|`` (unit speed toward the centre).
Convergence is spherical in RZ and 3D, cylindrical in 2D planar; the exact solution is
:func:`wsph.analytic.noh_solution` for that geometry. Errors are measured along rays:
stress particles within half an initial spacing of the ray, as a function of the distance
from the centre.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from wsph.analytic import l1_error, mean_in_window, noh_post_shock_density, noh_solution, shock_position
from wsph.lattice import grid_lattice
from wsph.params import Params as BaseParams
from wsph.params import param
from wsph.scene import (Body, FixedVelocity, HourglassControl, IdealGas, ReflectingPlane, ScalarViscosity, Scene,
                        TensorViscosity)
from wsph.scenes import _fields as fields


#: transverse factor of the shock-normal tensor viscosity in the gas-dynamics scenes: the
#: same value as the 1D hoop factor (ScalarViscosity.hoop_factor), for the same reason
TRANSVERSE_FACTOR = ScalarViscosity.hoop_factor

#: the density of the multi-dimensional gas scenes: the stress particles' own motion (see
#: ``Scene.density_update``; the motion is the same either way, only the density field differs)
DENSITY_UPDATE = "stress_lattice"


def density_update_param(default: str = DENSITY_UPDATE):
    """The ``--density-update`` field with ``default``."""
    return param(default, choices=("stress_lattice", "gradient"),
                 help="stress_lattice (density from the divergence of the stress particles' own velocity over "
                      "their stress neighbours) | gradient (from the MLS velocity gradient of the motion "
                      "particles, docs/method.md's continuity); the motion is the same")


@dataclass
class GasForm(BaseParams):
    """The viscosity form and the density update of the multi-dimensional gas scenes."""

    transverse_factor: float | None = param(TRANSVERSE_FACTOR, ge=-0.4, le=1.0, allow=("none",),
                                            help="tensor viscosity: shock-normal form with this factor on the "
                                                 "transverse directions (default "
                                                 f"{TRANSVERSE_FACTOR:g}, as the 1D hoop factor); 'none': the "
                                                 "seed's per-direction form")
    density_update: str = density_update_param()


def cells_param(default: int):
    """``--resolution`` of the Noh scenes: cells per side."""
    return param(default, min=2, help="cells per side")


def size_param(default: float):
    """``--size`` of the Noh scenes: the side of the quadrant / octant [cm]."""
    return param(default, gt=0.0, unit="cm", help="domain side L")


@dataclass
class NohParams(GasForm):
    """The multi-dimensional Noh problem (the 2D planar scene's defaults; each scene's
    ``Params`` changes the ones that differ)."""

    T_END: ClassVar[float] = 0.6  # us
    resolution: int = cells_param(100)
    size: float = size_param(1.0)
    gamma: float = fields.gamma(5.0 / 3.0)
    jitter: float = fields.jitter(0.0)
    seed: int = fields.seed()
    c1: float = fields.c1(1.0)
    c2: float = fields.c2(0.75)
    hourglass: float = fields.hourglass()
    hourglass_quadratic: bool = param(False, help="hourglass velocity scale c + |delta| (the earlier form) instead "
                                                  "of c plus the part of delta that does not close the pair")
    cfl: float = fields.cfl(0.5)
    momentum: str = param("compatible", choices=("compatible", "direct"), help="compatible (default) | direct")


def particle_counts(dim: int, params) -> tuple[int, int]:
    """(motion, stress): N^dim cell centres and (N + 1)^dim nodes of the N-cell grid."""
    return params.resolution ** dim, (params.resolution + 1) ** dim


def build(name: str, dim: int, geometry: str, params) -> Scene:
    h = params.size / params.resolution
    lattice = grid_lattice([0.0] * dim, [params.size] * dim, h, geometry, jitter=params.jitter, seed=params.seed)

    def inflow(x):
        r = np.linalg.norm(x[:, :dim], axis=1, keepdims=True)
        v = np.zeros_like(x)
        v[:, :dim] = -x[:, :dim] / np.maximum(r, 1e-300)
        return v

    gas = Body("gas", lattice, IdealGas(params.gamma), density=1.0, energy=0.0, velocity=inflow)
    y = lattice.stress_positions
    outer = np.flatnonzero((np.abs(y[:, :dim] - params.size) <= 1e-9 * h).any(axis=1))
    conditions = [ReflectingPlane(axis=k, position=0.0) for k in range(dim)]
    conditions.append(FixedVelocity(0, "stress", outer, inflow, "xyz"[:dim]))
    return Scene(
        name=name, geometry=geometry, bodies=[gas],
        t_end=params.end_time(),
        boundary_conditions=conditions,
        viscosity=TensorViscosity(params.c1, params.c2, transverse_factor=params.transverse_factor),
        hourglass=HourglassControl(params.hourglass, quadratic=params.hourglass_quadratic) if params.hourglass > 0 else None,
        cfl=params.cfl,
        momentum=params.momentum,
        density_update=params.density_update,
    )


def scene_functions(name: str, dim: int, geometry: str):
    """``(particle_counts, build, analyse, plot)`` of the Noh scene ``name`` in ``dim``
    dimensions and ``geometry``: what scenes/noh_2d.py, noh_3d.py and noh_rz.py export."""
    def scene_particle_counts(params) -> tuple[int, int]:
        return particle_counts(dim, params)

    def scene_build(params) -> Scene:
        return build(name, dim, geometry, params)

    def scene_analyse(sim, params) -> dict:
        return analyse(sim, params, dim, geometry)

    def scene_plot(sim, params, path):
        plot(sim, params, path, dim, geometry, name)

    return scene_particle_counts, scene_build, scene_analyse, scene_plot


#: what the headline error of ``wsph study`` is for the Noh scenes (the study plot's y axis)
ERROR_LABEL = 'L1 density error on [r_s/4, 7 r_s/4] [g/cc],\nmean of the three rays'


def convergence(dim: int, geometry: str) -> str:
    return "cylindrical" if (geometry == "planar" and dim == 2) else "spherical"


def ray_profile(positions: np.ndarray, values: np.ndarray, direction, width: float):
    """(distance from the centre, values) of the particles within ``width`` [cm] of the ray
    from the origin along ``direction``, sorted by distance."""
    u = np.asarray(direction, dtype=np.float64)
    u = u / np.linalg.norm(u)
    x = positions[:, : len(u)]
    along = x @ u
    off = np.linalg.norm(x - np.outer(along, u), axis=1)
    keep = (off <= width) & (along >= 0)
    r = np.linalg.norm(x[keep], axis=1)
    order = np.argsort(r)
    return r[order], values[keep][order]


def rays(dim: int) -> dict:
    if dim == 2:
        return {"x": (1.0, 0.0), "y": (0.0, 1.0), "diagonal": (1.0, 1.0)}
    return {"x": (1.0, 0.0, 0.0), "z": (0.0, 0.0, 1.0), "diagonal": (1.0, 1.0, 1.0)}


#: the rays as the axes name them (the keys of the metrics stay x / y / z / diagonal)
RAY_NAMES = {
    (2, "rz"): {"x": "along r (z = 0)", "y": "along z (the axis r = 0)", "diagonal": "diagonal r = z"},
    (2, "planar"): {"x": "along x (y = 0)", "y": "along y (x = 0)", "diagonal": "diagonal x = y"},
    (3, "planar"): {"x": "along x", "z": "along z", "diagonal": "diagonal x = y = z"},
}


def _clip_half_plane(poly: np.ndarray, axis: int) -> np.ndarray:
    """The part of polygon ``poly`` (K, 2) with ``x[axis] >= 0`` (Sutherland-Hodgman)."""
    out = []
    for i in range(len(poly)):
        a, b = poly[i], poly[(i + 1) % len(poly)]
        if a[axis] >= 0:
            out.append(a)
        if (a[axis] >= 0) != (b[axis] >= 0):
            out.append(a + a[axis] / (a[axis] - b[axis]) * (b - a))
    return np.array(out)


def geometric_density(positions: np.ndarray, mass: np.ndarray, geometry: str, within: float):
    """Mass over the volume of each stress particle's region, for 2D scenes: the Voronoi cell
    of the stress particles (mirrored in the two planes through the centre, clipped to the
    quadrant; per radian, ``int r dA``, in RZ). NaN beyond distance ``within`` [cm] of the
    centre and where scipy is missing. A diagnostic: the continuity density is the integral
    of the MLS divergence along the particle's path, this one is where the particles are."""
    out = np.full(len(mass), np.nan)
    try:
        from scipy.spatial import Voronoi
    except ImportError:
        return out
    y = positions[:, :2]
    vor = Voronoi(np.concatenate([y, y * [-1.0, 1.0], y * [1.0, -1.0], -y]))
    r = np.linalg.norm(y, axis=1)
    for i in np.flatnonzero(r <= within):
        region = vor.regions[vor.point_region[i]]
        if len(region) == 0 or -1 in region:
            continue
        poly = _clip_half_plane(_clip_half_plane(vor.vertices[region], 0), 1)
        if len(poly) < 3:
            continue
        x0, y0 = poly[:, 0], poly[:, 1]
        x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
        cross = x0 * y1 - x1 * y0
        volume = abs(((x0 + x1) * cross).sum() / 6.0) if geometry == "rz" else abs(0.5 * cross.sum())
        out[i] = mass[i] / volume
    return out


def closest_pair(positions: np.ndarray) -> float:
    """Smallest distance [cm] between two particles of one set (real particles only, not mirror
    images); NaN where scipy is missing. A check on the particle arrangement: the method has no
    force that keeps stress particles apart, and particles that bunch up are a defect the density
    may not show."""
    try:
        from scipy.spatial import cKDTree
    except ImportError:
        return float("nan")
    distance, _ = cKDTree(positions).query(positions, k=2)
    return float(distance[:, 1].min())


#: why a geometric diagnostic is NaN without scipy
NO_SCIPY = "needs scipy: pip install 'wsph[geometry]'"
#: why a shock radius is NaN
NO_SHOCK = "the density never falls through half the post-shock value along this ray: no shock found"


def add_closest_pairs(out: dict, fields: dict, h0: float):
    """``min_{stress,motion}_distance``: :func:`closest_pair` of each set, in initial spacings."""
    for name in ("stress", "motion"):
        out[f"min_{name}_distance"] = closest_pair(fields[name]["positions"]) / h0
        if not np.isfinite(out[f"min_{name}_distance"]):
            out.setdefault("notes", {})[f"min_{name}_distance"] = NO_SCIPY


def analyse(sim, params, dim: int, geometry: str, window=(0.2, 0.8)) -> dict:
    fields = sim.fields()
    s = fields["stress"]
    t = sim.time_now()
    conv = convergence(dim, geometry)
    rho_post = noh_post_shock_density(params.gamma, conv)
    exact_rs = noh_solution(np.array([1.0]), t, gamma=params.gamma, geometry=conv)["shock_radius"]
    h0 = params.size / params.resolution
    out = {"shock_radius_exact": exact_rs, "post_shock_density_exact": rho_post, "spacing": h0}
    lo, hi = window[0] * exact_rs, window[1] * exact_rs
    errors = []
    geo = geometric_density(s["positions"], s["mass"], geometry, 1.2 * hi) if dim == 2 else None
    for label, u in rays(dim).items():
        r, rho = ray_profile(s["positions"], s["density"], u, 0.5 * h0)
        exact = noh_solution(r, t, gamma=params.gamma, geometry=conv)["rho"]
        out[f"density_mean_{label}"] = mean_in_window(r, rho, lo, hi)
        out[f"density_rel_error_{label}"] = out[f"density_mean_{label}"] / rho_post - 1.0
        if geo is not None and np.isfinite(geo).any():
            rg, rho_geo = ray_profile(s["positions"], geo, u, 0.5 * h0)
            keep = np.isfinite(rho_geo)
            out[f"density_geometric_mean_{label}"] = mean_in_window(rg[keep], rho_geo[keep], lo, hi)
        out[f"shock_radius_{label}"] = shock_position(r, rho, 0.5 * rho_post)
        if not np.isfinite(out[f"shock_radius_{label}"]):
            out.setdefault("notes", {})[f"shock_radius_{label}"] = NO_SHOCK
        l1 = l1_error(r, rho, exact, 0.25 * exact_rs, 1.75 * exact_rs)
        out[f"l1_density_{label}"] = l1
        errors.append(l1)
    out["error"] = float(np.mean(errors))
    add_closest_pairs(out, fields, h0)
    out["min_density"] = float(s["density"].min())
    out["finite"] = bool(np.isfinite(s["density"]).all())
    return out


def plot(sim, params, path, dim: int, geometry: str, title: str):
    from wsph.io.plot import particles_and_rays_plot

    s = sim.fields()["stress"]
    t = sim.time_now()
    conv = convergence(dim, geometry)
    h0 = params.size / params.resolution
    names = RAY_NAMES[(dim, geometry)]
    profiles = [(names[label], *ray_profile(s["positions"], s["density"], u, 0.5 * h0), u)
                for label, u in rays(dim).items()]
    rr = np.linspace(1e-6, params.size, 2000)
    solution = noh_solution(rr, t, gamma=params.gamma, geometry=conv)
    exact = solution["rho"]
    pts = s["positions"]
    if dim == 3:  # a slab around the z = 0 plane
        slab = pts[:, 2] <= 0.75 * h0
        pts, rho = pts[slab], s["density"][slab]
    else:
        rho = s["density"]
    kind = {"rz": "axisymmetric RZ", "planar": f"{dim}D planar"}[geometry]
    slab = ", the slab z < 0.75 h" if dim == 3 else ""
    particles_and_rays_plot(path, f"Noh implosion, {kind} ({conv} convergence), {len(s['density'])} stress particles, "
                            f"t = {t:.3g} us{slab}", pts, rho, profiles, rr, exact,
                            xlabel=("r [cm]" if geometry == "rz" else "x [cm]"),
                            ylabel=("z [cm]" if geometry == "rz" else "y [cm]"),
                            shock_radius=solution["shock_radius"], density_post=noh_post_shock_density(params.gamma, conv),
                            exact_label=f"exact (Noh 1987, {conv}, gamma {params.gamma:.3g})")

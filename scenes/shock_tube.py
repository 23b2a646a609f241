"""Planar shock tubes against the exact Riemann solution: Sod, the 123 problem, LeBlanc.

One 1D planar body of ideal gas holds both sides of the diaphragm: the density, energy and
velocity jump at ``x0``, and every particle gets its share of the initial data (cell
averages, below). Presets (``--problem``):

=========  ===========================  ===============================  =====  ======  ====
problem    left (rho, u, p)             right (rho, u, p)                gamma  x0      t
=========  ===========================  ===============================  =====  ======  ====
sod        1, 0, 1                      0.125, 0, 0.1                    1.4    0.5     0.2
123        1, -2, 0.4                   1, 2, 0.4                        1.4    0.5     0.15
leblanc    1, 0, (gamma-1) 0.1          0.001, 0, (gamma-1) 1e-10        5/3    3       6
=========  ===========================  ===============================  =====  ======  ====

on [0, 1] (Sod, 123) and [0, 9] (LeBlanc) [cm, g/cc, cm/us, Mbar, us]. Sod and LeBlanc have
reflecting planes at both ends (no wave reaches them by the end time). In the 123 problem
the gas leaves the tube at 2 cm/us: a wall would send a shock back in that meets the fan
heads by t = 0.15, so the two end stress particles are pistons moving with the gas
(prescribed velocity -2 and +2 cm/us), which emit no wave; the exact solution then holds on
the whole body.

Lattice (``--lattice``): ``uniform`` (default; ``--resolution`` N cells, N + 1 stress
particles, the diaphragm on a node, so particles of different mass) or ``equal-mass``
(:func:`wsph.lattice.equal_mass_line_lattice`: the cells of each side hold equal masses, the
diaphragm is a node and the spacing jumps there by the density ratio).

Initial data: each stress particle gets the mean density and specific internal energy of
its dual cell (``rho_s = M_s / V_s``, ``e_s = E_s / M_s``), each motion particle the mean
velocity of its cell; the motion masses follow from the stress densities
(:meth:`wsph.lattice.Lattice.motion_masses`). So the particles carry exactly the mass,
momentum and energy of the initial data, and only the stress particle on the diaphragm has
a mixed state.

Reported (``analyse``): ``l1_density`` over the tube (mean absolute density error, g/cc,
:func:`wsph.analytic.l1_error`), the shock position (density half-way between the star and
the unshocked right state, outermost crossing) and its offset in spacings, the pressure
blip at the contact (largest ``|p - p*| / p*`` over stress particles within
``--blip-spacings`` (5) of their own spacings of the exact contact, with its signed
extremes), minimum density, pressure and energy, and the total energy change.
"""

from __future__ import annotations

from dataclasses import dataclass

import math

import numpy as np

from wsph.analytic import l1_error, riemann_solution, shock_position
from wsph.lattice import equal_mass_line_lattice, line_cell_bounds, line_lattice, radial_volume
from wsph.params import Params as BaseParams
from wsph.params import param
from wsph.scene import Body, FixedVelocity, IdealGas, ReflectingPlane, ScalarViscosity, Scene, SceneError
from wsph.scenes import _fields as fields

DESCRIPTION = "Planar shock tubes (Sod, 123, LeBlanc; --problem), 1D, against the exact Riemann solution"

#: the presets: left / right states (rho [g/cc], u [cm/us], p [Mbar]), gamma, tube, diaphragm, end time
PROBLEMS = {
    "sod": dict(left=(1.0, 0.0, 1.0), right=(0.125, 0.0, 0.1), gamma=1.4, lo=0.0, hi=1.0, x0=0.5, t_end=0.2,
                resolution=400),
    "123": dict(left=(1.0, -2.0, 0.4), right=(1.0, 2.0, 0.4), gamma=1.4, lo=0.0, hi=1.0, x0=0.5, t_end=0.15,
                resolution=400),
    "leblanc": dict(left=(1.0, 0.0, (5.0 / 3.0 - 1.0) * 0.1), right=(1.0e-3, 0.0, (5.0 / 3.0 - 1.0) * 1.0e-10),
                    gamma=5.0 / 3.0, lo=0.0, hi=9.0, x0=3.0, t_end=6.0, resolution=900),
}

STUDY_COLUMNS = ("shock_position", "contact_blip", "min_density")
#: what the headline error of ``wsph study`` is
ERROR_LABEL = "L1 density error over the tube [g/cc]\n(spacing-weighted mean |rho - exact|)"


@dataclass
class Params(BaseParams):
    """A 1D shock tube (Sod by default; Toro's test 2 as "123", LeBlanc)."""

    problem: str = param("sod", choices=sorted(PROBLEMS), help="preset")
    resolution: int | None = param(None, min=4,
                                   help="cells (motion particles) in the tube; stress particles = cells + 1 "
                                        "(default: sod 400, 123 400, leblanc 900)")
    lattice: str = param("uniform", choices=("uniform", "equal-mass"),
                         help="uniform spacing (default) or cells of equal mass")
    c1: float = fields.c1(1.0)
    c2: float = fields.c2(1.0)
    cfl: float = fields.cfl(0.5)
    support: float = fields.support()
    blip_spacings: float = param(5.0, gt=0.0,
                                 help="half width of the window around the contact for the pressure blip, in spacings")

    def end_time(self) -> float:
        """``t_end`` when given, else the preset's end time [us]."""
        t_end = getattr(self, "t_end", None)
        return float(t_end) if t_end is not None else PROBLEMS[self.problem]["t_end"]


def particle_counts(params) -> tuple[int, int]:
    """(motion, stress) particle counts: one motion particle per cell, cells + 1 nodes."""
    n = resolution(params)
    return n, n + 1


def preset(params) -> dict:
    return PROBLEMS[params.problem]


def resolution(params) -> int:
    n = params.resolution if params.resolution is not None else preset(params)["resolution"]
    if int(n) < 4:
        raise SceneError("resolution", f"need at least 4 cells (got {n})")
    return int(n)


def _overlap(a, b, lo, hi):
    """Length of [a, b] inside [lo, hi] (arrays a, b)."""
    return np.clip(np.minimum(b, hi) - np.maximum(a, lo), 0.0, None)


def cell_averages(lattice, pr: dict):
    """Per stress particle: mean density and specific energy of its dual cell; per motion
    particle: mean velocity of its cell, for the two-state initial data ``pr`` (planar)."""
    (rl, ul, pl), (rr, ur, pright), g, x0 = pr["left"], pr["right"], pr["gamma"], pr["x0"]
    s_lo, s_hi, m_lo, m_hi = line_cell_bounds(lattice)
    big = 1.0e30
    sl, sr = _overlap(s_lo, s_hi, -big, x0), _overlap(s_lo, s_hi, x0, big)
    mass = rl * sl + rr * sr
    internal = (pl * sl + pright * sr) / (g - 1.0)
    density = mass / radial_volume(s_lo, s_hi, "planar")
    energy = internal / mass
    ml, mr = _overlap(m_lo, m_hi, -big, x0), _overlap(m_lo, m_hi, x0, big)
    u = (rl * ul * ml + rr * ur * mr) / (rl * ml + rr * mr)
    velocity = np.zeros((lattice.n_motion, 3))
    velocity[:, 0] = u
    return density, energy, velocity


def build(params) -> Scene:
    pr = preset(params)
    n = resolution(params)
    lo, hi, x0 = pr["lo"], pr["hi"], pr["x0"]
    if params.lattice == "uniform":
        lattice = line_lattice(hi - lo, n + 1, "planar", origin=lo)
    else:
        rl, rr = pr["left"][0], pr["right"][0]
        try:
            lattice = equal_mass_line_lattice(lo, hi, n, lambda x: np.where(x < x0, rl, rr), breaks=[x0])
        except ValueError as exc:
            raise SceneError("lattice", f"equal-mass lattice of {n} cells: {exc}") from None
    density, energy, velocity = cell_averages(lattice, pr)
    gas = Body("gas", lattice, IdealGas(pr["gamma"]), density=density, energy=energy, velocity=velocity)
    if params.problem == "123":
        # pistons moving with the gas: no wave from the ends
        conditions = [FixedVelocity(0, "stress", [0], (pr["left"][1], 0.0, 0.0), "x"),
                      FixedVelocity(0, "stress", [-1], (pr["right"][1], 0.0, 0.0), "x")]
    else:
        conditions = [ReflectingPlane(axis=0, position=lo), ReflectingPlane(axis=0, position=hi)]
    return Scene(
        name="shock_tube",
        geometry="planar",
        bodies=[gas],
        t_end=params.end_time(),
        boundary_conditions=conditions,
        viscosity=ScalarViscosity(params.c1, params.c2),
        cfl=params.cfl,
        support_scale=params.support,
        boundary_support_scale=params.support + 1.0,
    )


def _profile(sim):
    f = sim.fields()
    s, m = f["stress"], f["motion"]
    order = np.argsort(s["positions"][:, 0])
    mo = np.argsort(m["positions"][:, 0])
    return ({k: s[k][order] for k in ("density", "pressure", "energy", "spacing")} | {"x": s["positions"][order, 0]},
            {"x": m["positions"][mo, 0], "u": m["velocity"][mo, 0]})


def analyse(sim, params) -> dict:
    pr = preset(params)
    s, m = _profile(sim)
    t = sim.time_now()
    x = s["x"]
    exact = riemann_solution(x, t, pr["left"], pr["right"], pr["gamma"], x0=pr["x0"])
    star = exact["star"]
    n = resolution(params)
    h0 = (pr["hi"] - pr["lo"]) / n
    out = {}
    lo, hi = max(pr["lo"], x.min()), min(pr["hi"], x.max())
    out["error"] = out["l1_density"] = l1_error(x, s["density"], exact["rho"], lo, hi)
    exact_u = riemann_solution(m["x"], t, pr["left"], pr["right"], pr["gamma"], x0=pr["x0"])["u"]
    out["l1_velocity"] = l1_error(m["x"], m["u"], exact_u, lo, hi)
    out["l1_pressure"] = l1_error(x, s["pressure"], exact["p"], lo, hi)
    if star.right_shock:
        x_shock_exact = pr["x0"] + star.right_head * t
        level = 0.5 * (star.rho_right + pr["right"][0])
        out["shock_position"] = shock_position(x, s["density"], level)
        out["shock_position_exact"] = x_shock_exact
        out["shock_offset_spacings"] = (out["shock_position"] - x_shock_exact) / h0
    else:
        out["shock_position"] = math.nan
    x_contact = pr["x0"] + star.contact * t
    near = np.abs(x - x_contact) <= params.blip_spacings * s["spacing"]
    if near.any() and star.p > 0:
        rel = s["pressure"][near] / star.p - 1.0
        out["contact_blip"] = float(np.max(np.abs(rel)))
        out["contact_blip_max"] = float(rel.max())
        out["contact_blip_min"] = float(rel.min())
    out["contact_position_exact"] = x_contact
    out["p_star"] = star.p
    out["u_star"] = star.u
    out["min_density"] = float(s["density"].min())
    out["min_pressure"] = float(s["pressure"].min())
    out["min_energy"] = float(s["energy"].min())
    if params.problem == "123":
        centre = int(np.argmin(np.abs(x - pr["x0"])))
        out["centre_density"] = float(s["density"][centre])
        out["centre_density_exact"] = star.rho_left
    budget0, budget = sim.initial_energy, sim.energy_budget()
    out["energy_change_relative"] = (budget["total"] - budget0["total"]) / abs(budget0["total"])
    # the pistons of the 123 problem take the work p u t out of the tube at each end (no wave
    # reaches them, so p and u there stay the initial ones); walls do no work
    work_out = 0.0
    if params.problem == "123":
        (_, ul, pl), (_, ur, p_r) = pr["left"], pr["right"]
        work_out = (p_r * ur - pl * ul) * t
    out["energy_change_expected"] = 0.0 - work_out / abs(budget0["total"])
    out["spacing"] = h0
    out["n_cells"] = n
    return out


def checks(metrics, params):
    out = []
    finite = all(math.isfinite(v) for v in (metrics["l1_density"], metrics["min_density"], metrics["min_pressure"]))
    out.append(("run finite, density and pressure positive", finite and metrics["min_density"] > 0
                and metrics["min_pressure"] >= 0, f"min rho {metrics['min_density']:.4g}, "
                                                   f"min p {metrics['min_pressure']:.4g}"))
    # LeBlanc's shock runs ahead at these resolutions (the excess heat of the contact; it falls
    # with resolution): reported, not checked
    if params.problem == "sod" and math.isfinite(metrics.get("shock_position", math.nan)):
        off = metrics["shock_offset_spacings"]
        out.append(("shock within 2 spacings of the exact position", abs(off) <= 2.0,
                    f"{metrics['shock_position']:.4f} vs {metrics['shock_position_exact']:.4f} ({off:+.2f} spacings)"))
    change = metrics["energy_change_relative"] - metrics["energy_change_expected"]
    out.append(("total energy within 1% of the initial energy less the pistons' work", abs(change) <= 0.01,
                f"{100 * metrics['energy_change_relative']:+.3f}% (pistons {100 * metrics['energy_change_expected']:+.3f}%)"))
    return out


def plot(sim, params, path):
    from wsph.io.plot import _pyplot

    pr = preset(params)
    s, m = _profile(sim)
    t = sim.time_now()
    xx = np.linspace(min(pr["lo"], s["x"].min()), max(pr["hi"], s["x"].max()), 4000)
    exact = riemann_solution(xx, t, pr["left"], pr["right"], pr["gamma"], x0=pr["x0"])
    plt = _pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(10.4, 7.6))
    panels = [("density [g/cc]", s["x"], s["density"], exact["rho"]), ("velocity [cm/us]", m["x"], m["u"], exact["u"]),
              ("pressure [Mbar]", s["x"], s["pressure"], exact["p"]),
              ("specific energy [Mbar cc/g]", s["x"], s["energy"], exact["e"])]
    for ax, (label, x, v, ex) in zip(axes.ravel(), panels):
        ax.plot(xx, ex, "k-", lw=1.2, label="exact")
        ax.plot(x, v, ".", ms=3, color="tab:red", label="wsph " + ("motion" if "velocity" in label else "stress")
                + " particles")
        ax.set_xlabel("x [cm]")
        ax.set_ylabel(label)
        if params.problem == "leblanc" and ("density" in label or "pressure" in label):
            ax.set_yscale("log")
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    fig.suptitle(f"shock tube {params.problem}, {resolution(params)} cells ({params.lattice}), t = {t:.3g} us", fontsize=10)
    fig.tight_layout()
    import os

    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


if __name__ == "__main__":
    from wsph.runner import main_script

    raise SystemExit(main_script())

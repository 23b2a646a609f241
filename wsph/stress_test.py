"""The stress-test suite: stiff, extreme and near-vacuum cases that must end stable or with a
clear error, never with NaN output or a silent hang.

Each case is one :class:`Case` entry in :data:`CASES`: a name, a one-line description, the
parameters of its full and its quick (reduced) size, and a function
``run(params, device) -> dict`` that returns the measured quantity. :func:`run_cases` times
each case, turns a :class:`~wsph.simulation.SimulationFault` or a validation error into the
outcome "clear error" (with its message), and anything else (a non-finite number in the
result, an unexpected exception) into "FAILED". ``wsph stress-test [--quick]`` prints the
table and writes ``runs/stress_test/stress_test.json``; ``tests/test_stress.py`` runs every
case at its quick size.

Adding a case is one more ``Case(...)`` in :data:`CASES` with a function that builds a
:class:`~wsph.scene.Scene`, runs it and returns
``{"quantity": ..., "value": ..., "passed": ..., "steps": ..., ...}``.

Cases (units cm, g, us; Mbar):

* ``stiff_K*``: 1D elastic bar (an iron-like Mie-Grueneisen solid with strength) at rest
  between two rigid walls (mirror-image reflecting planes), carrying a small velocity
  pulse; every modulus (bulk modulus ``K = rho0 c0^2``, shear modulus, yield stress) is
  scaled by 1, 10, 100, 1e4, so ``K`` runs from 1.64 to 1.64e4 Mbar. The CFL step must
  scale as ``K^-1/2`` and the total energy error stay bounded (and, the problem being
  self-similar in ``t sqrt(K)``, be the same for every K). These replace the earlier gas
  cases (an ideal gas whose pressure was scaled): the solid exercises the strength and
  Mie-Grueneisen stages as well, and its walls are reflecting planes, which keep a body at
  rest exactly, where the gas box needed two held particles at each end.
* ``leapfrog_limit``: the largest frequency ``omega_max`` of the linearised (semi-discrete)
  acoustic operator of the gas box, by power iteration on finite differences of the
  acceleration, predicts the leapfrog limit ``dt_crit = 2 / omega_max``; fixed-dt runs at
  0.95 and 1.05 of it must stay bounded and grow, and the CFL default must sit inside it.
* ``sedov_ratio_1e6`` / ``sedov_ratio_1e9``: the seed's Sedov blast with hot/background
  energy ratios 1e6 and 1e9 (shock radius against the similarity solution).
* ``noh_gamma_1.1``: spherical Noh with gamma 1.1 (post-shock compression 21^3 = 9261).
* ``rarefaction_u2`` / ``rarefaction_u4``: a gas whose halves recede at +-2 and +-4 cm/us
  (Toro's test 2 state: rho 1, p 0.4, gamma 1.4); at +-4 a vacuum opens. Density and energy
  must stay positive (energy >= the floor).
* ``tension_1d`` / ``tension_2d``: a Johnson-Cook Armco iron bar (1D strain) or strip (2D
  plane strain) pulled apart by its ends at +-0.01 cm/us until it is 10% / 20% longer; it
  must yield and stay stable, and the smallest neighbour distance over the run (relative to
  the initial spacing) shows whether particles clump in tension.
* ``ring_wall``: a 2D elastic ring striking a rigid wall, the symmetric half of two rings
  colliding; its centre-of-mass velocity must reverse, energy hold, and the layout stay
  regular (minimum neighbour distance reported).
* ``impact_1d`` / ``impact_2d``: Johnson-Cook Armco iron, a bar and a block, striking a rigid
  wall at 10x the Taylor speed (0.221 cm/us): stable (1D: the stress behind the shock
  against the Hugoniot ``rho0 Us v``; 2D: energy and layout) or a clear error.
* ``copper_mirror_12_cadence20``: the copper Taylor bar (rho0 8.93, E 117 GPa, nu 0.35, yield
  0.4 GPa with a 0.1 GPa tangent modulus, 3.24 x 0.32 cm, 227 m/s) on a mirror wall at 12
  cells across the radius, sampled every 2 us with the host looking every 20 steps. It used
  to die with a segmentation fault near 20 us (the steps replayed after the blow-up rebuilt
  the neighbour lists from positions of 1e25 cm); it must end, stable or with a clear error.

Walls and symmetry planes are :class:`~wsph.scene.ReflectingPlane` mirror images. The solid
cases leave free surfaces to the weak form (a stress particle on the surface keeps the
material's stress, and the momentum equation's adjoint form makes the surface traction-free
in the integral sense) rather than the :class:`~wsph.scene.FreeSurface` projection: that
projection changes the stress the force uses after the energy update has used the
unprojected one, so it does work that the energy budget does not see (an elastic ring striking a
wall gains up to 2.1 times its initial energy within 18 us with it, 1e-3 without).
"""

from __future__ import annotations

import math
import time
import traceback
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .lattice import line_lattice
from .scene import Body, FixedVelocity, IdealGas, ReflectingPlane, ScalarViscosity, Scene, SceneError


@dataclass
class Case:
    """One stress test: ``run(params, device) -> dict`` at the ``full`` or ``quick`` size."""

    name: str
    description: str
    run: Callable[[dict, str], dict]
    full: dict
    quick: dict
    tags: tuple = ()


@dataclass
class CaseResult:
    """One row of the table. ``outcome``: "stable", "clear error" or "FAILED"."""

    case: str
    parameters: dict
    particles: int
    steps: int
    wall_s: float
    outcome: str
    quantity: str
    value: float | None
    passed: bool
    detail: str = ""
    extra: dict = field(default_factory=dict)


# ------------------------------------------------------------------------------- helpers
def _run_scene(scene: Scene, device: str, cadence: int = 50):
    from .simulation import Simulation

    return Simulation(scene, device=device, cadence=cadence, failure_path=_scratch_path(scene.name))


def _scratch_path(name: str) -> str:
    import os
    import tempfile

    return os.path.join(tempfile.gettempdir(), f"wsph_stress_{name}_last_good.h5")


def _all_finite(sim) -> bool:
    return all(np.isfinite(a).all() for g in sim.fields().values() for a in g.values())


# ------------------------------------------------------------------------------- stiff gas
def acoustic_box(n_stress: int, pressure: float, gamma: float = 1.4, amplitude: float = 1.0e-3,
                 noise: float = 0.0, fixed_dt: float | None = None, t_end: float = 1.0,
                 cfl: float = 0.5, length: float = 1.0, seed: int = 1) -> Scene:
    """1D planar gas at rest (rho 1 g/cc, ``pressure`` Mbar) between fixed walls at 0 and
    ``length`` cm, with a Gaussian velocity pulse of peak ``amplitude * c`` at the middle
    (width 0.05 length) plus optional random velocity ``noise * c`` (seeds every mode).
    No artificial viscosity: the run is the bare acoustic operator.

    Each wall holds its end stress particle *and* the motion particle next to it at rest.
    Holding only the end stress particle is not enough: uniform pressure is not a discrete
    equilibrium next to a one-sided fit, the first motion particle is pulled into the wall
    and, after about five wall-to-wall crossings, leaves through it (measured at 81
    particles, CFL 0.5: "particle left the neighbour-search domain" at step 1309).
    """
    lattice = line_lattice(length, n_stress, "planar")
    rho = 1.0
    energy = pressure / ((gamma - 1.0) * rho)
    c = math.sqrt(gamma * pressure / rho)
    x = lattice.motion_positions[:, 0]
    u = amplitude * c * np.exp(-(((x - 0.5 * length) / (0.05 * length)) ** 2))
    if noise:
        u = u + noise * c * np.random.default_rng(seed).uniform(-1.0, 1.0, x.shape)
    u[[0, -1]] = 0.0
    velocity = np.zeros((len(x), 3))
    velocity[:, 0] = u
    gas = Body("gas", lattice, IdealGas(gamma), density=rho, energy=energy, velocity=velocity)
    return Scene(name="acoustic_box", geometry="planar", bodies=[gas], t_end=t_end,
                 boundary_conditions=[FixedVelocity(0, "stress", [0, -1], (0.0, 0.0, 0.0), "x"),
                                      FixedVelocity(0, "motion", [0, -1], (0.0, 0.0, 0.0), "x")],
                 viscosity=None, cfl=cfl, fixed_dt=fixed_dt)


def _energy_history(sim, t_end: float, segments: int) -> tuple[float, list]:
    """Run to ``t_end`` in ``segments`` pieces; max |E - E0| / E0 and the history."""
    e_ref = sim.initial_energy["total"]
    history = []
    worst = 0.0
    for k in range(1, segments + 1):
        sim.run(until=t_end * k / segments)
        de = abs(sim.energy_budget()["total"] - e_ref) / e_ref
        history.append(de)
        worst = max(worst, de)
    return worst, history


# ------------------------------------------------------------------------------- stiff solid
#: The iron-like elastic solid of ``scenes/elastic_bars.py`` at stiffness factor 1 (cm, g, us, Mbar).
ELASTIC_REFERENCE = dict(rho0=7.85, c0=0.4569, s=1.49, gamma0=2.17, shear_modulus=0.80, yield_stress=0.01)


def elastic_solid(factor: float = 1.0, yield_factor: float = 1.0):
    """The iron-like solid with every modulus scaled by ``factor``: ``K = rho0 c0^2`` (c0 by
    sqrt(factor)), the shear modulus G and the yield stress Y (times ``yield_factor``), so
    Poisson's ratio is the same for every factor and the longitudinal speed scales as
    ``sqrt(factor)``. ``s`` and ``Gamma0`` are dimensionless and stay."""
    from .materials import ElasticPerfectlyPlastic, MieGruneisen, Solid

    r = ELASTIC_REFERENCE
    eos = MieGruneisen(rho0=r["rho0"], c0=r["c0"] * math.sqrt(factor), s=r["s"], gamma0=r["gamma0"],
                       name=f"iron-like x{factor:g}")
    strength = ElasticPerfectlyPlastic(r["shear_modulus"] * factor, r["yield_stress"] * factor * yield_factor)
    return Solid(eos, strength, name=f"iron-like elastic x{factor:g}")


def elastic_box(n_stress: int, factor: float, amplitude: float = 1.0e-3, t_end: float = 1.0,
                cfl: float = 0.5, length: float = 1.0, fixed_dt: float | None = None,
                density: float | None = None) -> Scene:
    """1D planar elastic bar (the iron-like solid at stiffness ``factor``) at rest between
    two rigid walls, ReflectingPlanes at x = 0 and x = ``length`` [cm], carrying a Gaussian
    velocity pulse of peak ``amplitude * c_L`` at the middle (width 0.05 length).

    The walls are mirror images: the end stress particles lie on the planes (v_x = 0) and see
    the mirrored bar, so the bar at rest is an exact discrete equilibrium (no end particle is
    pulled into the wall, as happens beside fixed end particles). No artificial viscosity: the
    run is the bare elastic operator. With ``amplitude`` 1e-3 the strain is about 1e-3 and the
    peak von Mises stress well below the yield stress, so the bar stays elastic.
    ``density`` [g/cc] (default rho0) pre-compresses the bar uniformly.
    """
    solid = elastic_solid(factor)
    c_l = solid.longitudinal_speed()
    lattice = line_lattice(length, n_stress, "planar")
    x = lattice.motion_positions[:, 0]
    velocity = np.zeros((len(x), 3))
    velocity[:, 0] = amplitude * c_l * np.exp(-(((x - 0.5 * length) / (0.05 * length)) ** 2))
    rho = solid.eos.rho0 if density is None else density
    bar = Body("bar", lattice, solid, density=rho, energy=0.0, velocity=velocity)
    return Scene(name="elastic_box", geometry="planar", bodies=[bar], t_end=t_end,
                 boundary_conditions=[ReflectingPlane(0, 0.0), ReflectingPlane(0, length)],
                 viscosity=None, cfl=cfl, fixed_dt=fixed_dt)


def run_stiff(params: dict, device: str) -> dict:
    """One stiffness factor: the mean CFL step, in units of h/c_L, must equal the Courant
    number (so dt scales exactly as K^-1/2 across the sweep), |E - E0|/E0 stays bounded, and
    the bar stays elastic. The problem is self-similar in ``t sqrt(K)`` (velocities scale as
    sqrt(K), stresses and specific energies as K, strains not at all): every factor must give
    the same numbers."""
    n, crossings, factor = params["n_stress"], params["crossings"], params["factor"]
    solid = elastic_solid(factor)
    c_l = solid.longitudinal_speed()
    h = 1.0 / (n - 1)
    t_end = crossings * 1.0 / c_l
    sim = _run_scene(elastic_box(n, factor, t_end=t_end), device)
    worst, history = _energy_history(sim, t_end, params.get("segments", 8))
    dt_mean = sim.time_now() / sim.step_count()
    courant = dt_mean * c_l / h
    cfl = sim.scene.cfl
    plastic = float(sim.stress.plastic_strain.numpy().max())
    k = solid.eos.bulk_modulus
    ok = (abs(courant / cfl - 1.0) < params["dt_tolerance"] and worst < params["energy_tolerance"]
          and plastic == 0.0 and _all_finite(sim))
    return {"quantity": "mean dt*c_L/h", "value": courant, "passed": ok, "steps": sim.step_count(),
            "particles": sim.motion.count + sim.stress.count,
            "detail": f"K = {k:.3g} Mbar, G = {solid.shear_modulus:.3g} Mbar, mean dt {dt_mean:.4g} us = "
                      f"{courant:.4f} h/c_L (CFL {cfl:g}), max |dE|/E0 {worst:.3e} over {crossings} crossings, "
                      f"max eps_p {plastic:.2g}",
            "bulk_modulus_Mbar": k, "dt_mean_us": dt_mean, "energy_error_relative": worst,
            "energy_history": history, "max_plastic_strain": plastic}


def stiff_case(factor: float) -> Callable[[dict, str], dict]:
    def run(params, device):
        return run_stiff(dict(params, factor=factor), device)
    return run


# ------------------------------------------------------------------------------- solids
def nearest_neighbour_distance(positions: np.ndarray, dim: int, chunk: int = 512) -> float:
    """Smallest distance [cm] between two distinct points of ``positions`` (N, 3), using the
    first ``dim`` components (brute force in chunks: N is a few thousand at most here)."""
    x = np.asarray(positions, dtype=np.float64)[:, :dim]
    best = math.inf
    for a in range(0, len(x), chunk):
        d2 = np.sum((x[a:a + chunk, None, :] - x[None, :, :]) ** 2, axis=-1)
        rows = np.arange(a, min(a + chunk, len(x)))
        d2[rows - a, rows] = np.inf
        best = min(best, float(d2.min()))
    return math.sqrt(best)


class LayoutMonitor:
    """Run a simulation in ``samples`` pieces and track the particle layout: the smallest
    same-set neighbour distance over the run relative to the initial spacing ``h0``
    (motion and stress particles separately; clumping drives it toward 0), where it happened,
    and the total energy error. ``each(sim)`` is called after every piece (extra diagnostics)."""

    def __init__(self, sim, samples: int, each=None):
        self.sim, self.samples, self.each = sim, samples, each
        self.h0 = float(sim.scene.bodies[0].lattice.spacing)
        self.min_distance = {"motion": math.inf, "stress": math.inf}
        self.min_time = {"motion": 0.0, "stress": 0.0}
        self.energy_error = 0.0

    def run(self, t_end: float):
        sim = self.sim
        dim = sim.scene.dim
        e0 = sim.initial_energy["total"]
        for k in range(1, self.samples + 1):
            sim.run(until=t_end * k / self.samples)
            for name, particles in (("motion", sim.motion), ("stress", sim.stress)):
                d = nearest_neighbour_distance(particles.positions.numpy(), dim) / self.h0
                if d < self.min_distance[name]:
                    self.min_distance[name], self.min_time[name] = d, sim.time_now()
            if e0 > 0:
                self.energy_error = max(self.energy_error, abs(sim.energy_budget()["total"] / e0 - 1.0))
            if self.each is not None:
                self.each(sim)
        return self

    @property
    def smallest(self) -> float:
        return min(self.min_distance.values())

    def summary(self) -> str:
        which = min(self.min_distance, key=self.min_distance.get)
        return (f"min neighbour distance {self.smallest:.3f} h0 ({which} particles, t = {self.min_time[which]:.3g} us; "
                f"motion {self.min_distance['motion']:.3f}, stress {self.min_distance['stress']:.3f})")


def tension_bar(params: dict) -> Scene:
    """Johnson-Cook Armco iron bar pulled apart by its ends at +-``speed`` [cm/us], at rest at
    t = 0 (the pull starts as a tension wave from each end). By symmetry only the half
    x in [0, L/2] is modelled: a ReflectingPlane at x = 0 is the bar's centre, the end stress
    particles at x = L/2 move at ``+speed``.

    1D (``dim`` 1): uniaxial strain. 2D (``dim`` 2): a plane-strain strip of width W, with
    the mid-plane y = 0 a second ReflectingPlane; the pulled end moves only in x (free to
    contract in y) and the long sides are left traction-free by the weak form (no FreeSurface
    projection, see the module docstring). Scalar viscosity C1 0.3, C2 0.25 in 1D, tensor
    viscosity and hourglass control in 2D.
    """
    from .lattice import grid_lattice
    from .materials import MATERIALS
    from .scene import HourglassControl, TensorViscosity

    iron = MATERIALS["armco_iron"]()
    half, v = 0.5 * params["length"], params["speed"]
    if params["dim"] == 1:
        lattice = line_lattice(half, params["n_stress"], "planar")
        end = [lattice.n_stress - 1]
        viscosity, hourglass, domain = ScalarViscosity(0.3, 0.25), None, None
    else:
        h = half / params["cells"]
        lattice = grid_lattice([0.0, 0.0], [half, 0.5 * params["width"]], h)
        end = np.flatnonzero(np.abs(lattice.stress_positions[:, 0] - half) <= 1e-9 * h)
        viscosity = TensorViscosity(0.3, 0.25)
        hourglass = HourglassControl(params["hourglass"]) if params["hourglass"] > 0 else None
        reach = half + 2.0 * v * params["t_end"]
        domain = ((-0.5 * half, -0.5 * half, -1.0), (reach, params["width"], 1.0))
    bar = Body("bar", lattice, iron, density=iron.eos.rho0, energy=0.0)
    conditions = [ReflectingPlane(0, 0.0), FixedVelocity(0, "stress", end, (v, 0.0, 0.0), "x")]
    if params["dim"] == 2:
        conditions.insert(1, ReflectingPlane(1, 0.0))
    if domain is None:
        domain = ((-0.5 * half, -1.0, -1.0), (half + 2.0 * v * params["t_end"], 1.0, 1.0))
    return Scene(name=f"tension_{params['dim']}d", geometry="planar", bodies=[bar], t_end=params["t_end"],
                 boundary_conditions=conditions, viscosity=viscosity, hourglass=hourglass, domain=domain)


def run_tension(params: dict, device: str) -> dict:
    """The bar must stay stable while it yields (eps_p > 0), and its particles must not clump:
    the smallest same-set neighbour distance over the run stays above ``min_distance`` h0.
    (The bar stretches, so a uniform layout only moves apart; a value below 1 is local
    crowding.) Also reported: the spread of the final gaps (1D) and the work balance."""
    sim = _run_scene(tension_bar(params), device, cadence=25)
    monitor = LayoutMonitor(sim, params["samples"]).run(sim.scene.t_end)
    s = sim.fields()["stress"]
    plastic = float(s["plastic_strain"].max())
    stretch = 2.0 * params["speed"] * sim.time_now() / params["length"]
    extra = ""
    if params["dim"] == 1:
        gaps = np.diff(np.sort(sim.motion.positions.numpy()[:, 0]))
        extra = f", final motion gaps {gaps.min() / monitor.h0:.3f}..{gaps.max() / monitor.h0:.3f} h0"
    ok = (_all_finite(sim) and plastic > 0.0 and monitor.smallest >= params["min_distance"]
          and s["density"].min() > 0)
    return {"quantity": "min neighbour distance / h0", "value": monitor.smallest, "passed": ok,
            "steps": sim.step_count(), "particles": sim.motion.count + sim.stress.count,
            "detail": f"{monitor.summary()}; stretch {100 * stretch:.1f}%, max eps_p {plastic:.3f}, "
                      f"max sigma_xx {s['stress'][:, 0, 0].max():.3g} Mbar{extra}",
            "min_distance_motion": monitor.min_distance["motion"], "min_distance_stress": monitor.min_distance["stress"],
            "max_plastic_strain": plastic, "stretch": stretch}


def ring_at_wall(params: dict) -> Scene:
    """A 2D planar elastic ring (annulus, outer radius ``r_outer``, inner ``r_inner`` [cm]) of
    the iron-like elastic solid moving at ``-speed`` [cm/us] onto a rigid wall, a
    ReflectingPlane at x = 0: by symmetry, two rings colliding head-on at ``2 speed``.

    The ring touches the wall at t = 0 (a reflecting plane needs stress particles on it): the
    few stress particles on x = 0 are held at v_x = 0 from the start, so impact begins at
    t = 0. The ring's surfaces are traction-free through the weak form (no FreeSurface
    projection). Tensor viscosity C1 0.3, C2 0.25; no hourglass control (it dissipates
    energy that is not added to the internal energy, and the ring is stable without it).
    """
    from .lattice import grid_lattice
    from .scene import TensorViscosity

    ro, ri, h = params["r_outer"], params["r_inner"], params["spacing"]
    solid = elastic_solid(1.0, yield_factor=params["yield_factor"])

    def inside(p):
        r = np.hypot(p[:, 0] - ro, p[:, 1])
        return (r < ro) & (r > ri)

    lattice = grid_lattice([0.0, -ro], [2.0 * ro, ro], h, inside=inside)
    ring = Body("ring", lattice, solid, density=solid.eos.rho0, energy=0.0, velocity=(-params["speed"], 0.0, 0.0))
    return Scene(name="ring_wall", geometry="planar", bodies=[ring], t_end=params["t_end"],
                 boundary_conditions=[ReflectingPlane(0, 0.0)], viscosity=TensorViscosity(0.3, 0.25))


def run_ring_wall(params: dict, device: str) -> dict:
    """The ring's centre-of-mass velocity must reverse (a bounce: the largest rebound velocity
    is at least ``rebound_min`` of the impact speed), total energy stay within
    ``energy_tolerance`` and the layout stay regular (min neighbour distance >= ``min_distance`` h0)."""
    sim = _run_scene(ring_at_wall(params), device, cadence=25)
    mass = sim.motion.mass.numpy()
    history = []

    def centre_of_mass(sim):
        v = sim.motion.velocity.numpy()[:, 0]
        history.append((sim.time_now(), float(np.sum(mass * v) / mass.sum())))

    monitor = LayoutMonitor(sim, params["samples"], each=centre_of_mass).run(sim.scene.t_end)
    t, vcm = (np.array(c) for c in zip(*history))
    speed = params["speed"]
    rebound = float(vcm.max() / speed)
    reversal = float(t[np.argmax(vcm > 0)]) if (vcm > 0).any() else math.nan
    s = sim.fields()["stress"]
    plastic = float(s["plastic_strain"].max())
    ok = (_all_finite(sim) and rebound >= params["rebound_min"] and monitor.energy_error < params["energy_tolerance"]
          and monitor.smallest >= params["min_distance"])
    return {"quantity": "rebound v_cm / impact speed", "value": rebound, "passed": ok, "steps": sim.step_count(),
            "particles": sim.motion.count + sim.stress.count,
            "detail": f"v_cm reverses at t = {reversal:.3g} us, largest rebound {rebound:.3f} of {speed:g} cm/us at "
                      f"t = {t[np.argmax(vcm)]:.3g} us; max |dE|/E0 {monitor.energy_error:.2e}; {monitor.summary()}; "
                      f"max eps_p {plastic:.2g}",
            "centre_of_mass_velocity": vcm.tolist(), "times": t.tolist(), "energy_error_relative": monitor.energy_error,
            "min_distance_motion": monitor.min_distance["motion"], "min_distance_stress": monitor.min_distance["stress"],
            "reversal_time_us": reversal}


#: 10 times the Taylor-impact speed of the Armco-iron rod (221 m/s = 0.0221 cm/us).
TAYLOR_SPEED = 0.0221


def impact_body(params: dict) -> Scene:
    """Johnson-Cook Armco iron striking a rigid wall (ReflectingPlane x = 0) at ``speed``
    [cm/us], in contact from t = 0. 1D: a bar of length L (uniaxial strain), scalar viscosity
    C1 0.3, C2 0.25 (the Taylor-impact coefficients). 2D planar: the half block
    [0, L] x [0, W/2] with the mid-plane y = 0 a ReflectingPlane and free (weak-form) sides,
    tensor viscosity C1 1, C2 1 and hourglass control 0.1; the search domain leaves room for
    the lateral jet (3 W)."""
    from .lattice import grid_lattice
    from .materials import MATERIALS
    from .scene import HourglassControl, TensorViscosity

    iron = MATERIALS["armco_iron"]()
    length, v = params["length"], params["speed"]
    conditions = [ReflectingPlane(0, 0.0)]
    if params["dim"] == 1:
        lattice = line_lattice(length, params["n_stress"], "planar")
        viscosity, hourglass, domain = ScalarViscosity(0.3, 0.25), None, None
    else:
        width = params["width"]
        lattice = grid_lattice([0.0, 0.0], [length, 0.5 * width], length / params["cells"])
        conditions.append(ReflectingPlane(1, 0.0))
        viscosity, hourglass = TensorViscosity(1.0, 1.0), HourglassControl(0.1)
        domain = ((-0.5 * length, -0.5 * width, -1.0), (1.5 * length, 3.0 * width, 1.0))
    block = Body("iron", lattice, iron, density=iron.eos.rho0, energy=0.0, velocity=(-v, 0.0, 0.0))
    return Scene(name=f"impact_{params['dim']}d", geometry="planar", bodies=[block], t_end=params["t_end"],
                 boundary_conditions=conditions, viscosity=viscosity, hourglass=hourglass, domain=domain)


def _shock_speed(v: float) -> float:
    """Shock speed [cm/us] of Armco iron driven at particle velocity v (Us = c0 + s up)."""
    return ELASTIC_REFERENCE["c0"] + ELASTIC_REFERENCE["s"] * v


def run_impact(params: dict, device: str) -> dict:
    """Stable or a clear error, never NaN. 1D: the compression behind the shock must match
    the Hugoniot, ``-sigma_xx = rho0 Us v`` (within ``stress_tolerance``), and the energy hold.
    2D: the energy must hold and the layout stay finite; reported: lateral spread, min distance."""
    scene = impact_body(params)
    sim = _run_scene(scene, device, cadence=25)
    ymax = []
    monitor = LayoutMonitor(sim, params["samples"],
                            each=lambda sim: ymax.append(float(sim.stress.positions.numpy()[:, 1].max())))
    monitor.run(scene.t_end)
    s = sim.fields()["stress"]
    v, rho0 = params["speed"], scene.bodies[0].material.eos.rho0
    us = _shock_speed(v)
    plastic, t = float(s["plastic_strain"].max()), sim.time_now()
    base = (_all_finite(sim) and s["density"].min() > 0 and monitor.energy_error < params["energy_tolerance"])
    common = {"steps": sim.step_count(), "particles": sim.motion.count + sim.stress.count,
              "energy_error_relative": monitor.energy_error, "max_plastic_strain": plastic,
              "min_distance_motion": monitor.min_distance["motion"], "min_distance_stress": monitor.min_distance["stress"]}
    if params["dim"] == 1:
        x = s["positions"][:, 0]
        front = (us - v) * t  # the shock, in the wall's frame, leaves the wall at Us - v
        behind = (x > 0.25 * front) & (x < 0.75 * front)
        compression = float(np.mean(-s["stress"][behind, 0, 0]))
        exact = rho0 * us * v
        rel = compression / exact - 1.0
        ok = base and abs(rel) < params["stress_tolerance"]
        return {"quantity": "-sigma_xx behind shock / rho0 Us v - 1", "value": rel, "passed": ok,
                "detail": f"v = {v:g} cm/us = {v / TAYLOR_SPEED:.0f} x Taylor; -sigma_xx {compression:.4g} Mbar vs "
                          f"rho0 Us v {exact:.4g} Mbar ({100 * rel:+.2f}%); rho {np.mean(s['density'][behind]):.3f} vs "
                          f"{rho0 * us / (us - v):.3f}; max |dE|/E0 {monitor.energy_error:.2e}; max eps_p {plastic:.3f}; "
                          f"{monitor.summary()}",
                "compression_Mbar": compression, "hugoniot_stress_Mbar": exact, **common}
    ok = base and monitor.smallest > 0.0
    return {"quantity": "max |dE|/E0", "value": monitor.energy_error, "passed": ok,
            "detail": f"v = {v:g} cm/us = {v / TAYLOR_SPEED:.0f} x Taylor; lateral spread {max(ymax):.3f} cm "
                      f"(half width {0.5 * params['width']:g}); max eps_p {plastic:.3f}; min rho {s['density'].min():.3f}; "
                      f"{monitor.summary()}",
            "lateral_extent_cm": max(ymax), **common}


# ------------------------------------------------------------------------------- leapfrog limit
def acoustic_frequency_max(sim, iterations: int = 200, displacement: float = 1.0e-7, seed: int = 3) -> dict:
    """Largest frequency [1/us] of the linearised semi-discrete operator ``dv/dt^2 = -A v``.

    ``A w`` is found by finite differences of the code's own stages: from the current
    (equilibrium) state, give the motion particles velocity ``+-w``, advance the stress
    particles, their density, energy, pressure and every position over a tiny ``tau``
    (deformation, continuity, EOS and drift stages), rebuild lists and fit, and evaluate the
    acceleration: ``A w = -(a(+w) - a(-w)) / (2 tau)``. ``tau`` moves particles by
    ``displacement`` spacings, far above round-off and far below the nonlinear range. Power
    iteration with the mass-weighted Rayleigh quotient gives ``lambda_max = omega_max^2``.
    The leapfrog (kick-drift with the state at whole steps) is stable for
    ``dt < 2 / omega_max``. The state of ``sim`` is restored afterwards. The top modes
    cluster, so the Rayleigh quotient approaches ``lambda_max`` from below slowly (at 61
    particles, 300 iterations: 0.2% low against a dense eigen-decomposition).

    Why this and not the CFL formula: the MLS stencil (support 2 spacings, 3 at the walls)
    is wider than a two-point difference, so its highest frequency is not ``2 c / h``; the
    operator itself says where the limit is, walls and weights included.
    """
    from . import stages as st

    stages = sim.graph.stages
    rebuild = [s for s in stages if isinstance(s, (st.NeighborSearch, st.TransposeLists, st.FitGeometry))]
    momentum = [s for s in stages if isinstance(s, (st.CompatibleMomentum, st.DirectMomentum))]
    kick = next(i for i, s in enumerate(stages) if isinstance(s, st.Kick))
    guard = next(i for i, s in enumerate(stages) if isinstance(s, st.Guards))
    update = stages[kick + 1:guard]
    saved = [a.numpy().copy() for a in sim._state_arrays()]
    clock0 = sim.clock.numpy().copy()
    mass = sim.motion.mass.numpy()
    h = float(sim.stress.spacing.numpy().min())
    dim = sim.scene.dim
    # prescribed motion components are not degrees of freedom: keep them at 0
    free = np.stack([(sim.motion.fixed_mask.numpy() >> k) & 1 == 0 for k in range(dim)], axis=1)
    tau = displacement * h

    def restore():
        for arr, data in zip(sim._state_arrays(), saved):
            arr.assign(data)

    def acceleration(w):
        restore()
        for s in rebuild:
            s.launch()
        v = np.zeros((sim.motion.count, 3))
        v[:, :dim] = w
        sim.motion.velocity.assign(v)
        clock = clock0.copy()
        clock[1], clock[2] = tau, 0.0
        sim.clock.assign(clock)
        for s in update:
            s.launch()
        for s in rebuild + momentum:
            s.launch()
        return sim.motion.acceleration.numpy()[:, :dim].copy()

    def apply(w):
        return -(acceleration(w) - acceleration(-w)) / (2.0 * tau) * free

    rng = np.random.default_rng(seed)
    w = rng.uniform(-1.0, 1.0, (sim.motion.count, dim)) * free
    lam = 0.0
    history = []
    for _ in range(iterations):
        w = w / np.abs(w).max()
        aw = apply(w)
        lam = float(np.sum(mass[:, None] * w * aw) / np.sum(mass[:, None] * w * w))
        history.append(lam)
        w = aw
    restore()
    sim.clock.assign(clock0)
    for s in rebuild:
        s.launch()
    omega = math.sqrt(max(lam, 0.0))
    change = abs(history[-1] - history[-11]) / abs(history[-1]) if len(history) > 10 else float("nan")
    return {"lambda_max": lam, "omega_max": omega, "dt_critical": 2.0 / omega if omega > 0 else math.inf,
            "iterations": iterations, "relative_change_last_10": change}


def run_leapfrog_limit(params: dict, device: str) -> dict:
    """Predicted limit from the operator; fixed-dt runs at 0.95 and 1.05 of it."""
    from .simulation import SimulationFault

    n, p = params["n_stress"], params["pressure"]
    probe = _run_scene(acoustic_box(n, p), device)
    pred = acoustic_frequency_max(probe, iterations=params["iterations"])
    dt_crit = pred["dt_critical"]
    c = math.sqrt(1.4 * p)
    h = 1.0 / (n - 1)
    dt_cfl_default = Scene.cfl * h / c  # the default Courant number 0.5 (signal = c at rest)
    runs = {}
    steps = 0
    for ratio in (0.95, 1.05):
        dt = ratio * dt_crit
        t_end = params["steps"] * dt
        sim = _run_scene(acoustic_box(n, p, noise=params["noise"], fixed_dt=dt, t_end=t_end), device, cadence=10)
        try:
            worst, history = _energy_history(sim, t_end, 10)
            runs[ratio] = {"ratio": ratio, "dt_us": dt, "steps": sim.step_count(), "max_energy_error_relative": worst,
                           "grew": bool(worst > params["growth_threshold"]), "fault": None}
        except SimulationFault as exc:
            runs[ratio] = {"ratio": ratio, "dt_us": dt, "steps": exc.info.get("step") or sim.step_count(),
                           "max_energy_error_relative": math.inf, "grew": True, "fault": str(exc)}
        steps += runs[ratio]["steps"]
    stable, unstable = runs[0.95], runs[1.05]
    ok = (not stable["grew"] and stable["max_energy_error_relative"] < params["energy_tolerance"]
          and unstable["grew"] and dt_cfl_default < dt_crit)
    how = "guard stopped it: " + unstable["fault"].split(":")[1].strip() if unstable["fault"] else \
        f"|dE|/E0 reached {unstable['max_energy_error_relative']:.3g}"
    return {"quantity": "dt_crit*c/h (predicted)", "value": dt_crit * c / h, "passed": ok, "steps": steps,
            "particles": 2 * n - 1,
            "detail": f"omega_max {pred['omega_max']:.4g}/us -> dt_crit {dt_crit:.4g} us = {dt_crit * c / h:.4f} h/c; "
                      f"0.95: max |dE|/E0 {stable['max_energy_error_relative']:.2e} over {stable['steps']} steps; "
                      f"1.05 grew ({how}); default CFL step = {dt_cfl_default / dt_crit:.3f} dt_crit",
            "prediction": pred, "runs": list(runs.values()), "dt_cfl_default_over_crit": dt_cfl_default / dt_crit}


# ------------------------------------------------------------------------------- scenes
def run_sedov(params: dict, device: str) -> dict:
    from .runner import make_parser
    from .scenes import sedov_1d

    argv = ["--spacing", str(params["spacing"]), "--background-energy", str(params["background_energy"]),
            "--hot-energy", str(params["hot_energy"]), "--quiet"]
    args = make_parser(sedov_1d).parse_args(argv)
    sim = _run_scene(sedov_1d.build(args), device)
    sim.run()
    m = sedov_1d.analyse(sim, args)
    s = sim.fields()["stress"]
    ok = (abs(m["shock_radius_relative_error"]) < params["shock_tolerance"] and _all_finite(sim)
          and s["density"].min() > 0 and s["energy"].min() >= sim.scene.energy_floor)
    return {"quantity": "shock radius rel. error", "value": m["shock_radius_relative_error"], "passed": ok,
            "steps": sim.step_count(), "particles": sim.motion.count + sim.stress.count,
            "detail": f"shock {m['shock_radius']:.2f} cm vs {m['shock_radius_exact']:.2f} cm, peak p "
                      f"{m['peak_pressure']:.3g} Mbar, energy drift {100 * m['energy_drift_relative']:+.2f}%, "
                      f"ratio {params['hot_energy'] / params['background_energy']:.0e}",
            "metrics": m}


def run_noh(params: dict, device: str) -> dict:
    from .analytic import noh_post_shock_density
    from .runner import make_parser
    from .scenes import noh_1d

    args = make_parser(noh_1d).parse_args(["--resolution", str(params["resolution"]), "--gamma",
                                           str(params["gamma"]), "--quiet"])
    sim = _run_scene(noh_1d.build(args), device)
    sim.run()
    m = noh_1d.analyse(sim, args)
    s = sim.fields()["stress"]
    exact = noh_post_shock_density(params["gamma"], "spherical")
    rel = m["post_shock_density_mean"] / exact - 1.0
    ok = abs(rel) < params["density_tolerance"] and _all_finite(sim) and s["density"].min() > 0
    return {"quantity": "post-shock rho / exact - 1", "value": rel, "passed": ok, "steps": sim.step_count(),
            "particles": sim.motion.count + sim.stress.count,
            "detail": f"mean rho on [0.25, 0.75] r_shock = {m['post_shock_density_mean']:.1f} (exact {exact:.1f}), "
                      f"peak rho {s['density'].max():.1f}, shock {m['shock_offset_spacings']:+.2f} spacings",
            "metrics": m}


def symmetric_rarefaction_density(x: np.ndarray, t: float, rho: float, p: float, u: float,
                                  gamma: float) -> np.ndarray:
    """Exact density [g/cc] of two rarefactions: gas at ``rho``, ``p`` with velocity
    ``-u`` for x < 0 and ``+u`` for x > 0 [cm/us] (centre at x = 0, time t [us]): the Riemann
    problem solved by :func:`wsph.analytic.riemann_solution` (a vacuum opens between the fans
    when ``u >= 2c/(gamma-1)``)."""
    from .analytic.riemann import riemann_solution

    return riemann_solution(np.abs(np.asarray(x, dtype=np.float64)), max(t, 1e-300), (rho, -u, p), (rho, u, p),
                            gamma)["rho"]


def receding_halves(n_stress: int, u: float, t_end: float, rho: float = 1.0, p: float = 0.4,
                    gamma: float = 1.4, half_length: float = 1.0) -> Scene:
    """1D planar gas on [-L, L] whose halves recede at -u and +u [cm/us]; the end particles
    move with the gas (pistons receding at the gas speed emit no wave)."""
    n = int(n_stress) | 1  # odd: a stress particle sits on the centre
    lattice = line_lattice(2.0 * half_length, n, "planar", origin=-half_length)
    x = lattice.motion_positions[:, 0]
    velocity = np.zeros((len(x), 3))
    velocity[:, 0] = np.sign(x) * u
    gas = Body("gas", lattice, IdealGas(gamma), density=rho, energy=p / ((gamma - 1.0) * rho), velocity=velocity)
    reach = half_length + u * t_end + 0.5 * half_length
    return Scene(name=f"rarefaction_u{u:g}", geometry="planar", bodies=[gas], t_end=t_end,
                 boundary_conditions=[FixedVelocity(0, "stress", [0], (-u, 0.0, 0.0), "x"),
                                      FixedVelocity(0, "stress", [-1], (u, 0.0, 0.0), "x")],
                 viscosity=ScalarViscosity(1.0, 1.0), domain=((-reach, -1.0, -1.0), (reach, 1.0, 1.0)))


def run_rarefaction(params: dict, device: str) -> dict:
    u, t_end = params["u"], params["t_end"]
    sim = _run_scene(receding_halves(params["n_stress"], u, t_end), device)
    sim.run()
    s = sim.fields()["stress"]
    x, rho, e = s["positions"][:, 0], s["density"], s["energy"]
    exact = symmetric_rarefaction_density(x, sim.time_now(), 1.0, 0.4, u, 1.4)
    centre = int(np.argmin(np.abs(x)))
    inner = np.abs(x) < 0.5
    l1 = float(np.mean(np.abs(rho[inner] - exact[inner])))
    positive = bool(rho.min() > 0 and e.min() >= sim.scene.energy_floor and _all_finite(sim))
    ok = positive and l1 < params["l1_tolerance"]
    return {"quantity": "min density (positivity)", "value": float(rho.min()), "passed": ok,
            "steps": sim.step_count(), "particles": sim.motion.count + sim.stress.count,
            "detail": f"min rho {rho.min():.3e}, min e {e.min():.3e}, centre rho {rho[centre]:.4g} "
                      f"(exact {exact[centre]:.4g}), L1(rho) on |x|<0.5 = {l1:.3g}",
            "l1_density": l1, "centre_density": float(rho[centre]), "centre_density_exact": float(exact[centre])}


# ------------------------------------------------------------------------------- the table
STIFF = dict(n_stress=201, crossings=4, dt_tolerance=0.1, energy_tolerance=0.01)
STIFF_QUICK = dict(n_stress=81, crossings=2, dt_tolerance=0.1, energy_tolerance=0.01)

TENSION_1D = dict(dim=1, n_stress=201, length=2.0, speed=0.01, t_end=10.0, samples=50, min_distance=0.9)
TENSION_2D = dict(dim=2, cells=40, width=0.5, length=2.0, speed=0.01, t_end=20.0, hourglass=0.3, samples=40,
                  min_distance=0.3)
RING = dict(r_outer=1.0, r_inner=0.6, spacing=0.05, speed=0.005, yield_factor=100.0, t_end=24.0, samples=48,
            rebound_min=0.5, energy_tolerance=0.01, min_distance=0.5)
IMPACT_1D = dict(dim=1, n_stress=401, length=1.0, speed=10 * TAYLOR_SPEED, samples=20, energy_tolerance=0.01,
                 stress_tolerance=0.02)
IMPACT_2D = dict(dim=2, cells=40, width=1.0, length=1.0, speed=10 * TAYLOR_SPEED, t_end=2.0, samples=20,
                 energy_tolerance=0.02)
# the 1D impact runs until the shock is half-way up the bar: t = L / (2 (Us - v))
IMPACT_1D["t_end"] = 0.5 * IMPACT_1D["length"] / (_shock_speed(IMPACT_1D["speed"]) - IMPACT_1D["speed"])

def run_taylor_fast(params: dict, device: str) -> dict:
    """The Taylor impact (``scenes/taylor_impact_rz.py --wall``) at ``speed`` [cm/us]: it must
    end stable (finite, energy within ``energy_tolerance``) or stop with a guard's message."""
    from .runner import make_parser
    from .scenes import taylor_impact_rz as taylor

    args = make_parser(taylor).parse_args(["--wall", "--speed", str(params["speed"]), "--spacing",
                                           str(params["spacing"]), "--t-end", str(params["t_end"]), "--quiet"])
    scene = taylor.build(args)
    scene.name = "taylor_fast"
    sim = _run_scene(scene, device, cadence=25)
    e0 = sim.energy_budget()["total"]
    sim.run()
    drift = abs(sim.energy_budget()["total"] / e0 - 1.0)
    ok = _all_finite(sim) and drift < params["energy_tolerance"]
    return {"quantity": "|dE|/E0", "value": drift, "passed": ok, "steps": sim.step_count(),
            "particles": sim.motion.count + sim.stress.count,
            "detail": f"v = {params['speed']:g} cm/us = {params['speed'] / TAYLOR_SPEED:.0f} x Taylor, reached "
                      f"t = {sim.time_now():.3g} us"}


TAYLOR_FAST = dict(speed=10 * TAYLOR_SPEED, spacing=0.076, t_end=20.0, energy_tolerance=0.05)


def copper_bar_scene(cells: int, t_end: float, wall: str = "mirror") -> Scene:
    """The copper Taylor bar of the finite-element benchmark, through the public API: rho0
    8.93 g/cc, E 117 GPa, nu 0.35 (linear EOS: Mie-Grueneisen with s = Gamma0 = 0 and
    ``c0 = sqrt(K / rho0)``), yield 0.4 GPa with linear hardening of tangent modulus 0.1 GPa
    (Johnson-Cook A 0.004, B 0.001 Mbar, n 1, C 0, thermal softening off), length 3.24 cm,
    radius 0.32 cm, 227 m/s, ``cells`` across the radius; ``wall`` "mirror" (ReflectingPlane)
    or "rigid" (RigidWall)."""
    from .lattice import grid_lattice
    from .materials import JohnsonCook, MieGruneisen, Solid
    from .scene import FreeSurface, HourglassControl, RigidWall, SwitchedTensorViscosity, SymmetryAxis

    rho0, young, poisson = 8.93, 1.17, 0.35
    shear, bulk = young / (2.0 * (1.0 + poisson)), young / (3.0 * (1.0 - 2.0 * poisson))
    radius, length, speed = 0.32, 3.24, 0.0227
    copper = Solid(MieGruneisen(rho0=rho0, c0=math.sqrt(bulk / rho0), s=0.0, gamma0=0.0, name="copper (linear)"),
                   JohnsonCook(shear_modulus=shear, A=0.004, B=0.001, n=1.0, C=0.0, m=1.0, T_room=294.0,
                               T_melt=1356.0, specific_heat=383.0e-8, taylor_quinney=0.0),
                   name="copper, linear hardening")
    h = radius / cells
    n_z = int(round(length / h))
    lat = grid_lattice([0.0, 0.0], [radius, n_z * h], h, "rz")
    stretch = length / (n_z * h)  # exact length
    lat.stress_positions[:, 1] *= stretch
    lat.motion_positions[:, 1] *= stretch
    lat.stress_volume = lat.stress_volume * stretch
    lat.motion_volume = lat.motion_volume * stretch
    plane = ReflectingPlane(axis=1, position=0.0) if wall == "mirror" else RigidWall(axis=1, position=0.0, bodies=(0,))
    return Scene(name=f"copper_{wall}_{cells}", geometry="rz",
                 bodies=[Body("copper bar", lat, copper, density=rho0, velocity=(0.0, -speed, 0.0))],
                 boundary_conditions=[SymmetryAxis(), plane, FreeSurface(0)], t_end=t_end,
                 viscosity=SwitchedTensorViscosity(0.3, 0.25), hourglass=HourglassControl(0.1), cfl=0.5,
                 domain=((-0.5 * radius, -0.5 * length, -1.0), (4.0 * radius, 1.5 * length, 1.0)))


def run_copper_cadence(params: dict, device: str) -> dict:
    """The copper bar sampled every ``sample`` us with host checks every ``cadence`` steps:
    it must reach ``t_end`` stable or stop with a guard's message (SimulationFault)."""
    scene = copper_bar_scene(params["cells"], params["t_end"], params.get("wall", "mirror"))
    sim = _run_scene(scene, device, cadence=params["cadence"])
    t = 0.0
    while t < params["t_end"] - 1e-12:
        t = min(t + params["sample"], params["t_end"])
        sim.run(until=t)
    y = sim.stress.positions.numpy()
    ok = _all_finite(sim)
    return {"quantity": "final length [cm]", "value": float(y[:, 1].max() - y[:, 1].min()), "passed": ok,
            "steps": sim.step_count(), "particles": sim.motion.count + sim.stress.count,
            "detail": f"{params['cells']} cells, cadence {params['cadence']}, reached t = {sim.time_now():.3g} us"}


COPPER_CADENCE = dict(cells=12, t_end=80.0, sample=2.0, cadence=20)


CASES = [
    *[Case(f"stiff_K{f:g}", f"elastic bar between mirror walls, moduli x{f:g}", stiff_case(f), STIFF, STIFF_QUICK,
           ("stiff",)) for f in (1.0, 10.0, 100.0, 1.0e4)],
    Case("leapfrog_limit", "fixed dt at 0.95 / 1.05 of the predicted leapfrog limit", run_leapfrog_limit,
         dict(n_stress=201, pressure=0.01, iterations=300, steps=3000, noise=1e-6, growth_threshold=0.1,
              energy_tolerance=0.02),
         dict(n_stress=61, pressure=0.01, iterations=150, steps=600, noise=1e-6, growth_threshold=0.1,
              energy_tolerance=0.02), ("stiff",)),
    Case("sedov_ratio_1e6", "seed Sedov, hot/background energy 1e4/1e-2", run_sedov,
         dict(spacing=0.2, hot_energy=1e4, background_energy=1e-2, shock_tolerance=0.01),
         dict(spacing=1.0, hot_energy=1e4, background_energy=1e-2, shock_tolerance=0.02), ("extreme",)),
    Case("sedov_ratio_1e9", "Sedov, hot/background energy 1e4/1e-5", run_sedov,
         dict(spacing=0.2, hot_energy=1e4, background_energy=1e-5, shock_tolerance=0.01),
         dict(spacing=1.0, hot_energy=1e4, background_energy=1e-5, shock_tolerance=0.02), ("extreme",)),
    Case("noh_gamma_1.1", "spherical Noh, gamma 1.1 (compression 21^3)", run_noh,
         dict(resolution=400, gamma=1.1, density_tolerance=0.25),
         dict(resolution=100, gamma=1.1, density_tolerance=0.5), ("extreme",)),
    Case("rarefaction_u2", "halves receding at +-2 cm/us (Toro test 2)", run_rarefaction,
         dict(n_stress=401, u=2.0, t_end=0.3, l1_tolerance=0.05),
         dict(n_stress=101, u=2.0, t_end=0.3, l1_tolerance=0.1), ("extreme",)),
    Case("rarefaction_u4", "halves receding at +-4 cm/us (vacuum opens)", run_rarefaction,
         dict(n_stress=401, u=4.0, t_end=0.3, l1_tolerance=0.05),
         dict(n_stress=101, u=4.0, t_end=0.3, l1_tolerance=0.1), ("extreme",)),
    Case("tension_1d", "JC iron bar pulled apart at +-0.01 cm/us (1D strain)", run_tension, TENSION_1D,
         dict(TENSION_1D, n_stress=51, samples=25), ("solid",)),
    Case("tension_2d", "JC iron strip pulled apart at +-0.01 cm/us (2D plane strain)", run_tension, TENSION_2D,
         dict(TENSION_2D, cells=20, samples=20), ("solid",)),
    Case("ring_wall", "elastic ring bouncing off a rigid wall (= two rings colliding)", run_ring_wall, RING,
         dict(RING, spacing=0.1, samples=24), ("solid",)),
    Case("impact_1d", "JC iron bar on a rigid wall at 10x the Taylor speed", run_impact, IMPACT_1D,
         dict(IMPACT_1D, n_stress=101, samples=10), ("solid", "extreme")),
    Case("impact_2d", "JC iron block on a rigid wall at 10x the Taylor speed", run_impact, IMPACT_2D,
         dict(IMPACT_2D, cells=20, samples=10), ("solid", "extreme")),
    Case("taylor_10x", "Taylor impact RZ (rod on rigid wall) at 10x the seed's speed", run_taylor_fast,
         TAYLOR_FAST, dict(TAYLOR_FAST, t_end=4.0), ("solid", "extreme", "error-ok")),
    Case("copper_mirror_12_cadence20", "copper Taylor bar, 12 cells, mirror wall, host check every 20 steps",
         run_copper_cadence, COPPER_CADENCE, dict(COPPER_CADENCE, cells=3, t_end=4.0),
         ("solid", "extreme", "error-ok")),
]


def case_named(name: str) -> Case:
    for case in CASES:
        if case.name == name:
            return case
    raise ValueError(f"cases: unknown case {name!r}; available: {', '.join(c.name for c in CASES)}")


def run_case(case: Case, quick: bool = False, device: str = "cpu") -> CaseResult:
    """Run one case; a guarded failure or bad input is the outcome "clear error"."""
    from .io.hdf5 import RestartError
    from .simulation import DeviceError, SimulationFault

    params = case.quick if quick else case.full
    start = time.perf_counter()
    try:
        out = case.run(dict(params), device)
    except (SimulationFault, SceneError, DeviceError, RestartError) as exc:
        # a clear error is the accepted end of a case tagged "error-ok" (beyond the method's reach)
        return CaseResult(case.name, params, getattr(exc, "info", {}).get("particles", 0),
                          int(getattr(exc, "info", {}).get("step") or 0), time.perf_counter() - start, "clear error",
                          "", None, "error-ok" in case.tags, str(exc))
    except Exception as exc:  # anything else is a defect of the code, not of the case
        return CaseResult(case.name, params, 0, 0, time.perf_counter() - start, "FAILED", "", None, False,
                          f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}")
    wall = time.perf_counter() - start
    value = out["value"]
    finite = value is not None and math.isfinite(value)
    outcome = "stable" if finite else "FAILED"
    extra = {k: v for k, v in out.items() if k not in ("quantity", "value", "passed", "steps", "particles", "detail")}
    return CaseResult(case.name, params, int(out.get("particles", 0)), int(out.get("steps", 0)), wall, outcome,
                      out["quantity"], float(value) if finite else None, bool(out["passed"] and finite),
                      out.get("detail", ""), extra)


def format_table(results: list[CaseResult]) -> str:
    head = f"{'case':18s} {'particles':>9s} {'steps':>7s} {'wall [s]':>9s} {'outcome':12s} {'check':5s}  quantity = value"
    lines = [head, "-" * len(head)]
    for r in results:
        value = "-" if r.value is None else f"{r.value:.4g}"
        lines.append(f"{r.case:18s} {r.particles:9d} {r.steps:7d} {r.wall_s:9.2f} {r.outcome:12s} "
                     f"{'pass' if r.passed else 'FAIL':5s}  {r.quantity} = {value}")
        lines.append(f"{'':18s} {r.detail.splitlines()[0] if r.detail else ''}")
    return "\n".join(lines)


def run_cases(names: list[str] | None = None, quick: bool = False, device: str = "cpu",
              output: str | None = None, echo: bool = True) -> list[CaseResult]:
    """Run the named cases (default: all), print the table, write ``OUTPUT/stress_test.json``."""
    import dataclasses
    import os

    from .io.report import write_report
    from .simulation import resolve_device

    resolve_device(device)  # an absent device is one clear error before anything runs
    cases = CASES if not names else [case_named(n) for n in names]
    results = []
    for case in cases:
        result = run_case(case, quick=quick, device=device)
        results.append(result)
        if echo:
            value = "-" if result.value is None else f"{result.value:.4g}"
            print(f"  {case.name}: {result.outcome}, {result.quantity} = {value} "
                  f"[{'pass' if result.passed else 'FAIL'}] ({result.wall_s:.1f} s)", flush=True)
    scaling = stiffness_scaling(results)
    if echo:
        print(format_table(results))
        if scaling is not None:
            print(f"dt*sqrt(K) over the {scaling['cases']} stiff cases: relative spread {scaling['spread']:.2e} "
                  f"(dt scales as K^-1/2); |dE|/E0 spread {scaling['energy_spread']:.2e}")
    if output:
        write_report(os.path.join(output, "stress_test.json"),
                     {"quick": quick, "device": device, "stiffness_scaling": scaling,
                      "cases": [dataclasses.asdict(r) for r in results]})
    return results


def stiffness_scaling(results: list[CaseResult]) -> dict | None:
    """Across the stiff cases: spread of dt sqrt(K) (0 when dt scales exactly as K^-1/2)."""
    rows = [r for r in results if "bulk_modulus_Mbar" in r.extra]
    if len(rows) < 2:
        return None
    scaled = np.array([r.extra["dt_mean_us"] * math.sqrt(r.extra["bulk_modulus_Mbar"]) for r in rows])
    energy = np.array([r.extra["energy_error_relative"] for r in rows])
    return {"cases": len(rows), "dt_sqrtK": scaled.tolist(), "spread": float(scaled.max() / scaled.min() - 1.0),
            "energy_spread": float(energy.max() - energy.min())}

"""Stiff cases: the elastic bar between mirror walls with every modulus scaled (the CFL step
must scale as K^-1/2 and the energy error stay bounded), and the leapfrog limit of the acoustic
gas box predicted from the largest frequency of its linearised operator. Units cm, g, us; Mbar."""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from ..lattice import line_lattice
from ..scene import Body, FixedVelocity, IdealGas, ReflectingPlane, Scene
from . import all_finite, run_scene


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
    from ..materials import ElasticPerfectlyPlastic, MieGruneisen, Solid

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
    sim = run_scene(elastic_box(n, factor, t_end=t_end), device)
    worst, history = _energy_history(sim, t_end, params.get("segments", 8))
    dt_mean = sim.time_now() / sim.step_count()
    courant = dt_mean * c_l / h
    cfl = sim.scene.cfl
    plastic = float(sim.stress.plastic_strain.numpy().max())
    k = solid.eos.bulk_modulus
    ok = (abs(courant / cfl - 1.0) < params["dt_tolerance"] and worst < params["energy_tolerance"]
          and plastic == 0.0 and all_finite(sim))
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
    from .. import stages as st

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
    from ..simulation import SimulationFault

    n, p = params["n_stress"], params["pressure"]
    probe = run_scene(acoustic_box(n, p), device)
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
        sim = run_scene(acoustic_box(n, p, noise=params["noise"], fixed_dt=dt, t_end=t_end), device, cadence=10)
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



"""Two elastic bars meeting head-on, as one bar striking a rigid wall (1D planar, uniaxial strain).

Set-up: a bar of length L (default 1 cm, 200 stress particles on the nodes, 199 motion
particles at the cell centres) of an iron-like elastic solid (Mie-Grueneisen rho0 7.85 g/cc,
c0 0.4569 cm/us, s 1.49, Gamma0 2.17; shear modulus 0.80 Mbar; von Mises yield 0.01 Mbar,
seven times the peak von Mises stress of the default impact, so it stays elastic) moves at
-v/2 towards a rigid wall at x = 0: the stress particle on the wall has its velocity held at
0. By symmetry this is two bars meeting at relative speed v (default 0.001 cm/us = 10 m/s).

Exact (linear elasticity in 1D strain): the wall sees a square compressive pulse of
``sigma_xx = -rho0 c_L v/2`` with ``c_L = sqrt((K + 4G/3)/rho0)``, ``K = rho0 c0^2``, which
lasts ``2L/c_L`` (the compression wave runs to the free end and returns as the release).
At 10 m/s the compression is ``v/(2 c_L) ~ 1e-3``, so the Hugoniot's curvature
(``~2 s eta``) changes the stress by about 0.3%: well inside the 2% check.

Measured every step (in a second, identical run, since the scene protocol hands analyse()
only the final state):

* at the wall, the traction ``sum_a m_a a_a`` (force per unit area the wall exerts, the
  exact rate of change of the bar's momentum): ``wall_plateau`` is its mean over the middle
  half of the exact pulse, ``wall_duration`` the time it exceeds half that plateau,
  ``wall_overshoot`` its largest value over the plateau minus 1 (this is the impact
  start-up transient of the first few steps, where the bar's velocity jumps at the wall);
* at mid-bar, ``-sigma_xx`` of the middle stress particle (plateau, duration L/c_L,
  overshoot of the front);
* ``wall_particle_stress_relative_error``: ``-sigma_xx`` of the wall stress particle itself.
  It is *not* the wall traction: a stress particle with a prescribed velocity and a one-sided
  fit passes the force ``V_0 sigma_0 . e_0`` to the bar (``e_0 = sum_a w_a B d_a``, the sum of
  its gradient weights; in 1D ``V_0 e_0 = (h/2)(1.5/h) = 3/4``), so its stored strain is 4/3
  of the physical one at every resolution while the traction and the interior are right.

After 2L/c_L the held wall pulls on the bar (a fixed velocity carries tension), where two
real bars would separate; the duration is measured before that.

Viscosity: the scalar von Neumann-Richtmyer form with the seed's Taylor-impact
coefficients C1 0.3, C2 0.25 by default (``--c1 0 --c2 0`` removes the stage: the front
then rings, with a 30% overshoot at mid-bar).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wsph.lattice import line_lattice
from wsph.params import Params as BaseParams
from wsph.params import param
from wsph.materials import ElasticPerfectlyPlastic, MieGruneisen, Solid
from wsph.scene import Body, FixedVelocity, ScalarViscosity, Scene
from wsph.scenes import _fields as fields

DESCRIPTION = "Elastic bar on a rigid wall (= two bars head-on), 1D strain: stress pulse height and duration"

#: what the headline error of ``wsph study`` is (the study plot's y axis)
ERROR_LABEL = '|wall plateau stress / (rho0 c_L v/2) - 1|'


@dataclass
class Params(BaseParams):
    """An elastic bar striking a rigid wall in 1D strain (an iron-like solid at 10 m/s)."""

    resolution: int = param(200, min=3, help="stress particles along the bar")
    length: float = param(1.0, gt=0.0, unit="cm", help="bar length L")
    speed: float = param(0.001, gt=0.0, unit="cm/us",
                         help="relative impact speed v (the bar moves at v/2; default 0.001 = 10 m/s)")
    shear_modulus: float = param(0.80, gt=0.0, unit="Mbar", help="shear modulus G")
    yield_stress: float = param(0.01, gt=0.0, unit="Mbar", help="von Mises yield stress")
    c1: float = param(0.3, ge=0.0, help="linear viscosity coefficient (0 with --c2 0: none)")
    c2: float = fields.c2(0.25)
    cfl: float = fields.cfl(0.5)
    periods: float = param(1.5, gt=0.0, help="run time in units of the pulse 2L/c_L")

    def end_time(self) -> float:
        """``t_end`` when given, else ``periods`` pulse durations [us]."""
        t_end = getattr(self, "t_end", None)
        return float(t_end) if t_end is not None else self.periods * exact_pulse(self)["duration"]


def particle_counts(params) -> tuple[int, int]:
    return params.resolution - 1, params.resolution


def material(params) -> Solid:
    eos = MieGruneisen(rho0=7.85, c0=0.4569, s=1.49, gamma0=2.17, name="iron-like")
    return Solid(eos, ElasticPerfectlyPlastic(params.shear_modulus, params.yield_stress), name="iron-like elastic")


def exact_pulse(params) -> dict:
    """Plateau stress [Mbar] (compression positive) and duration [us] of linear 1D-strain elasticity."""
    solid = material(params)
    c_l = solid.longitudinal_speed()
    return {"stress": solid.eos.rho0 * c_l * 0.5 * params.speed, "duration": 2.0 * params.length / c_l,
            "longitudinal_speed": c_l}


def exact_stress(x, t, params):
    """Compression ``-sigma_xx`` [Mbar] of linear 1D-strain elasticity at x [cm], times t [us],
    for the bar held at the wall (x = 0 fixed, x = L free, initially moving at -v/2).

    d'Alembert: wave fronts pass x at ``(2 m L + x)/c_L`` and ``(2 (m + 1) L - x)/c_L``
    (m = 0, 1, ...); after each one the state steps through compression ``+S``, rest-free
    ``0``, tension ``-S`` (the held wall pulls), ``0``, with ``S = rho0 c_L v/2``.
    """
    ex = exact_pulse(params)
    c, length = ex["longitudinal_speed"], params.length
    t = np.asarray(t, dtype=np.float64)
    periods = int(np.ceil(t.max() * c / (2 * length))) + 1
    m = np.arange(periods)
    arrivals = np.sort(np.concatenate([(2 * m * length + x) / c, (2 * (m + 1) * length - x) / c]))
    fronts = np.searchsorted(arrivals, t, side="right")
    return ex["stress"] * np.array([0.0, 1.0, 0.0, -1.0])[np.mod(fronts, 4)]


def build(params) -> Scene:
    solid = material(params)
    lattice = line_lattice(params.length, params.resolution, "planar")
    bar = Body("bar", lattice, solid, density=solid.eos.rho0, energy=0.0, velocity=(-0.5 * params.speed, 0.0, 0.0))
    viscosity = None if params.c1 == 0 and params.c2 == 0 else ScalarViscosity(params.c1, params.c2)
    return Scene(
        name="elastic_bars",
        geometry="planar",
        bodies=[bar],
        t_end=params.end_time(),
        boundary_conditions=[FixedVelocity(0, "stress", [0], (0.0, 0.0, 0.0), "x")],  # the rigid wall
        viscosity=viscosity,
        cfl=params.cfl,
    )


def wall_history(params, device=None):
    """Every step: time [us], wall traction [Mbar] and ``-sigma_xx`` [Mbar] of the middle stress
    particle, from a fresh run of the scene.

    The wall traction is the force per unit area the wall exerts on the bar,
    ``sum_a m_a a_a`` over the bar's motion particles: the only external force, so it is
    the exact rate of change of the bar's momentum. (The wall stress particle's own
    ``-sigma_xx`` is not the traction: with its one-sided fit it transmits
    ``V_0 (sigma_0 . e_0)``, see the module docstring, and is reported separately.)
    """
    from wsph.simulation import Simulation

    sim = Simulation(build(params), device=device or getattr(params, "device", "cpu"),
                     capture=not getattr(params, "no_capture", False))
    middle = sim.stress.count // 2
    mass = sim.motion.mass.numpy()

    rows = []
    t = 0.0
    while t < sim.scene.t_end * (1.0 - 1e-12):
        stress = sim.stress.stress.numpy()  # at time t: the stress the next kick uses
        sim.advance(1)
        if sim.fault.numpy()[0]:
            sim.run()  # raises SimulationFault naming the particle, step and time
        traction = float(np.sum(mass * sim.motion.acceleration.numpy()[:, 0]))
        rows.append((t, traction, -float(stress[middle][0, 0]), -float(stress[0][0, 0])))
        t = sim.time_now()
    return {k: np.array(v) for k, v in zip(("time", "wall_traction", "middle_stress", "wall_particle_stress"),
                                           zip(*rows))}


def pulse_metrics(times, stress, plateau_window, stress_exact, duration_exact) -> dict:
    """Plateau (mean over ``plateau_window`` [us]), duration above half the plateau, overshoot."""
    lo, hi = plateau_window
    inside = (times > lo) & (times < hi)
    plateau = float(np.mean(stress[inside]))
    above = stress > 0.5 * plateau
    first = int(np.argmax(above))
    last = len(above) - 1 - int(np.argmax(above[::-1]))

    def crossing(i, j):  # time the stress crosses half the plateau between samples i and j
        s0, s1 = stress[i] - 0.5 * plateau, stress[j] - 0.5 * plateau
        return float(times[i] + (times[j] - times[i]) * s0 / (s0 - s1))

    t_on = crossing(first - 1, first) if first > 0 else float(times[0])
    t_off = crossing(last, last + 1) if last + 1 < len(times) else float(times[-1])
    return {
        "plateau": plateau,
        "plateau_relative_error": plateau / stress_exact - 1.0,
        "duration": t_off - t_on,
        "duration_relative_error": (t_off - t_on) / duration_exact - 1.0,
        "start": t_on,
        "overshoot": float(np.max(stress[above]) / plateau - 1.0),
        "ripple_rms": float(np.std(stress[inside]) / plateau),
    }


def analyse(sim, params) -> dict:
    exact = exact_pulse(params)
    history = wall_history(params, device=str(sim.device))
    sim.wall_history = history  # for plot()
    t, duration, c_l = history["time"], exact["duration"], exact["longitudinal_speed"]
    wall = pulse_metrics(t, history["wall_traction"], (0.25 * duration, 0.75 * duration), exact["stress"], duration)
    # the middle of the bar is compressed from L/(2 c_L) until the release returns at 3L/(2 c_L)
    t_mid = 0.5 * params.length / c_l
    middle = pulse_metrics(t, history["middle_stress"], (1.5 * t_mid, 2.5 * t_mid), exact["stress"], 2 * t_mid)
    wall_particle = pulse_metrics(t, history["wall_particle_stress"], (0.25 * duration, 0.75 * duration),
                                  exact["stress"], duration)
    metrics = {"wall_" + k: v for k, v in wall.items()}
    metrics["plateau_stress_exact"] = exact["stress"]
    metrics["pulse_duration_exact"] = duration
    metrics["longitudinal_speed"] = c_l
    metrics.update({"middle_" + k: v for k, v in middle.items() if k in ("plateau_relative_error", "overshoot",
                                                                         "duration_relative_error")})
    metrics["wall_particle_stress_relative_error"] = wall_particle["plateau_relative_error"]
    metrics["error"] = abs(wall["plateau_relative_error"])
    energy0, energy1 = sim.initial_energy, sim.energy_budget()
    metrics["energy_drift_relative"] = energy1["total"] / energy0["total"] - 1.0
    metrics["max_plastic_strain"] = float(sim.stress.plastic_strain.numpy().max())
    return metrics


def checks(metrics, params):
    return [
        ("wall traction plateau within 2% of rho0 c_L v/2", abs(metrics["wall_plateau_relative_error"]) <= 0.02,
         f"{100 * metrics['wall_plateau_relative_error']:+.2f}% ({metrics['wall_plateau']:.5g} vs "
         f"{metrics['plateau_stress_exact']:.5g} Mbar)"),
        ("pulse duration at the wall within 5% of 2L/c_L", abs(metrics["wall_duration_relative_error"]) <= 0.05,
         f"{100 * metrics['wall_duration_relative_error']:+.2f}% ({metrics['wall_duration']:.4g} vs "
         f"{metrics['pulse_duration_exact']:.4g} us)"),
        ("stress at mid-bar within 2% of rho0 c_L v/2", abs(metrics["middle_plateau_relative_error"]) <= 0.02,
         f"{100 * metrics['middle_plateau_relative_error']:+.2f}%"),
        ("the bar stays elastic", metrics["max_plastic_strain"] == 0.0, f"max eps_p {metrics['max_plastic_strain']:.3g}"),
    ]


def plot(sim, params, path):
    from wsph.io.plot import profile_plot

    history = getattr(sim, "wall_history", None) or wall_history(params)
    t = history["time"]
    tt = np.linspace(0.0, t[-1], 4000)
    x_mid = sim.scene.bodies[0].lattice.stress_positions[sim.stress.count // 2, 0]
    profile_plot(path, f"Elastic bar on a rigid wall, {sim.stress.count} stress particles, v = {params.speed:g} cm/us "
                       f"(exact: linear elasticity, wall held)",
                 [("wall traction [Mbar]", t, history["wall_traction"], tt, exact_stress(0.0, tt, params)),
                  (f"-sigma_xx at x = {x_mid:.3g} cm [Mbar]", t, history["middle_stress"], tt,
                   exact_stress(x_mid, tt, params))],
                 xlabel="t [us]")


if __name__ == "__main__":
    from wsph.runner import main_script

    raise SystemExit(main_script())

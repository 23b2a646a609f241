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

Adding a case is one more ``Case(...)`` in :data:`CASES` with a function (in a module of
:mod:`wsph.cases`) that builds a :class:`~wsph.scene.Scene`, runs it and returns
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

from .cases.gas import receding_halves, run_noh, run_rarefaction, run_sedov, symmetric_rarefaction_density
from .cases.solid import (TAYLOR_SPEED, copper_bar_scene, impact_body, nearest_neighbour_distance, ring_at_wall,
                          run_copper_cadence, run_impact, run_ring_wall, run_taylor_fast, run_tension, shock_speed,
                          tension_bar)
from .cases.stiff import (ELASTIC_REFERENCE, acoustic_box, acoustic_frequency_max, elastic_box, elastic_solid,
                          run_leapfrog_limit, run_stiff, stiff_case)
from .scene import SceneError

#: the case builders and measurements live in wsph.cases; these names stay importable from here
__all__ = ["CASES", "Case", "CaseResult", "case_named", "run_case", "run_cases", "format_table", "stiffness_scaling",
           "ELASTIC_REFERENCE", "TAYLOR_SPEED", "acoustic_box", "acoustic_frequency_max", "copper_bar_scene",
           "elastic_box", "elastic_solid", "impact_body", "nearest_neighbour_distance", "receding_halves",
           "ring_at_wall", "run_copper_cadence", "run_impact", "run_leapfrog_limit", "run_noh", "run_rarefaction",
           "run_ring_wall", "run_sedov", "run_stiff", "run_taylor_fast", "run_tension", "stiff_case",
           "symmetric_rarefaction_density", "tension_bar"]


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
IMPACT_1D["t_end"] = 0.5 * IMPACT_1D["length"] / (shock_speed(IMPACT_1D["speed"]) - IMPACT_1D["speed"])


TAYLOR_FAST = dict(speed=10 * TAYLOR_SPEED, spacing=0.076, t_end=20.0, energy_tolerance=0.05)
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

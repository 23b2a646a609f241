"""Solid cases: a Johnson-Cook iron bar and strip pulled apart, an elastic ring on a rigid wall,
bars and blocks striking a wall at 10x the Taylor speed, the Taylor rod itself at that speed and
the copper Taylor bar sampled at a short host cadence. Units cm, g, us; Mbar."""

from __future__ import annotations

import math

import numpy as np

from ..lattice import line_lattice
from ..scene import Body, FixedVelocity, ReflectingPlane, ScalarViscosity, Scene
from . import all_finite, run_scene
from .stiff import ELASTIC_REFERENCE, elastic_solid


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
    from ..lattice import grid_lattice
    from ..materials import MATERIALS
    from ..scene import HourglassControl, TensorViscosity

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
    sim = run_scene(tension_bar(params), device, cadence=25)
    monitor = LayoutMonitor(sim, params["samples"]).run(sim.scene.t_end)
    s = sim.fields()["stress"]
    plastic = float(s["plastic_strain"].max())
    stretch = 2.0 * params["speed"] * sim.time_now() / params["length"]
    extra = ""
    if params["dim"] == 1:
        gaps = np.diff(np.sort(sim.motion.positions.numpy()[:, 0]))
        extra = f", final motion gaps {gaps.min() / monitor.h0:.3f}..{gaps.max() / monitor.h0:.3f} h0"
    ok = (all_finite(sim) and plastic > 0.0 and monitor.smallest >= params["min_distance"]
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
    from ..lattice import grid_lattice
    from ..scene import TensorViscosity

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
    sim = run_scene(ring_at_wall(params), device, cadence=25)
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
    ok = (all_finite(sim) and rebound >= params["rebound_min"] and monitor.energy_error < params["energy_tolerance"]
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
    from ..lattice import grid_lattice
    from ..materials import MATERIALS
    from ..scene import HourglassControl, TensorViscosity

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


def shock_speed(v: float) -> float:
    """Shock speed [cm/us] of Armco iron driven at particle velocity v (Us = c0 + s up)."""
    return ELASTIC_REFERENCE["c0"] + ELASTIC_REFERENCE["s"] * v


def run_impact(params: dict, device: str) -> dict:
    """Stable or a clear error, never NaN. 1D: the compression behind the shock must match
    the Hugoniot, ``-sigma_xx = rho0 Us v`` (within ``stress_tolerance``), and the energy hold.
    2D: the energy must hold and the layout stay finite; reported: lateral spread, min distance."""
    scene = impact_body(params)
    sim = run_scene(scene, device, cadence=25)
    ymax = []
    monitor = LayoutMonitor(sim, params["samples"],
                            each=lambda sim: ymax.append(float(sim.stress.positions.numpy()[:, 1].max())))
    monitor.run(scene.t_end)
    s = sim.fields()["stress"]
    v, rho0 = params["speed"], scene.bodies[0].material.eos.rho0
    us = shock_speed(v)
    plastic, t = float(s["plastic_strain"].max()), sim.time_now()
    base = (all_finite(sim) and s["density"].min() > 0 and monitor.energy_error < params["energy_tolerance"])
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


def run_taylor_fast(params: dict, device: str) -> dict:
    """The Taylor impact (``scenes/taylor_impact_rz.py --wall``) at ``speed`` [cm/us]: it must
    end stable (finite, energy within ``energy_tolerance``) or stop with a guard's message."""
    from ..runner import arguments
    from ..scenes import taylor_impact_rz as taylor

    args = arguments(taylor, wall=True, speed=params["speed"], spacing=params["spacing"], t_end=params["t_end"])
    scene = taylor.build(args)
    scene.name = "taylor_fast"
    sim = run_scene(scene, device, cadence=25)
    e0 = sim.energy_budget()["total"]
    sim.run()
    drift = abs(sim.energy_budget()["total"] / e0 - 1.0)
    ok = all_finite(sim) and drift < params["energy_tolerance"]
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
    from ..lattice import grid_lattice
    from ..materials import JohnsonCook, MieGruneisen, Solid
    from ..scene import FreeSurface, HourglassControl, RigidWall, SwitchedTensorViscosity, SymmetryAxis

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
    sim = run_scene(scene, device, cadence=params["cadence"])
    t = 0.0
    while t < params["t_end"] - 1e-12:
        t = min(t + params["sample"], params["t_end"])
        sim.run(until=t)
    y = sim.stress.positions.numpy()
    ok = all_finite(sim)
    return {"quantity": "final length [cm]", "value": float(y[:, 1].max() - y[:, 1].min()), "passed": ok,
            "steps": sim.step_count(), "particles": sim.motion.count + sim.stress.count,
            "detail": f"{params['cells']} cells, cadence {params['cadence']}, reached t = {sim.time_now():.3g} us"}


COPPER_CADENCE = dict(cells=12, t_end=80.0, sample=2.0, cadence=20)


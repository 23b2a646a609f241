"""Method presets: every numerical choice of one method, applied to a scene in one step.

A :class:`Method` names the choices that make a method (the momentum form, the neighbour
relation and search, the viscosity form and coefficients, the hourglass force, the continuity
density, the strength model, the free-surface model). :func:`apply_method` sets them on a
:class:`wsph.scene.Scene`; ``Scene(..., method="seed")`` does the same on construction, and
every scene script takes ``--method seed`` (:mod:`wsph.runner`). The same objects serve both.

* ``"default"``: this project's method: nothing is changed, each scene keeps its own choices.
* ``"seed"``: the seed paper's method (docs/seed_method.md says what each choice is, where the
  paper states it, and the one place where the preset goes beyond the paper's text):

  - momentum by the exact adjoint of the paper's deformation rate, eq. (2)
    (``Scene.momentum = "compatible"``): eq. (1)'s stencil on a uniform lattice, and the one
    departure from the paper, because eq. (1) itself (an MLS stress divergence at motion
    particles with the WLS interpolation of specific volume and stress, section 2.3) does not
    conserve energy; ``"seed_eq1"`` is the preset with eq. (1) (``Scene.momentum = "direct"``);
  - one symmetric neighbour relation for both MLS fits; in 1D the closest shell (support 1.2
    spacings; one more layer, 2.2, on boundary particles, section 2.1), as the paper's Fig. 3
    shows ("the current neighbor list (closest unfilled stars)"); in 2D and 3D two shells
    (2.0 / 3.0), because the closest shell (four corners) does not keep the RZ Noh run alive;
  - neighbours by the neighbours-of-neighbours-of-neighbours refresh of the previous lists,
    all three hops (section 2.4; ``Simulation(neighbor_search="refresh")``, hop reach off);
  - viscosity: 1D the standard scalar von Neumann-Richtmyer form, ``q`` added to the pressure
    (``ScalarViscosity.hoop_factor = 1``); multi-D the tensor form per principal direction
    (``TensorViscosity.transverse_factor = None``); coefficients per problem from the paper
    (:data:`SEED_VISCOSITY`), a scene not listed keeps its own;
  - the pairwise hourglass force (:class:`wsph.scene.HourglassControl`) on multi-D scenes;
  - gradient continuity ``rho^{n+1} = rho^n / det(I + dt L)`` (``density_update="gradient"``);
  - von Mises perfect plasticity: a Johnson-Cook solid becomes elastic-perfectly plastic with
    the same shear modulus and yield stress :data:`SEED_YIELD_STRESS`;
  - the stress-free projection alone on free surfaces (``FreeSurface.plane_stress = False``).

:func:`seed_inflow_heating` and :func:`seed_noh_plateau` give the heating of the cold Noh
inflow by the seed's tensor viscosity and the plateau density it leads to, the derivation of
why the preset misses the RZ Noh target at the seed's resolution (docs/seed_method.md).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

#: the seed paper's viscosity coefficients (C1, C2) per problem (docs/method.md section 9); keys are
#: scene names (a scene whose name starts with a key takes its coefficients)
SEED_VISCOSITY = {
    "noh_1d": (1.0, 1.0),
    "sedov_1d": (1.0, 2.0),
    "noh_rz": (1.0, 0.75),
    "taylor_impact_rz": (0.3, 0.25),
}

#: von Mises yield stress [Mbar] of the seed preset's perfect plasticity (the paper gives no
#: value): 0.0075 Mbar = 750 MPa, within the 0.007-0.01 Mbar commonly quoted (docs/method.md section 9) for Armco iron,
#: about the Johnson-Cook flow stress at the strains (0.3-0.5) and rates (1e4-1e5 /s) of the
#: Taylor impact face; the ``taylor_impact_rz --strength perfect`` default
SEED_YIELD_STRESS = 0.0075


@dataclass(frozen=True)
class Method:
    """Every choice of one method. ``None`` in a field: keep what the scene sets.

    Attributes:
        name: the preset's name (``Scene.method``, ``--method``).
        summary: one line.
        momentum: ``Scene.momentum`` (``"direct"``: the paper's eq. (1); ``"compatible"``).
        support_scale, boundary_support_scale: neighbour radii [spacings] (``Scene`` fields).
        support_by_dim: ``{dim: (support_scale, boundary_support_scale)}``, per dimension
            (it takes precedence over the two fields above for the dimensions it lists).
        neighbor_search: how :class:`wsph.simulation.Simulation` builds the lists by default:
            ``"hash_grid"`` (cell grid) or ``"refresh"`` (neighbours of neighbours of neighbours).
        hop_reach: refresh only: first two hops limited to this many spacings (``<= 0``: the
            full three hops; ``None``: :attr:`wsph.stages.NeighborRefresh.hop_reach`).
        hoop_factor: 1D :class:`~wsph.scene.ScalarViscosity` hoop factor (1: ``Q = -q I``).
        tensor_viscosity: multi-D: replace the viscosity by a per-direction
            :class:`~wsph.scene.TensorViscosity` (no transverse factor, no switch).
        viscosity_coefficients: ``{scene name prefix: (C1, C2)}``.
        hourglass: multi-D: ensure a pairwise hourglass force (the scene's, or the default).
        density_update: ``Scene.density_update``.
        perfect_plasticity_yield: a Johnson-Cook strength becomes von Mises perfect
            plasticity with this yield stress [Mbar] (``None``: keep).
        plane_stress: ``FreeSurface.plane_stress`` of every free surface (``None``: keep).
    """

    name: str
    summary: str
    momentum: str | None = None
    support_scale: float | None = None
    boundary_support_scale: float | None = None
    support_by_dim: dict = field(default_factory=dict)
    neighbor_search: str = "hash_grid"
    hop_reach: float | None = None
    hoop_factor: float | None = None
    tensor_viscosity: bool = False
    viscosity_coefficients: dict = field(default_factory=dict)
    hourglass: bool = False
    density_update: str | None = None
    perfect_plasticity_yield: float | None = None
    plane_stress: bool | None = None

    def coefficients(self, scene_name: str):
        """(C1, C2) for a scene, or None (keep the scene's)."""
        for key in sorted(self.viscosity_coefficients, key=len, reverse=True):
            if scene_name.startswith(key):
                return self.viscosity_coefficients[key]
        return None

    def configure(self, scene) -> None:
        """Set this method's choices on ``scene`` in place (it is validated afterwards by the
        caller). Only the fields this method names change."""
        from .materials import ElasticPerfectlyPlastic, JohnsonCook, Solid
        from .scene import (FreeSurface, HourglassControl, ScalarViscosity, SwitchedTensorViscosity,
                            TensorViscosity)

        if self.momentum is not None:
            scene.momentum = self.momentum
        if self.support_scale is not None:
            scene.support_scale = float(self.support_scale)
        if self.boundary_support_scale is not None:
            scene.boundary_support_scale = float(self.boundary_support_scale)
        if scene.dim in self.support_by_dim:
            scene.support_scale, scene.boundary_support_scale = (float(x) for x in self.support_by_dim[scene.dim])
        if self.density_update is not None:
            scene.density_update = self.density_update
        coefficients = self.coefficients(scene.name)
        visc = scene.viscosity
        if visc is not None:
            c1, c2 = coefficients if coefficients is not None else (visc.c_linear, visc.c_quadratic)
            if scene.dim == 1 and isinstance(visc, ScalarViscosity):
                hoop = visc.hoop_factor if self.hoop_factor is None else float(self.hoop_factor)
                scene.viscosity = ScalarViscosity(float(c1), float(c2), hoop_factor=hoop)
            elif scene.dim > 1 and self.tensor_viscosity and isinstance(
                    visc, (TensorViscosity, SwitchedTensorViscosity)):
                scene.viscosity = TensorViscosity(float(c1), float(c2), transverse_factor=None)
            elif coefficients is not None:
                visc = copy.copy(visc)
                visc.c_linear, visc.c_quadratic = float(c1), float(c2)
                scene.viscosity = visc
        if self.hourglass and scene.dim > 1 and scene.hourglass is None:
            scene.hourglass = HourglassControl()
        if self.perfect_plasticity_yield is not None:
            for body in scene.bodies:
                mat = body.material
                if isinstance(mat, Solid) and isinstance(mat.strength, JohnsonCook):
                    body.material = Solid(copy.deepcopy(mat.eos),
                                          ElasticPerfectlyPlastic(mat.shear_modulus, float(self.perfect_plasticity_yield)),
                                          name=f"{mat.name} (perfect plasticity)", source=mat.source)
        if self.plane_stress is not None:
            for i, bc in enumerate(scene.boundary_conditions):
                if bc.kind == "free_surface":
                    scene.boundary_conditions[i] = FreeSurface(bc.body, plane_stress=bool(self.plane_stress))


METHODS = {
    "default": Method("default", "this project's method: each scene's own choices"),
    "seed": Method(
        "seed", "the seed paper's method: energy-conserving adjoint of eq. (2) for momentum, closest-shell (1D) "
                "neighbours by refresh, "
                "scalar / tensor vNR viscosity, hourglass force, gradient density, perfect plasticity, "
                "stress-free projection",
        momentum="compatible", support_by_dim={1: (1.2, 2.2), 2: (2.0, 3.0), 3: (2.0, 3.0)}, neighbor_search="refresh",
        hop_reach=0.0, hoop_factor=1.0, tensor_viscosity=True, viscosity_coefficients=dict(SEED_VISCOSITY),
        hourglass=True, density_update="gradient", perfect_plasticity_yield=SEED_YIELD_STRESS,
        plane_stress=False),
}
#: the seed preset with the paper's literal eq. (1) momentum (on the same symmetric closest-shell
#: relation): not energy-conserving (docs/seed_method.md); runs the 1D problems
METHODS["seed_eq1"] = Method(**{**METHODS["seed"].__dict__, "name": "seed_eq1", "momentum": "direct",
                                "summary": "the seed preset with the paper's literal eq. (1) momentum"})


def get_method(method) -> Method:
    """The :class:`Method` for a name or a Method; a clear error names the field otherwise."""
    from .scene import SceneError

    if isinstance(method, Method):
        return method
    if method not in METHODS:
        raise SceneError("method", f"unknown method {method!r}; expected one of {sorted(METHODS)}")
    return METHODS[method]


def apply_method(scene, method):
    """A copy of ``scene`` with every choice of ``method`` (a name or a :class:`Method`) set,
    validated, and ``scene.method`` naming it. The scene passed in is not changed."""
    m = get_method(method)
    out = copy.deepcopy(scene)
    out.method = m.name if METHODS.get(m.name) is m else m  # a custom Method travels as itself
    m.configure(out)
    out.validate()
    return out


# --- the seed viscosity's heating of the Noh inflow (docs/seed_method.md, "Why the seed's
# viscosity misses the Noh targets") -------------------------------------------------------

def seed_inflow_heating(radius: float, start_radius: float, spacing: float, c_linear: float, c_quadratic: float,
                        gamma: float = 5.0 / 3.0, directions: float = 2.0, steps: int = 4000) -> float:
    """Specific internal energy [Mbar cc/g] that the seed's per-direction tensor viscosity,
    eq. (4), gives a particle of the cold spherical Noh inflow (unit speed, rho0 = 1) when it
    has moved from ``start_radius`` to ``radius`` [cm] (R0 > R).

    The exact inflow ``v = -x / |x|`` has no radial strain rate but ``directions`` transverse
    principal rates ``eps = -1 / R`` (in RZ the in-plane tangential one and the hoop one: 2),
    each compressive, so eq. (4) puts ``q = rho h |eps| (C1 c + C2 h |eps|)`` on each. With
    ``h = h0 (R / R0)^(1/2)`` (the in-plane spacing: the radial spacing of the inflow is fixed,
    the tangential one shrinks like R) and the adiabatic compression ``-p/rho div v = 2 (gamma - 1) e / R``
    along the path ``dR/dt = -1``::

        de/dR = -[2 (gamma - 1) e / R + directions h / R^2 (C1 c + C2 h / R)],  c = sqrt(gamma (gamma - 1) e)

    integrated from ``e(R0) = 0`` (classical RK4 in ``R``). ``e`` is proportional to ``h0^2``.
    """
    if not 0.0 < radius < start_radius:
        raise ValueError(f"radius: expected 0 < radius < start_radius (got {radius}, {start_radius})")
    g1 = gamma * (gamma - 1.0)

    def rate(r, e):
        h = spacing * (r / start_radius) ** 0.5
        c = (g1 * max(e, 0.0)) ** 0.5
        return -(2.0 * (gamma - 1.0) * e / r + directions * h / (r * r) * (c_linear * c + c_quadratic * h / r))

    r, e = float(start_radius), 0.0
    dr = (radius - start_radius) / steps
    for _ in range(steps):
        k1 = rate(r, e)
        k2 = rate(r + 0.5 * dr, e + 0.5 * dr * k1)
        k3 = rate(r + 0.5 * dr, e + 0.5 * dr * k2)
        k4 = rate(r + dr, e + dr * k3)
        e += dr * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0
        r += dr
    return e


def seed_noh_plateau(radius: float, spacing: float, c_linear: float, c_quadratic: float, gamma: float = 5.0 / 3.0,
                     directions: float = 2.0) -> float:
    """Post-shock density [g/cc] of the spherical Noh problem at ``radius`` [cm] when the inflow
    arrives heated by :func:`seed_inflow_heating` (the similarity closure of
    docs/seed_method.md).

    The shock moves at a constant speed ``D`` (``R_s = D t``) with the gas behind it at rest, so
    the inflow meets it with ``rho1 = (1 + 1/D)^2``, having started at ``R0 = R (1 + 1/D)``;
    mass gives ``rho2 = rho1 (1 + D) / D = (1 + 1/D)^3``, momentum ``p2 = p1 + rho1 (1 + D)``,
    energy ``rho1 (1 + D) (e2 - e1 - 1/2) = p1`` (the upstream pressure's work), with
    ``p = (gamma - 1) rho e``. With ``e1 = 0`` this is Noh's solution (``D = (gamma - 1) / 2``,
    ``rho2 = ((gamma + 1) / (gamma - 1))^3 = 64``); ``D`` is found by bisection."""
    g1 = gamma - 1.0

    def residual(d):
        rho1 = (1.0 + 1.0 / d) ** 2
        e1 = seed_inflow_heating(radius, radius * (1.0 + 1.0 / d), spacing, c_linear, c_quadratic, gamma,
                                 directions, steps=400) if spacing > 0 else 0.0
        p1 = g1 * rho1 * e1
        flux = rho1 * (1.0 + d)
        e2 = (p1 + flux) / (g1 * (1.0 + 1.0 / d) ** 3)
        return flux * (e2 - e1 - 0.5) - p1

    lo, hi = 0.05, 50.0
    f_lo = residual(lo)
    if f_lo * residual(hi) > 0:
        raise ValueError(f"spacing: no shock speed in [{lo}, {hi}] for spacing {spacing} at radius {radius}")
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        f_mid = residual(mid)
        if f_mid * f_lo > 0:
            lo, f_lo = mid, f_mid
        else:
            hi = mid
    d = 0.5 * (lo + hi)
    return (1.0 + 1.0 / d) ** 3

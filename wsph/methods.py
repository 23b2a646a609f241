"""Method presets: every numerical choice of one method, applied to a scene in one step.

A :class:`Method` names the choices that make a method (the momentum form, the neighbour
relation and search, the viscosity form and coefficients, the hourglass force, the continuity
density, the strength model, the free-surface model). :func:`apply_method` sets them on a
:class:`wsph.scene.Scene`; ``Scene(..., method="seed")`` does the same on construction, and
every scene script takes ``--method seed`` (:mod:`wsph.runner`). The same objects serve both.

* ``"default"``: this project's method: nothing is changed, each scene keeps its own choices.
* ``"seed"``: the seed paper's method (docs/seed_method.md says what each choice is, where the
  paper states it, and the one place where the preset goes beyond the paper's text):

  - momentum by the paper's eq. (1), an MLS stress divergence at motion particles
    (``Scene.momentum = "direct"``) with the WLS interpolation of specific volume and stress
    to motion particles (section 2.3);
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
                if isinstance(bc, FreeSurface):
                    scene.boundary_conditions[i] = FreeSurface(bc.body, plane_stress=bool(self.plane_stress))


METHODS = {
    "default": Method("default", "this project's method: each scene's own choices"),
    "seed": Method(
        "seed", "the seed paper's method: eq. (1) momentum, closest-shell neighbours by refresh, "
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

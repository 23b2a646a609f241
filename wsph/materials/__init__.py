"""Materials as data: equations of state, strength models and the materials built from them.

One module per model, each registering its class (:func:`wsph.materials.base.register`);
importing a module here is its registration. A material (``Body.material``) has
``validate(where)`` and ``stages(ctx, body)`` (:mod:`wsph.materials.base`):

* :class:`IdealGas` (``ideal_gas.py``): ``p = (gamma - 1) rho e``.
* :class:`StiffenedGas` (``stiffened_gas.py``): ``p = (gamma - 1) rho e - gamma p_inf`` (water).
* :class:`Solid` (``solid.py``): an EOS plus an optional strength model; :func:`elastic_solid`,
  :func:`elastic_moduli` build one from engineering constants.
* EOS of a solid: :class:`MieGruneisen` (``mie_gruneisen.py``), :class:`LinearEOS` (``linear_eos.py``).
* Strength: :class:`ElasticPerfectlyPlastic` (``perfect_plasticity.py``), :class:`JohnsonCook`
  (``johnson_cook.py``), :class:`LinearHardening` (``linear_hardening.py``),
  :class:`PowerLawHardening` (``power_law_hardening.py``).
* :data:`MATERIALS` / :data:`MATERIAL_SOURCES` (``library.py``): ready-made metals and where
  their numbers come from.

Every class validates itself on ``validate(where)`` (called by :class:`wsph.scene.Body`),
raising :class:`wsph.validation.SceneError` whose message starts with the dotted field name,
e.g. ``bodies[0].material.strength.shear_modulus: must be > 0 and finite (got -1)``. The numpy
methods (``pressure``, ``sound_speed``, ``flow_stress``, ...) are the reference formulas the
Warp kernels implement; tests compare the two.
"""

from .base import GPA, J_PER_KG_K, MPA, PER_SECOND, REGISTRY, TAYLOR_QUINNEY, register, registered
from .ideal_gas import IdealGas
from .mie_gruneisen import MieGruneisen
from .linear_eos import LinearEOS
from .perfect_plasticity import ElasticPerfectlyPlastic
from .johnson_cook import JohnsonCook
from .linear_hardening import LinearHardening
from .power_law_hardening import PowerLawHardening
from .solid import Solid, elastic_moduli, elastic_solid
from .stiffened_gas import StiffenedGas
from .library import MATERIAL_SOURCES, MATERIALS

#: The strength models a :class:`Solid` takes (the registered ones).
STRENGTH_MODELS = registered("strength")

__all__ = ["GPA", "J_PER_KG_K", "MPA", "PER_SECOND", "REGISTRY", "TAYLOR_QUINNEY", "register", "registered",
           "IdealGas", "StiffenedGas", "MieGruneisen", "LinearEOS", "ElasticPerfectlyPlastic", "JohnsonCook",
           "LinearHardening", "PowerLawHardening", "STRENGTH_MODELS", "Solid", "elastic_moduli", "elastic_solid",
           "MATERIALS", "MATERIAL_SOURCES"]

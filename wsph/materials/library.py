"""Ready-made materials with their sources (:data:`MATERIALS`, :data:`MATERIAL_SOURCES`).
"""

from __future__ import annotations

from .base import GPA, J_PER_KG_K, MPA, PER_SECOND
from .johnson_cook import JohnsonCook
from .linear_hardening import LinearHardening
from .mie_gruneisen import MieGruneisen
from .solid import Solid, elastic_solid


def _johnson_cook_metal(name: str, eos: dict, jc: dict, T_melt: float, specific_heat: float, source: str,
                        eos_name: str | None = None) -> Solid:
    """A Mie-Grueneisen metal with Johnson-Cook strength: ``eos`` the :class:`MieGruneisen`
    constants (named ``eos_name``, default ``name``), ``jc`` the shear modulus G [Mbar], A, B
    [MPa], n, C, m; room temperature 294 K, ``T_melt`` [K], ``specific_heat`` [J/(kg K)],
    reference strain rate 1/s."""
    strength = JohnsonCook(shear_modulus=jc["G"], A=jc["A"] * MPA, B=jc["B"] * MPA, n=jc["n"], C=jc["C"], m=jc["m"],
                           T_room=294.0, T_melt=T_melt, specific_heat=specific_heat * J_PER_KG_K,
                           eps_dot_ref=1.0 * PER_SECOND)
    return Solid(MieGruneisen(**eos, name=eos_name or name), strength, name=name, source=source)


def _armco_iron() -> Solid:
    return _johnson_cook_metal("Armco iron", dict(rho0=7.85, c0=0.4569, s=1.49, gamma0=2.17),
                               dict(G=0.80, A=175.0, B=380.0, n=0.32, C=0.060, m=0.55), T_melt=1811.0,
                               specific_heat=452.0,
                               source="JC: Johnson & Cook 1983 (7th Int. Symp. Ballistics), Table 1; "
                                      "EOS: see MATERIAL_SOURCES")


def _ofhc_copper() -> Solid:
    return _johnson_cook_metal("OFHC copper", dict(rho0=8.93, c0=0.394, s=1.489, gamma0=2.02),
                               dict(G=0.477, A=90.0, B=292.0, n=0.31, C=0.025, m=1.09), T_melt=1356.0,
                               specific_heat=383.0,
                               source="JC: Johnson & Cook 1983, Table 1; EOS and G: Steinberg 1996 "
                                      "(UCRL-MA-106439), Cu")


def _copper_taylor_benchmark() -> Solid:
    return elastic_solid(8.93, E=117.0 * GPA, nu=0.35,
                         strength=LinearHardening(yield_stress=0.4 * GPA, tangent_modulus=0.1 * GPA),
                         name="copper (Taylor benchmark)",
                         source="Kamoulakos 1990 copper-bar impact benchmark: see MATERIAL_SOURCES")


def _aluminium_2024() -> Solid:
    return _johnson_cook_metal("2024-T351 aluminium", dict(rho0=2.785, c0=0.5328, s=1.338, gamma0=2.0),
                               dict(G=0.286, A=265.0, B=426.0, n=0.34, C=0.015, m=1.0), T_melt=775.0,
                               specific_heat=875.0, eos_name="2024 aluminium",
                               source="JC: Johnson & Cook 1983, Table 1 (2024-T351); EOS and G: Steinberg 1996, "
                                      "2024 Al")


#: Ready-made materials (call ``MATERIALS[name]()`` for a fresh, independent copy).
MATERIALS = {"armco_iron": _armco_iron, "ofhc_copper": _ofhc_copper, "aluminium_2024": _aluminium_2024,
             "copper_taylor_benchmark": _copper_taylor_benchmark}

#: Where each number of :data:`MATERIALS` comes from.
MATERIAL_SOURCES = {
    "armco_iron": {
        "johnson_cook": "G. R. Johnson and W. H. Cook (1983), 'A constitutive model and data for metals subjected to "
                        "large strains, high strain rates and high temperatures', Proc. 7th Int. Symp. on Ballistics, "
                        "The Hague, Table 1 (Armco iron): A 175 MPa, B 380 MPa, n 0.32, C 0.060, m 0.55, "
                        "T_melt 1811 K, c_p 452 J/(kg K); reference rate 1/s.",
        "mie_gruneisen": "rho0 7.85 g/cc, c0 4.569 km/s, s 1.49, Gamma0 2.17: the alpha-iron values commonly used "
                         "for Armco iron in Taylor-impact studies (docs/method.md section 9: c0 about 0.46 cm/us, s about 1.49, "
                         "Gamma0 1.7-2.2); not checked here against a primary table (Steinberg 1996 or "
                         "Marsh 1980 LASL Shock Hugoniot Data, whose Armco fits are phase-dependent).",
        "shear_modulus": "0.80 Mbar (docs/method.md section 9; Steinberg 1996 lists about 0.82 Mbar for iron).",
    },
    "ofhc_copper": {
        "johnson_cook": "Johnson & Cook (1983), Table 1 (OFHC copper): A 90 MPa, B 292 MPa, n 0.31, C 0.025, "
                        "m 1.09, T_melt 1356 K, c_p 383 J/(kg K).",
        "mie_gruneisen": "D. J. Steinberg (1996), 'Equation of state and strength properties of selected materials', "
                         "LLNL UCRL-MA-106439, copper: rho0 8.93 g/cc, c0 3.94 km/s, S1 1.489, Gamma0 2.02.",
        "shear_modulus": "Steinberg (1996), copper: G0 0.477 Mbar.",
    },
    "aluminium_2024": {
        "johnson_cook": "Johnson & Cook (1983), Table 1 (2024-T351 aluminium): A 265 MPa, B 426 MPa, n 0.34, "
                        "C 0.015, m 1.00, T_melt 775 K, c_p 875 J/(kg K).",
        "mie_gruneisen": "Steinberg (1996), 2024 aluminium: rho0 2.785 g/cc, c0 5.328 km/s, S1 1.338, Gamma0 2.0.",
        "shear_modulus": "Steinberg (1996), 2024 aluminium: G0 0.286 Mbar.",
    },
    "copper_taylor_benchmark": {
        "elastic": "The copper of the copper-bar impact benchmark (A. Kamoulakos, 'A simple benchmark for impact', "
                   "NAFEMS Benchmark, 1990; widely recomputed with finite elements and meshfree methods): "
                   "rho0 8.93 g/cc, E 117 GPa, nu 0.35 (K 130 GPa, G 43.3 GPa), linear bulk response.",
        "linear_hardening": "Y0 0.4 GPa, tangent modulus E_t 0.1 GPa (plastic modulus H = E E_t/(E - E_t) "
                            "= 0.1001 GPa); no rate or temperature dependence.",
    },
}

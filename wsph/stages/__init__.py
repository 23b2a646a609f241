"""Host-side launchers, one per physics stage, each feeding one kernel module.

A stage only enqueues work (``launch``): no allocation, no reads back to the host, so the
whole ordered list can be captured once as a graph and replayed. Each module here launches
the kernel module of the same name (``wsph.stages.momentum`` launches ``wsph.kernels.momentum``);
kernel modules are imported inside the stage constructors, so a scene that has no viscosity
never even imports ``wsph.kernels.viscosity``, let alone compiles it. This package re-exports
every stage class and helper, so ``from wsph import stages as st; st.Kick`` works.
"""

from .base import Stage
from .timestep import TimeStep
from .cell_grid import CellGridBuilder
from .neighbors import (
    NeighborSearch,
    NeighborRefresh,
    NEIGHBOR_SEARCHES,
    refresh_partner,
    refresh_bridge,
    link_refresh_partners,
    TransposeLists,
)
from .support import StretchedNeighborSearch, StretchTracking
from .deformation import FitGeometry, Deformation, StressPowerHeating
from .quadrature import IntegrationCorrection, open_stress_particles, correction_arrays
from .momentum import CompatibleMomentum, DirectMomentum
from .integrate import Kick, HourglassHeating, Drift
from .hourglass import PairQuery, Hourglass
from .viscosity import ScalarViscosityStage
from .viscosity_tensor import TensorViscosityStage
from .viscosity_solid import SwitchedTensorViscosityStage
from .continuity import Continuity
from .eos_ideal_gas import IdealGasStage
from .strength import StrengthStage
from .eos_mie_gruneisen import mie_gruneisen_params, MieGruneisenStage, solid_stages
from .boundary import SurfaceStress
from .contact import ContactStage, WallKeepOut, BodyKeepOut, body_overlap
from .guards import Guards

__all__ = [
    "Stage",
    "TimeStep",
    "CellGridBuilder",
    "NeighborSearch",
    "NeighborRefresh",
    "NEIGHBOR_SEARCHES",
    "refresh_partner",
    "refresh_bridge",
    "link_refresh_partners",
    "TransposeLists",
    "StretchedNeighborSearch",
    "StretchTracking",
    "FitGeometry",
    "Deformation",
    "StressPowerHeating",
    "IntegrationCorrection",
    "open_stress_particles",
    "correction_arrays",
    "CompatibleMomentum",
    "DirectMomentum",
    "Kick",
    "HourglassHeating",
    "Drift",
    "PairQuery",
    "Hourglass",
    "ScalarViscosityStage",
    "TensorViscosityStage",
    "SwitchedTensorViscosityStage",
    "Continuity",
    "IdealGasStage",
    "StrengthStage",
    "mie_gruneisen_params",
    "MieGruneisenStage",
    "solid_stages",
    "SurfaceStress",
    "ContactStage",
    "WallKeepOut",
    "BodyKeepOut",
    "body_overlap",
    "Guards",
]

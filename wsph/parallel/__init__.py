"""Distributed runs on MPI (mpi4py): one Warp device per rank (docs/parallel.md).

``mpiexec -n N wsph run SCENE`` runs :class:`DistributedRun` when launched with more than one
rank; :func:`world` says whether that is the case.
"""

from .decompose import Decomposition
from .run import DistributedRun, RankError, world

__all__ = ["Decomposition", "DistributedRun", "RankError", "world"]

"""The MPI side of a distributed run: whether one runs, each rank's device, the error every
rank raises when one fails."""

from __future__ import annotations

import os

import warp as wp


def world():
    """The MPI world communicator, or None when mpi4py is absent or only one rank runs."""
    if os.environ.get("WSPH_NO_MPI"):
        return None
    if not any(k in os.environ for k in ("PMI_RANK", "PMI_SIZE", "OMPI_COMM_WORLD_SIZE", "PMIX_RANK",
                                         "MPI_LOCALNRANKS", "HYDRA_CONTROL_FD")):
        return None  # not launched by mpiexec: do not even initialise MPI
    try:
        from mpi4py import MPI
    except ImportError:
        return None
    comm = MPI.COMM_WORLD
    return comm if comm.Get_size() > 1 else None


def rank_device(comm, device):
    """``cuda:{local rank}`` when CUDA is there and no device was named, else ``device`` (CPU default)."""
    if device not in (None, "cuda"):
        return device
    if wp.is_cuda_available():
        local = comm.Split_type(split_type=__import__("mpi4py").MPI.COMM_TYPE_SHARED).Get_rank()
        return f"cuda:{local % wp.get_cuda_device_count()}"
    return "cpu" if device is None else device


class RankError(RuntimeError):
    """A rank raised; every rank raises this with the failing rank's message."""

"""Ghost refresh: owners send the current values of per-particle arrays to the ranks that
hold those particles as ghosts (host numpy buffers through mpi4py, one message per
neighbour rank and refresh, all arrays of the refresh packed into it)."""

from __future__ import annotations

import time

import numpy as np


class Exchanger:
    """Refreshes ghost values of a local run from their owners, along a :class:`~wsph.parallel.plan.Plan`.

    ``arrays``: list of (wp.array, set) of the local run. On the CPU the arrays' numpy views
    are written in place; on CUDA each array is copied to the host and back (a first version:
    see docs/parallel.md).
    """

    TAG = 17

    def __init__(self, comm, plan, arrays):
        self.comm = comm
        self.plan = plan
        self.arrays = list(arrays)
        self.seconds = 0.0
        self.bytes_sent = 0
        self.messages = 0
        self.refreshes = 0
        self._views = None

    def _host_views(self):
        if self._views is None:
            views = []
            for arr, s in self.arrays:
                on_cpu = arr.device.is_cpu
                views.append((arr, s, arr.numpy() if on_cpu else None, on_cpu))
            self._views = views
        return self._views

    def refresh(self, which=None):
        """Send owned values to ghosts, for all arrays (or the positions ``which`` in ``arrays``)."""
        from mpi4py import MPI

        start = time.perf_counter()
        views = self._host_views()
        chosen = range(len(views)) if which is None else which
        hosts = []
        for i in chosen:
            arr, s, view, on_cpu = views[i]
            hosts.append((i, arr, s, view if on_cpu else arr.numpy(), on_cpu))
        plan = self.plan
        requests, incoming = [], []
        for q in plan.neighbours:
            size = sum(len(plan.recv[s][q]) * h[0].nbytes for _, _, s, h, _ in hosts if len(h))
            buffer = np.empty(size, dtype=np.uint8)
            incoming.append((q, buffer))
            requests.append(self.comm.Irecv(buffer, source=q, tag=self.TAG))
        outgoing = []
        for q in plan.neighbours:
            parts = [np.ascontiguousarray(h[plan.send[s][q]]).view(np.uint8).ravel() for _, _, s, h, _ in hosts
                     if len(h)]
            buffer = np.concatenate(parts) if parts else np.empty(0, dtype=np.uint8)
            outgoing.append(buffer)
            requests.append(self.comm.Isend(buffer, dest=q, tag=self.TAG))
            self.bytes_sent += buffer.nbytes
            self.messages += 1
        MPI.Request.Waitall(requests)
        for q, buffer in incoming:
            offset = 0
            for _, arr, s, h, _ in hosts:
                if not len(h):
                    continue
                idx = plan.recv[s][q]
                nbytes = len(idx) * h[0].nbytes
                h[idx] = buffer[offset:offset + nbytes].view(h.dtype).reshape((len(idx),) + h.shape[1:])
                offset += nbytes
        for _, arr, _, h, on_cpu in hosts:
            if not on_cpu:
                arr.assign(h)
        self.refreshes += 1
        self.seconds += time.perf_counter() - start

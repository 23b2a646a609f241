"""Ghost refresh: owners send the current values of per-particle arrays to the ranks that
hold those particles as ghosts.

The rows move packed: per neighbour rank the exchanger keeps device index arrays of the rows
it sends (owned particles that the neighbour holds as ghosts) and of the rows it receives
(its ghosts that the neighbour owns). A refresh packs the send rows of every array of the
refresh into one contiguous device buffer (one gather kernel per array and neighbour), moves
that buffer to the host in one copy (on the CPU backend the buffer's numpy view is handed to
MPI: no copy at all), sends one message per neighbour rank through mpi4py, copies the received
bytes to the device in one copy and scatters them into the ghost rows (one kernel per array
and neighbour). Nothing else of an array crosses between device and host.

Every array is viewed as rows of unsigned words sharing its memory: 64-bit words when every
array's rows are whole 8 bytes (float64 and its vectors and matrices: a ``wp.vec3d`` is three
words, a ``wp.mat33d`` nine), 32-bit words otherwise (an int32 is one), so one pair of
kernels serves every dtype and shape and a copy is bit for bit. The launches of each kind of
refresh (which arrays) are recorded once and replayed.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import warp as wp


@wp.kernel
def pack_rows(source: wp.array2d(dtype=Any), rows: wp.array(dtype=wp.int32), buffer: wp.array(dtype=Any),
              offset: int):
    """Row i of a message: ``buffer[offset + i * words + j] = source[rows[i], j]`` (dim: rows;
    one thread per row: on the CPU backend a thread per word costs more than the copy)."""
    i = wp.tid()
    words = source.shape[1]
    row = rows[i]
    base = offset + i * words
    for j in range(words):
        buffer[base + j] = source[row, j]


@wp.kernel
def unpack_rows(buffer: wp.array(dtype=Any), offset: int, rows: wp.array(dtype=wp.int32),
                target: wp.array2d(dtype=Any)):
    """The inverse of :func:`pack_rows`: ``target[rows[i], j] = buffer[offset + i * words + j]``."""
    i = wp.tid()
    words = target.shape[1]
    row = rows[i]
    base = offset + i * words
    for j in range(words):
        target[row, j] = buffer[base + j]


#: word size [bytes] -> the unsigned integer type the packed buffers are made of
WORD_TYPES = {8: wp.uint64, 4: wp.uint32}


def word_size(arrays) -> int:
    """8 (bytes) when every array's rows are whole 8-byte words (float64 and its vectors and
    matrices), else 4; ValueError for rows that are not whole 32-bit words."""
    size = 8
    for arr in arrays:
        row_bytes = wp.types.type_size_in_bytes(arr.dtype) * int(np.prod(arr.shape[1:], dtype=np.int64))
        if row_bytes % 4:
            raise ValueError(f"exchange: rows of {row_bytes} bytes (dtype {arr.dtype}) are not whole 32-bit words")
        if row_bytes % 8:
            size = 4
    return size


def word_view(arr, word: int = 4) -> wp.array:
    """The rows of a contiguous per-particle array as a (rows, words) array of ``word``-byte
    unsigned words sharing its memory (the caller keeps ``arr`` alive)."""
    if not arr.is_contiguous:
        raise ValueError(f"exchange: a per-particle array of shape {arr.shape} is not contiguous")
    row_bytes = wp.types.type_size_in_bytes(arr.dtype) * int(np.prod(arr.shape[1:], dtype=np.int64))
    if row_bytes % word:
        raise ValueError(f"exchange: rows of {row_bytes} bytes (dtype {arr.dtype}) are not whole {word}-byte words")
    shape = (arr.shape[0], row_bytes // word)
    if arr.shape[0] == 0 or row_bytes == 0:
        return wp.zeros(shape, dtype=WORD_TYPES[word], device=arr.device)
    return wp.array(ptr=arr.ptr, dtype=WORD_TYPES[word], shape=shape, device=arr.device)


def packed_rows(arr, rows: np.ndarray) -> np.ndarray:
    """Host copy of rows ``rows`` (local indices) of the per-particle array ``arr``, gathered on
    its device first, so only those rows cross to the host (what a migration or a gather
    sends): the values ``arr.numpy()[rows]`` has."""
    rows = np.asarray(rows, dtype=np.int32)
    scalar = getattr(arr.dtype, "_wp_scalar_type_", arr.dtype)  # a vector's or matrix's element type
    np_dtype = np.dtype(wp.dtype_to_numpy(scalar))
    trailing = tuple(arr.shape[1:]) + tuple(getattr(arr.dtype, "_shape_", ()))
    word = word_size([arr])
    source = word_view(arr, word)
    buffer = wp.empty(max(len(rows) * source.shape[1], 1), dtype=WORD_TYPES[word], device=arr.device)
    if len(rows) and source.shape[1]:
        wp.launch(pack_rows, dim=len(rows), inputs=[source, wp.array(rows, dtype=wp.int32, device=arr.device),
                                                     buffer, 0], device=arr.device)
    host = buffer.numpy()[:len(rows) * source.shape[1]]
    return host.view(np_dtype).reshape((len(rows),) + trailing).copy()


class Exchanger:
    """Refreshes ghost values of a local run from their owners, along a :class:`~wsph.parallel.plan.Plan`.

    ``arrays``: list of (wp.array, set) of the local run, all on one device.

    Counters: ``seconds`` in refreshes (``pack_seconds`` of them packing, staging and
    unpacking, the rest posting and waiting for the messages), ``bytes_sent`` through MPI,
    ``staged_bytes`` copied between device and host memory (0 on the CPU backend),
    ``messages``, ``refreshes``.
    """

    TAG = 17

    def __init__(self, comm, plan, arrays):
        self.comm = comm
        self.plan = plan
        self.arrays = list(arrays)
        self.seconds = 0.0
        self.bytes_sent = 0
        self.staged_bytes = 0
        self.pack_seconds = 0.0  # of ``seconds``: packing, posting, staging, unpacking (not the wait)
        self.messages = 0
        self.refreshes = 0
        devices = {str(a.device) for a, _ in self.arrays}
        if len(devices) > 1:
            raise ValueError(f"exchange: the arrays lie on several devices ({sorted(devices)})")
        self.device = wp.get_device(devices.pop()) if devices else wp.get_device("cpu")
        self.word = word_size([a for a, _ in self.arrays])
        word_type = WORD_TYPES[self.word]
        self.words = [word_view(a, self.word) for a, _ in self.arrays]
        self.neighbours = list(plan.neighbours)

        def on_device(index):
            return wp.array(np.asarray(index, dtype=np.int32), dtype=wp.int32, device=self.device)

        self.rows = {"send": {q: {s: on_device(plan.send[s][q]) for s in plan.send} for q in self.neighbours},
                     "recv": {q: {s: on_device(plan.recv[s][q]) for s in plan.recv} for q in self.neighbours}}
        everything = tuple(range(len(self.arrays)))
        self.buffer, self.host, self._pinned = {}, {}, {}
        for side in ("send", "recv"):
            total = self._blocks(everything, side)[1]
            self.buffer[side] = wp.zeros(max(total, 1), dtype=word_type, device=self.device)
            if self.device.is_cpu:  # MPI reads and writes the device buffers themselves: no copy
                self.host[side] = self.buffer[side].numpy()
            else:  # one pinned host buffer each way, one copy per refresh
                self._pinned[side] = wp.zeros(max(total, 1), dtype=word_type, device="cpu", pinned=True)
                self.host[side] = self._pinned[side].numpy()
        self._plans = {}

    def _blocks(self, chosen: tuple, side: str):
        """Where each (neighbour, array) block of a refresh of ``chosen`` lies in the ``side``
        buffer: ``({q: (start, end, [(k, rows, offset), ...])}, total words)``. Neighbour q's
        message is words [start, end), its arrays in the order of ``chosen``; the receiver's
        layout of a message equals the sender's (both follow the same global-order lists)."""
        rows_of = self.rows[side]
        blocks, offset = {}, 0
        for q in self.neighbours:
            start, parts = offset, []
            for k in chosen:
                rows = rows_of[q][self.arrays[k][1]]
                if rows.shape[0] and self.words[k].shape[1]:
                    parts.append((k, rows, offset))
                    offset += rows.shape[0] * self.words[k].shape[1]
            blocks[q] = (start, offset, parts)
        return blocks, offset

    def _plan(self, chosen: tuple):
        """The recorded launches and message bounds of a refresh of ``chosen`` (built once)."""
        if chosen not in self._plans:
            sends, send_total = self._blocks(chosen, "send")
            recvs, recv_total = self._blocks(chosen, "recv")
            pack = [wp.launch(pack_rows, dim=rows.shape[0], inputs=[self.words[k], rows, self.buffer["send"], offset],
                              device=self.device, record_cmd=True)
                    for q in self.neighbours for k, rows, offset in sends[q][2]]
            unpack = [wp.launch(unpack_rows, dim=rows.shape[0],
                                inputs=[self.buffer["recv"], offset, rows, self.words[k]],
                                device=self.device, record_cmd=True)
                      for q in self.neighbours for k, rows, offset in recvs[q][2]]
            bounds = [(q, sends[q][:2], recvs[q][:2]) for q in self.neighbours]
            self._plans[chosen] = (pack, unpack, bounds, send_total, recv_total)
        return self._plans[chosen]

    def refresh(self, which=None):
        """Send owned values to ghosts, for all arrays (or the positions ``which`` in ``arrays``)."""
        from mpi4py import MPI

        start = time.perf_counter()
        chosen = tuple(range(len(self.arrays))) if which is None else tuple(which)
        pack, unpack, bounds, send_total, recv_total = self._plan(chosen)
        for launch in pack:
            launch.launch()
        if not self.device.is_cpu:
            if send_total:
                wp.copy(self._pinned["send"], self.buffer["send"], count=send_total)
                self.staged_bytes += self.word * send_total
            # the send buffer is complete before MPI reads it, and the last refresh's copy out
            # of the receive buffer is done before MPI writes into it again
            wp.synchronize_stream(self.device.stream)
        requests = []
        for q, _, (first, last) in bounds:
            requests.append(self.comm.Irecv(self.host["recv"][first:last], source=q, tag=self.TAG))
        for q, (first, last), _ in bounds:
            requests.append(self.comm.Isend(self.host["send"][first:last], dest=q, tag=self.TAG))
            self.bytes_sent += self.word * (last - first)
            self.messages += 1
        packed = time.perf_counter()
        MPI.Request.Waitall(requests)
        waited = time.perf_counter()
        if not self.device.is_cpu and recv_total:
            wp.copy(self.buffer["recv"], self._pinned["recv"], count=recv_total)
            self.staged_bytes += self.word * recv_total
        for launch in unpack:
            launch.launch()
        self.refreshes += 1
        end = time.perf_counter()
        self.seconds += end - start
        self.pack_seconds += (packed - start) + (end - waited)

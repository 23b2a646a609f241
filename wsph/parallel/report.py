"""What a distributed run reports about itself: exchange counters, memory, per-rank counts."""

from __future__ import annotations


class RunReport:
    """The reporting half of :class:`~wsph.parallel.run.DistributedRun` (its counters and plan)."""

    def exchange_totals(self) -> dict:
        """This rank's ghost refreshes since the start (every exchanger of every rebuild):
        ``seconds`` in refreshes (``pack_seconds`` of them packing and unpacking), ``bytes``
        and ``messages`` sent through MPI, ``staged`` bytes copied between device and host
        (0 on the CPU), ``refreshes`` done."""
        ex = self.exchanger
        return {"seconds": self.seconds["exchange"] + ex.seconds,
                "bytes": self._done["bytes_sent"] + ex.bytes_sent,
                "staged": self._done["staged_bytes"] + ex.staged_bytes,
                "pack_seconds": self._done["pack_seconds"] + ex.pack_seconds,
                "messages": self._done["messages"] + ex.messages,
                "refreshes": self._done["refreshes"] + ex.refreshes}

    def memory(self) -> dict:
        """This rank's memory [bytes]: ``local_run`` (every array of the local Simulation, on
        its device), ``template`` (rank 0's host copy of the global state; 0 on the others),
        ``exchange_buffers`` (packed send and receive buffers, device and pinned host) and
        ``peak_rss`` (the process's peak resident set, all of it)."""
        import resource

        from ..memory import device_array_bytes

        ex = self.exchanger
        buffers = sum(b.capacity for b in ex.buffer.values()) + sum(b.capacity for b in ex._pinned.values())
        return {"local_run": device_array_bytes(self.local),
                "template": device_array_bytes(self.template) if self.template is not None else 0,
                "exchange_buffers": int(buffers),
                "peak_rss": int(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss) * 1024}

    def report(self) -> dict:
        """Per-rank particle counts, ghost fractions, times, bytes and memory (every rank gets
        all ranks'). Collective."""
        totals = self.exchange_totals()
        mine = {"rank": self.rank, "device": self.local_device,
                "seconds": dict(self.seconds, exchange=totals["seconds"]),
                "bytes_sent": totals["bytes"], "staged_bytes": totals["staged"], "moved_bytes": self.moved_bytes,
                "refreshes": totals["refreshes"], "messages": totals["messages"],
                "neighbour_ranks": len(self.plan.neighbours), "memory": self.memory()}
        mine.update(self.plan.counts())
        everyone = self.comm.allgather(mine)
        return {"ranks": self.size, "depth": self.depth, "halo_cm": self.halo, "rebuilds": self.rebuilds,
                "rebalances": self.rebalances, "regrows": self.regrows, "migrated": self.migrated, "per_rank": everyone}

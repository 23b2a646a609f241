"""StepGraph: the ordered stages of one time step, launched eagerly or replayed as a graph.

The same stage list runs on the CPU and on CUDA. ``capture()`` records one step with
``wp.ScopedCapture`` (supported on both backends since Warp 1.19); ``step()`` then replays
it, which costs about 0.1 us per launch instead of ~7.5 us of Python launch overhead on the
CPU. Everything a step reads that changes (dt, time) lives in device arrays, so the replay
is exact: a captured step equals the eager step bit for bit (tested).
"""

from __future__ import annotations

import time

import warp as wp


class StepGraph:
    def __init__(self, stages, device):
        self.stages = list(stages)
        self.device = wp.get_device(device)
        self.graph = None

    def modules(self) -> list:
        """The Warp modules the stages launch (each compiled once, on first use)."""
        seen = {}
        for stage in self.stages:
            for kernel in stage.kernels:
                seen[kernel.module.name] = kernel.module
        return list(seen.values())

    def compile(self) -> float:
        """Compile (or load from the kernel cache) every module; returns seconds spent."""
        start = time.perf_counter()
        for module in self.modules():
            wp.load_module(module, device=self.device)
        return time.perf_counter() - start

    def launch_eager(self, hook=None):
        """Launch every stage in order; ``hook(stage)`` (if given) is called before each
        stage's launch (a distributed run refreshes the ghost copies of ``stage.reads`` there)."""
        for stage in self.stages:
            if hook is not None:
                hook(stage)
            stage.launch()

    def capture(self):
        with wp.ScopedCapture(device=self.device) as capture:
            self.launch_eager()
        self.graph = capture.graph

    def invalidate(self):
        """Forget the captured graph (after arrays were reallocated)."""
        self.graph = None

    def step(self, count: int = 1):
        for _ in range(count):
            if self.graph is not None:
                wp.capture_launch(self.graph)
            else:
                self.launch_eager()

    def names(self) -> list[str]:
        return [stage.name for stage in self.stages]

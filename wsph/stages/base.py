"""The :class:`Stage` interface every launcher implements, and helpers shared by several launchers."""

from __future__ import annotations


class Stage:
    """One step of the step graph. ``kernels`` lists what it launches (for compilation)."""

    name = "stage"
    kernels: tuple = ()

    def launch(self) -> None:  # pragma: no cover - interface
        raise NotImplementedError


def _body_views(ctx, body: int, names) -> dict:
    """Views of one body's slice of stress-particle arrays (each body has its own material)."""
    a, b = ctx.stress.ranges[body]
    return {f: getattr(ctx.stress, f)[a:b] for f in names}

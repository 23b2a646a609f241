"""The :class:`Stage` interface every launcher implements, and helpers shared by several launchers."""

from __future__ import annotations


class Stage:
    """One stage of the step: what it launches and which fields it reads and writes.

    ``ctx`` (the constructor's first argument) is the run's :class:`wsph.context.StepContext`;
    a stage that needs another stage's arrays takes that stage as a constructor argument.

    Attributes:
        name: shown by ``wsph graph`` and used as the group of its arrays in state files.
        reads / writes: field names of :mod:`wsph.fields` (``"stress.density"``,
            ``"fit.min_spacing"``, ...) this stage's launches read / write; a stage whose
            fields depend on the scene sets them in its constructor. The step is checked
            against them (every read has a writer or is constant), they decide which fields
            are carried from one step to the next, and a distributed run refreshes the ghost
            copies of ``reads`` before the stage.
        kernels: the Warp kernels it launches (compiled up front, printed by ``wsph graph``).
    """

    name = "stage"
    reads: tuple = ()
    writes: tuple = ()
    kernels: tuple = ()

    def launch(self) -> None:  # pragma: no cover - interface
        """Enqueue this stage's work: no allocation, no reads back to the host."""
        raise NotImplementedError

    def initialise(self) -> None:
        """Once at t = 0, after the neighbour lists are built (default: nothing)."""

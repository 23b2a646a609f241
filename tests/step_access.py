"""Test helper: what each stage's launches actually read and write, from the kernels' source and one eager step.

Kernel side: a parameter is written where it is the target of ``p[i] = ...`` / ``p[i] += ...``
or an atomic, read where it is indexed otherwise; a ``wp.func`` it is handed to is followed.
Run side: ``wp.launch``/``wp.copy``/radix sorts of one eager step are recorded per stage and
their arrays named by the address ranges of the named arrays of the run.
"""

from __future__ import annotations

import ast
import inspect
import textwrap

import warp as wp

_CACHE = {}
ATOMICS = {"atomic_add", "atomic_sub", "atomic_min", "atomic_max", "atomic_cas", "atomic_exch"}


def _path(node):
    """('p',) for Name p, ('p', 'attr') for p.attr (struct member); None otherwise."""
    if isinstance(node, ast.Name):
        return (node.id,)
    if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
        return (node.value.id, node.attr)
    return None


def function_access(func) -> tuple[dict, dict]:
    """(reads, writes): parameter name -> set of member paths (() for the parameter itself)."""
    key = id(func)
    if key in _CACHE:
        return _CACHE[key]
    src = textwrap.dedent(inspect.getsource(func))
    tree = ast.parse(src)
    fdef = next(n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef))
    params = [a.arg for a in fdef.args.args]
    reads, writes = {p: set() for p in params}, {p: set() for p in params}
    _CACHE[key] = (reads, writes)  # recursion guard
    glob = func.__globals__

    def note(target, path, kind):
        if path and path[0] in reads:
            (writes if kind == "w" else reads)[path[0]].add(tuple(path[1:]))

    class V(ast.NodeVisitor):
        def visit_Subscript(self, node):
            path = _path(node.value)
            if path:
                note(None, path, "w" if isinstance(node.ctx, ast.Store) else "r")
            self.generic_visit(node)

        def visit_AugAssign(self, node):
            if isinstance(node.target, ast.Subscript):
                path = _path(node.target.value)
                if path:
                    note(None, path, "r")
                    note(None, path, "w")
            self.generic_visit(node)

        def visit_Call(self, node):
            f = node.func
            name = f.attr if isinstance(f, ast.Attribute) else (f.id if isinstance(f, ast.Name) else None)
            callee = None
            if isinstance(f, ast.Name):
                callee = glob.get(f.id)
            elif isinstance(f, ast.Attribute) and isinstance(f.value, ast.Name):
                mod = glob.get(f.value.id)
                callee = getattr(mod, f.attr, None) if mod is not None and mod is not wp else None
            if name in ATOMICS and node.args:
                path = _path(node.args[0])
                if path:
                    note(None, path, "r")
                    note(None, path, "w")
            elif type(callee).__name__ == "Function" and hasattr(callee, "func"):
                self._follow(callee, node)
            else:
                for a in node.args:
                    path = _path(a)
                    if path and path[0] in reads and not isinstance(a, ast.Attribute) or \
                            (path and len(path) == 2 and path[0] in reads):
                        note(None, path, "r")
            self.generic_visit(node)

        def _follow(self, callee, node):
            r, w = function_access(callee.func)
            cparams = list(r)
            for i, a in enumerate(node.args):
                path = _path(a)
                if not path or path[0] not in reads or i >= len(cparams):
                    continue
                for sub in r[cparams[i]]:
                    note(None, path + sub, "r")
                for sub in w[cparams[i]]:
                    note(None, path + sub, "w")

    V().visit(fdef)
    return reads, writes


def kernel_params(kernel):
    src = textwrap.dedent(inspect.getsource(kernel.func))
    fdef = next(n for n in ast.walk(ast.parse(src)) if isinstance(n, ast.FunctionDef))
    return [a.arg for a in fdef.args.args]


class Namer:
    """Names device arrays by address: ``{name: array}`` -> name of any array (or view) inside one."""

    def __init__(self, named: dict):
        self.ranges = []
        for name, arrs in named.items():
            for a in (arrs if isinstance(arrs, (tuple, list)) else (arrs,)):
                if isinstance(a, wp.array) and a.ptr is not None:
                    self.ranges.append((a.ptr, a.ptr + a.capacity, name))

    def __call__(self, a):
        if not isinstance(a, wp.array) or a.ptr is None:
            return None
        for lo, hi, name in self.ranges:
            if lo <= a.ptr < hi:
                return name
        return None


class Recorder:
    """Patches wp.launch / wp.copy / radix_sort_pairs; ``stage`` says whom to book accesses to."""

    def __init__(self, namer):
        self.namer = namer
        self.stage = None
        self.reads, self.writes, self.unknown = {}, {}, {}

    def _book(self, a, kind):
        name = self.namer(a)
        if self.stage is None:
            return
        if name is None:
            self.unknown.setdefault(self.stage, set()).add(kind)
            return
        (self.reads if kind == "r" else self.writes).setdefault(self.stage, set()).add(name)

    def launch(self, kernel, dim=None, inputs=(), outputs=(), **kw):
        args = list(inputs) + list(outputs)
        r, w = function_access(kernel.func)
        params = list(r)
        for p, a in zip(params, args):
            if isinstance(a, wp.array):
                if r[p]:
                    self._book(a, "r")
                if w[p]:
                    self._book(a, "w")
            elif hasattr(a, "_cls") or type(a).__name__.endswith("Struct") or hasattr(type(a), "vars"):
                for sub in r[p] | w[p]:
                    if len(sub) == 1:
                        member = getattr(a, sub[0], None)
                        if isinstance(member, wp.array):
                            if sub in r[p]:
                                self._book(member, "r")
                            if sub in w[p]:
                                self._book(member, "w")
        return self._orig_launch(kernel, dim=dim, inputs=inputs, outputs=outputs, **kw)

    def copy(self, dest, src, *a, **kw):
        self._book(src, "r")
        self._book(dest, "w")
        return self._orig_copy(dest, src, *a, **kw)

    def sort(self, keys, values, count, *a, **kw):
        for x in (keys, values):
            self._book(x, "r")
            self._book(x, "w")
        return self._orig_sort(keys, values, count, *a, **kw)

    def __enter__(self):
        self._orig_launch, self._orig_copy, self._orig_sort = wp.launch, wp.copy, wp.utils.radix_sort_pairs
        wp.launch, wp.copy, wp.utils.radix_sort_pairs = self.launch, self.copy, self.sort
        return self

    def __exit__(self, *exc):
        wp.launch, wp.copy, wp.utils.radix_sort_pairs = self._orig_launch, self._orig_copy, self._orig_sort


def audit(sim) -> dict:
    """{stage name: (reads, writes, unknown)} of one eager step of ``sim``."""
    rec = Recorder(Namer(sim.named_arrays()))

    def hook(stage):
        rec.stage = stage.name

    with rec:
        sim.graph.launch_eager(hook)
    wp.synchronize()
    return {s.name: (sorted(rec.reads.get(s.name, ())), sorted(rec.writes.get(s.name, ())),
                     sorted(rec.unknown.get(s.name, ()))) for s in sim.graph.stages}

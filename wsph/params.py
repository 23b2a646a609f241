"""Typed parameters: one dataclass declaration gives the command-line flags, their checks and
the Python API.

A scene (or any tool) declares its parameters as a dataclass of :class:`Params` whose fields
come from :func:`param` (default, range or choices, unit, help)::

    @dataclass
    class Params(wsph.params.Params):
        T_END: ClassVar[float] = 0.6                       # the scene's end time [us]
        resolution: int = param(400, min=3, help="stress particles on [0, R]")
        gamma: float = param(5 / 3, gt=1.0, help="ratio of specific heats")
        geometry: str = param("spherical", choices=("planar", "cylindrical", "spherical"))
        wall: bool = param(False, exclusive="wall", help="...")   # a store_true flag

        def check(self):                                   # conditions between fields
            if ...: raise UsageError("--gamma", "...")

The field ``resolution`` is the flag ``--resolution`` (underscores become dashes). The same
declaration checks

* the command line (:meth:`Params.add_arguments` on a :class:`Parser`: a bad value is one
  line, ``error: SCENE --flag: ...``, exit status 2, no usage block, no traceback), and
* the Python API: ``Params(resolution=0)`` raises :class:`UsageError`, a ``ValueError``
  whose message starts with the flag (``--resolution: expected an integer >= 3, got 0``).

Values are coerced as the command line would give them (``int`` / ``float``), so a scene
built from Python equals the one built from the same flags.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import re
import sys
import typing
from typing import Any, Callable, ClassVar


class UsageError(ValueError):
    """A bad flag value. ``flag`` is the flag as typed (``--resolution``)."""

    def __init__(self, flag: str, message: str):
        self.flag = flag
        super().__init__(f"{flag}: {message}")


class Bounded:
    """An argparse ``type`` for a number in a range; also checks values given from Python.

    ``kind`` is ``int`` or ``float``; ``lo``/``hi`` the bounds (None: none), ``lo_open``/
    ``hi_open`` whether they are excluded. Non-finite floats are always rejected.
    """

    def __init__(self, kind, lo=None, hi=None, lo_open=False, hi_open=False, allow=()):
        self.kind, self.lo, self.hi, self.lo_open, self.hi_open = kind, lo, hi, lo_open, hi_open
        self.allow = tuple(allow)  # extra literal words accepted (e.g. "none" -> None)
        self.__name__ = self.describe()  # argparse names the type in some messages

    def describe(self) -> str:
        noun = "an integer" if self.kind is int else "a number"
        parts = []
        if self.lo is not None:
            parts.append(f"{'>' if self.lo_open else '>='} {self.lo:g}")
        if self.hi is not None:
            parts.append(f"{'<' if self.hi_open else '<='} {self.hi:g}")
        text = noun + (" " + " and ".join(parts) if parts else "")
        if self.allow:
            text += " or " + " / ".join(repr(a) for a in self.allow)
        return text

    def __call__(self, text):
        """Parse a command-line string (argparse calls this)."""
        word = str(text).strip()
        if word.lower() in self.allow:
            return None
        try:
            value = int(word) if self.kind is int else float(word)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {self.describe()}, got {text!r}") from None
        return self.check(value, raise_as=argparse.ArgumentTypeError)

    def check(self, value, raise_as=None):
        """``value`` if it is in range, else an error naming the range (``raise_as(message)``)."""
        def bad():
            message = f"expected {self.describe()}, got {value!r}"
            return (raise_as or ValueError)(message)

        if value is None and self.allow:
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise bad()
        if self.kind is int and not float(value).is_integer():
            raise bad()
        if not math.isfinite(value):
            raise bad()
        if self.lo is not None and (value < self.lo or (self.lo_open and value == self.lo)):
            raise bad()
        if self.hi is not None and (value > self.hi or (self.hi_open and value == self.hi)):
            raise bad()
        return self.kind(value)


def Int(min=None, max=None) -> Bounded:
    """An integer in ``[min, max]``."""
    return Bounded(int, min, max)


def Real(gt=None, ge=None, lt=None, le=None, allow=()) -> Bounded:
    """A finite number with ``> gt`` or ``>= ge`` and ``< lt`` or ``<= le``."""
    return Bounded(float, gt if gt is not None else ge, lt if lt is not None else le,
                   lo_open=gt is not None, hi_open=lt is not None, allow=allow)


class RangeHelp(argparse.HelpFormatter):
    """``--help`` lists each flag's declared range (and choices) after its help text."""

    def _get_help_string(self, action):
        text = action.help or ""
        if isinstance(action.type, Bounded) and "expected" not in text:
            text += f" [{action.type.describe()}]"
        return text


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line: ``error: PROG --flag: what is wrong``.

    Exit status 2 (argparse's own). ``--help`` shows each flag's range (:class:`RangeHelp`).
    With ``params_class`` (a :class:`Params` dataclass whose flags were added with
    :meth:`Params.add_arguments`), :meth:`parse_args` returns an instance of it (a condition
    between fields that fails raises :class:`UsageError`, for the caller to print).
    """

    def __init__(self, *args, params_class=None, **kwargs):
        kwargs.setdefault("formatter_class", RangeHelp)
        super().__init__(*args, **kwargs)
        self.params_class = params_class

    def parse_args(self, args=None, namespace=None):
        parsed = super().parse_args(args, namespace)
        if self.params_class is None:
            return parsed
        return self.params_class.from_namespace(parsed)  # a condition between flags: UsageError

    def error(self, message):
        if message.startswith("argument "):
            message = message[len("argument "):]
        message = message.replace(": not allowed with argument ", ": not allowed together with ")
        message = re.sub(r"^(--([\w-]+)): \2: ", r"\1: ", message)  # a type that names its flag itself
        sys.stderr.write(f"error: {self.prog} {message} (see {self.prog} --help)\n")
        sys.exit(2)


# ------------------------------------------------------------------------------ declarations
def param(default, *, min=None, max=None, gt=None, ge=None, lt=None, le=None, allow=(), choices=None,
          unit: str = "", help: str = "", exclusive: str | None = None, parse: Callable | None = None,
          metavar: str | None = None, group: str | None = None):
    """A dataclass field that is also a flag.

    ``min``/``max`` bound an ``int`` field; ``gt``/``ge``/``lt``/``le`` a ``float`` field
    (``allow``: words such as ``"none"`` that mean None); ``choices`` a ``str`` field; a
    ``bool`` field is a switch (``--flag`` sets it). ``unit`` is shown in ``--help``;
    ``exclusive`` names a group of switches of which at most one may be set; ``parse``
    turns a command-line (or Python) string into the value (its errors are
    ``argparse.ArgumentTypeError``); ``group`` titles the flag's block in ``--help``.
    A ``tuple`` default makes a flag that takes any number of values.
    """
    meta = dict(min=min, max=max, gt=gt, ge=ge, lt=lt, le=le, allow=tuple(allow), choices=choices, unit=unit,
                help=help, exclusive=exclusive, parse=parse, metavar=metavar, group=group)
    return dataclasses.field(default=default, metadata={"wsph": meta})


@dataclasses.dataclass(frozen=True)
class Flag:
    """One declared parameter: the field ``name``, its flag ``--name``, its value ``kind``
    (int, float, str, bool) and whether it takes several values (``many``)."""

    name: str
    kind: type
    default: Any
    many: bool
    meta: dict

    @property
    def flag(self) -> str:
        return "--" + self.name.replace("_", "-")

    def bounded(self) -> Bounded | None:
        m = self.meta
        if self.kind is int:
            return Bounded(int, m["min"], m["max"])
        if self.kind is float:
            return Real(gt=m["gt"], ge=m["ge"], lt=m["lt"], le=m["le"], allow=m["allow"])
        return None

    def help_text(self) -> str:
        text = self.meta["help"]
        if self.meta["unit"]:
            text += f" [{self.meta['unit']}]"
        if self.kind is not bool and self.default not in (None, ()) and "default" not in text:
            shown = f"{self.default:g}" if isinstance(self.default, float) else f"{self.default}"
            text += f" (default {shown})"
        return text

    def add_to(self, parser):
        if self.kind is bool:
            parser.add_argument(self.flag, action="store_true", help=self.help_text())
            return
        kwargs = dict(default=self.default, help=self.help_text(), metavar=self.meta["metavar"])
        if self.meta["parse"] is not None:
            kwargs["type"] = self.meta["parse"]
        elif self.kind in (int, float):
            kwargs["type"] = self.bounded()
        if self.meta["choices"] is not None:
            kwargs["choices"] = tuple(self.meta["choices"])
        if self.many:
            kwargs["nargs"] = "*"
        parser.add_argument(self.flag, **{k: v for k, v in kwargs.items() if v is not None})

    def check(self, value):
        """``value`` checked and coerced as the command line would give it; UsageError if bad."""
        if self.many:
            if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
                raise UsageError(self.flag, f"expected a list of values, got {value!r}")
            return tuple(self._one(item) for item in value)
        return self._one(value)

    def _one(self, value):
        if value is None and self.default is None:
            return None
        if self.meta["parse"] is not None:
            if not isinstance(value, str):
                return value
            try:
                return self.meta["parse"](value)
            except argparse.ArgumentTypeError as exc:
                raise UsageError(self.flag, str(exc)) from None
        if self.kind is bool:
            if not isinstance(value, bool):
                raise UsageError(self.flag, f"expected True or False, got {value!r}")
            return value
        bounded = self.bounded()
        if bounded is not None:
            try:
                return bounded.check(value)
            except ValueError as exc:
                raise UsageError(self.flag, str(exc)) from None
        choices = self.meta["choices"]
        if choices is not None and value not in choices:
            raise UsageError(self.flag, f"invalid choice {value!r} (choose from "
                                        f"{', '.join(repr(c) for c in choices)})")
        return value


def _value_kind(hint) -> tuple[type, bool]:
    """(kind, many) of a field's type hint: ``int | None`` -> (int, False), ``tuple[float, ...]``
    -> (float, True)."""
    args = [a for a in typing.get_args(hint) if a is not type(None)]
    if typing.get_origin(hint) is tuple:
        return args[0], True
    if args and typing.get_origin(hint) is not None:
        return _value_kind(args[0])
    return hint, False


class Params:
    """Base of every parameter dataclass (see the module docstring).

    ``T_END`` (class attribute, us): the scene's own end time, used when no ``t_end`` is
    given (:meth:`end_time`). :meth:`check` (override) checks conditions between fields;
    it runs, after each field's own check, whenever an instance is made.
    """

    T_END: ClassVar[float | None] = None

    def __post_init__(self):
        for flag in self.declared():
            setattr(self, flag.name, flag.check(getattr(self, flag.name)))
        self._check_exclusive()
        self.check()

    def check(self) -> None:
        """Conditions between fields (raise :class:`UsageError` naming the flag); none here."""

    @classmethod
    def declared(cls) -> list[Flag]:
        """The :class:`Flag` of every field declared with :func:`param`, in order."""
        hints = typing.get_type_hints(cls)
        flags = []
        for f in dataclasses.fields(cls):
            if "wsph" in f.metadata:
                kind, many = _value_kind(hints[f.name])
                flags.append(Flag(f.name, kind, f.default, many, f.metadata["wsph"]))
        return flags

    def _check_exclusive(self):
        groups: dict[str, list[Flag]] = {}
        for flag in self.declared():
            if flag.meta["exclusive"] and getattr(self, flag.name):
                groups.setdefault(flag.meta["exclusive"], []).append(flag)
        for given in groups.values():
            if len(given) > 1:
                raise UsageError(given[1].flag, f"not allowed together with {given[0].flag}")

    @classmethod
    def add_arguments(cls, parser) -> None:
        """Add every declared flag to ``parser`` (mutually exclusive groups, titled blocks)."""
        exclusive, titled = {}, {}
        for flag in cls.declared():
            target = parser
            if flag.meta["group"]:
                target = titled.setdefault(flag.meta["group"], parser.add_argument_group(flag.meta["group"]))
            if flag.meta["exclusive"]:
                key = flag.meta["exclusive"]
                if key not in exclusive:
                    exclusive[key] = target.add_mutually_exclusive_group()
                target = exclusive[key]
            flag.add_to(target)

    @classmethod
    def from_namespace(cls, namespace: argparse.Namespace):
        """An instance from a parsed command line (checked)."""
        return cls(**{f.name: getattr(namespace, f.name) for f in cls.declared()})

    @classmethod
    def with_values(cls, **values):
        """The defaults with ``values`` (field names), checked; an unknown name is a
        :class:`UsageError` listing the known ones."""
        known = {f.name for f in cls.declared()}
        for key in values:
            if key not in known:
                raise UsageError("--" + key.replace("_", "-"), f"no such flag (known: {', '.join(sorted(known))})")
        return cls(**values)

    @classmethod
    def command_words(cls, values: dict) -> list[str]:
        """The command-line words that give ``values`` (field names): ``{"resolution": 100,
        "wall": True}`` -> ``["--resolution", "100", "--wall"]`` (for printing a command)."""
        flags = {f.name: f for f in cls.declared()}
        words = []
        for key, value in values.items():
            flag = flags[key] if key in flags else None
            if flag is None:
                raise UsageError("--" + key.replace("_", "-"), "no such flag")
            if flag.kind is bool:
                words += [flag.flag] if value else []
            elif flag.many:
                words += [flag.flag, *(str(v) for v in value)]
            elif value is None and flag.meta["allow"]:
                words += [flag.flag, flag.meta["allow"][0]]  # the word that means None ("none")
            elif value is not None:
                words += [flag.flag, str(value)]
        return words

    def changed(self) -> dict:
        """``{field: value}`` of the declared fields whose value is not the default."""
        return {f.name: getattr(self, f.name) for f in self.declared() if getattr(self, f.name) != f.default}

    def replace(self, **values):
        """A checked copy with ``values`` changed."""
        return dataclasses.replace(self, **values)

    def values(self) -> dict:
        """``{field: value}`` of every declared field (for reports)."""
        return {f.name: getattr(self, f.name) for f in self.declared()}

    def end_time(self) -> float:
        """The end time [us]: ``t_end`` when one is given (the run options'), else ``T_END``."""
        t_end = getattr(self, "t_end", None)
        return float(t_end) if t_end is not None else self.T_END

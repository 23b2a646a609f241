"""Flag declarations with their ranges, checked once for the command line and the Python API.

A scene declares each flag once, in its ``add_arguments(parser)``, with a range-carrying
type from here instead of a bare ``int`` / ``float``::

    parser.add_argument("--resolution", type=Int(min=3), default=400, help=...)
    parser.add_argument("--gamma", type=Real(gt=1.0), default=5/3)
    group = parser.add_mutually_exclusive_group()      # flags that exclude each other

The same parser then checks

* the command line (:class:`Parser`: a bad value is one line, ``error: SCENE --flag: ...``,
  exit status 2, no usage block, no traceback), and
* an ``argparse.Namespace`` built by hand for the Python API (:func:`check_namespace`:
  raises :class:`UsageError`, a ``ValueError`` whose message starts with the flag).

Cross-flag conditions a single range cannot say (a snapshot after the end time, a spacing
that does not divide the radius) go in an optional ``check(args)`` of the scene module,
which raises :class:`UsageError` too.
"""

from __future__ import annotations

import argparse
import math
import re
import sys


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
    """

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", RangeHelp)
        super().__init__(*args, **kwargs)

    def error(self, message):
        if message.startswith("argument "):
            message = message[len("argument "):]
        message = message.replace(": not allowed with argument ", ": not allowed together with ")
        message = re.sub(r"^(--([\w-]+)): \2: ", r"\1: ", message)  # a type that names its flag itself
        sys.stderr.write(f"error: {self.prog} {message} (see {self.prog} --help)\n")
        sys.exit(2)


def _flag(action) -> str:
    return action.option_strings[-1] if action.option_strings else action.dest


def check_namespace(parser: argparse.ArgumentParser, args: argparse.Namespace) -> argparse.Namespace:
    """Check a Namespace (for example one built by hand) against ``parser``'s declarations:
    ranges, choices and mutually exclusive flags. Raises :class:`UsageError`."""
    for action in parser._actions:
        if not hasattr(args, action.dest) or action.dest == "help":
            continue
        value = getattr(args, action.dest)
        if value is None or value is argparse.SUPPRESS:
            continue
        values = value if isinstance(value, (list, tuple)) and action.nargs not in (None, "?") else [value]
        for item in values:
            if isinstance(action.type, Bounded):
                try:
                    action.type.check(item)
                except ValueError as exc:
                    raise UsageError(_flag(action), str(exc)) from None
            if action.choices is not None and item not in action.choices:
                raise UsageError(_flag(action), f"invalid choice {item!r} (choose from "
                                                f"{', '.join(repr(c) for c in action.choices)})")
    for group in parser._mutually_exclusive_groups:
        given = [a for a in group._group_actions
                 if hasattr(args, a.dest) and getattr(args, a.dest) not in (None, False, a.default)]
        if len(given) > 1:
            raise UsageError(_flag(given[1]), f"not allowed together with {_flag(given[0])}")
    return args


def defaults(parser: argparse.ArgumentParser, **overrides) -> argparse.Namespace:
    """The Namespace of ``parser``'s defaults with ``overrides`` (names as attributes:
    ``t_end=0.1``), checked by :func:`check_namespace`."""
    args = parser.parse_args([])
    known = {a.dest for a in parser._actions}
    for key, value in overrides.items():
        if key not in known:
            raise UsageError(f"--{key.replace('_', '-')}", f"no such flag (known: "
                                                           f"{', '.join(sorted(k for k in known if k != 'help'))})")
        setattr(args, key, value)
    return check_namespace(parser, args)

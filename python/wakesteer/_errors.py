"""The exceptions of wakesteer.

Every error raised by the Rust crates reaches Python as one of these classes, with the Rust
error text (which names the field and the offending value) as its message. Each class also
derives from the built-in exception a Python user would expect, so ``except ValueError`` keeps
working for bad input and ``except NotImplementedError`` for unsupported FLORIS features.
"""

from __future__ import annotations

__all__ = [
    "WakesteerError",
    "InputError",
    "UnsupportedError",
    "SolveError",
    "NotRunError",
    "InternalError",
]


class WakesteerError(Exception):
    """Base class of every wakesteer error."""


class InputError(ValueError, WakesteerError):
    """Bad input: a value out of range, a wrong length, an unknown key, an unreadable file."""


class UnsupportedError(NotImplementedError, WakesteerError):
    """A FLORIS call, argument or model option that wakesteer does not implement."""


class SolveError(RuntimeError, WakesteerError):
    """A fit, synthesis, optimisation or simulation that failed."""


class NotRunError(RuntimeError, WakesteerError):
    """Results were asked for before ``run()`` (FLORIS raises ``RuntimeError`` here too)."""


class InternalError(WakesteerError):
    """A bug: a Rust panic, caught and turned into an ordinary exception. Please report it."""

"""poise's one error tree, and values quoted short enough to print in its messages.

Every error poise raises about its user's input is a :class:`PoiseError`
whose message is one line naming the field and what it accepts::

    PoiseError
     ├─ ConfigError          a scenario, flag, sweep or study input out of range
     │   └─ UnknownNameError a robot, controller or body name that does not exist (lists the valid ones)
     └─ SpecError            a robot spec that does not match its model (lists every problem)

The command line catches :class:`PoiseError` and prints its message (exit
status 2); a program catches it the same way. A value the user gave is quoted with :func:`quote`: at most
:data:`QUOTE_CHARS` characters of it, whatever its size or nesting, so a
50 MB field or an alias-expanded list never ends up in a message.
"""

from __future__ import annotations

import reprlib
from collections.abc import Iterable

#: Most characters of a user's value quoted in a message (the rest becomes "…").
QUOTE_CHARS = 80
#: Most characters of a whole message printed on the command line.
MESSAGE_CHARS = 1000


class PoiseError(Exception):
    """Bad input to poise, already phrased as one line naming what was wrong."""


class ConfigError(PoiseError, ValueError):
    """A configuration problem, already phrased as one line naming the field."""


class UnknownNameError(ConfigError):
    """A name (robot, controller, body, …) that is not one of the valid ones; the message lists them.

    Args:
        field: what the name was given for (``controller``, ``--robot``, ``push.body``).
        what: the kind of thing named (``controller``, ``robot``, ``body``).
        name: the name given.
        options: the valid names.
    """

    def __init__(self, field: str, what: str, name: object, options: Iterable[str]) -> None:
        self.name = name
        self.options = tuple(options)
        super().__init__(f"{field}: unknown {what} {quote(name)}; available: {', '.join(self.options)}")


class SpecError(PoiseError, ValueError):
    """A robot spec that does not match its model; the message lists every problem."""


def _bounded_repr() -> reprlib.Repr:
    """A ``repr`` that never walks more than a few levels and items of a container."""
    shortener = reprlib.Repr()
    shortener.maxlevel = 3
    shortener.maxlist = shortener.maxtuple = shortener.maxset = shortener.maxdict = 6
    shortener.maxstring = shortener.maxother = shortener.maxlong = QUOTE_CHARS
    return shortener


_REPR = _bounded_repr()


def clip(text: str, limit: int = QUOTE_CHARS) -> str:
    """``text`` on one line and at most ``limit`` characters (an ellipsis marks the cut)."""
    text = " ".join(text.splitlines())
    return text if len(text) <= limit else text[: limit - 1] + "…"


def quote(value: object, limit: int = QUOTE_CHARS) -> str:
    """``repr(value)`` cut to ``limit`` characters, computed without walking all of a huge value."""
    return clip(_REPR.repr(value), limit)


def install_hint(extra: str) -> str:
    """How to install one of poise's extras, from PyPI and from a checkout."""
    return f"install the {extra} extra: pip install 'poise[{extra}]' (from a checkout: pip install '.[{extra}]')"

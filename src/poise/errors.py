"""One-line errors about the user's input, and values quoted short enough to print in them.

Every message poise prints about bad input is one line naming the field and
what it accepts. A value the user gave is quoted with :func:`quote`: at most
:data:`QUOTE_CHARS` characters of it, whatever its size or nesting, so a
50 MB field or an alias-expanded list never ends up in a message.
"""

from __future__ import annotations

import reprlib

#: Most characters of a user's value quoted in a message (the rest becomes "…").
QUOTE_CHARS = 80
#: Most characters of a whole message printed on the command line.
MESSAGE_CHARS = 1000


class ConfigError(ValueError):
    """A configuration problem, already phrased as one line naming the field."""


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

"""The parser of poise's command lines: argparse with one-line errors (exit status 2).

``poise`` (:mod:`poise.cli`) and ``python -m poise.experiments.sweep`` both
parse with :class:`OneLineParser` and report bad input with :func:`usage_error`.
"""

from __future__ import annotations

import argparse
import re
import sys

from poise.errors import MESSAGE_CHARS, clip

#: Exit status of a command line given bad input.
EXIT_USAGE = 2


def usage_error(problem: object) -> int:
    """Print ``poise: error: PROBLEM`` on stderr, one line of at most MESSAGE_CHARS; the exit status of bad input."""
    sys.stderr.write(f"poise: error: {clip(str(problem), MESSAGE_CHARS)}\n")
    return EXIT_USAGE


class OneLineParser(argparse.ArgumentParser):
    """argparse with one-line errors, taking ``-180,0.1`` as a flag's value, not as an option.

    argparse reads any word that begins with ``-`` as an option unless it is
    a plain negative number; a value that begins with ``-`` and a digit
    (``--push -180,0.1``, ``--duration -1e-3``) is a value here, for every
    flag that takes one (poise has no option spelt with a digit).
    """

    def __init__(self, *args, **kwargs) -> None:  # type: ignore[no-untyped-def]
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-\.?\d")

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"{self.prog}: error: {clip(message, MESSAGE_CHARS)} (see '{self.prog} --help')\n")
        raise SystemExit(EXIT_USAGE)

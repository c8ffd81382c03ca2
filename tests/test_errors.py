"""Tests of poise.errors: values quoted short, whatever their size, and install hints that work in a checkout."""

from __future__ import annotations

import time

from poise.errors import QUOTE_CHARS, clip, install_hint, quote


def test_quote_cuts_a_huge_shared_structure_without_walking_it() -> None:
    """A list that expands to 43 million items through shared references is quoted in microseconds."""
    value: object = ["x"] * 9
    for _ in range(7):
        value = [value] * 9
    started = time.perf_counter()
    text = quote(value)
    assert time.perf_counter() - started < 0.05
    assert len(text) <= QUOTE_CHARS and text.startswith("[[") and text.endswith("…")


def test_quote_keeps_short_values_whole_and_cuts_long_ones() -> None:
    """Short values are their repr; a 50 MB string becomes at most QUOTE_CHARS characters."""
    assert quote("zmp") == "'zmp'" and quote(1.5) == "1.5" and quote(None) == "None"
    assert len(quote("x" * 50_000_000)) <= QUOTE_CHARS


def test_clip_makes_one_line() -> None:
    """Newlines become spaces; the cut is marked."""
    assert clip("a\nb") == "a b"
    assert clip("y" * 100, 10) == "y" * 9 + "…"


def test_install_hint_names_the_checkout_form() -> None:
    """The hint gives the PyPI form and the form that works in a source checkout."""
    hint = install_hint("video")
    assert "pip install 'poise[video]'" in hint and "pip install '.[video]'" in hint

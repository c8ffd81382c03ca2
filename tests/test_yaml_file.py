"""Tests of poise.yaml_file: hostile and malformed YAML files end in one short line, fast."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from poise.errors import ConfigError
from poise.yaml_file import MAX_BYTES, MAX_DEPTH, read_yaml

#: 335 bytes that expand to 9⁸ ≈ 43 million items (a "billion laughs" file).
ALIAS_BOMB = "".join(
    f"{name}: &{name} [{', '.join([f'*{previous}' if previous else 'x'] * 9)}]\n"
    for previous, name in zip(["", *"abcdefg"], "abcdefgh"))


def _refusal(tmp_path: Path, content: bytes | str) -> str:
    """The one-line message of reading ``content`` as a file."""
    path = tmp_path / "f.yaml"
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    with pytest.raises(ConfigError) as error:
        read_yaml(path)
    message = str(error.value)
    assert "\n" not in message and message.startswith(str(path))
    return message


def test_alias_bomb_is_refused_without_expanding_it(tmp_path: Path) -> None:
    """The few-hundred-byte nested-alias file is refused in a short line naming the aliases, the expansion
    (43 million items) never built or printed: in a child process, so that a regression fails on its
    timeout or its message instead of holding the suite."""
    assert len(ALIAS_BOMB) < 500
    path = tmp_path / "bomb.yaml"
    path.write_text(ALIAS_BOMB)
    code = ("from poise.errors import ConfigError\nfrom poise.yaml_file import read_yaml\n"
            f"try:\n    read_yaml({str(path)!r})\nexcept ConfigError as error:\n    print(error)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    message = done.stdout.strip()
    assert "aliases" in message and len(message) < 300, (message[:300], done.stderr[-300:])


def test_aliases_and_merge_keys_that_stay_small_are_read(tmp_path: Path) -> None:
    """Ordinary anchors, aliases and ``<<`` merges still work (and may override a merged key)."""
    path = tmp_path / "ok.yaml"
    path.write_text("base: &push {peak_n: 100, duration_s: 0.1}\npush: {<<: *push, peak_n: 120}\nmore: *push\n")
    data = read_yaml(path)
    assert data == {"base": {"peak_n": 100, "duration_s": 0.1}, "push": {"peak_n": 120, "duration_s": 0.1},
                    "more": {"peak_n": 100, "duration_s": 0.1}}


@pytest.mark.parametrize("content", ["push: " + "[" * 5000 + "]" * 5000 + "\n",
                                     "push: " + "{k: " * 5000 + "1" + "}" * 5000 + "\n",
                                     "".join("  " * i + "k:\n" for i in range(200)) + "  " * 200 + "1\n"])
def test_deep_nesting_is_one_line_not_a_recursion_error(tmp_path: Path, content: str) -> None:
    """5,000 nested lists or mappings, 200 indented mappings: one line naming poise's limit (libyaml's own
    scanner meets 5,000 flow lists first: its "exceeded maximum nesting depth" says the same, with the limit)."""
    message = _refusal(tmp_path, content)
    assert f"nested deeper than {MAX_DEPTH} levels" in message and len(message) < 300


def test_nesting_within_the_limit_is_read(tmp_path: Path) -> None:
    """A file nested exactly to the limit is data, not an error."""
    path = tmp_path / "deep.yaml"
    path.write_text("[" * MAX_DEPTH + "]" * MAX_DEPTH)
    assert read_yaml(path) is not None


def test_non_utf8_bytes_name_the_byte_and_the_line(tmp_path: Path) -> None:
    """Latin-1 bytes: one line with the offending byte and its line, no UnicodeDecodeError."""
    message = _refusal(tmp_path, b"name: ok\ndescription: caf\xe9\n")
    assert "not UTF-8" in message and "0xe9" in message and "line 2" in message


def test_utf8_with_a_bom_is_read(tmp_path: Path) -> None:
    """A UTF-8 byte-order mark (some editors write one) is allowed."""
    path = tmp_path / "bom.yaml"
    path.write_bytes(b"\xef\xbb\xbfname: caf\xc3\xa9\n")
    assert read_yaml(path) == {"name": "café"}


@pytest.mark.parametrize(("content", "key", "line"), [
    ("duration_s: 1\nseed: 2\nduration_s: 3\n", "'duration_s'", 3),
    ("push:\n  peak_n: 50\n  peak_n: 60\n", "'peak_n'", 3),
    ("grid: {seed: [1], seed: [2]}\n", "'seed'", 1),
])
def test_duplicate_keys_are_refused_naming_the_key(tmp_path: Path, content: str, key: str, line: int) -> None:
    """A key given twice in one mapping names the key and its line (YAML would silently keep the last)."""
    message = _refusal(tmp_path, content)
    assert f"key {key} is given twice" in message and f"line {line}" in message


def test_oversized_files_are_refused_after_reading_the_limit(tmp_path: Path) -> None:
    """A file over the limit is refused."""
    assert "larger than" in _refusal(tmp_path, "#" + "x" * MAX_BYTES + "\nname: a\n")


def test_devices_and_pipes_are_refused_without_reading_them(tmp_path: Path) -> None:
    """/dev/zero (endless) and a FIFO nobody writes to (opening it blocks) are refused before they are opened:
    in a child process, so that a regression fails on its timeout instead of hanging the suite."""
    fifo = tmp_path / "scenario.yaml"
    os.mkfifo(fifo)
    for path in ("/dev/zero", str(fifo)):
        code = ("from poise.errors import ConfigError\nfrom poise.yaml_file import read_yaml\n"
                f"try:\n    read_yaml({path!r})\nexcept ConfigError as error:\n    print(error)\n")
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
        assert "not a regular file" in done.stdout, (path, done.stdout, done.stderr)


def test_long_values_are_never_echoed_in_full(tmp_path: Path) -> None:
    """An error quoting a long value (here a 5,000-digit integer) quotes a few dozen characters of it."""
    message = _refusal(tmp_path, "duration_s: " + "9" * 5000 + "\n")
    assert "too many digits" in message and len(message) < 300


@pytest.mark.parametrize(("content", "expected"), [
    ("name: !!binary aGVsbG8=\n", "!!binary is not accepted"),
    ("name: !!set {a, b}\n", "!!set is not accepted"),
    ("name: !!python/object/apply:os.system ['true']\n", "not valid YAML"),
    ("name: a\n---\nname: b\n", "not valid YAML"),
    ("? [1, 2]\n: 3\n", "a key must be a plain value"),
])
def test_tags_beyond_json_and_odd_documents_are_refused(tmp_path: Path, content: str, expected: str) -> None:
    """Binary, sets, Python objects, two documents, unhashable keys: each one line."""
    assert expected in _refusal(tmp_path, content)


def test_dates_stay_the_text_they_are_written_as(tmp_path: Path) -> None:
    """``description: 2024-01-01`` is that text, not a date a string field would refuse."""
    path = tmp_path / "date.yaml"
    path.write_text("description: 2024-01-01\n")
    assert read_yaml(path) == {"description": "2024-01-01"}


def test_unreadable_paths_are_one_line(tmp_path: Path) -> None:
    """A missing file and a folder: ``cannot read`` with the reason."""
    with pytest.raises(ConfigError, match="cannot read: No such file"):
        read_yaml(tmp_path / "missing.yaml")
    with pytest.raises(ConfigError, match="cannot read: Is a directory"):
        read_yaml(tmp_path)

"""Tests of poise.io: output paths checked before any work, files complete or absent."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from poise.errors import ConfigError
from poise.io import atomic_output, check_output_dir, check_output_file


def _listing(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


def test_a_new_or_existing_folder_passes_and_nothing_is_created(tmp_path: Path) -> None:
    """A folder to be created (several levels deep) or one that exists passes; the check writes nothing."""
    assert check_output_dir(tmp_path / "a" / "b") == tmp_path / "a" / "b"
    assert check_output_dir(tmp_path) == tmp_path
    assert _listing(tmp_path) == []


@pytest.mark.parametrize(("make", "expected"), [
    (lambda tmp: "", "give a folder name"),
    (lambda tmp: "   ", "give a folder name"),
    (lambda tmp: tmp / "file", "is a file; give a folder"),
    (lambda tmp: tmp / "file" / "sub", "is a file, not a folder"),
    (lambda tmp: "/proc/poise-out", "cannot write in /proc"),
    (lambda tmp: tmp / ("n" * 300), "File name too long"),
])
def test_bad_output_folders_are_one_line_naming_the_flag(tmp_path: Path, make, expected: str) -> None:  # type: ignore[no-untyped-def]
    """Empty names, files, folders under a file, unwritable places: one line, and nothing left behind."""
    (tmp_path / "file").write_text("x")
    with pytest.raises(ConfigError) as error:
        check_output_dir(make(tmp_path), "--out")
    assert str(error.value).startswith("--out: ") and expected in str(error.value) and "\n" not in str(error.value)
    assert _listing(tmp_path) == ["file"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes through permission bits")
def test_a_read_only_folder_is_refused(tmp_path: Path) -> None:
    """Permission bits count for an ordinary user."""
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    with pytest.raises(ConfigError, match="cannot write in"):
        check_output_dir(locked / "out")


def test_output_files_are_checked_for_folder_suffix_and_parent(tmp_path: Path) -> None:
    """A folder, a wrong ending, a parent that is a file: each refused naming the flag."""
    (tmp_path / "file").write_text("x")
    assert check_output_file(tmp_path / "new" / "run.mp4", "--video", (".mp4",)) == tmp_path / "new" / "run.mp4"
    for path, expected in ((tmp_path, "is a folder"), (tmp_path / "run.txt", "must end in .mp4"),
                           (tmp_path / "file" / "run.mp4", "is a file, not a folder"), ("", "give a file name"),
                           ("/proc/run.mp4", "cannot write in /proc")):
        with pytest.raises(ConfigError, match=expected):
            check_output_file(path, "--video", (".mp4",))
    assert _listing(tmp_path) == ["file"]


def test_atomic_output_leaves_nothing_on_failure(tmp_path: Path) -> None:
    """An exception inside the block leaves neither the file nor its temporary."""
    target = tmp_path / "out.json"
    with pytest.raises(RuntimeError), atomic_output(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("interrupted")
    assert _listing(tmp_path) == []

"""Output files that are either complete or absent, at paths checked before any work.

Every command checks its output paths first (:func:`check_output_dir`,
:func:`check_output_file`): an empty name, a file where a folder is wanted, a
folder that cannot be written is one line naming the flag, before anything
is simulated, and nothing is created by the check. Files are then written
through :func:`atomic_output`.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

from poise.errors import ConfigError, clip


@contextmanager
def atomic_output(path: Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` only on success.

    A failure or an interruption inside the block leaves no ``path`` behind (and
    no stale temporary file), so a file that exists is a complete one.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.partial{path.suffix}")  # the suffix kept: writers infer formats from it
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_study(out_dir: str | Path, stem: str, draw: Callable[[Path], None], text: str, data: object) -> list[Path]:
    """A study's three files in ``out_dir``: ``stem.png`` (drawn by ``draw(path)``), ``stem.md`` (``text``) and
    ``stem.json`` (``data``), each through :func:`atomic_output`, the JSON last: its presence says the set is complete."""
    png, md, js = (Path(out_dir) / f"{stem}.{suffix}" for suffix in ("png", "md", "json"))
    draw(png)
    with atomic_output(md) as tmp:
        tmp.write_text(text)
    with atomic_output(js) as tmp:
        tmp.write_text(json.dumps(data, indent=2) + "\n")
    return [png, md, js]


def _writable_ancestor(path: Path, flag: str) -> None:
    """Raise unless the nearest existing folder at or above ``path`` is a folder poise can write in.

    Writing is tried (a temporary file, removed at once): permission bits say
    nothing for root, a read-only file system or ``/proc``.
    """
    ancestor = path
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    shown = clip(str(path), 200)
    if not ancestor.is_dir():
        raise ConfigError(f"{flag}: cannot create {shown}: {clip(str(ancestor), 200)} is a file, not a folder")
    try:
        handle, probe = tempfile.mkstemp(prefix=".poise-write-check-", dir=ancestor)
    except OSError as error:
        raise ConfigError(f"{flag}: cannot write in {clip(str(ancestor), 200)} ({error.strerror or error});"
                          " choose a folder you can write to") from None
    os.close(handle)
    os.unlink(probe)


def check_output_dir(path: str | Path, flag: str = "--out") -> Path:
    """``path`` as a folder poise can create or write into, else a one-line :class:`ConfigError`."""
    if not str(path).strip():
        raise ConfigError(f"{flag}: give a folder name (got an empty one)")
    path = Path(path)
    try:
        if path.exists() and not path.is_dir():
            raise ConfigError(f"{flag}: {clip(str(path), 200)} is a file; give a folder (it is created if missing)")
        _writable_ancestor(path, flag)
    except OSError as error:  # a name too long, a loop of links
        raise ConfigError(f"{flag}: cannot use {clip(str(path), 200)}: {error.strerror or error}") from None
    return path


def check_output_file(path: str | Path, flag: str, suffixes: tuple[str, ...] = ()) -> Path:
    """``path`` as a file poise can write (replacing a file there), else a one-line :class:`ConfigError`.

    ``suffixes``: the endings accepted (lower case, with the dot), if the format depends on it.
    """
    if not str(path).strip():
        raise ConfigError(f"{flag}: give a file name (got an empty one)")
    path = Path(path)
    try:
        if path.is_dir() or str(path).endswith(os.sep):
            raise ConfigError(f"{flag}: {clip(str(path), 200)} is a folder; give a file name")
        if suffixes and path.suffix.lower() not in suffixes:
            raise ConfigError(f"{flag}: the file name must end in {' or '.join(suffixes)} (got {clip(path.name)})")
        _writable_ancestor(path.parent, flag)
    except OSError as error:
        raise ConfigError(f"{flag}: cannot use {clip(str(path), 200)}: {error.strerror or error}") from None
    return path

"""Robots by name or by spec file: the one way poise gets a RobotSpec.

A robot is a spec file (:mod:`poise.robot.user_robot`). The built-in ones
ship in ``poise/robot/specs/`` and go by their file's stem (``coman``,
``g1``); any other is given by its path. :func:`robot_reference` turns what a
user wrote into what a scenario stores (a built-in's name, or the file's
absolute path, so that a Dask worker in another process or folder loads the
same file); :func:`load_robot` reads it, once per file and modification time
in a process.
"""

from __future__ import annotations

import functools
from importlib import resources
from pathlib import Path

from poise.errors import UnknownNameError, clip
from poise.robot.spec import RobotSpec

#: The built-in robots' spec files.
SPECS = Path(str(resources.files("poise.robot") / "specs"))
#: What the options of an unknown robot end with.
_OR_A_FILE = "or the path of a robot spec file (YAML)"


def builtin_robots() -> tuple[str, ...]:
    """The built-in robots' names (their spec files' stems), sorted."""
    return tuple(sorted(p.stem for p in SPECS.glob("*.yaml")))


class UnknownRobot(UnknownNameError):
    """Neither a built-in robot nor an existing file; the message lists the built-ins and says a path works.

    Args:
        field: where the robot was given (``robot``, ``--robot``).
        name: what was given.
        looked_at: the absolute path it was read as, when it looks like one.
    """

    def __init__(self, field: str, name: str, looked_at: Path | None = None) -> None:
        super().__init__(field, "robot", name, (*builtin_robots(), _OR_A_FILE))
        #: The message without its ``field: `` head (a validator's, whose field pydantic names).
        self.reason = str(self).removeprefix(f"{field}: ") + (f" (no such file: {clip(str(looked_at))})"
                                                              if looked_at else "")
        self.args = (f"{field}: {self.reason}",)


def robot_reference(name_or_path: str | Path, field: str = "robot") -> str:
    """A built-in robot's name as it is; a spec file's path made absolute (relative: to the working directory).

    Raises:
        UnknownRobot: neither a built-in name nor an existing file, named by ``field``.
    """
    text = str(name_or_path)
    if text in builtin_robots():
        return text
    try:  # a name the system refuses (too long, a NUL, a loop of links) is no file either
        path = Path(text).expanduser().resolve()
        found = path.is_file()
    except (OSError, ValueError, RuntimeError):
        path, found = Path(text), False
    if not found:
        looks_like_a_path = bool(Path(text).suffix) or "/" in text or "\\" in text
        raise UnknownRobot(field, text, path if looks_like_a_path else None)
    return str(path)


def load_robot(name_or_path: str | Path) -> RobotSpec:
    """The RobotSpec of a built-in robot's name or of a spec file's path.

    Raises:
        UnknownRobot: neither (see :func:`robot_reference`).
        ConfigError, SpecError: the spec file is wrong (see :func:`~poise.robot.user_robot.load_robot_spec`).
    """
    reference = robot_reference(name_or_path)
    path = SPECS / f"{reference}.yaml" if reference in builtin_robots() else Path(reference)
    return _load(str(path), path.stat().st_mtime_ns)


@functools.lru_cache(maxsize=32)
def _load(path: str, mtime_ns: int) -> RobotSpec:
    """The spec of the file at ``path`` as it was at ``mtime_ns`` (the key that makes an edit reload it)."""
    from poise.robot.user_robot import load_robot_spec

    return load_robot_spec(path)

"""Robots by name."""

from __future__ import annotations

from poise.errors import UnknownNameError
from poise.robot.coman import COMAN
from poise.robot.g1 import G1
from poise.robot.spec import RobotSpec

ROBOTS: dict[str, RobotSpec] = {COMAN.name: COMAN, G1.name: G1}


class UnknownRobot(UnknownNameError):
    """A robot name that is not registered; the message lists the valid ones."""

    def __init__(self, name: str) -> None:
        super().__init__("robot", "robot", name, sorted(ROBOTS))


def robot_spec(name: str) -> RobotSpec:
    """The registered spec of ``name``."""
    try:
        return ROBOTS[name]
    except KeyError:
        raise UnknownRobot(name) from None

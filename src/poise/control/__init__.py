"""Balance controllers: one file, one class each, registered by name."""

from poise.control.base import Stabilizer
from poise.types import RobotInfo
from poise.control.registry import CONTROLLERS, make_controller

__all__ = ["CONTROLLERS", "RobotInfo", "Stabilizer", "make_controller"]

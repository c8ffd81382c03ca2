"""Balance controllers: one file, one class each, registered by name."""

from poise.control.base import Stabilizer
from poise.control.controller import Controller
from poise.control.whole_body import WholeBodyPlanner
from poise.types import RobotInfo
from poise.control.registry import CONTROLLERS, make_controller

__all__ = ["CONTROLLERS", "Controller", "RobotInfo", "Stabilizer", "WholeBodyPlanner", "make_controller"]

"""The Controller interface: what every balance controller is, whatever it commands.

A controller reads the estimated :class:`~poise.types.RobotState` once per
control period and returns a command: a :class:`~poise.control.base.Stabilizer`
a :class:`~poise.types.BodyReference` for the inverse kinematics, a
:class:`~poise.control.whole_body.WholeBodyPlanner` a
:class:`~poise.types.JointReference` for the joints directly. The registry
(:mod:`poise.control.registry`) knows controllers of both kinds by name.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar, Generic, TypeVar

from poise.epsac import RobustVia
from poise.types import Actuation, BodyReference, JointReference, RobotInfo, RobotState

Command = TypeVar("Command", BodyReference, JointReference)


class Controller(ABC, Generic[Command]):
    """A balance controller: RobotState in, a command out, every ``info.ts`` seconds.

    Subclasses implement :meth:`_start` and :meth:`_step`. The base class
    keeps the last command and, when a sample's readings are faulty
    (``state.fault``), holds it instead of computing a new one, so that a NaN
    or a glitch never reaches the actuators.
    """

    #: The name the command line knows the controller by.
    name: ClassVar[str]
    #: The actuations it can drive (a scenario with another one is refused, naming its ``actuation``).
    actuations: ClassVar[tuple[Actuation, ...]] = ("series-elastic", "stiff")

    def __init__(self) -> None:
        self.info: RobotInfo | None = None
        self._last: Command | None = None

    @classmethod
    def with_robust_strength(cls, strength: float, via: RobustVia = "svd") -> "Controller":
        """A default instance whose EPSAC loops use this SVD-extension strength.

        ``via = "penalty"`` realises the strength as the move penalty that gives
        each loop the same first move instead (:func:`poise.epsac.matched_weight`).
        Controllers without EPSAC have nothing to set and return their default.
        """
        return cls()

    def reset(self, state: RobotState, info: RobotInfo) -> Command:
        """Start from the current state; returns the first command."""
        self.info = info
        self._start(state, info)
        self._last = self._step(state)
        return self._last

    def step(self, state: RobotState) -> Command:
        """The command for this control period (the last one again if ``state.fault``)."""
        if self._last is None:
            raise RuntimeError(f"{type(self).__name__}.step called before reset")
        if state.fault is not None:
            return self._last
        self._last = self._step(state)
        return self._last

    @abstractmethod
    def _start(self, state: RobotState, info: RobotInfo) -> None:
        """Initialise from the first state."""

    @abstractmethod
    def _step(self, state: RobotState) -> Command:
        """Compute the command from a good state."""

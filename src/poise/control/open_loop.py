"""`open-loop`: hold the standing posture, whatever happens."""

from __future__ import annotations

from poise.control.base import Stabilizer
from poise.types import BodyReference, RobotInfo, RobotState


class OpenLoop(Stabilizer):
    """No balance feedback: the joints are servoed to the standing posture.

    The compliant joints still yield to a push; nothing moves the CoM or the
    torso on purpose. The paper's baseline "open loop".
    """

    name = "open-loop"

    def _start(self, state: RobotState, info: RobotInfo) -> None:
        self._reference = self.standing_reference()

    def _step(self, state: RobotState) -> BodyReference:
        return self._reference

"""Robot-agnostic EPSAC predictive control with the robust SVD extension.

Public API::

    from poise.epsac import LinearModel, DisturbanceModel, Epsac
    from poise.epsac import first_move_gain, matched_weight   # the first move, and the penalty matching it
"""

from poise.epsac.controller import Epsac, RobustVia
from poise.epsac.disturbance import DisturbanceModel
from poise.epsac.gain import first_move_gain, matched_weight
from poise.epsac.linear_maps import EpsacStep
from poise.epsac.model import LinearModel
from poise.epsac.qp import QpStatus
from poise.epsac.robust import RobustG, robustify

__all__ = ["DisturbanceModel", "Epsac", "EpsacStep", "LinearModel", "QpStatus", "RobustG",
           "RobustVia", "first_move_gain", "matched_weight", "robustify"]

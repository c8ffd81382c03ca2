"""Controllers by name."""

from __future__ import annotations

from poise.errors import ConfigError, UnknownNameError, quote
from poise.control.attitude import AttitudeController
from poise.control.base import Stabilizer
from poise.control.compliant import CompliantStabilizer
from poise.control.controller import Controller
from poise.control.dcm import DcmStabilizer
from poise.control.integrated import Integrated, IntegratedNoCompensation
from poise.control.lqr import LqrStabilizer
from poise.control.mppi import Mppi
from poise.control.open_loop import OpenLoop
from poise.control.predictive_sampling import PredictiveSampling
from poise.control.whole_body import WholeBodyPlanner
from poise.control.zmp import ZmpController

CONTROLLERS: dict[str, type[Controller]] = {cls.name: cls for cls in (
    OpenLoop, ZmpController, AttitudeController, Integrated, IntegratedNoCompensation,
    CompliantStabilizer, DcmStabilizer, LqrStabilizer, PredictiveSampling, Mppi,
)}


class UnknownController(UnknownNameError):
    """A controller name that is not registered; the message lists the valid ones."""

    def __init__(self, name: str) -> None:
        super().__init__("controller", "controller", name, CONTROLLERS)


def register_controller(cls: type[Controller]) -> type[Controller]:
    """Make a stabilizer or whole-body planner class known by its ``name`` to scenarios, :func:`make_controller`
    and ``poise run``.

    Usable as a class decorator. A name already taken by another class is
    refused (:class:`~poise.errors.ConfigError`); registering the same class
    again is a no-op. Registration lives in this process: a sweep's Dask
    workers know the class if they import the module that registers it.

    Raises:
        ConfigError: ``cls`` is no :class:`Stabilizer` or :class:`WholeBodyPlanner` subclass, has no ``name``,
            or the name is taken.
    """
    if not (isinstance(cls, type) and issubclass(cls, (Stabilizer, WholeBodyPlanner))):
        raise ConfigError(f"register_controller: {quote(cls)} is not a Stabilizer or WholeBodyPlanner subclass")
    name = getattr(cls, "name", None)
    if not isinstance(name, str) or not name or name != name.strip() or "," in name:
        raise ConfigError(f"register_controller: {cls.__name__}.name must be a non-empty name without commas or"
                          f" surrounding spaces (got {quote(name)})")
    if CONTROLLERS.get(name, cls) is not cls:
        raise ConfigError(f"register_controller: the name {quote(name)} is taken by {CONTROLLERS[name].__name__};"
                          f" taken: {', '.join(CONTROLLERS)}")
    CONTROLLERS[name] = cls
    return cls


#: The scenario's ``robust_mode`` values: how every EPSAC loop of a controller treats its robustness.
ROBUST_MODES = ("robust", "nominal", "matched")


def make_controller(name: str, robust_strength: float | None = None, robust_mode: str | None = None) -> Controller:
    """A new controller of the named kind with its default parameters.

    Args:
        name: a registered name.
        robust_strength: if given, the strength of the SVD extension in every
            EPSAC loop of the controller (0: the nominal G); controllers without
            EPSAC ignore it.
        robust_mode: if given, every EPSAC loop is ``"robust"`` (the SVD
            extension at ``robust_strength``, default 1), ``"nominal"`` (the
            nominal G, strength 0, no move penalty) or ``"matched"`` (the nominal
            G with the move penalty that gives each loop the first move of the
            robust one: :func:`poise.epsac.matched_weight`).

    Raises:
        UnknownController: ``name`` is not registered.
        ConfigError: a ``robust_strength`` outside [0, 1] (or no number), an unknown ``robust_mode``.
    """
    try:
        cls = CONTROLLERS[name]
    except (KeyError, TypeError):  # TypeError: a name that cannot be a key (a list)
        raise UnknownController(name) from None
    strength_ok = isinstance(robust_strength, (int, float)) and not isinstance(robust_strength, bool) and (
        0.0 <= robust_strength <= 1.0)
    if robust_strength is not None and not strength_ok:
        raise ConfigError(f"robust_strength: must be None or a number in [0, 1] (got {quote(robust_strength)})")
    if robust_mode is None:
        return cls() if robust_strength is None else cls.with_robust_strength(robust_strength)
    if robust_mode not in ROBUST_MODES:
        raise ConfigError(f"robust_mode: must be None or one of {', '.join(ROBUST_MODES)} (got {quote(robust_mode)})")
    strength = 0.0 if robust_mode == "nominal" else 1.0 if robust_strength is None else robust_strength
    return cls.with_robust_strength(strength, "penalty" if robust_mode == "matched" else "svd")

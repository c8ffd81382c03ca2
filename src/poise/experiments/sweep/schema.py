"""The sweep file's own keys, as pydantic models, and the error a sweep that cannot start raises.

The keys (the package docstring, :mod:`poise.experiments.sweep`, says what
each does): ``name``, ``description``, ``controllers``, ``grid`` (or
``grids``) and ``random`` (``draws``, ``seed``, ``parameters``: each
``{lo, hi}``, a :class:`UniformDraw`, or a list of choices). Every other key
is a fixed scenario field, validated with the runs
(:mod:`poise.experiments.sweep.plan`).
"""

from __future__ import annotations

import math
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, model_validator

from poise.errors import ConfigError
from poise.validation import MAX_SEED, Real, StrictModel, Whole

#: Most runs in one sweep (grid × draws), checked before the plan is expanded: 10⁶ runs of 5 s are
#: about 1,400 CPU days, and validating them alone takes minutes.
MAX_RUNS = 1_000_000
#: Short grid names of DESIGN.md and what they stand for (``direction`` is resolved per sweep).
ALIASES = {"peak": "push.peak_n", "duration": "duration_s", "controller": "controller", "seed": "seed"}


class SweepError(ConfigError):
    """A sweep that cannot start, phrased as one line (exit status 2 on the command line)."""


class UniformDraw(StrictModel):
    """A parameter drawn uniform in [lo, hi]."""

    lo: Real
    hi: Real

    @model_validator(mode="after")
    def _ordered(self) -> UniformDraw:
        if not self.lo <= self.hi:
            raise ValueError(f"lo ({self.lo:g}) must not exceed hi ({self.hi:g})")
        if not math.isfinite(self.hi - self.lo):
            raise ValueError(f"hi − lo must be a finite number (got lo = {self.lo:g}, hi = {self.hi:g})")
        return self


class RandomSection(StrictModel):
    """Monte Carlo draws: ``draws`` samples of ``parameters``, from ``seed``."""

    draws: Whole = Field(ge=1, le=MAX_RUNS, description="number of draws, combined with every grid point")
    seed: Whole = Field(default=0, ge=0, le=MAX_SEED, description="seed of the draws")
    parameters: dict[str, Any] = Field(min_length=1, description="parameter → {lo, hi} or a list of choices")


class SweepFile(BaseModel):
    """The sweep's own keys; every other key is a fixed scenario field."""

    model_config = ConfigDict(extra="allow", frozen=True)

    name: str = "sweep"
    description: str = ""
    controllers: list[str] | None = Field(default=None, min_length=1)
    grid: dict[str, list[Any]] = Field(default_factory=dict)
    random: RandomSection | None = None

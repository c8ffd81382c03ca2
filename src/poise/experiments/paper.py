"""The seed paper as data: its figures (and poise's panels beyond them), and the numbers in its text.

:mod:`poise.experiments.reproduce` runs these figures and judges these
numbers (:mod:`poise.experiments.verdict`); :mod:`poise.experiments.figures`
draws them and :mod:`poise.experiments.report` lays them out. All three read
them here, and none of them imports another for them.
"""

from __future__ import annotations

from dataclasses import dataclass, replace


@dataclass(frozen=True)
class Figure:
    """One figure: a scenario run with several controllers, overlaid, on one actuation."""

    key: str
    title: str
    scenario: str
    controllers: tuple[str, ...]
    paper: str = ""
    actuation: str = "series-elastic"


#: The paper's figures, on poise's series-elastic COMAN.
PAPER_FIGURES: tuple[Figure, ...] = (
    Figure("fig2", "Fig. 2: independent strategies, 180 N for 0.1 s at the neck", "paper_push",
           ("open-loop", "zmp", "attitude", "compliant"), "Fig. 2"),
    Figure("fig3", "Fig. 3: combined strategies, 180 N for 0.1 s at the neck", "paper_push",
           ("integrated-ni", "integrated", "compliant"), "Fig. 3"),
    Figure("fig4", "Fig. 4: soft push, 73 N for 1 s at the pelvis", "soft_push", ("integrated", "open-loop"), "Fig. 4"),
    Figure("fig5", "Fig. 5: a 2 kg ball at 5 m/s", "ball", ("integrated", "open-loop"), "Fig. 5"),
)
STIFF_SUFFIX = "-stiff"


def stiff_twin(figure: Figure) -> Figure:
    """The same figure with stiff joints, the paper's simulation assumption (:mod:`poise.robot.actuation`)."""
    return replace(figure, key=figure.key + STIFF_SUFFIX, title=figure.title + ", stiff joints", actuation="stiff")


#: The paper's figures on both actuations, then poise's additions.
FIGURES: tuple[Figure, ...] = (
    *PAPER_FIGURES,
    *(stiff_twin(f) for f in PAPER_FIGURES),
    Figure("fig4-neck", "Fig. 4 at the neck: 73 N for 1 s", "soft_push_neck", ("integrated", "open-loop")),
    Figure("neck-all", "Beyond: every controller under the paper's push at the neck", "paper_push",
           ("open-loop", "zmp", "attitude", "integrated-ni", "integrated", "compliant", "dcm", "lqr")),
    Figure("pelvis", "Beyond: the paper's push at the pelvis", "paper_push_pelvis",
           ("open-loop", "zmp", "attitude", "integrated-ni", "integrated", "compliant", "dcm", "lqr")),
    Figure("side", "Beyond: 120 N for 0.1 s at the neck, to the left", "paper_push_side",
           ("open-loop", "zmp", "attitude", "integrated", "compliant", "dcm", "lqr")),
)


@dataclass(frozen=True)
class PaperNumber:
    """A number in the paper's text and where poise measures it."""

    quantity: str
    paper: float | bool | str
    unit: str
    figure: str
    controller: str
    metric: str


#: Every number in the paper's section IV text.
PAPER_NUMBERS: tuple[PaperNumber, ...] = (
    PaperNumber("max orientation change, ZMP-based controller", 1.3, "deg", "fig2", "zmp", "torso_pitch_max_deg"),
    PaperNumber("max orientation change, open loop", 5.2, "deg", "fig2", "open-loop", "torso_pitch_max_deg"),
    PaperNumber("max orientation change, attitude controller", 18.6, "deg", "fig2", "attitude", "torso_pitch_max_deg"),
    PaperNumber("max orientation change, compliant stabilizer", 6.7, "deg", "fig3", "compliant", "torso_pitch_max_deg"),
    PaperNumber("max orientation change, NI", 4.2, "deg", "fig3", "integrated-ni", "torso_pitch_max_deg"),
    PaperNumber("max orientation change, I", 10.9, "deg", "fig3", "integrated", "torso_pitch_max_deg"),
    PaperNumber("CoM settling time, ZMP-based controller", 0.8, "s", "fig2", "zmp", "com_settling_time_s"),
    PaperNumber("CoM settling time, attitude controller", 1.0, "s", "fig2", "attitude", "com_settling_time_s"),
    PaperNumber("CoM settling time, compliant stabilizer", 1.7, "s", "fig2", "compliant", "com_settling_time_s"),
    PaperNumber("CoM settling time, I (about)", 1.0, "s", "fig3", "integrated", "com_settling_time_s"),
    PaperNumber("compliant stabilizer leaves an offset from the initial posture", True, "", "fig2", "compliant",
                "com_final_offset_m"),
    PaperNumber("soft push: max orientation change, I", 1.76, "deg", "fig4", "integrated", "torso_pitch_max_deg"),
    PaperNumber("soft push: max CoM deviation, I", 0.0177, "m", "fig4", "integrated", "com_dev_max_m"),
    PaperNumber("soft push: open loop falls", True, "", "fig4", "open-loop", "fell"),
    PaperNumber("ball: falls without the stabilizer", True, "", "fig5", "open-loop", "fell"),
    PaperNumber("ball: falls with the stabilizer", False, "", "fig5", "integrated", "fell"),
)

#: An offset counts as one when it is larger than this (m): the metric's 1 mm settling floor, twice.
OFFSET_THRESHOLD_M = 0.002

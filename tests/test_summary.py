"""The reproduction's sentences: generated from results.json, and the README says what they say."""

from __future__ import annotations

import json
from pathlib import Path

from poise.experiments.summary import BEGIN, END, summary_lines, summary_markdown

ROOT = Path(__file__).resolve().parents[1]
COMMITTED = ROOT / "docs" / "reproduction" / "results.json"


def test_readme_states_what_the_committed_reproduction_measured() -> None:
    readme = (ROOT / "README.md").read_text()
    start, end = readme.index(BEGIN), readme.index(END) + len(END)
    assert readme[start:end] == summary_markdown(json.loads(COMMITTED.read_text()))


def _document(pitches: dict[str, tuple[float, bool]]) -> dict:
    runs = [{"figure": figure, "controller": c, "metrics": {"fell": fell, "torso_pitch_max_deg": pitch}}
            for figure in ("fig2", "fig2-stiff") for c, (pitch, fell) in pitches.items()]
    tally = {"matches": 3, "close": 1, "differs": 12}
    return {"tally": {"series-elastic": tally, "stiff": tally}, "comparison": [{}] * 16, "tolerance": "t.",
            "runs": runs}


def test_an_ordering_holds_only_when_the_pitches_rise_and_nobody_falls() -> None:
    rising = {"zmp": (1.0, False), "open-loop": (5.0, False), "compliant": (7.0, False)}
    assert "zmp < open-loop < compliant holds" in summary_lines(_document(rising))[1]
    fallen = {**rising, "compliant": (45.0, True)}
    assert "zmp < open-loop < compliant does not hold" in summary_lines(_document(fallen))[1]
    assert "fall: compliant" in summary_lines(_document(fallen))[1]


def test_readme_states_what_the_committed_no_harm_studies_measured() -> None:
    from poise.experiments.no_harm import README_BEGIN, README_END, readme_lines
    from poise.experiments.summary import generated_block

    documents = [json.loads((ROOT / "docs" / "no-harm" / f"{study}.json").read_text())
                 for study in ("coman", "g1", "coman-stiff")]
    readme = (ROOT / "README.md").read_text()
    start, end = readme.index(README_BEGIN), readme.index(README_END) + len(README_END)
    assert readme[start:end] == generated_block(README_BEGIN, README_END, readme_lines(documents))


def test_no_harm_lines_count_each_controllers_harms() -> None:
    from poise.experiments.no_harm import readme_lines

    document = {"robot": "coman", "cases": 4,
                "summary": {"zmp": {"harms": 0, "settled_slower": 2, "settled_both": 3},
                            "attitude": {"harms": 1, "settled_slower": 0, "settled_both": 1}},
                "harms": [{"controller": "attitude", "push": "pelvis, half-sine 0.1 s", "direction_deg": 90.0,
                           "peak_n": 300.0}],
                "bound_n": {"pelvis, half-sine 0.1 s": {"90": 400.0}}}
    (line,) = readme_lines([document])
    assert line.startswith("On coman, in 4 runs")
    assert "zmp 0, attitude 1 times" in line and "90° 300 N (75% of the bound)" in line
    assert "later than the open loop's: attitude 0 of 1, zmp 2 of 3." in line
    (stiff,) = readme_lines([{**document, "actuation": "stiff"}])
    assert stiff.startswith("On coman with stiff joints, in 4 runs")


def test_readme_states_what_the_committed_studies_measured() -> None:
    from poise.experiments.summary import STUDIES_BEGIN, STUDIES_END, generated_block, study_lines

    documents = [json.loads((ROOT / "docs" / "studies" / f"{name}.json").read_text())
                 for name in ("robustness", "sensing", "robust-vs-penalty")]
    readme = (ROOT / "README.md").read_text()
    start, end = readme.index(STUDIES_BEGIN), readme.index(STUDIES_END) + len(STUDIES_END)
    assert readme[start:end] == generated_block(STUDIES_BEGIN, STUDIES_END, study_lines(*documents))


def test_readme_states_the_compliant_laws_held_push_share_as_predicted_and_measured() -> None:
    """The README's shares: held_force_share's prediction and the committed capacity's ratios, to 2 decimals."""
    import re

    from sim_helpers import coman_info

    from poise.control.compliant import CompliantParams, held_force_share

    predicted_x, predicted_y = held_force_share(CompliantParams(), coman_info())
    capacity = json.loads((ROOT / "docs" / "capacity" / "coman-held-pelvis-compliant.json").read_text())
    assert capacity["directions_deg"] == [0.0, 90.0, 180.0, 270.0] and capacity["push"]["body"] == "pelvis"
    ours, theirs = capacity["controllers"]["compliant"], capacity["controllers"]["open-loop"]
    forward, side, backward = (ours[k] / theirs[k] for k in (0, 1, 2))
    readme = re.sub(r"\s+", " ", (ROOT / "README.md").read_text())
    assert (f"predicted {predicted_x:.2f} forward and backward and {predicted_y:.2f} sideways on COMAN" in readme)
    assert (f"{forward:.2f} forward, {backward:.2f} backward and {side:.2f} sideways. Its held-push harms are"
            in readme)
    for measured, predicted in ((forward, predicted_x), (backward, predicted_x), (side, predicted_y)):
        assert abs(measured - predicted) < 0.03  # within the bisection's 0.5 N of ~30–54 N and the model's rounding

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

"""The example scripts a new user copies still run."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


@pytest.mark.parametrize(("script", "expected"), [
    ("epsac_cart_table.py", "after 2 s: CoM"),
    ("push_recovery.py", "integrated: stayed up"),
    ("custom_stabilizer.py", "capture-point: stayed up"),
])
def test_example_runs(script: str, expected: str) -> None:
    """Each example exits 0 and prints what it promises."""
    result = subprocess.run([sys.executable, str(EXAMPLES / script)], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert expected in result.stdout


def test_run_user_robot_runs_a_spec_file() -> None:
    """examples/run_user_robot.py takes a spec file's path and prints the run's metrics."""
    spec = EXAMPLES.parent / "src" / "poise" / "robot" / "specs" / "coman.yaml"
    result = subprocess.run([sys.executable, str(EXAMPLES / "run_user_robot.py"), str(spec), "--controller",
                             "open-loop", "--no-push", "--duration", "0.5"], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert '"robot": "coman"' in result.stdout and '"fell": false' in result.stdout

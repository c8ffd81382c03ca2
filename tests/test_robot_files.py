"""Robots as data: `--robot NAME|SPEC.yaml` everywhere, spec files loaded once, and on Dask workers.

Real MuJoCo, real Dask worker processes, the real command line; nothing mocked.
"""

from __future__ import annotations

import json
import os
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from poise.cli import main
from poise.config import build_scenario
from poise.errors import ConfigError
from poise.experiments.sweep import plan_sweep, run_sweep
from poise.robot.registry import SPECS, UnknownRobot, builtin_robots, load_robot, robot_reference

COMAN_XML = SPECS.parent / "assets" / "coman.xml"


@pytest.fixture
def coman_copy(tmp_path: Path) -> Path:
    """A user's copy of COMAN's spec file in ``tmp_path/robot.yaml``, under another name."""
    fields = yaml.safe_load((SPECS / "coman.yaml").read_text())
    fields["name"] = "my-coman"
    fields["model"] = str(COMAN_XML)
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(fields, sort_keys=False))
    return path


def test_the_built_in_robots_are_the_shipped_spec_files() -> None:
    """coman and g1 are the two files in poise/robot/specs, read by the same loader as a user's."""
    assert builtin_robots() == ("coman", "g1")
    assert load_robot("coman").name == "coman"
    assert load_robot("coman").model_file == COMAN_XML.resolve()


def test_a_spec_file_is_loaded_once_until_it_changes(coman_copy: Path) -> None:
    """Loading a file twice gives the same spec object; touching it (a new mtime) reloads it."""
    first = load_robot(coman_copy)
    assert load_robot(str(coman_copy)) is first
    stat = coman_copy.stat()
    os.utime(coman_copy, ns=(stat.st_atime_ns, stat.st_mtime_ns + 1_000_000_000))
    again = load_robot(coman_copy)
    assert again is not first and again == first


def test_a_relative_path_is_stored_absolute(coman_copy: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A path relative to the working directory becomes the file's absolute path; a name stays a name."""
    monkeypatch.chdir(coman_copy.parent)
    assert robot_reference("robot.yaml") == str(coman_copy.resolve())
    assert build_scenario({"robot": "robot.yaml"}, "test").robot == str(coman_copy.resolve())
    assert build_scenario({"robot": "g1"}, "test").robot == "g1"


@pytest.mark.parametrize("robot", ["talos", "nowhere/robot.yaml"])
def test_an_unknown_robot_in_a_scenario_names_the_field_and_what_it_accepts(robot: str) -> None:
    """One line: the field, the value, the built-in names, and that a spec file's path is accepted."""
    with pytest.raises(ConfigError) as error:
        build_scenario({"robot": robot}, "scenario.yaml")
    message = str(error.value)
    assert "\n" not in message
    assert message.startswith(f"scenario.yaml: robot: unknown robot '{robot}'; available: coman, g1, or the path of"
                              " a robot spec file (YAML)")
    assert ("no such file" in message) == ("/" in robot)


@pytest.mark.parametrize("command", [["run"], ["describe"], ["capacity", "--directions", "1"]])
def test_an_unknown_robot_flag_is_exit_2_on_one_line(command: list[str], tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    """`poise run|describe|capacity --robot` of neither a name nor a file: exit 2, one line naming --robot."""
    extra = ["--out", str(tmp_path / "out")] if command[0] == "capacity" else []
    assert main([*command, "--robot", "nowhere.yaml", *extra]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("poise: error: --robot: unknown robot 'nowhere.yaml'; available: coman, g1, or the path")
    assert not (tmp_path / "out").exists()


def test_a_broken_spec_file_is_exit_2_on_one_line(coman_copy: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A spec file that exists but lacks a field: exit 2, one line naming the file and the field, no output."""
    fields = yaml.safe_load(coman_copy.read_text())
    del fields["torso_body"]
    coman_copy.write_text(yaml.safe_dump(fields))
    assert main(["run", "--robot", str(coman_copy), "--json"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.count("\n") == 1 and f"{coman_copy}: torso_body: Field required" in captured.err


def test_poise_run_and_describe_take_a_spec_file(coman_copy: Path) -> None:
    """`poise run --robot robot.yaml --json` and `poise describe --robot robot.yaml`, as a user types them."""
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parent.parent / "src")}
    run = subprocess.run([sys.executable, "-m", "poise.cli", "run", "--robot", "robot.yaml", "--duration", "0.5",
                          "--json"], cwd=coman_copy.parent, env=env, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    record = json.loads(run.stdout)
    assert record["fell"] is False and record["com_dev_max_m"] < 1e-3
    describe = subprocess.run([sys.executable, "-m", "poise.cli", "describe", "--robot", "robot.yaml", "--json"],
                              cwd=coman_copy.parent, env=env, capture_output=True, text=True, timeout=300)
    assert describe.returncode == 0, describe.stderr
    assert json.loads(describe.stdout)["robot"] == "my-coman"


def test_a_sweep_over_a_spec_file_runs_on_dask_worker_processes(coman_copy: Path, tmp_path: Path,
                                                                monkeypatch: pytest.MonkeyPatch) -> None:
    """A sweep whose grid names a built-in and a spec file (relative to the working directory): each run
    is done by a Dask worker process, which loads the file from the absolute path the scenario carries."""
    monkeypatch.chdir(coman_copy.parent)
    plan = plan_sweep({"name": "robots", "duration_s": 0.3, "controller": "open-loop",
                       "grid": {"robot": ["coman", "robot.yaml"]}}, "robots.yaml")
    assert [run.scenario.robot for run in plan.runs] == ["coman", str(coman_copy.resolve())]
    summary = run_sweep(plan, tmp_path / "out", workers=1, progress=False)
    assert summary.errors == [] and not summary.lost
    with sqlite3.connect(tmp_path / "out" / "results.sqlite") as db:
        rows = db.execute("SELECT robot, status, fell, worker FROM runs ORDER BY run_index").fetchall()
    assert [r[:3] for r in rows] == [("coman", "ok", 0), (str(coman_copy.resolve()), "ok", 0)]
    assert all(not worker.endswith(f":{os.getpid()}") for *_, worker in rows)  # not this process


def test_unknown_robot_lists_the_built_ins() -> None:
    """The error a program gets from load_robot is the same one line, named by its field."""
    with pytest.raises(UnknownRobot, match=r"^robot: unknown robot 'atlas'; available: coman, g1, or the path"):
        load_robot("atlas")

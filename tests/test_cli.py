"""End-to-end tests of the `poise` command line."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest


def run_poise(*args: str) -> subprocess.CompletedProcess[str]:
    """Run `python -m poise.cli ARGS` as a user would run `poise ARGS`."""
    return subprocess.run([sys.executable, "-m", "poise.cli", *args], capture_output=True, text=True, timeout=300)


def test_demo_writes_png_and_summary(tmp_path: Path) -> None:
    """`poise demo` writes a PNG and one summary line, with the ZMP inside the foot."""
    result = run_poise("demo", "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    lines = result.stdout.strip().splitlines()
    assert len(lines) == 1 and "inside ±0.100 m" in lines[0]
    png = tmp_path / "demo.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob(".*.partial*"))


def test_unknown_command_is_one_line_exit_2() -> None:
    """A bad sub-command gets one line on stderr and exit status 2, no traceback."""
    result = run_poise("dance")
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1
    assert "Traceback" not in result.stderr


DESIGN_METRICS = {"fell", "torso_pitch_max_deg", "torso_roll_max_deg", "com_dev_max_m", "com_settling_time_s",
                  "com_final_offset_m", "zmp_margin_min_m", "qp_infeasible_samples", "controller_time_median_us",
                  "real_time_factor"}


def test_run_json_is_exactly_one_object_with_the_design_metrics() -> None:
    """`poise run --json` prints one JSON object and nothing else."""
    import json

    result = run_poise("run", "--push", "60,0.1,at=0.5", "--duration", "1.5", "--json")
    assert result.returncode == 0, result.stderr
    record = json.loads(result.stdout)
    assert isinstance(record, dict) and DESIGN_METRICS <= set(record)
    assert record["fell"] is False and record["com_dev_max_m"] > 0.001


def test_run_out_writes_log_config_plot_and_metrics(tmp_path: Path) -> None:
    """--out writes the log (.npz), the resolved scenario, a plot and the metrics."""
    import json

    import numpy as np
    import yaml

    out = tmp_path / "run"
    result = run_poise("run", "--push", "60,0.1,at=0.5,direction=90", "--duration", "1", "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert "stayed up" in result.stdout
    log = np.load(out / "log.npz")
    assert log["com_true_m"].shape == (200, 3)
    assert yaml.safe_load((out / "scenario.yaml").read_text())["push"]["direction_deg"] == 90.0
    assert (out / "plot.png").read_bytes()[:4] == b"\x89PNG"
    assert json.loads((out / "metrics.json").read_text())["fell"] is False
    assert not list(tmp_path.glob(".poise-*"))  # no staging folder left


def test_run_scenario_file_with_flag_override(tmp_path: Path) -> None:
    """A scenario file's fields are used and a flag overrides one of them."""
    import json

    scenario = tmp_path / "s.yaml"
    scenario.write_text("duration_s: 0.5\npush: {peak_n: 40, duration_s: 0.1, at_s: 0.2}\n")
    result = run_poise("run", str(scenario), "--duration", "0.8", "--json")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["com_dev_max_m"] > 0


def test_describe_json() -> None:
    """`poise describe --json`: the model as the controllers see it."""
    import json

    result = run_poise("describe", "--robot", "coman", "--json")
    assert result.returncode == 0, result.stderr
    d = json.loads(result.stdout)
    assert d["dof"] == 25 and abs(d["mass_kg"] - 31.2) < 1e-6 and 0.47 < d["com_height_m"] < 0.51
    assert "l_ft_force" in d["sensors"] and "RKneeSag" in d["joints"] and "DWYTorso" in d["bodies"]


@pytest.mark.parametrize("args", [
    ("run", "--controller", "nope"),
    ("run", "--robot", "asimo"),
    ("run", "--push", "abc"),
    ("run", "--push=-5,0.1"),
    ("run", "--push", "100,0.1,body=nose"),
    ("run", "--ball=-2,5"),
    ("run", "--duration", "-1"),
    ("run", "/nonexistent/scenario.yaml"),
    ("describe", "--robot", "asimo"),
])
def test_bad_input_is_one_line_exit_2(args: tuple[str, ...], tmp_path: Path) -> None:
    """Unknown names, malformed flags, negative values: one line naming the field, exit 2, no traceback."""
    result = run_poise(*args, "--out", str(tmp_path / "out")) if args[0] == "run" else run_poise(*args)
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "out").exists()


def test_run_video_renders_headless(tmp_path: Path) -> None:
    """--video writes an MP4 rendered offscreen (EGL here, no display)."""
    video = tmp_path / "run.mp4"
    result = run_poise("run", "--duration", "0.4", "--video", str(video))
    assert result.returncode == 0, result.stderr
    data = video.read_bytes()
    assert len(data) > 1000 and data[4:8] == b"ftyp"
    assert result.stdout.splitlines()[-1] == f"wrote {video}"


def poise_main(*argv: str) -> tuple[int, str]:
    """`poise ARGV` in this process: its exit status and what it wrote on stderr."""
    import contextlib
    import io

    from poise.cli import main

    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        try:
            status = main(list(argv))
        except SystemExit as exit_:  # argparse's own errors
            status = int(exit_.code or 0)
    return status, err.getvalue()


def assert_one_line_refusal(status: int, err: str, *expected: str) -> None:
    """Exit status 2 and exactly one line on stderr, containing each of ``expected``."""
    assert status == 2, err
    assert len(err.splitlines()) == 1, err
    for text in expected:
        assert text in err, err


@pytest.mark.parametrize(("args", "expected"), [
    (("--push", "-180,0.1"), "--push: peak_n: Input should be greater than 0 (got -180.0)"),
    (("--ball", "-2,5"), "--ball: mass_kg: Input should be greater than 0"),
    (("--duration", "-1e-3"), "duration_s: Input should be greater than 0"),
    (("--duration", "0.001"), "duration_s: must hold at least one control period: in [0.005, 600] s"),
    (("--push", "50,0.1,at=3", "--duration", "2"), "push.at_s: must be before the run ends: in [0, 2) s"),
    (("--ball", "1,3,at=2", "--duration", "2"), "ball.at_s: must be before the run ends: in [0.1, 2) s"),
    (("--push", "50,0.1,body="), "--push: body: String should have at least 1 character"),
    (("--ball", "1,3,body="), "--ball: body: String should have at least 1 character"),
    (("--push", "50,0.1,at=nan"), "--push: at_s: Input should be a finite number"),
    (("--push", "1e400,0.1"), "--push: peak_n: Input should be a finite number"),
    (("--push", "true,0.1"), "--push: peak_n: Input should be a valid number"),
    (("--out", ""), "--out: give a folder name"),
    (("--video", "run.txt"), "--video: the file name must end in .mp4"),
    (("--controller", "c" * 100_000), "unknown controller 'ccc"),
])
def test_run_flags_are_refused_in_validation(args: tuple[str, ...], expected: str, tmp_path: Path) -> None:
    """Each bad flag: one line naming the field and the range, exit 2, before any simulation, nothing written."""
    status, err = poise_main("run", *args, *(() if "--out" in args else ("--out", str(tmp_path / "out"))))
    assert_one_line_refusal(status, err, expected)
    assert len(err) < 400
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("command", [
    ("run", "--duration", "600"),
    ("demo",),
    ("reproduce",),
    ("capacity", "--directions", "1"),
    ("sweep", "robustness"),
])
@pytest.mark.parametrize("where", ["a file", "under a file", "unwritable"])
def test_output_paths_are_checked_before_any_work(command: tuple[str, ...], where: str, tmp_path: Path) -> None:
    """--out naming a file, a folder under a file, or /proc: one line, exit 2, within seconds (nothing ran)."""
    import time

    afile = tmp_path / "afile"
    afile.write_text("x")
    out = {"a file": afile, "under a file": afile / "sub", "unwritable": Path("/proc/poise-out")}[where]
    started = time.perf_counter()
    status, err = poise_main(*command, "--out", str(out))
    assert_one_line_refusal(status, err, "poise: error: --out: ")
    assert time.perf_counter() - started < 10.0  # a 600 s run, the reproduction or a sweep take minutes
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"] and afile.read_text() == "x"


def test_unwritable_video_is_refused_before_simulating_and_writes_no_out(tmp_path: Path) -> None:
    """--video /proc/x.mp4 with --out DIR: one line, exit 2, DIR never created."""
    status, err = poise_main("run", "--duration", "600", "--video", "/proc/x.mp4", "--out", str(tmp_path / "out"))
    assert_one_line_refusal(status, err, "--video: cannot write in /proc")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(("args", "expected"), [
    (("--workers", "0"), "--workers: must be at least 1 (got 0)"),
    (("--workers", "-2"), "--workers: must be at least 1 (got -2)"),
    (("--body", ""), "--body: give a push point or body name"),
    (("--robot", "asimo"), "--robot: unknown robot 'asimo'"),
    (("--controller", "zmp,nope"), "--controller: unknown controller 'nope'"),
])
def test_capacity_flags_are_refused_before_any_run(args: tuple[str, ...], expected: str, tmp_path: Path) -> None:
    """capacity's bad flags: one line naming the flag, exit 2, nothing written."""
    status, err = poise_main("capacity", *args, "--directions", "1", "--out", str(tmp_path / "out"))
    assert_one_line_refusal(status, err, expected)
    assert not (tmp_path / "out").exists()


def test_describe_quotes_a_long_robot_name_short() -> None:
    """A 100 kB --robot is quoted in a few dozen characters."""
    status, err = poise_main("describe", "--robot", "r" * 100_000)
    assert_one_line_refusal(status, err, "--robot: unknown robot 'rrr")
    assert len(err) < 300


def test_a_closed_stdout_ends_quietly() -> None:
    """`poise describe | head` with the reader gone: exit 141, no BrokenPipeError traceback, nothing on stderr."""
    import os

    read, write = os.pipe()
    os.close(read)
    try:
        result = subprocess.run([sys.executable, "-m", "poise.cli", "describe"], stdout=write, stderr=subprocess.PIPE,
                                text=True, timeout=120)
    finally:
        os.close(write)
    assert result.returncode == 141 and result.stderr == ""


def test_an_unusable_mujoco_gl_is_one_line() -> None:
    """MUJOCO_GL=garbage makes `import mujoco` raise: one line naming the variable and what works, exit 2."""
    import os

    result = subprocess.run([sys.executable, "-m", "poise.cli", "describe"], capture_output=True, text=True,
                            timeout=120, env={**os.environ, "MUJOCO_GL": "garbage"})
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert result.stderr.splitlines() == [result.stderr.strip()] and "MUJOCO_GL='garbage'" in result.stderr
    assert "MUJOCO_GL=egl" in result.stderr


def test_python_dash_m_poise_is_the_command_line() -> None:
    """`python -m poise` runs `poise` (it had no __main__: "No module named poise.__main__")."""
    result = subprocess.run([sys.executable, "-m", "poise", "describe", "--robot", "nosuch"], capture_output=True,
                            text=True, timeout=120)
    assert result.returncode == 2 and result.stderr.startswith("poise: error: --robot: unknown robot 'nosuch'")
    assert subprocess.run([sys.executable, "-m", "poise", "--help"], capture_output=True, text=True,
                          timeout=120).stdout.startswith("usage: poise")


def test_both_command_lines_report_bad_input_as_one_clipped_line(capsys: pytest.CaptureFixture[str]) -> None:
    """`poise` and `python -m poise.experiments.sweep` share usage_error: one line of at most 1,000 characters
    (the sweep's own printed the whole message)."""
    from poise.argument_parser import EXIT_USAGE, usage_error
    from poise.errors import MESSAGE_CHARS, PoiseError

    assert usage_error(PoiseError("x" * 5000 + "\nsecond line")) == EXIT_USAGE
    err = capsys.readouterr().err
    assert err.startswith("poise: error: xxx") and err.count("\n") == 1
    assert len(err) <= len("poise: error: \n") + MESSAGE_CHARS

"""`poise sweep`: many runs of a parameter grid on Dask, one SQLite row per run.

A sweep file is a YAML mapping of

- fixed scenario fields, laid under every run: ``robot``, ``duration_s``
  (or ``duration``), ``push``, ``ball``, ``mismatch``, ``sensors``, ``seed``,
  … (any field of :class:`poise.config.Scenario`); ``controller`` or
  ``controllers`` (a list: one more grid axis, the outermost). ``robot`` (a
  field or a grid axis) is a built-in robot's name or a robot spec file's
  path, relative to the working directory; the runs carry the file's absolute
  path, and each Dask worker loads the file from it;
- ``grid``: parameter → list of values; the sweep runs their product. A
  parameter is a dotted path into the scenario (``push.peak_n``,
  ``push.direction_deg``, ``push.body``, ``ball.mass_kg``,
  ``mismatch.mass_scale``, ``sensors.delay_s``, ``seed``, ``controller``, …)
  or a short alias: ``peak`` (``push.peak_n``), ``direction`` (the push's
  ``direction_deg``, the ball's if there is only a ball), ``duration``
  (``duration_s``, the simulated time, as ``poise run --duration``),
  ``controller``, ``seed``;
- ``grids`` (instead of ``grid``): a list of such mappings; the sweep runs
  the union of their products (each with the fixed fields, the controllers
  and the random draws), a run that two grids share once. A study whose axes
  do not form one product (pushes at the neck and at the pelvis, each with
  its own magnitudes) is a list of grids;
- ``random`` (optional, Monte Carlo): ``draws: N``, ``seed: S`` and
  ``parameters``: parameter → ``{lo: A, hi: B}`` (uniform in [A, B]; whole
  numbers in [A, B] for an integer field such as ``seed``) or a list (one of
  its entries, each equally likely). The N draws are made once and combined
  with every grid point (``grid size × N`` runs), so the controllers meet the
  same draws. Each parameter draws from its own stream, seeded by ``S`` and
  its name: adding a parameter leaves the others' draws unchanged.
- ``name``, ``description``: recorded with the results.

Every run is validated as a :class:`~poise.config.Scenario` (and its push and
ball bodies looked up on the robot) before anything runs; the first bad one
ends the sweep with one line naming it and the field. A sweep holds at most
:data:`MAX_RUNS` runs, counted before the plan is expanded.

Runs go to a Dask cluster (:mod:`poise.experiments.cluster`: a
:class:`distributed.LocalCluster` of one single-threaded worker process per
core, or an existing scheduler, checked in seconds). Each
task returns a plain dict; the client, and only the client, inserts it into
the table ``runs`` of ``DIR/results.sqlite`` and commits it, so a finished
run is on disk as soon as it is reported. ``run_id`` (a hash of the resolved
scenario, name and description left out) is the primary key: ``--resume``
skips the run_ids already there, and no run can be recorded twice. A run
whose simulation raised is recorded with ``status = 'error'`` and the error
text; a task Dask could not complete (its workers kept dying) is not
recorded, so a later ``--resume`` runs it again. Sweeps sharing one
database (two ``--resume`` at once) claim runs before running them
(:mod:`poise.experiments.claims`, tables ``claims`` and ``claimers``), so no
run is run twice.

The columns: ``run_id``, ``run_index`` (position in the plan), ``status``,
``error``; every scenario field flattened (``robot``, ``controller``,
``duration_s``, ``push_peak_n``, ``push_body``, ``mismatch_mass_scale``,
``sensors_delay_s``, ``seed``, …; NULL for an absent section); every metric
of :func:`poise.experiments.run.metrics_record` (``fell`` as 0/1,
``torso_pitch_max_deg``, ``com_settling_time_s``, …; NULL for NaN and
infinities); ``poise_version``, ``wall_time_s`` (the run on its worker),
``worker``, ``finished_at`` (UTC) and ``scenario_json`` (the resolved
scenario: write it as YAML and ``poise run`` it to reproduce the row;
:func:`~poise.experiments.columns.scenario_from_row` rebuilds it from the
flat columns alone). A second table, ``sweep``, keeps the sweep's name, plan
and provenance (key, value).

One job per module: :mod:`~poise.experiments.sweep.schema` (the sweep file's
keys), :mod:`~poise.experiments.sweep.plan` (the file expanded into runs),
:mod:`~poise.experiments.sweep.store` (the SQLite tables),
:mod:`~poise.experiments.sweep.task` (a run on a worker),
:mod:`~poise.experiments.sweep.runner` (the plan on Dask),
:mod:`~poise.experiments.sweep.figures` (``--figures``) and
:mod:`~poise.experiments.sweep.cli` (the command line).
"""

from poise.experiments.sweep.cli import add_parser, main
from poise.experiments.sweep.plan import SWEEPS, PlannedRun, SweepPlan, load_sweep, plan_sweep, run_id, sweep_file
from poise.experiments.sweep.runner import SweepSummary, run_sweep
from poise.experiments.sweep.schema import MAX_RUNS, SweepError
from poise.experiments.sweep.store import DB_NAME, ResultsDB
from poise.experiments.sweep.task import run_task

__all__ = ["DB_NAME", "MAX_RUNS", "SWEEPS", "PlannedRun", "ResultsDB", "SweepError", "SweepPlan", "SweepSummary",
           "add_parser", "load_sweep", "main", "plan_sweep", "run_id", "run_sweep", "run_task", "sweep_file"]

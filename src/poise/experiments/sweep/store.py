"""The sweep's results database: the table ``runs``, one committed row per finished run.

The client, and only the client, writes it (:class:`ResultsDB`): a row goes
in and is committed as soon as its run is reported, ``run_id`` the primary
key, so a finished run is on disk at once and none is recorded twice. The
columns (the package docstring, :mod:`poise.experiments.sweep`, lists them):
``run_id``, ``run_index``, ``status``, ``error``; the scenario's flat
parameter columns (:mod:`poise.experiments.columns`); the metrics
(:data:`METRIC_COLUMNS`, a new metric gets a column when first seen); the
provenance. The table ``sweep`` holds the sweep's name, plan and provenance
(key, value); :func:`open_results` refuses a database that holds another
sweep.
"""

from __future__ import annotations

import json
import math
import sqlite3
from collections.abc import Mapping
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from poise.experiments.columns import PARAMETER_COLUMNS, field_types, scenario_columns
from poise.experiments.sweep.plan import PlannedRun, SweepPlan
from poise.experiments.sweep.schema import SweepError

#: The results database inside ``--out``.
DB_NAME = "results.sqlite"
#: Metric columns and their SQL types (metrics_record's keys; new keys get a column when first seen).
METRIC_COLUMNS = {
    "fell": "INTEGER", "torso_pitch_max_deg": "REAL", "torso_roll_max_deg": "REAL", "com_dev_max_m": "REAL",
    "com_settling_time_s": "REAL", "com_final_offset_m": "REAL", "zmp_margin_min_m": "REAL",
    "qp_infeasible_samples": "INTEGER", "controller_time_median_us": "REAL",
    "controller_time_max_us": "REAL", "tick_time_median_us": "REAL",
    "real_time_factor": "REAL", "fall_time_s": "REAL", "fall_reason": "TEXT", "sensor_fault_samples": "INTEGER",
}
_HEAD_COLUMNS = {"run_id": "TEXT PRIMARY KEY", "run_index": "INTEGER", "status": "TEXT NOT NULL", "error": "TEXT"}
_TAIL_COLUMNS = {"poise_version": "TEXT", "wall_time_s": "REAL", "worker": "TEXT", "finished_at": "TEXT",
                 "scenario_json": "TEXT"}


def _sql_type(allowed: set[object]) -> str:
    """The SQL type of a column holding the Python types ``allowed``."""
    if int in allowed or bool in allowed:
        return "INTEGER"
    if float in allowed:
        return "REAL"
    return "TEXT"


def _parameter_types() -> dict[str, str]:
    """Every parameter column and its SQL type."""
    return {column: _sql_type(field_types(path)) for path, column in PARAMETER_COLUMNS.items()}


def sql_name(name: str) -> str:
    """A metric name as a column name: letters, digits and underscores, not starting with a digit."""
    safe = "".join(c if c.isalnum() or c == "_" else "_" for c in name)
    return f"m_{safe}" if not safe or safe[0].isdigit() else safe


class ResultsDB:
    """The client's connection to ``results.sqlite``: one committed INSERT per finished run."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.connection = sqlite3.connect(self.path, timeout=30.0)
        self.columns = self._columns()

    def _columns(self) -> list[str]:
        return [row[1] for row in self.connection.execute("PRAGMA table_info(runs)")]

    def create(self) -> None:
        """Create the tables (if missing) with every known column."""
        columns = {**_HEAD_COLUMNS, **_parameter_types(), **METRIC_COLUMNS, **_TAIL_COLUMNS}
        body = ", ".join(f'"{name}" {kind}' for name, kind in columns.items())
        with self.connection:
            self.connection.execute(f"CREATE TABLE IF NOT EXISTS runs ({body})")
            self.connection.execute("CREATE TABLE IF NOT EXISTS sweep (key TEXT PRIMARY KEY, value TEXT)")
        self.columns = self._columns()
        for name, kind in columns.items():  # a table from an older poise: add what it lacks
            if name not in self.columns and "PRIMARY" not in kind:
                self._add_column(name, kind.replace(" NOT NULL", ""))

    def _add_column(self, name: str, kind: str) -> None:
        with self.connection:
            self.connection.execute(f'ALTER TABLE runs ADD COLUMN "{name}" {kind}')
        self.columns.append(name)

    def run_ids(self) -> set[str]:
        """The run_ids recorded so far."""
        if "run_id" not in self.columns:
            return set()
        return {row[0] for row in self.connection.execute("SELECT run_id FROM runs")}

    def meta(self) -> dict[str, str]:
        """The ``sweep`` table as a dict (empty if there is none)."""
        try:
            return dict(self.connection.execute("SELECT key, value FROM sweep").fetchall())
        except sqlite3.OperationalError:
            return {}

    def set_meta(self, **values: object) -> None:
        """Record provenance of the sweep (key → value)."""
        with self.connection:
            self.connection.executemany("INSERT OR REPLACE INTO sweep (key, value) VALUES (?, ?)",
                                        [(k, v if isinstance(v, str) else json.dumps(v)) for k, v in values.items()])

    def insert(self, row: Mapping[str, object]) -> bool:
        """Insert and commit one row; False if its run_id is already there."""
        for name, value in row.items():
            if name not in self.columns:
                kind = "INTEGER" if isinstance(value, (bool, int)) else "REAL" if isinstance(value, float) else "TEXT"
                self._add_column(name, kind)
        names = list(row)
        sql = f'INSERT INTO runs ({", ".join(f"{chr(34)}{n}{chr(34)}" for n in names)}) VALUES ({", ".join("?" * len(names))})'
        try:
            with self.connection:
                self.connection.execute(sql, [_sql_value(row[n]) for n in names])
        except sqlite3.IntegrityError:
            return False
        return True

    def close(self) -> None:
        self.connection.close()


def _sql_value(value: object) -> object:
    if hasattr(value, "item"):
        value = value.item()  # numpy scalar
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, (dict, list, tuple)):
        return json.dumps(value)
    return value


def run_row(run: PlannedRun, record: Mapping[str, Any]) -> dict[str, object]:
    """A task's dict as a row of ``runs``."""
    row: dict[str, object] = {"run_id": run.run_id, "run_index": run.index, "status": record["status"],
                              "error": record["error"]}
    row.update(record["parameters"] or scenario_columns(run.scenario))
    for name, value in (record["metrics"] or {}).items():
        column = sql_name(name)
        row[f"metric_{column}" if column in row or column in _TAIL_COLUMNS else column] = value
    row.update({"poise_version": record["poise_version"], "wall_time_s": record["wall_time_s"],
                "worker": record["worker"], "finished_at": datetime.now(UTC).isoformat(timespec="seconds"),
                "scenario_json": run.scenario.model_dump_json()})
    return row


def open_results(out_dir: Path, plan: SweepPlan, resume: bool) -> tuple[ResultsDB, set[str]]:
    """The database, checked: never two sweeps in one table. Returns it and the run_ids done."""
    path = out_dir / DB_NAME
    existed = path.exists()
    if existed and not resume:
        try:
            db = ResultsDB(path)
            rows = len(db.run_ids())
            db.close()
        except sqlite3.DatabaseError:
            raise SweepError(f"--out: {path} exists and is not an SQLite database; choose another --out") from None
        if rows:
            raise SweepError(f"--out: {path} already holds {rows} runs; add --resume to finish that sweep,"
                             " or choose another --out")
    out_dir.mkdir(parents=True, exist_ok=True)
    try:
        db = ResultsDB(path)
        db.create()
    except sqlite3.DatabaseError:
        raise SweepError(f"--out: {path} is not an SQLite database; choose another --out") from None
    done = db.run_ids()
    meta = db.meta()
    foreign = done - {r.run_id for r in plan.runs}
    if (meta.get("plan_hash") and meta["plan_hash"] != plan.plan_hash) or foreign:
        db.close()
        raise SweepError(f"--resume: {path} holds another sweep ('{meta.get('name', '?')}', "
                         f"{meta.get('planned_runs', '?')} runs planned, {len(done)} recorded); resume it with its own"
                         " sweep file, or choose another --out")
    return db, done

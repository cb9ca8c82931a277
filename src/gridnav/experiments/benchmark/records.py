"""The benchmark's records: one JSON object per line, a header per session, and the GPPC csv.

A run file (``runs.jsonl``) holds JSON Lines: a ``header`` record each time a
run starts or resumes, then one ``query`` record per planned query. The fields
of both are declared once, here (:data:`QUERY_FIELDS`, :data:`HEADER_FIELDS`);
the runner writes them, :func:`read_run` reads them back and the docs and tests
list them from these tables.

A query is known by its :func:`query_key` (scenario file, index, algorithm):
a resumed run skips the keys already in the file. Records are appended and
flushed chunk by chunk, so an interrupted run keeps every finished chunk; a
line cut short by the interruption is dropped when the run resumes.
"""

from __future__ import annotations

import csv
import io
import json
import os
import time
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from ..._checks import is_whole
from ...errors import RecordsFormatError, shown

__all__ = ["SCHEMA", "QUERY_FIELDS", "HEADER_FIELDS", "GPPC_COLUMNS", "query_key", "read_run", "cut_partial_line", "RunWriter",
           "gppc_rows", "write_gppc_csv"]

SCHEMA = "gridnav.bench/1"

QUERY_FIELDS: dict[str, str] = {
    "kind": '"query"',
    "map": "the map file the query ran on",
    "scen": "the scenario file, as given",
    "index": "the query's position among the file's scenarios, from 0 (the GPPC experiment_id)",
    "line": "its line in the scenario file, from 1",
    "bucket": "the file's bucket number",
    "start": "start cell [row, col]",
    "goal": "goal cell [row, col]",
    "start_xy": "start as the file writes it, [x, y] = [col, row]",
    "goal_xy": "goal as the file writes it, [x, y]",
    "algorithm": "the algorithm's name (gridnav.ALGORITHMS)",
    "options": "the planning options it ran with (heuristic: the one it really uses)",
    "backend": "the engine that ran it (python or numba)",
    "status": "the plan's status (FOUND, NO_PATH, START_BLOCKED, GOAL_BLOCKED, LIMIT_REACHED)",
    "length": "the path's length in cells as the planner reported it (null unless found)",
    "ref_length": "the scenario's published optimal length",
    "verdict": "optimal, suboptimal, valid, invalid, no_path or limit (gridnav.experiments.benchmark.validate)",
    "reason": "why the verdict is not optimal, in words (null when optimal)",
    "promise": "what the algorithm promises with these options: optimal, <= w x optimal, fewest steps, a legal path",
    "promise_kept": "whether the result keeps that promise (null where it cannot be judged)",
    "expanded": "cells closed",
    "visited": "distinct cells that entered the open list",
    "path_nodes": "points on the path (0 unless found)",
    "time_s": "the planner's own clock for the query, in seconds",
}

HEADER_FIELDS: dict[str, str] = {
    "kind": '"header"',
    "schema": f'"{SCHEMA}"',
    "started": "UTC time the session started (ISO 8601)",
    "gridnav": "gridnav's version",
    "python": "Python version",
    "numpy": "NumPy version",
    "numba": "numba version (null when it is not installed)",
    "host": "the machine's network name",
    "platform": "operating system and architecture",
    "cpu": "processor model",
    "cpus": "CPUs the process may use",
    "load_average": "1, 5 and 15 minute load averages when the session started (null where unknown)",
    "algorithms": "the algorithms that run (those refusing the options are in refused)",
    "refused": "algorithm -> why it cannot run with these options (those are skipped)",
    "options": "the planning options shared by every algorithm",
    "scenario_files": "the scenario files of the run",
    "queries": "queries this session plans (after skipping those already recorded)",
    "skipped": "queries already recorded in the file, not planned again",
    "sample": "queries drawn per scenario file (null: all of them)",
    "seed": "seed of that draw",
    "chunk_size": "queries per task",
    "executor": "kind (serial, processes, dask), workers and scheduler address",
}

GPPC_COLUMNS = ("map", "scen", "experiment_id", "path_size", "path_length", "ref_length", "time_cost",
                "20steps_cost", "max_step_time")
"""The columns of the Grid-Based Path Planning Competition start kit's ``result.csv``."""


def query_key(record: dict[str, Any]) -> tuple[str, int, str]:
    """The identity of a query record: (scenario file, index, algorithm)."""
    return (record["scen"], int(record["index"]), record["algorithm"])


def read_run(path: str | Path) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """The header and query records of a run file, in file order.

    A last line without its newline is what an interrupted write leaves: it is
    ignored (:func:`cut_partial_line` removes it before appending). Any other
    line that is not a record raises :class:`gridnav.RecordsFormatError`
    naming the file and line.
    """
    path = Path(path)
    data = path.read_bytes()
    complete = data.rfind(b"\n") + 1
    headers: list[dict[str, Any]] = []
    queries: list[dict[str, Any]] = []
    for number, line in enumerate(data[:complete].splitlines(), start=1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except ValueError:
            raise RecordsFormatError(f"not a JSON record: {line[:60]!r}", path=str(path), line=number) from None
        kind = record.get("kind") if isinstance(record, dict) else None
        if kind == "header":
            if record.get("schema") != SCHEMA:
                raise RecordsFormatError(f"schema {record.get('schema')!r}; gridnav reads {SCHEMA!r} run files",
                                         path=str(path), line=number)
            headers.append(record)
        elif kind == "query":
            missing = [name for name in QUERY_FIELDS if name not in record]
            if missing:
                raise RecordsFormatError(f"query record without {', '.join(missing)}", path=str(path), line=number)
            index = record["index"]
            if not (is_whole(index) and index >= 0 and isinstance(record["scen"], str)
                    and isinstance(record["algorithm"], str)):
                # query_key would read "1_0" as query 10 (and a resumed run skip that query)
                raise RecordsFormatError(
                    f"query record whose index {shown(index)} is not a whole number >= 0, or whose scen or "
                    "algorithm is not a name", path=str(path), line=number)
            queries.append(record)
        else:
            raise RecordsFormatError(f"record of unknown kind {kind!r}; expected 'header' or 'query'",
                                     path=str(path), line=number)
    if queries and not headers:
        raise RecordsFormatError("query records without a header record; not a gridnav run file", path=str(path), line=1)
    return headers, queries


def cut_partial_line(path: str | Path) -> bool:
    """Cut a last line left without its newline by an interrupted write; whether there was one."""
    path = Path(path)
    if not path.exists():
        return False
    with open(path, "r+b") as handle:
        size = handle.seek(0, os.SEEK_END)
        position = size
        while position > 0:
            step = min(65536, position)
            handle.seek(position - step)
            block = handle.read(step)
            newline = block.rfind(b"\n")
            if newline >= 0:
                position = position - step + newline + 1
                break
            position -= step
        if position == size:
            return False
        handle.truncate(position)
        return True


class RunWriter:
    """Appends records to a run file, one JSON object per line.

    Each :meth:`write` is flushed to the operating system at once, so a run
    that is interrupted or killed keeps every record written; it is synced to
    the disk at most every ``sync_every_s`` seconds (a sync costs milliseconds)
    and on :meth:`close`.
    """

    def __init__(self, path: str | Path, sync_every_s: float = 10.0):
        self.path = Path(path)
        self.sync_every_s = sync_every_s
        self._handle = open(self.path, "a", encoding="utf-8")
        self._synced = time.monotonic()

    def write(self, records: Iterable[dict[str, Any]]) -> None:
        text = "".join(json.dumps(r, allow_nan=False, separators=(", ", ": ")) + "\n" for r in records)
        self._handle.write(text)
        self._handle.flush()
        if time.monotonic() - self._synced >= self.sync_every_s:
            os.fsync(self._handle.fileno())
            self._synced = time.monotonic()

    def close(self) -> None:
        if not self._handle.closed:
            self._handle.flush()
            os.fsync(self._handle.fileno())
            self._handle.close()

    def __enter__(self) -> "RunWriter":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def gppc_rows(records: Sequence[dict[str, Any]]) -> list[list[str]]:
    """The records as rows of :data:`GPPC_COLUMNS`, in (scenario, index) order.

    Times are integer nanoseconds, as the start kit's timer counts them. A
    planner that returns its whole path at once has ``time_cost`` =
    ``20steps_cost`` = ``max_step_time``; a query without a path has size and
    length 0, as the start kit writes them.
    """
    rows = []
    for r in sorted(records, key=lambda r: (r["scen"], r["index"])):
        found = r["status"] == "FOUND"
        ns = str(round(r["time_s"] * 1e9))
        rows.append([r["map"], r["scen"], str(r["index"]), str(r["path_nodes"] if found else 0),
                     f"{r['length'] if found else 0.0:.9f}", f"{r['ref_length']:.9f}", ns, ns, ns])
    return rows


def write_gppc_csv(records: Sequence[dict[str, Any]], path: Any) -> None:
    """Write one algorithm's records as a GPPC ``result.csv``: to a file name (atomically, by the rules of
    :mod:`gridnav.io.atomic`) or through an :class:`gridnav.io.atomic.Output` reserved beforehand."""
    from ...io.atomic import atomic_write_text

    algorithms = {r["algorithm"] for r in records}
    if len(algorithms) > 1:
        raise ValueError(f"a GPPC csv holds one algorithm's results, got {sorted(algorithms)}")
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(GPPC_COLUMNS)
    writer.writerows(gppc_rows(records))
    if hasattr(path, "commit_text"):
        path.commit_text(buffer.getvalue())
    else:
        atomic_write_text(path, buffer.getvalue())

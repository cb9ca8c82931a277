"""The benchmark runner: whole Moving AI scenario sets, several algorithms, any executor.

:func:`run_benchmark` reads ``.scen`` files (or folders of them) and the maps
they name, plans every query with each algorithm, checks each path with an
independent validator (:mod:`gridnav.experiments.benchmark.validate`) and writes one
JSON Lines record per query (:mod:`gridnav.experiments.benchmark.records`). The work is
cut into picklable :class:`Task` objects (a map file, a slice of its
scenarios, an algorithm and its options) run by :func:`run_task` through an
executor (:mod:`gridnav.experiments.benchmark.executors`): here, in local processes or
on a Dask cluster, with the same records whichever runs them. Each worker
loads a map once and warms each algorithm's engine once.

Everything that can be wrong with the input (a malformed scenario file, a
missing map, a scenario that does not fit its map, options no algorithm
accepts, a run file recorded with other options) is found before anything is
written. A run with ``out`` appends records chunk by chunk; run again with the
same ``out`` and it plans only the queries not yet recorded.

>>> from pathlib import Path; import tempfile
>>> folder = Path(tempfile.mkdtemp())
>>> _ = (folder / "tiny.map").write_text("type octile\\nheight 2\\nwidth 3\\nmap\\n...\\n.@.\\n")
>>> _ = (folder / "tiny.map.scen").write_text("version 1\\n0\\ttiny.map\\t3\\t2\\t0\\t1\\t2\\t1\\t4.00000000\\n")
>>> run = run_benchmark([folder], algorithms=["astar", "greedy"], progress=False)
>>> [(r["algorithm"], r["start"], r["goal"], r["verdict"]) for r in run.records]
[('astar', [1, 0], [1, 2], 'optimal'), ('greedy', [1, 0], [1, 2], 'optimal')]
"""

from __future__ import annotations

import contextlib
import datetime
import os
import platform
import sys
import time
from collections import OrderedDict
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..._checks import check_flag, check_whole
from ...errors import InvalidRequestError, MapFormatError, RecordsFormatError, UnknownOptionError, shown
from .records import SCHEMA, RunWriter, cut_partial_line, query_key, read_run, write_gppc_csv

__all__ = ["Query", "Task", "BenchmarkRun", "ScenarioFile", "run_benchmark", "run_task", "load_scenario_files",
           "plan_tasks", "find_map", "gppc_paths"]

DEFAULT_CHUNK = 100


@dataclass(frozen=True)
class Query:
    """One scenario row: where it is in its file, its cells (row, col) and published length."""

    index: int
    line: int
    bucket: int
    start: tuple[int, int]
    goal: tuple[int, int]
    ref_length: float
    tolerance: float


@dataclass(frozen=True)
class Task:
    """A picklable unit of work: one algorithm on a slice of one scenario file's queries on one map."""

    scen: str
    map_path: str
    algorithm: str
    options: tuple[tuple[str, Any], ...]
    queries: tuple[Query, ...]


@dataclass(frozen=True)
class ScenarioFile:
    """A scenario file read and checked: its queries grouped by the map file each names, and the maps' shapes."""

    scen: str
    maps: dict[str, tuple[Query, ...]]
    shapes: dict[str, tuple[int, int]]

    @property
    def count(self) -> int:
        return sum(len(q) for q in self.maps.values())


# ------------------------------------------------------------------ reading the input

def _scenario_paths(paths: Iterable[str | Path]) -> list[Path]:
    found: list[Path] = []
    for given in paths:
        path = Path(given)
        if path.is_dir():
            inside = sorted(p for p in path.rglob("*.scen") if p.is_file())
            if not inside:
                raise MapFormatError("folder holds no .scen file; give scenario files or folders of them", path=path)
            found.extend(inside)
        elif path.exists():
            found.append(path)
        else:
            raise MapFormatError("no such scenario file or folder; check the path", path=path)
    unique, seen = [], set()
    for p in found:  # a file named twice (itself and through its folder) runs once, as first named
        if p.resolve() not in seen:
            seen.add(p.resolve())
            unique.append(Path(os.path.normpath(p)))
    if not unique:
        raise InvalidRequestError("no scenario file given; name .scen files or folders of them")
    return unique


_LEADS_OUT = "leads out of {where}"


def find_map(scen: Path, map_name: str, maps_dir: Path | None) -> tuple[Path | None, list[tuple[str, str, str]]]:
    """The map a scenario row names, by the rules for a path read from a file rather than typed by the user.

    1. The name ends with a Moving AI map suffix (``.map``).
    2. It is looked for below ``maps_dir`` first, then below the scenario
       file's folder; in each, as written (``maps/dao/arena.map``) and by its
       last part alone. The candidate's real path (``..`` and symbolic links
       resolved) must lie below the real path of that folder: a name cannot
       lead out of it, and an absolute name counts only when it lies below it.
    3. It is a regular file: a FIFO, a device, a socket or a folder is refused as such.

    Nothing is opened or read before a candidate passes all three. Returns
    the path found (or None) and each refusal: (the folder, ``"the maps
    folder"`` or ``"the scenario's folder"``; the name looked for in it; the
    rule that refused it, with ``{where}`` for the folder). The folder is
    empty when rule 1 refused the name.
    """
    from ...io.files import _kind
    from ...io.movingai import MAP_SUFFIXES

    name = Path(map_name)
    if name.suffix.lower() not in MAP_SUFFIXES or "\0" in map_name:
        return None, [("", map_name, f"is not a map file name (a scenario names maps ending in "
                                     f"{' or '.join(MAP_SUFFIXES)})")]
    refused: list[tuple[str, str, str]] = []
    tried: list[Path] = []
    folders = ([(maps_dir, "the maps folder")] if maps_dir is not None else []) + [(scen.parent, "the scenario's folder")]
    for folder, where in folders:
        root = os.path.realpath(folder)
        for part in dict.fromkeys((map_name, name.name)):
            candidate = folder / part
            if candidate in tried:
                continue
            tried.append(candidate)
            real = os.path.realpath(candidate)
            if os.path.commonpath([root, real]) != root:
                refused.append((where, part, _LEADS_OUT))
                continue
            try:
                kind = _kind(os.stat(real).st_mode)
            except (FileNotFoundError, NotADirectoryError):
                refused.append((where, part, "is not in {where}"))
                continue
            except (OSError, ValueError) as err:
                refused.append((where, part, f"in {{where}} cannot be examined ({getattr(err, 'strerror', None) or err})"))
                continue
            if kind is not None:
                refused.append((where, part, f"in {{where}} is {kind}, not a regular file"))
                continue
            return candidate, refused
    return None, refused


def _refusal(map_name: str, refused: list[tuple[str, str, str]]) -> str:
    """Why no map was found for ``map_name``: each name looked for and the rule that refused it, and where."""
    rules: dict[tuple[str, str], list[str]] = {}
    for where, part, rule in refused:
        rules.setdefault((part, rule), []).append(where)
    parts = [f"{shown(part)} " + rule.format(where=" nor ".join(w for w in wheres) if rule.startswith("is not")
                                             else " and ".join(wheres))
             for (part, rule), wheres in rules.items()]
    verb = "not found" if all(rule.startswith("is not in") for _, _, rule in refused) else "refused"
    text = f"map {shown(map_name)} {verb}: " + "; ".join(parts)
    if any(rule == _LEADS_OUT for _, _, rule in refused):
        text += " (a map a scenario names must lie below the folder: no '..', absolute name or symbolic link out)"
    return text + "; give the folder of the maps (--maps DIR)"


def _map_shape(path: Path) -> tuple[int, int]:
    return _WORKER.grid(str(path)).shape  # kept loaded: a serial run plans on it next


def load_scenario_files(paths: Iterable[str | Path], maps_dir: str | Path | None = None) -> list[ScenarioFile]:
    """Read and check every scenario file (or folder of them) and find its maps.

    Raises :class:`gridnav.MapFormatError` naming the file and line of the
    first problem: a malformed row, a map that cannot be found or read, a row
    whose width and height are not its map's, a start or goal off the map.
    """
    from ...io import load_scenarios

    maps_folder = None if maps_dir is None else Path(maps_dir)
    if maps_folder is not None and not maps_folder.is_dir():
        raise MapFormatError("maps folder does not exist; give the folder that holds the .map files", path=maps_folder)
    shapes: dict[Path, tuple[int, int]] = {}
    files = []
    for scen in _scenario_paths(paths):
        scenarios = load_scenarios(scen)
        groups: dict[str, list[Query]] = {}
        resolved: dict[str, Path] = {}
        for index, s in enumerate(scenarios):
            if s.map_name not in resolved:
                found, refused = find_map(scen, s.map_name, maps_folder)
                if found is None:
                    raise MapFormatError(_refusal(s.map_name, refused), path=scen, line=s.line)
                resolved[s.map_name] = found
            map_path = resolved[s.map_name]
            if map_path not in shapes:
                shapes[map_path] = _map_shape(map_path)
            rows, cols = shapes[map_path]
            if (s.width, s.height) != (cols, rows):
                raise MapFormatError(
                    f"row is for a {s.width}x{s.height} map (width x height) but {map_path} is {cols}x{rows}",
                    path=scen, line=s.line)
            for what, (r, c) in (("start", s.start), ("goal", s.goal)):
                if not (r < rows and c < cols):
                    raise MapFormatError(f"{what} x, y = {c}, {r} is off the {cols}x{rows} map {map_path}",
                                         path=scen, line=s.line)
            groups.setdefault(str(map_path), []).append(
                Query(index, s.line, s.bucket, s.start, s.goal, s.optimal_length, s.length_tolerance))
        files.append(ScenarioFile(str(scen), {m: tuple(q) for m, q in groups.items()},
                                  {m: shapes[Path(m)] for m in groups}))
    return files


def _grid_options() -> dict[str, Any]:
    """The options a benchmark of grid scenarios can set: those of the families its algorithms read.

    A Moving AI scenario is a pair of cells, so the algorithms that search cells or grid corners run it;
    the options of other families (a vehicle's, for poses) have no place in its runs.
    """
    from ...options import OPTIONS
    from ...registry import ALGORITHMS

    families = {"search"} | {family for spec in ALGORITHMS.values() if {"cells", "corners"} & set(spec.spaces)
                             for family in spec.reads}
    return {name: option for name, option in OPTIONS.items() if name != "algorithm" and option.family in families}


def _check_options(options: dict[str, Any]) -> dict[str, Any]:
    known = _grid_options()
    for name in options:
        if name not in known:
            raise UnknownOptionError("planning option", name, list(known))
    # Every option, defaults filled in: the same run is the same header, however it was asked for.
    return {name: option.check(options.get(name, option.default)) for name, option in known.items()}


def _accepted(algorithms: Sequence[str], options: dict[str, Any]) -> tuple[list[str], dict[str, str]]:
    """The algorithms that accept ``options`` (each reads the options of its families), and why others refuse them."""
    from ...registry import ALGORITHMS, resolve

    if isinstance(algorithms, str):
        algorithms = [algorithms]
    names = list(dict.fromkeys(algorithms))
    if not names:
        raise InvalidRequestError("no algorithm given; name one or more of gridnav.ALGORITHMS")
    accepted, refused = [], {}
    for name in names:
        try:
            spec = ALGORITHMS.get(name)
            if spec is None:
                raise UnknownOptionError("algorithm", name, ALGORITHMS)
            resolve(algorithm=name, **spec.options_read(options))
        except UnknownOptionError:
            raise
        except InvalidRequestError as err:
            refused[name] = str(err)
        else:
            accepted.append(name)
    if not accepted:
        reasons = "; ".join(f"{name}: {why}" for name, why in refused.items())
        raise InvalidRequestError(f"no algorithm accepts these options ({reasons})")
    return accepted, refused


def _sample(files: list[ScenarioFile], sample: int | None, seed: int) -> list[ScenarioFile]:
    if sample is None:
        return files
    rng = np.random.default_rng(seed)
    picked = []
    for f in files:
        every = [(m, q) for m, qs in f.maps.items() for q in qs]
        keep = sorted(rng.choice(len(every), size=min(sample, len(every)), replace=False).tolist())
        groups: dict[str, list[Query]] = {}
        for k in keep:
            groups.setdefault(every[k][0], []).append(every[k][1])
        picked.append(ScenarioFile(f.scen, {m: tuple(q) for m, q in groups.items()}, f.shapes))
    return picked


def plan_tasks(files: Sequence[ScenarioFile], algorithms: Sequence[str], options: dict[str, Any],
               chunk_size: int = DEFAULT_CHUNK, done: set[tuple[str, int, str]] | frozenset = frozenset()) -> list[Task]:
    """Cut the queries into tasks of at most ``chunk_size``, leaving out the ``done`` keys.

    Tasks of one map follow each other (a worker keeps its map loaded), largest
    maps first (the long tasks start early, the short ones fill the end).
    """
    frozen = tuple(sorted(options.items()))
    per_map: dict[str, list[Task]] = {}
    cells: dict[str, int] = {}
    for f in files:
        for map_path, queries in f.maps.items():
            cells[map_path] = f.shapes[map_path][0] * f.shapes[map_path][1]
            for algorithm in algorithms:
                todo = [q for q in queries if (f.scen, q.index, algorithm) not in done]
                for k in range(0, len(todo), chunk_size):
                    per_map.setdefault(map_path, []).append(
                        Task(f.scen, map_path, algorithm, frozen, tuple(todo[k:k + chunk_size])))
    order = sorted(per_map, key=lambda m: -cells[m])  # stable: equal sizes keep the files' order
    return [task for m in order for task in per_map[m]]


# ------------------------------------------------------------------ the workers

class _WorkerState:
    """What a worker process keeps between tasks: a few maps, their planners, the warmed engines."""

    max_maps = 4

    def __init__(self) -> None:
        self.grids: OrderedDict[str, Any] = OrderedDict()
        self.planners: dict[tuple, Any] = {}
        self.warm: set[tuple] = set()

    def grid(self, map_path: str):
        if map_path in self.grids:
            self.grids.move_to_end(map_path)
            return self.grids[map_path]
        from ...io import load_map

        grid = load_map(map_path)
        self.grids[map_path] = grid
        while len(self.grids) > self.max_maps:
            old, _ = self.grids.popitem(last=False)
            self.planners = {k: v for k, v in self.planners.items() if k[0] != old}
        return grid

    def planner(self, task: Task):
        key = (task.map_path, task.algorithm, task.options)
        if key not in self.planners:
            from ...grid import Grid
            from ...planner import Planner

            from ...registry import ALGORITHMS

            options = ALGORITHMS[task.algorithm].options_read(dict(task.options))  # each reads its families
            if (task.algorithm, task.options) not in self.warm:
                # Load (or compile) the engine once, before any query is timed.
                Planner(Grid(np.zeros((8, 8), dtype=bool)), algorithm=task.algorithm, **options).plan((0, 0), (7, 7))
                self.warm.add((task.algorithm, task.options))
            self.planners[key] = Planner(self.grid(task.map_path), algorithm=task.algorithm, **options)
        return self.planners[key]


_WORKER = _WorkerState()


def run_task(task: Task) -> list[dict[str, Any]]:
    """Plan a task's queries and return their records (run in a worker process, or here)."""
    from .validate import judge

    planner = _WORKER.planner(task)
    grid = planner.grid
    spec, options = planner.spec, planner.options
    blocked = grid.blocked
    bound = spec.cost_bound(options)
    nodes = getattr(options, "nodes", "centers")
    recorded = {name: value for name, value in options.as_dict().items() if name != "algorithm"}
    recorded["heuristic"] = options.effective_heuristic
    records = []
    for q in task.queries:
        result = planner.plan(q.start, q.goal)
        status = result.status.value
        found = status == "FOUND"
        length = float(result.length) if found else None
        verdict = judge(status, result.path, length, blocked=blocked, start=q.start, goal=q.goal,
                        ref_length=q.ref_length, tolerance=q.tolerance, path_kind=spec.path_kind,
                        neighborhood=options.neighborhood, corner_cutting=options.corner_cutting,
                        nodes=result.extras.get("nodes", nodes), optimality=spec.optimality, bound=bound)
        records.append({
            "kind": "query", "map": task.map_path, "scen": task.scen, "index": q.index, "line": q.line,
            "bucket": q.bucket, "start": [q.start[0], q.start[1]], "goal": [q.goal[0], q.goal[1]],
            "start_xy": [q.start[1], q.start[0]], "goal_xy": [q.goal[1], q.goal[0]],
            "algorithm": task.algorithm, "options": recorded, "backend": result.backend, "status": status,
            "length": length, "ref_length": q.ref_length, "verdict": verdict.verdict, "reason": verdict.reason,
            "promise": verdict.promise, "promise_kept": verdict.promise_kept, "expanded": int(result.expanded),
            "visited": int(result.visited), "path_nodes": result.path_nodes, "time_s": float(result.time_s),
        })
    return records


# ------------------------------------------------------------------ the run

@dataclass
class BenchmarkRun:
    """What :func:`run_benchmark` did.

    ``records`` are the query records of the run file, earlier sessions
    included (without ``out``: this session's); ``header`` this session's
    header record; ``planned`` and ``skipped`` count this session's queries;
    ``refused`` maps an algorithm to why it could not run with the options;
    ``wall_s`` is the session's wall time, executor start-up included.
    """

    header: dict[str, Any]
    records: list[dict[str, Any]]
    planned: int
    skipped: int
    refused: dict[str, str] = field(default_factory=dict)
    wall_s: float = 0.0
    gppc_files: list[str] = field(default_factory=list)

    def summary(self, baseline: str | None = None) -> list[dict[str, Any]]:
        """Per map and algorithm statistics (:func:`gridnav.experiments.benchmark.report.summarize`)."""
        from .report import summarize

        return summarize(self.records, baseline=baseline)

    def table(self, baseline: str | None = None) -> str:
        """The summary as a text table."""
        from .report import format_summary

        return format_summary(self.summary(baseline))


def _versions() -> dict[str, Any]:
    from ... import __version__

    try:
        from importlib.metadata import version

        numba_version = version("numba")
    except Exception:  # not installed
        numba_version = None
    return {"gridnav": __version__, "python": platform.python_version(), "numpy": np.__version__,
            "numba": numba_version}


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as handle:
            for line in handle:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _cpus() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def _header(algorithms, refused, options, files, queries, skipped, sample, seed, chunk_size, executor) -> dict:
    try:
        load: list[float] | None = [round(x, 2) for x in os.getloadavg()]
    except OSError:
        load = None
    return {
        "kind": "header", "schema": SCHEMA,
        "started": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        **_versions(), "host": platform.node(), "platform": platform.platform(), "cpu": _cpu_model(),
        "cpus": _cpus(), "load_average": load, "algorithms": list(algorithms), "refused": dict(refused),
        "options": dict(options), "scenario_files": [f.scen for f in files], "queries": queries,
        "skipped": skipped, "sample": sample, "seed": seed, "chunk_size": chunk_size, "executor": executor,
    }


def _resume(out: Path, options: dict[str, Any]) -> list[dict[str, Any]]:
    """The query records already in ``out``; refuses a file recorded with other options."""
    if not out.exists():
        return []
    headers, queries = read_run(out)
    if headers:
        first = headers[0]
        if first.get("options") != options:
            before = first.get("options") or {}
            changed = sorted(k for k in set(before) | set(options) if before.get(k) != options.get(k))
            described = ", ".join(f"{k}={before.get(k)!r} there, {options.get(k)!r} here" for k in changed)
            raise RecordsFormatError(
                f"was recorded with other planning options ({described}); resume with the same options or "
                "give another output file", path=str(out), line=1)
    return queries


def gppc_paths(path: str | Path, algorithms: Sequence[str]) -> dict[str, Path]:
    """Where each algorithm's GPPC csv goes: ``path`` for one algorithm, ``STEM-ALGORITHM.csv`` beside it for more."""
    path = Path(path)
    if len(algorithms) == 1:
        return {algorithms[0]: path}
    return {a: path.with_name(f"{path.stem}-{a}{path.suffix or '.csv'}") for a in algorithms}


def _check_output(path: Path | None, what: str) -> None:
    if path is None:
        return
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise InvalidRequestError(f"{what} {str(path)!r}: directory {str(parent)!r} does not exist; create it first")
    if path.is_dir():
        raise InvalidRequestError(f"{what} {str(path)!r} is a directory; give a file name")


def _inputs(files: Sequence[ScenarioFile]) -> list[str]:
    """The files a run reads: its scenario files and their maps."""
    return [f.scen for f in files] + [m for f in files for m in f.maps]


def _check_not_inputs(inputs: Sequence[str], outputs: Sequence[tuple[str, Path | None]]) -> None:
    """Refuse an output that is one of the run's inputs (a scenario file or a map): writing it would destroy it."""
    from ...io.atomic import _same_file

    for what, path in outputs:
        if path is None or not path.exists():
            continue
        for source in inputs:
            if _same_file(str(path), source):
                raise InvalidRequestError(f"{what} {str(path)!r} is the input {source!r}; writing it would destroy "
                                          "the input, give another file name")


def _progress_bar(progress: bool | None, total: int):
    if progress is None:
        progress = sys.stderr.isatty()
    if not progress or total == 0:
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="query", desc="bench", file=sys.stderr, smoothing=0.05, dynamic_ncols=True)


def run_benchmark(
    scenarios: Iterable[str | Path],
    algorithms: Sequence[str] = ("astar",),
    *,
    out: str | Path | None = None,
    maps_dir: str | Path | None = None,
    workers: int = 1,
    dask: str | None = None,
    chunk_size: int = DEFAULT_CHUNK,
    sample: int | None = None,
    seed: int = 0,
    gppc_csv: str | Path | None = None,
    progress: bool | None = None,
    on_refused: Callable[[str, str], None] | None = None,
    **options: Any,
) -> BenchmarkRun:
    """Plan every query of ``scenarios`` with each of ``algorithms``; record and judge each one.

    Parameters
    ----------
    scenarios : paths
        Moving AI ``.scen`` files, or folders searched for them (recursively).
    algorithms : names of :data:`gridnav.ALGORITHMS`
        Each runs every query. An algorithm that refuses ``options`` is left
        out, with its reason in ``refused`` (and passed to ``on_refused``).
    out : path, optional
        The JSON Lines run file, appended to. Queries it already records
        (same scenario file, index and algorithm) are not planned again; a
        file recorded with other ``options`` is refused.
    maps_dir : path, optional
        Where the maps are, before the scenario file's own folder.
    workers, dask
        The executor (:func:`gridnav.experiments.benchmark.executors.open_executor`):
        1 = here, N = local processes, ``dask="local"`` a Dask LocalCluster of
        ``workers`` processes, ``dask="tcp://HOST:PORT"`` an existing scheduler.
    chunk_size : int
        Queries per task, and per flush of ``out``.
    sample, seed
        Plan ``sample`` queries per scenario file drawn with ``seed`` (None: all).
    gppc_csv : path, optional
        Also write the GPPC start kit's ``result.csv`` columns (one file per
        algorithm, :func:`gppc_paths`), from every record of the run file;
        each is reserved before the first query (:class:`gridnav.io.atomic.Output`:
        neither ``out`` nor an input) and written when the run ends.
    progress : bool or None
        A progress bar on stderr (None: when stderr is a terminal).
    **options
        Planning options of :data:`gridnav.options.OPTIONS` (``heuristic``,
        ``neighborhood``, ``corner_cutting``, ``weight``, ``backend``, ...).

    Returns
    -------
    BenchmarkRun
        The header, the records and counts; ``.summary()`` and ``.table()``
        give per map and algorithm statistics.
    """
    began = time.perf_counter()
    options = _check_options(options)
    accepted, refused = _accepted(algorithms, options)
    chunk_size = check_whole(chunk_size, "chunk_size", 1)  # type: ignore[assignment]
    sample = check_whole(sample, "sample", 1, none="every query")
    seed = check_whole(seed, "seed", 0)  # type: ignore[assignment]
    if progress is not None:
        progress = check_flag(progress, "progress")
    from .executors import describe, open_executor

    executor_info = describe(workers, dask)
    out_path = None if out is None else Path(out)
    gppc_path = None if gppc_csv is None else Path(gppc_csv)
    _check_output(out_path, "out")
    files = _sample(load_scenario_files(scenarios, maps_dir), sample, seed)
    gppc_targets = {} if gppc_path is None else gppc_paths(gppc_path, accepted)
    inputs = _inputs(files)
    _check_not_inputs(inputs, [("out", out_path)])
    # The GPPC files are reserved now, before any planning, and written when the run ends (gridnav.io.atomic):
    # a target that cannot be written fails at once, and a failed run leaves none of them.
    with _reserved(gppc_targets, out_path, inputs) as gppc_outputs:
        earlier = [] if out_path is None else _resume(out_path, options)
        done = {query_key(r) for r in earlier}
        tasks = plan_tasks(files, accepted, options, chunk_size, done)
        total = sum(len(t.queries) for t in tasks)
        wanted = sum(f.count for f in files) * len(accepted)
        for name, why in refused.items():
            if on_refused is not None:
                on_refused(name, why)
        header = _header(accepted, refused, options, files, total, wanted - total, sample, seed, chunk_size, executor_info)

        records: list[dict[str, Any]] = []
        writer = None
        if out_path is not None and tasks:  # nothing is written before here, and nothing when all is recorded
            cut_partial_line(out_path)
            writer = RunWriter(out_path)
            writer.write([header])
        bar = _progress_bar(progress, total)
        try:
            if tasks:
                with open_executor(workers, dask) as executor:
                    for chunk in executor.imap_unordered(run_task, tasks):
                        if writer is not None:
                            writer.write(chunk)
                        records.extend(chunk)
                        if bar is not None:
                            bar.update(len(chunk))
        finally:
            if bar is not None:
                bar.close()
            if writer is not None:
                writer.close()
        every = earlier + records
        run = BenchmarkRun(header, every, total, wanted - total, refused, time.perf_counter() - began)
        for name, output in gppc_outputs.items():
            write_gppc_csv([r for r in every if r["algorithm"] == name], output)
            run.gppc_files.append(str(gppc_targets[name]))
        return run


@contextlib.contextmanager
def _reserved(targets: dict[str, Path], out_path: Path | None, inputs: Sequence[str]) -> Iterator[dict[str, Any]]:
    """An :class:`gridnav.io.atomic.Output` for each GPPC csv (none the records file or an input), given up
    unless committed inside the block."""
    from ...io.atomic import Output, check_distinct

    check_distinct([("out", out_path), *(("gppc_csv", path) for path in targets.values())])
    with contextlib.ExitStack() as reserved:
        yield {name: reserved.enter_context(Output(path, "gppc_csv", inputs=inputs)) for name, path in targets.items()}


def summary_line(run: BenchmarkRun) -> str:
    """One line: queries, verdicts, broken promises, wall time."""
    from collections import Counter

    verdicts = Counter(r["verdict"] for r in run.records)
    broken = sum(r["promise_kept"] is False for r in run.records)
    shown = ", ".join(f"{verdicts[v]} {v}" for v in ("optimal", "suboptimal", "valid", "invalid", "no_path", "limit")
                      if verdicts[v])
    return (f"{len(run.records)} queries ({run.planned} planned now, {run.skipped} already recorded): {shown or 'none'}; "
            f"{broken} broken promise{'s' if broken != 1 else ''}; {run.wall_s:.1f} s wall")

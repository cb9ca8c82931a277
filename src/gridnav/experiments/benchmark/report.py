"""Summaries, reports and figures of benchmark records (``gridnav bench-report``).

:func:`summarize` turns query records (:mod:`gridnav.experiments.benchmark.records`)
into one row per map and algorithm, plus an ``(all)`` row per algorithm:
queries, solved, verdict counts, broken promises, median and 95th percentile
time, expansions per second, and the speed-up over a baseline algorithm on the
queries both ran. :func:`write_report` writes them as ``report.md`` and
``summary.json`` with two figures: time against path length per algorithm,
and, if any path was longer than the published optimum, how much longer.

>>> rows = summarize([
...     {"map": "m.map", "scen": "m.scen", "index": 0, "algorithm": "a", "status": "FOUND", "verdict": "optimal",
...      "promise_kept": True, "time_s": 0.002, "expanded": 100, "length": 5.0, "ref_length": 5.0},
...     {"map": "m.map", "scen": "m.scen", "index": 0, "algorithm": "b", "status": "FOUND", "verdict": "suboptimal",
...      "promise_kept": True, "time_s": 0.001, "expanded": 40, "length": 5.5, "ref_length": 5.0}])
>>> [(r["map"], r["algorithm"], r["optimal"], r["speedup"]) for r in rows]
[('m', 'a', 1, 1.0), ('m', 'b', 0, 2.0), ('(all)', 'a', 1, 1.0), ('(all)', 'b', 0, 2.0)]
"""

from __future__ import annotations

import contextlib
import json
import math
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .validate import VERDICTS

__all__ = ["summarize", "format_summary", "markdown_summary", "write_report", "report_files", "plot_time_vs_length",
           "plot_suboptimality"]

ALL = "(all)"


def _map_name(path: str) -> str:
    name = Path(path).name
    return name[:-4] if name.endswith(".map") else name


def _row(map_name: str, algorithm: str, group: list[dict[str, Any]], base: dict | None) -> dict[str, Any]:
    times = np.array([r["time_s"] for r in group], dtype=float)
    solved = [r for r in group if r["status"] == "FOUND"]
    excess = [r["length"] / r["ref_length"] - 1 for r in group if r["verdict"] == "suboptimal" and r["ref_length"] > 0]
    row: dict[str, Any] = {"map": map_name, "algorithm": algorithm, "queries": len(group), "solved": len(solved)}
    for verdict in VERDICTS:
        row[verdict] = sum(r["verdict"] == verdict for r in group)
    row["broken"] = sum(r["promise_kept"] is False for r in group)
    row["median_ms"] = float(np.median(times)) * 1e3 if len(times) else math.nan
    row["p95_ms"] = float(np.percentile(times, 95)) * 1e3 if len(times) else math.nan
    row["total_s"] = float(times.sum())
    expanded = sum(int(r["expanded"]) for r in group)
    row["expansions_per_s"] = expanded / row["total_s"] if row["total_s"] > 0 else math.nan
    row["max_excess"] = max(excess) if excess else 0.0
    row["speedup"] = math.nan
    if base is not None:
        mine = {(r["scen"], r["index"]): r["time_s"] for r in group}
        common = [k for k in mine if k in base]
        if common:
            ours = sum(mine[k] for k in common)
            theirs = sum(base[k] for k in common)
            row["speedup"] = theirs / ours if ours > 0 else math.nan
    return row


def summarize(records: Sequence[dict[str, Any]], baseline: str | None = None) -> list[dict[str, Any]]:
    """One row per map and algorithm, then one ``(all)`` row per algorithm (see the module text).

    ``speedup`` is the baseline's total time over this algorithm's on the
    queries both planned (> 1: faster than the baseline); the baseline is the
    first algorithm of the records unless named.
    """
    algorithms = list(dict.fromkeys(r["algorithm"] for r in records))
    if baseline is None and algorithms:
        baseline = algorithms[0]
    if baseline is not None and records and baseline not in algorithms:
        raise ValueError(f"baseline {baseline!r} is not among the records' algorithms {algorithms}")
    maps = sorted({_map_name(r["map"]) for r in records})
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in records:
        groups.setdefault((_map_name(r["map"]), r["algorithm"]), []).append(r)
    base_time = {}
    for r in records:
        if r["algorithm"] == baseline:
            base_time[(_map_name(r["map"]), r["scen"], r["index"])] = r["time_s"]
    rows = []
    for m in maps:
        base = {(s, i): t for (mm, s, i), t in base_time.items() if mm == m}
        for a in algorithms:
            if (m, a) in groups:
                rows.append(_row(m, a, groups[(m, a)], base))
    everywhere = {(s, i): t for (_, s, i), t in base_time.items()}
    for a in algorithms:
        rows.append(_row(ALL, a, [r for r in records if r["algorithm"] == a], everywhere))
    return rows


def _columns(rows: Sequence[dict[str, Any]]) -> list[tuple[str, str]]:
    shown = [("map", "map"), ("algorithm", "algorithm"), ("queries", "queries"), ("solved", "solved"),
             ("optimal", "optimal")]
    for verdict in VERDICTS[1:]:
        if any(r[verdict] for r in rows):
            shown.append((verdict, verdict))
    shown += [("broken", "broken"), ("median_ms", "median ms"), ("p95_ms", "p95 ms"),
              ("expansions_per_s", "M exp/s")]
    if len({r["algorithm"] for r in rows}) > 1:
        shown.append(("speedup", "speed-up"))
    return shown


def _cell(key: str, value: Any) -> str:
    if isinstance(value, float):
        if math.isnan(value):
            return "-"
        if key == "expansions_per_s":
            return f"{value / 1e6:.2f}"
        if key == "speedup":
            return f"{value:.2f}x"
        return f"{value:.3f}"
    return str(value)


def format_summary(rows: Sequence[dict[str, Any]]) -> str:
    """The summary rows as an aligned text table."""
    columns = _columns(rows)
    cells = [[_cell(k, r[k]) for k, _ in columns] for r in rows]
    widths = [max(len(title), *(len(c[i]) for c in cells)) if cells else len(title)
              for i, (_, title) in enumerate(columns)]
    left = {"map", "algorithm"}
    def line(values):
        return "  ".join(v.ljust(w) if k in left else v.rjust(w) for (k, _), v, w in zip(columns, values, widths))
    return "\n".join([line([t for _, t in columns])] + [line(c) for c in cells])


def markdown_summary(rows: Sequence[dict[str, Any]]) -> str:
    """The summary rows as a Markdown table."""
    columns = _columns(rows)
    out = ["| " + " | ".join(t for _, t in columns) + " |", "|" + "---|" * len(columns)]
    out += ["| " + " | ".join(_cell(k, r[k]) for k, _ in columns) + " |" for r in rows]
    return "\n".join(out)


# ------------------------------------------------------------------------- figures

def _pyplot():
    import matplotlib

    if "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_time_vs_length(records: Sequence[dict[str, Any]], title: str | None = None):
    """Time per query (ms, log scale) against the published length, one colour per algorithm; the Axes."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    for algorithm in dict.fromkeys(r["algorithm"] for r in records):
        mine = [r for r in records if r["algorithm"] == algorithm and r["time_s"] > 0]
        ax.scatter([r["ref_length"] for r in mine], [r["time_s"] * 1e3 for r in mine], s=3, alpha=0.35,
                   label=algorithm, linewidths=0)
    ax.set_yscale("log")
    ax.set_xlabel("published optimal length (cells)")
    ax.set_ylabel("time per query (ms)")
    ax.grid(True, which="major", alpha=0.3)
    legend = ax.legend(markerscale=4, frameon=False)
    for handle in legend.legend_handles:
        handle.set_alpha(1)
    ax.set_title(title or "Time against path length")
    return ax


def _excess(records: Sequence[dict[str, Any]]) -> dict[str, list[float]]:
    """Per algorithm, how much longer than the published optimum (%) each suboptimal path is."""
    excess: dict[str, list[float]] = {}
    for r in records:
        if r["verdict"] == "suboptimal" and r["ref_length"] > 0:
            excess.setdefault(r["algorithm"], []).append(100 * (r["length"] / r["ref_length"] - 1))
    return excess


def plot_suboptimality(records: Sequence[dict[str, Any]], title: str | None = None):
    """How much longer than the published optimum the suboptimal paths are, per algorithm; the Axes (None if none)."""
    excess = _excess(records)
    if not excess:
        return None
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    top = max(max(v) for v in excess.values())
    bins = np.linspace(0, top if top > 0 else 1, 40)
    for algorithm, values in excess.items():
        ax.hist(values, bins=bins, alpha=0.6, label=f"{algorithm} ({len(values)} paths)")
    ax.set_xlabel("length over the published optimum (%)")
    ax.set_ylabel("queries")
    ax.legend(frameon=False)
    ax.set_title(title or "Suboptimal paths")
    return ax


# -------------------------------------------------------------------------- report

def report_files(records: Sequence[dict[str, Any]]) -> list[str]:
    """The files :func:`write_report` writes for ``records``, in the order it writes them: the figures
    (``suboptimality.png`` only when some path is longer than the published optimum), ``summary.json``,
    ``report.md``."""
    figures = ["time_vs_length.png"] + (["suboptimality.png"] if _excess(records) else [])
    return figures + ["summary.json", "report.md"]


def write_report(headers: Sequence[dict[str, Any]], records: Sequence[dict[str, Any]], out: str | Path,
                 baseline: str | None = None, source: str | None = None,
                 outputs: Mapping[str, Any] | None = None) -> list[str]:
    """Write :func:`report_files` into folder ``out``; the names of the files written.

    Every file follows the rules of :mod:`gridnav.io.atomic`, reserved before
    anything is drawn: ``outputs`` maps each name to an
    :class:`gridnav.io.atomic.Output` the caller reserved (the command line
    does, as for every file it writes), else they are reserved here in ``out``
    (created if absent). A failure leaves no file of the report half written.
    A ``suboptimality.png`` of an earlier report that no longer applies is removed.
    """
    from ...io.atomic import Output
    from ...viz import save_figure

    out = Path(out)
    names = report_files(records)
    with contextlib.ExitStack() as reserved:
        if outputs is None:
            out.mkdir(parents=True, exist_ok=True)
            outputs = {name: reserved.enter_context(Output(out / name, name)) for name in names}
        missing = sorted(set(names) - set(outputs))
        if missing:
            raise ValueError(f"write_report needs an output for each of {names}; missing {missing}")
        rows = summarize(records, baseline)
        figures = [("time_vs_length.png", "Time per query against the published optimal length")]
        save_figure(plot_time_vs_length(records), outputs["time_vs_length.png"])
        if "suboptimality.png" in names:
            save_figure(plot_suboptimality(records), outputs["suboptimality.png"])
            figures.append(("suboptimality.png", "How much longer than the published optimum the suboptimal paths are"))
        summary = {"source": source, "sessions": list(headers), "rows": rows}
        outputs["summary.json"].commit_text(json.dumps(_json_ready(summary), indent=1, allow_nan=False) + "\n")
        outputs["report.md"].commit_text(_markdown(headers, records, rows, figures, source))
    if "suboptimality.png" not in names and (out / "suboptimality.png").is_file():
        (out / "suboptimality.png").unlink()  # a figure of an earlier report that no longer applies
    return names


def _json_ready(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_ready(v) for v in value]
    return value


def _markdown(headers, records, rows, figures, source) -> str:
    lines = ["# Benchmark report", ""]
    if source:
        lines += [f"Records: `{source}` ({len(records)} queries).", ""]
    if headers:
        first, last = headers[0], headers[-1]
        load = ", ".join(f"{x:g}" for x in last["load_average"]) if last.get("load_average") else "unknown"
        executor = last.get("executor") or {}
        options = ", ".join(f"{k}={v}" for k, v in (first.get("options") or {}).items()) or "defaults"
        lines += [
            f"gridnav {last.get('gridnav')}, Python {last.get('python')}, numba {last.get('numba')}; "
            f"host {last.get('host')} ({last.get('cpu')}, {last.get('cpus')} CPUs, load average {load} at the start); "
            f"executor {executor.get('kind')} with {executor.get('workers')} worker(s); "
            f"{len(headers)} session(s), the first started {first.get('started')}.",
            "",
            f"Algorithms: {', '.join(first.get('algorithms', []))}; options: {options}.",
            "",
        ]
        refused = {k: v for h in headers for k, v in (h.get("refused") or {}).items()}
        for name, why in refused.items():
            lines += [f"Not run: {name} ({why}).", ""]
    lines += [
        "Times are the planner's own clock per query; speed-up is the baseline's total time over the algorithm's "
        "on the queries both planned; M exp/s is millions of expansions per second of planner time. "
        "A broken promise is a result that breaks what the algorithm's specification promises "
        "(an invalid path, no path where one exists, a path longer than its bound allows).",
        "",
        markdown_summary(rows),
        "",
    ]
    bad = [r for r in records if r["promise_kept"] is False or r["verdict"] == "invalid"]
    if bad:
        lines += [f"## Broken promises and invalid paths ({len(bad)})", ""]
        for r in bad[:20]:
            lines.append(f"- {r['algorithm']} on `{r['scen']}` line {r['line']} (index {r['index']}): "
                         f"{r['verdict']}, {r['reason']}")
        if len(bad) > 20:
            lines.append(f"- ... and {len(bad) - 20} more (see the records)")
        lines.append("")
    for name, caption in figures:
        lines += [f"![{caption}]({name})", ""]
    return "\n".join(lines)

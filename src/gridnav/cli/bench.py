"""``gridnav bench`` and ``gridnav bench-report``: whole scenario sets, their records and report."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import click

from ..options import DEFAULTS
from ._group import EXIT_OK, cli
from ._params import MAP, Integer, check_writable, output_folder, planning_options, reserve_outputs


class AlgorithmList(click.ParamType):
    """``astar,jps,...``: names of :data:`gridnav.ALGORITHMS`, in order, without repeats."""

    name = "NAME[,NAME...]"

    def convert(self, value: Any, param: Any, ctx: Any) -> list[str]:
        if isinstance(value, list):
            return value
        from ..registry import ALGORITHMS

        names = [part.strip() for part in str(value).split(",") if part.strip()]
        if not names:
            self.fail("give one or more algorithm names separated by commas, e.g. astar,dijkstra", param, ctx)
        unknown = [n for n in names if n not in ALGORITHMS]
        if unknown:
            self.fail(f"unknown algorithm {unknown[0]!r}; valid values: {', '.join(ALGORITHMS)}", param, ctx)
        return list(dict.fromkeys(names))


def _dask_address(ctx: Any, param: Any, value: str | None) -> str | None:
    if value is None or value == "local" or "://" in value:
        return value
    raise click.BadParameter(f"{value!r} is neither 'local' nor a scheduler address like tcp://HOST:8786")


@cli.command("bench", short_help="Plan whole Moving AI scenario sets: records, verdicts, GPPC csv, a summary.")
@click.argument("scenarios", nargs=-1, required=True, metavar="SCEN_OR_DIR...", type=MAP)
@click.option("--algorithm", "algorithms", type=AlgorithmList(), default=DEFAULTS.algorithm, show_default=True,
              help="Algorithms to compare, separated by commas; each plans every query.")
@planning_options(exclude=("algorithm",))
@click.option("--maps", "maps_dir", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Folder of the maps the scenarios name, searched before each scenario's own folder. A map a "
                   "scenario names must be a regular .map file below one of them: '..', absolute names and "
                   "symbolic links may not lead out.")
@click.option("--out", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="JSON Lines records, one per query, appended; run again with the same file to resume.")
@click.option("--gppc-csv", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also write the GPPC start kit's result.csv columns (one file per algorithm: FILE-ALGORITHM.csv).")
@click.option("--workers", type=Integer(min=1), default=1, show_default=True,
              help="Processes that plan (with --dask local: Dask workers).")
@click.option("--dask", callback=_dask_address, default=None, metavar="local|tcp://HOST:PORT",
              help="Run on Dask: 'local' starts a LocalCluster of --workers processes; or a scheduler's address "
                   "(needs pip install gridnav[dask]).")
@click.option("--chunk-size", type=Integer(min=1), default=100, show_default=True,
              help="Queries per task, and per write of --out.")
@click.option("--sample", type=Integer(min=1), default=None,
              help="Plan only N queries per scenario file, drawn with --seed.")
@click.option("--seed", type=Integer(min=0), default=0, show_default=True, help="Seed of --sample.")
@click.option("--baseline", default=None, metavar="NAME",
              help="Algorithm the summary's speed-up is measured against [default: the first].")
@click.option("--progress/--no-progress", default=None,
              help="Progress bar on stderr [default: when stderr is a terminal].")
def bench_command(scenarios, algorithms, maps_dir, out, gppc_csv, workers, dask, chunk_size, sample, seed, baseline,
                  progress, **plan_options) -> int:
    """Plan every query of the Moving AI .scen files (or folders of them) with each algorithm.

    A scenario file may be example:NAME, one shipped with gridnav ('gridnav examples' lists them).

    Every path is checked by an independent validator and judged against the
    scenario's published length: optimal, suboptimal, valid (rules other than
    the benchmark's), invalid, no_path or limit. Prints a summary per map and
    algorithm; with --out writes one JSON record per query (and a header per
    session) and resumes where an earlier run of the same file stopped. An
    algorithm that does not accept the options is skipped, saying why.
    Records: docs/benchmarks.md.
    """
    from ..experiments.benchmark.runner import run_benchmark, summary_line

    check_writable(out, "--out")
    check_writable(gppc_csv, "--gppc-csv")
    if baseline is not None and baseline not in algorithms:
        raise click.BadParameter(f"{baseline!r} is not among --algorithm {','.join(algorithms)}",
                                 param_hint="--baseline")

    def refused(name: str, why: str) -> None:
        click.echo(f"gridnav: bench: skipping {name}: {why}", err=True)

    try:
        run = run_benchmark(scenarios, algorithms, out=out, maps_dir=maps_dir, workers=workers, dask=dask,
                            chunk_size=chunk_size, sample=sample, seed=seed, gppc_csv=gppc_csv, progress=progress,
                            on_refused=refused, **plan_options)
    except KeyboardInterrupt:
        if out is not None:
            click.echo(f"gridnav: bench: the finished queries are in {out}; run the same command to go on",
                       err=True)
        raise
    if baseline is not None and baseline in run.refused:
        baseline = None
    click.echo(run.table(baseline))
    click.echo(summary_line(run))
    if out is not None:
        click.echo(f"records: {out}")
    for path in run.gppc_files:
        click.echo(f"wrote       {path}")
    return EXIT_OK


@cli.command("bench-report", short_help="Summarize a bench run file: tables, report.md and figures.")
@click.argument("runs", metavar="RUNS.jsonl", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Folder for report.md, summary.json and the figures (created if absent).")
@click.option("--baseline", default=None, metavar="NAME",
              help="Algorithm the speed-up is measured against [default: the first in the records].")
@click.option("--json", "as_json", is_flag=True, help="Print the summary rows as JSON instead of a table.")
def bench_report_command(runs: Path, out: Path | None, baseline: str | None, as_json: bool) -> int:
    """Per map and algorithm: solved, verdicts, median and p95 time, expansions per second, speed-up.

    With --out also writes OUT/report.md, OUT/summary.json, and the figures
    time_vs_length.png and (when some path is longer than the published
    optimum) suboptimality.png.
    """
    from ..experiments.benchmark.report import format_summary, report_files, summarize, write_report
    from ..experiments.benchmark.records import read_run

    headers, records = read_run(runs)
    if not records:
        raise click.ClickException(f"{runs} holds no query records yet; run gridnav bench --out {runs} first")
    algorithms = list(dict.fromkeys(r["algorithm"] for r in records))
    if baseline is not None and baseline not in algorithms:
        raise click.BadParameter(f"{baseline!r} is not among the records' algorithms {', '.join(algorithms)}",
                                 param_hint="--baseline")
    files = {}
    if out is not None:
        if out.exists() and not out.is_dir():
            raise click.BadParameter(f"{str(out)!r} is a file; give a folder", param_hint="--out")
        output_folder(out)  # created now; removed again if the command fails before writing into it
        files = reserve_outputs({f"--out {name}": out / name for name in report_files(records)}, [runs])
    rows = summarize(records, baseline)
    if as_json:
        click.echo(json.dumps([{k: (None if isinstance(v, float) and v != v else v) for k, v in r.items()}
                               for r in rows]))
    else:
        click.echo(format_summary(rows))
    if out is not None:
        written = write_report(headers, records, out, baseline, source=str(runs),
                               outputs={what[len("--out "):]: output for what, output in files.items()})
        if not as_json:  # as plan and field: no lines besides the JSON
            for name in written:
                click.echo(f"wrote       {out / name}")
    return EXIT_OK

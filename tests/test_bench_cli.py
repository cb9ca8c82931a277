"""``gridnav bench``, ``gridnav bench-report`` and ``gridnav plan --scen``: output, files, exit codes."""

from __future__ import annotations

import json
import statistics

import pytest

from gridnav.experiments.benchmark.records import read_run
from gridnav.registry import AlgorithmSpec, register_algorithm, unregister_algorithm

from conftest import require_shared_data, run_cli
from test_bench_runner import write_scenario_set


@pytest.fixture
def scenario_set(tmp_path):
    folder = tmp_path / "set"
    folder.mkdir()
    write_scenario_set(folder, queries=20)
    return folder


def test_bench_writes_records_gppc_csv_and_prints_a_summary(scenario_set, tmp_path, capsys):
    out, csv = tmp_path / "runs.jsonl", tmp_path / "result.csv"
    code, stdout, stderr = run_cli(["bench", scenario_set, "--algorithm", "astar,greedy", "--out", out,
                                    "--gppc-csv", csv, "--chunk-size", "9"], capsys)
    assert code == 0, stderr
    assert stderr == ""                                   # no progress bar when stderr is not a terminal
    lines = stdout.splitlines()
    assert lines[0].split()[:5] == ["map", "algorithm", "queries", "solved", "optimal"]
    assert [line.split()[:4] for line in lines[1:7]] == [
        ["random-0", "astar", "20", "20"], ["random-0", "greedy", "20", "20"], ["random-1", "astar", "20", "20"],
        ["random-1", "greedy", "20", "20"], ["(all)", "astar", "40", "40"], ["(all)", "greedy", "40", "40"]]
    assert lines[7].startswith("80 queries (80 planned now, 0 already recorded): ")
    assert "0 broken promises" in lines[7]
    assert lines[8:] == [f"records: {out}", f"wrote       {tmp_path / 'result-astar.csv'}",
                         f"wrote       {tmp_path / 'result-greedy.csv'}"]
    headers, records = read_run(out)
    assert len(records) == 80 and headers[0]["chunk_size"] == 9
    # run again: everything is recorded already
    code, stdout, _ = run_cli(["bench", scenario_set, "--algorithm", "astar,greedy", "--out", out], capsys)
    assert code == 0 and "80 queries (0 planned now, 80 already recorded)" in stdout


def test_bench_shows_progress_when_asked(scenario_set, capsys):
    code, _, stderr = run_cli(["bench", scenario_set, "--progress", "--sample", "3"], capsys)
    assert code == 0 and "query" in stderr and "6/6" in stderr


def test_bench_reports_a_refused_algorithm_and_runs_the_others(scenario_set, capsys):
    register_algorithm(AlgorithmSpec("eight_only", "A* on 8 neighbours only",
                                     reference="gridnav.search.best_first:AStar", neighborhoods=(8,)))
    try:
        code, stdout, stderr = run_cli(["bench", scenario_set, "--algorithm", "eight_only,astar",
                                        "--neighborhood", "4"], capsys)
    finally:
        unregister_algorithm("eight_only")
    assert code == 0
    assert stderr == "gridnav: bench: skipping eight_only: algorithm 'eight_only' supports neighborhood 8 only, got 4\n"
    assert "eight_only" not in stdout and "40 valid" in stdout


@pytest.mark.parametrize("argv, message", [
    (["--algorithm", "astar,astra"], "unknown algorithm 'astra'; valid values: astar, dijkstra"),
    (["--dask", "nowhere"], "'nowhere' is neither 'local' nor a scheduler address"),
    (["--baseline", "bfs"], "'bfs' is not among --algorithm astar"),
    (["--workers", "0"], "--workers"),
    (["--out", "missing-dir/runs.jsonl"], "does not exist; create it first"),
    (["--heuristic", "manhatan"], "--heuristic"),
])
def test_bench_bad_options_are_one_line_errors(scenario_set, capsys, argv, message, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, stdout, stderr = run_cli(["bench", scenario_set, *argv], capsys)
    assert code == 2 and stdout == ""
    assert stderr.count("\n") == 1 and stderr.startswith("gridnav: error: ") and message in stderr, stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["set"]


def test_bench_on_a_malformed_scenario_file_writes_nothing(scenario_set, tmp_path, capsys):
    scen = scenario_set / "random-1.map.scen"
    lines = scen.read_text().splitlines()
    lines[7] = lines[7].replace("\t", " ", 1).rsplit("\t", 1)[0]
    scen.write_text("\n".join(lines) + "\n")
    out, csv = tmp_path / "runs.jsonl", tmp_path / "result.csv"
    code, stdout, stderr = run_cli(["bench", scenario_set, "--out", out, "--gppc-csv", csv], capsys)
    assert code == 2 and stdout == ""
    assert stderr == f"gridnav: error: {scen}:8: expected 9 fields (bucket map width height start_x start_y goal_x " \
                     "goal_y length), found 8\n"
    assert not out.exists() and not csv.exists()


@pytest.mark.parametrize("name, rule", [
    ("../../../../../../../../etc/passwd", "is not a map file name"),
    ("../../secret.map", "leads out of the maps folder and the scenario's folder"),
    ("fifo.map", "is a FIFO (named pipe), not a regular file"),
])
def test_bench_refuses_a_map_path_of_a_scenario_by_its_rule_without_reading_it(tmp_path, capsys, name, rule):
    import os

    maps = tmp_path / "scen" / "maps"
    maps.mkdir(parents=True)
    (tmp_path / "secret.map").write_text("type octile\nheight 1\nwidth 6\nmap\nSECRET\n")  # beside, not below
    os.mkfifo(maps / "fifo.map")
    scen = tmp_path / "scen" / "s.scen"
    scen.write_text(f"version 1\n0\t{name}\t6\t1\t0\t0\t1\t0\t1\n")
    out = tmp_path / "runs.jsonl"
    code, stdout, stderr = run_cli(["bench", scen, "--maps", maps, "--out", out], capsys)
    assert code == 2 and stdout == "" and stderr.count("\n") == 1, stderr
    assert stderr.startswith(f"gridnav: error: {scen}:2: map {name!r} refused: ") and rule in stderr, stderr
    assert "SECRET" not in stderr and "root:" not in stderr and "Traceback" not in stderr
    assert not out.exists()


def test_an_unwritable_gppc_csv_fails_before_anything_is_planned(scenario_set, tmp_path, capsys):
    import os

    out, csv = tmp_path / "runs.jsonl", tmp_path / "result.csv"
    os.mkfifo(csv)  # nobody reads it
    code, stdout, stderr = run_cli(["bench", scenario_set, "--out", out, "--gppc-csv", csv], capsys)
    assert code == 2 and stdout == "" and stderr.count("\n") == 1
    assert "is a FIFO that no process is reading" in stderr
    assert not out.exists()  # refused before the first query, not after the whole run
    code, stdout, stderr = run_cli(["bench", scenario_set, "--out", out, "--gppc-csv", out], capsys)
    assert code == 2 and "name the same file" in stderr and stderr.count("\n") == 1
    assert not out.exists()  # the records were not written, then overwritten by the csv
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result.csv", "set"]  # no temporary file left


def test_bench_report_out_is_reserved_before_anything_is_written(scenario_set, tmp_path, capsys, monkeypatch):
    import os

    import gridnav.experiments.benchmark.report as report_module
    from gridnav.errors import InvalidRequestError

    out = tmp_path / "runs.jsonl"
    assert run_cli(["bench", scenario_set, "--algorithm", "astar,greedy", "--out", out], capsys)[0] == 0
    report = tmp_path / "report"
    report.mkdir()
    os.mkfifo(report / "report.md")  # the last file the report writes cannot be written
    code, stdout, stderr = run_cli(["bench-report", out, "--out", report], capsys)
    assert code == 2 and stdout == "" and stderr.count("\n") == 1 and "report.md" in stderr
    assert sorted(p.name for p in report.iterdir()) == ["report.md"]  # no figure, no summary.json before it

    def broken(records):
        raise InvalidRequestError("drawing failed")

    monkeypatch.setattr(report_module, "plot_time_vs_length", broken)
    fresh = tmp_path / "new" / "report"
    code, stdout, stderr = run_cli(["bench-report", out, "--out", fresh], capsys)
    assert code == 2 and "drawing failed" in stderr
    assert not (tmp_path / "new").exists()  # the folders made for the report are gone again


def test_bench_report_summarizes_and_draws(scenario_set, tmp_path, capsys):
    out = tmp_path / "runs.jsonl"
    assert run_cli(["bench", scenario_set, "--algorithm", "astar,greedy,bfs", "--out", out], capsys)[0] == 0
    code, stdout, stderr = run_cli(["bench-report", out, "--json", "--baseline", "greedy"], capsys)
    assert code == 0, stderr
    rows = json.loads(stdout)
    _, records = read_run(out)
    for row in rows:
        mine = [r for r in records if r["algorithm"] == row["algorithm"]
                and (row["map"] == "(all)" or r["map"].endswith(f"/{row['map']}.map"))]
        assert row["queries"] == len(mine) and row["solved"] == sum(r["status"] == "FOUND" for r in mine)
        assert row["optimal"] + row["suboptimal"] == row["queries"]
        assert row["median_ms"] == pytest.approx(1e3 * statistics.median(r["time_s"] for r in mine))
        assert row["expansions_per_s"] == pytest.approx(sum(r["expanded"] for r in mine) / sum(r["time_s"] for r in mine))
        base = {(r["scen"], r["index"]): r["time_s"] for r in records if r["algorithm"] == "greedy"}
        assert row["speedup"] == pytest.approx(sum(base[(r["scen"], r["index"])] for r in mine)
                                               / sum(r["time_s"] for r in mine))
    report = tmp_path / "report"
    code, stdout, stderr = run_cli(["bench-report", out, "--out", report], capsys)
    assert code == 0, stderr
    assert stdout.splitlines()[-4:] == [f"wrote       {report / name}" for name in (
        "time_vs_length.png", "suboptimality.png", "summary.json", "report.md")]
    text = (report / "report.md").read_text()
    assert "| map | algorithm | queries |" in text and "![" in text and "(all)" in text
    for png in ("time_vs_length.png", "suboptimality.png"):
        assert (report / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    summary = json.loads((report / "summary.json").read_text())
    assert len(summary["sessions"]) == 1 and len(summary["rows"]) == len(rows)


def test_bench_report_bad_files_are_one_line_errors(tmp_path, capsys):
    code, _, stderr = run_cli(["bench-report", tmp_path / "absent.jsonl"], capsys)
    assert code == 2 and "absent.jsonl" in stderr and stderr.count("\n") == 1
    broken = tmp_path / "broken.jsonl"
    broken.write_text('{"kind": "header", "schema": "gridnav.bench/1"}\n{"kind": "query"}\n')
    code, _, stderr = run_cli(["bench-report", broken], capsys)
    assert code == 2 and f"{broken}:2: query record without map, scen" in stderr
    # A query's identity: its index is a whole number (query_key read "1_0" as query 10, "x" raised ValueError).
    from gridnav import examples
    from gridnav.experiments.benchmark import run_benchmark

    run_benchmark([examples.path("arena.map.scen")], out=tmp_path / "one.jsonl", sample=1, progress=False)
    _, records = read_run(tmp_path / "one.jsonl")
    for index in ("1_0", "x", 1.5, True, -1, None):
        doctored = tmp_path / "doctored.jsonl"
        header = '{"kind": "header", "schema": "gridnav.bench/1"}\n'
        doctored.write_text(header + json.dumps({**records[0], "index": index}) + "\n")
        code, _, stderr = run_cli(["bench-report", doctored], capsys)
        assert code == 2 and f"{doctored}:2: query record whose index" in stderr and stderr.count("\n") == 1, stderr
    empty = tmp_path / "empty.jsonl"
    empty.write_text("")
    code, _, stderr = run_cli(["bench-report", empty], capsys)
    assert code == 2 and "holds no query records yet" in stderr


def test_plan_takes_a_query_of_a_scenario_file(capsys):
    folder = require_shared_data("movingai")
    scen = folder / "den312d.map.scen"
    fields = scen.read_text().splitlines()[1 + 200].split("\t")
    code, stdout, stderr = run_cli(["plan", folder / "den312d.map", "--scen", scen, "--index", "200", "--json"],
                                   capsys)
    assert code == 0, stderr
    result = json.loads(stdout)
    x0, y0, x1, y1 = (int(v) for v in fields[4:8])
    assert result["path"][0] == [y0, x0] and result["path"][-1] == [y1, x1]
    from gridnav import load_scenarios

    assert abs(result["length"] - float(fields[8])) <= load_scenarios(scen)[200].length_tolerance


@pytest.mark.parametrize("extra, message", [
    (["--index", "999"], "999: "),
    ([], "--scen FILE and --index N go together"),
    (["--index", "0", "--start", "1,1", "--goal", "2,2"], "leave out --start"),
])
def test_plan_scenario_errors(capsys, extra, message):
    folder = require_shared_data("movingai")
    code, _, stderr = run_cli(["plan", folder / "arena.map", "--scen", folder / "arena.map.scen", *extra], capsys)
    assert code == 2 and message in stderr and stderr.count("\n") == 1


def test_plan_refuses_a_scenario_of_another_map(capsys):
    folder = require_shared_data("movingai")
    code, _, stderr = run_cli(["plan", folder / "den312d.map", "--scen", folder / "arena.map.scen", "--index", "3"],
                              capsys)
    assert code == 2 and "is for a 49x49 map (maps/dao/arena.map)" in stderr


def test_plan_and_bench_read_shipped_scenarios_as_examples(tmp_path, capsys):
    from gridnav import examples, load_scenarios

    query = load_scenarios(examples.path("arena.map.scen"))[40]
    code, stdout, stderr = run_cli(["plan", "example:arena.map", "--scen", "example:arena.map.scen", "--index", "40",
                                    "--json"], capsys)
    assert code == 0, stderr
    result = json.loads(stdout)
    assert result["path"][0] == list(query.start) and result["path"][-1] == list(query.goal)
    assert abs(result["length"] - query.optimal_length) <= query.length_tolerance
    out = tmp_path / "runs.jsonl"
    code, stdout, stderr = run_cli(["bench", "example:arena.map.scen", "--algorithm", "jps", "--sample", "5",
                                    "--out", out], capsys)
    assert code == 0, stderr
    records = [json.loads(line) for line in out.read_text().splitlines()][1:]
    assert len(records) == 5 and {r["verdict"] for r in records} == {"optimal"}


def test_plan_refuses_to_write_over_its_scenario_file(tmp_path, capsys):
    folder = require_shared_data("movingai")
    scen = tmp_path / "queries.json"  # a suffix --out accepts: only the input rule can refuse it
    scen.write_bytes((folder / "arena.map.scen").read_bytes())
    before = scen.read_bytes()
    code, _, stderr = run_cli(["plan", folder / "arena.map", "--scen", scen, "--index", "3", "--out", tmp_path / "p.json"],
                              capsys)
    assert code == 0, stderr
    code, _, stderr = run_cli(["plan", folder / "arena.map", "--scen", scen, "--index", "3", "--out", scen], capsys)
    assert code == 2 and "is the input" in stderr and stderr.count("\n") == 1 and scen.read_bytes() == before


@pytest.mark.parametrize("option", ["--out", "--gppc-csv"])
@pytest.mark.parametrize("victim", ["arena.map.scen", "arena.map"])
def test_bench_refuses_to_write_over_its_inputs(tmp_path, capsys, monkeypatch, option, victim):
    folder = require_shared_data("movingai")
    for name in ("arena.map.scen", "arena.map"):
        (tmp_path / name).write_bytes((folder / name).read_bytes())
    monkeypatch.chdir(tmp_path)
    before = (tmp_path / victim).read_bytes()
    code, _, stderr = run_cli(["bench", "arena.map.scen", "--sample", "3", option, victim], capsys)
    assert code == 2 and f"is the input {victim!r}" in stderr and stderr.count("\n") == 1
    assert (tmp_path / victim).read_bytes() == before


def test_benchmarks_page_lists_every_record_field_and_its_example_runs(monkeypatch):
    import doctest
    import re

    from conftest import ROOT
    from gridnav.experiments.benchmark.records import HEADER_FIELDS, QUERY_FIELDS

    page = (ROOT / "docs" / "benchmarks.md").read_text()
    tables = re.findall(r"\| field \| meaning \|\n\|---\|---\|\n((?:\|.*\|\n)+)", page)
    assert len(tables) == 2
    for table, fields in zip(tables, (QUERY_FIELDS, HEADER_FIELDS)):
        assert [line.split("`")[1] for line in table.splitlines()] == list(fields)
    require_shared_data("movingai", "arena.map.scen")
    monkeypatch.chdir(ROOT)  # the page names the data where a checkout finds it
    from conftest import shared_data_dir

    text = page.replace("../shared/data", str(shared_data_dir()))
    parser = doctest.DocTestParser()
    test = parser.get_doctest(text, {}, "benchmarks.md", "docs/benchmarks.md", 0)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    runner.run(test)
    assert runner.failures == 0 and runner.tries >= 3

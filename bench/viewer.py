"""Web viewer benchmark: plan + trace round trip on a 512x512 Moving AI map, animation frame rate.

Part 1 starts ``gridnav view`` (uvicorn, 127.0.0.1) and times ``POST /api/plan``
over one kept-alive HTTP connection, from sending the request to holding the
decoded binary answer (path, metrics, the whole trace), for ``--queries``
scenarios of the longest bucket of a 512x512 Moving AI map (octile A*, the
default options). The peer is the library itself in this process:
``Planner.plan(..., trace=True)`` on the same query; the ratio says what the
web adds. The request's map encoding (packed bits, base64) is built once per
map, as the page does.

Part 2 opens the page in headless Chromium (Debian's chromium + chromedriver,
selenium), runs Dijkstra on a query that expands over 100,000 cells and plays
the trace at two speeds; the page counts animation frames and the time spent
in its own drawing per frame.

Results: ``bench/results/viewer.json`` and ``viewer.md``.
"""

from __future__ import annotations

import argparse
import base64
import http.client
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))

import gridnav  # noqa: E402
from gridnav.viewer import wire  # noqa: E402


def data_dir() -> Path:
    env = os.environ.get("GRIDNAV_DATA")
    return Path(env) if env else ROOT.parent / "shared" / "data"


def start_server(map_path: Path) -> tuple[subprocess.Popen, str, int]:
    proc = subprocess.Popen([sys.executable, "-m", "gridnav.cli", "view", str(map_path), "--no-browser", "--port", "0"],
                            stdout=subprocess.PIPE, text=True, cwd=ROOT)
    line = proc.stdout.readline()
    url = line.split()[3]
    host, port = url.split("//")[1].rstrip("/").split(":")
    return proc, host, int(port)


def round_trips(map_path: Path, queries: int) -> dict:
    grid = gridnav.load_map(map_path)
    scenarios = gridnav.load_scenarios(Path(str(map_path) + ".scen"))
    last = max(s.bucket for s in scenarios)
    chosen = [s for s in scenarios if s.bucket == last][:queries]
    planner = gridnav.Planner(grid)
    map_record = wire.encode_grid(grid)
    proc, host, port = start_server(map_path)
    rows = []
    try:
        conn = http.client.HTTPConnection(host, port, timeout=120)
        for warm in (True, False):
            for s in chosen[:1] if warm else chosen:
                body = json.dumps({"map": map_record, "start": list(s.start), "goal": list(s.goal), "trace": True})
                t0 = time.perf_counter()
                conn.request("POST", "/api/plan", body=body, headers={"Content-Type": "application/json"})
                answer = conn.getresponse().read()
                header, columns = wire.decode_plan(answer)
                elapsed = time.perf_counter() - t0
                planner.plan(s.start, s.goal, trace=True)  # warm
                t1 = time.perf_counter()
                local = planner.plan(s.start, s.goal, trace=True)
                local_s = time.perf_counter() - t1
                assert abs(header["result"]["length"] - s.optimal_length) <= s.length_tolerance
                assert header["events"] == len(local.trace)
                if not warm:
                    rows.append({"start": list(s.start), "goal": list(s.goal), "round_trip_ms": elapsed * 1e3,
                                 "server_ms": header["server_ms"], "library_ms": local_s * 1e3,
                                 "request_bytes": len(body), "answer_bytes": len(answer), "events": header["events"],
                                 "expanded": header["result"]["expanded"]})
        conn.close()
    finally:
        proc.terminate()
        proc.communicate(timeout=30)
    med = lambda key: statistics.median(r[key] for r in rows)  # noqa: E731
    return {"map": map_path.name, "bucket": last, "queries": len(rows), "rows": rows,
            "median_round_trip_ms": med("round_trip_ms"), "max_round_trip_ms": max(r["round_trip_ms"] for r in rows),
            "median_server_ms": med("server_ms"), "median_library_ms": med("library_ms"),
            "median_ratio_round_trip_to_library": statistics.median(r["round_trip_ms"] / r["library_ms"] for r in rows),
            "median_answer_bytes": med("answer_bytes"), "median_request_bytes": med("request_bytes"),
            "median_events": med("events"), "bytes_per_event": wire.BYTES_PER_EVENT}


def frame_rate(map_path: Path, start, goal, speeds) -> dict:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.support.ui import Select, WebDriverWait
    from selenium.webdriver.common.by import By

    proc, host, port = start_server(map_path)
    options = webdriver.ChromeOptions()
    options.binary_location = shutil.which("chromium")
    for arg in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=1400,900"):
        options.add_argument(arg)
    driver = webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=options)
    out = {"map": map_path.name, "start": list(start), "goal": list(goal), "algorithm": "dijkstra", "runs": []}
    try:
        driver.get(f"http://{host}:{port}/")
        WebDriverWait(driver, 120).until(lambda d: d.execute_script("return document.body.dataset.ready === '1'"))
        driver.execute_script("window.gridnavViewer.start = arguments[0]; window.gridnavViewer.goal = arguments[1];",
                              list(start), list(goal))
        Select(driver.find_element(By.CSS_SELECTOR, "#config-a [name=algorithm]")).select_by_value("dijkstra")
        for value in speeds:
            driver.execute_script("const s = document.getElementById('speed'); s.value = arguments[0];"
                                  "s.dispatchEvent(new Event('input'));", value)
            runs = driver.execute_script("return window.gridnavViewer.runs")
            driver.find_element(By.ID, "run").click()
            WebDriverWait(driver, 600).until(lambda d: d.execute_script(
                f"const v = window.gridnavViewer; return v.runs > {runs} && !v.playing"))
            stats = driver.execute_script("return window.gridnavViewer.stats")
            expansions = driver.execute_script("return window.gridnavViewer.panels[0].header.expansions")
            per_frame = driver.execute_script("return document.getElementById('speed-value').textContent")
            out["runs"].append({"expansions": expansions, "expansions_per_frame": int(per_frame),
                                "frames": stats["frames"], "fps": stats["fps"],
                                "page_work_ms_per_frame": stats["work_ms"] / max(1, stats["frames"] + 1)})
        out["browser"] = driver.capabilities.get("browserVersion")
    finally:
        driver.quit()
        proc.terminate()
        proc.communicate(timeout=30)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--map", default="AR0011SR.map", help="a 512x512 Moving AI map of the shared data")
    parser.add_argument("--queries", type=int, default=10)
    parser.add_argument("--speeds", type=int, nargs="+", default=[50, 70], help="slider values (10**(v/20) per frame)")
    args = parser.parse_args()
    map_path = data_dir() / "movingai" / args.map
    trips = round_trips(map_path, args.queries)
    grid = gridnav.load_map(map_path)
    scenario = max(gridnav.load_scenarios(Path(str(map_path) + ".scen")), key=lambda s: s.optimal_length)
    fps = frame_rate(map_path, scenario.start, scenario.goal, args.speeds)
    record = {"round_trip": trips, "animation": fps, "host": platform.node(), "cpus": os.cpu_count(),
              "load_average": os.getloadavg(), "python": platform.python_version(), "numpy": np.__version__,
              "grid": list(grid.shape), "when": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    results = ROOT / "bench" / "results"
    results.mkdir(exist_ok=True)
    (results / "viewer.json").write_text(json.dumps(record, indent=2) + "\n")
    t = trips
    lines = [
        "# Web viewer",
        "",
        f"`python bench/viewer.py` on {record['when']}, load average {', '.join(f'{x:.2f}' for x in record['load_average'])}, "
        f"{record['cpus']} CPUs.",
        "",
        f"## Plan + trace round trip, {t['map']} (512x512), bucket {t['bucket']}, {t['queries']} queries",
        "",
        "| median round trip | slowest | median server time | library alone (plan + trace) | ratio | answer size | events |",
        "| --- | --- | --- | --- | --- | --- | --- |",
        f"| {t['median_round_trip_ms']:.1f} ms | {t['max_round_trip_ms']:.1f} ms | {t['median_server_ms']:.1f} ms | "
        f"{t['median_library_ms']:.1f} ms | {t['median_ratio_round_trip_to_library']:.2f}x | "
        f"{t['median_answer_bytes'] / 1e6:.2f} MB ({t['bytes_per_event']} B/event) | {t['median_events']:.0f} |",
        "",
        f"Request body (the map as packed bits in base64): {t['median_request_bytes'] / 1e3:.1f} kB.",
        "",
        f"## Animation in headless Chromium {fps.get('browser', '')}: Dijkstra, {fps['map']}",
        "",
        "| expansions | expansions per frame | frames | frames per second | page work per frame |",
        "| --- | --- | --- | --- | --- |",
    ]
    for r in fps["runs"]:
        lines.append(f"| {r['expansions']} | {r['expansions_per_frame']} | {r['frames']} | {r['fps']:.1f} | "
                     f"{r['page_work_ms_per_frame']:.2f} ms |")
    (results / "viewer.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()

"""The viewer's server through Starlette's test client: what it offers, plans, refuses."""

from __future__ import annotations

import base64
import json
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("starlette", reason="the viewer extra (pip install gridnav[viewer]) is not installed")
pytest.importorskip("httpx2", reason="Starlette's test client needs httpx2 (the test extra installs it)")

from starlette.testclient import TestClient  # noqa: E402

import gridnav  # noqa: E402
from gridnav.options import OPTIONS  # noqa: E402
from gridnav.registry import ALGORITHMS, register_algorithm, unregister_algorithm  # noqa: E402
from gridnav.viewer import wire  # noqa: E402
from gridnav.viewer.app import Limits, create_app  # noqa: E402

from conftest import require_shared_data, run_cli  # noqa: E402


def maze(seed: int = 3, shape=(40, 50), density: float = 0.2) -> gridnav.Grid:
    rng = np.random.default_rng(seed)
    blocked = rng.random(shape) < density
    blocked[0, 0] = blocked[-1, -1] = False
    return gridnav.Grid(blocked)


@pytest.fixture
def client():
    grid = maze()
    with TestClient(create_app(grid, name="maze.map", start=(0, 0), goal=(39, 49),
                               options={"heuristic": "euclidean"})) as c:
        yield c


def plan_body(grid, start, goal, **options):
    return {"map": wire.encode_grid(grid), "start": list(start), "goal": list(goal), "options": options, "trace": True}


def post_plan(client, body):
    response = client.post("/api/plan", content=json.dumps(body))
    assert response.status_code == 200, response.text
    assert response.headers["content-type"] == "application/octet-stream"
    return wire.decode_plan(response.content)


def error_of(response, status):
    assert response.status_code == status, response.text
    reason = response.json()["error"]
    assert "\n" not in reason and "Traceback" not in reason
    return reason


# ------------------------------------------------------------------ what it offers
def test_options_are_the_registry_and_the_option_table(client):
    described = client.get("/api/options").json()
    # The page plans between cells: the algorithms over cells, and the options of the families they read
    # (not a vehicle's: planning over poses is not on the page).
    offered = [name for name, spec in ALGORITHMS.items() if "cells" in spec.spaces]
    families = {"search"} | {f for name in offered for f in ALGORITHMS[name].reads}
    assert [o["name"] for o in described["options"]] == [n for n, o in OPTIONS.items() if o.family in families]
    assert list(described["algorithms"]) == offered and "hybrid_astar" not in offered
    assert "vehicle" not in [o["name"] for o in described["options"]]
    for name in offered:
        spec = ALGORITHMS[name]
        entry = described["algorithms"][name]
        assert entry["neighborhoods"] == list(spec.neighborhoods)
        assert entry["corner_rules"] == list(spec.corner_rules)
        assert entry["uses_heuristic"] is spec.uses_heuristic and entry["uses_weight"] is spec.uses_weight
    heuristic = next(o for o in described["options"] if o["name"] == "heuristic")
    assert "octile" in heuristic["choices"] and "complex_diagonal" not in heuristic["choices"]  # an alias


def test_a_newly_registered_algorithm_is_offered_without_touching_the_page(client):
    spec = replace(ALGORITHMS["astar"], name="astar_uniform_test", summary="A* on uniform grids (test)",
                   cell_costs=False, neighborhoods=(8,))
    register_algorithm(spec)
    try:
        described = client.get("/api/options").json()
        assert described["algorithms"]["astar_uniform_test"]["cell_costs"] is False
        algorithm = next(o for o in described["options"] if o["name"] == "algorithm")
        assert "astar_uniform_test" in algorithm["choices"]
        # and the server refuses what the spec does not support, saying why
        costs = np.ones((5, 5))
        costs[2, 2] = 3.0
        grid = gridnav.Grid(np.zeros((5, 5), dtype=bool), cost=costs)
        reason = error_of(client.post("/api/plan", json=plan_body(grid, (0, 0), (4, 4), algorithm="astar_uniform_test")), 400)
        assert "uniform-cost grids only" in reason
        reason = error_of(client.post("/api/plan", json=plan_body(maze(), (0, 0), (39, 49), algorithm="astar_uniform_test",
                                                                  neighborhood=4)), 400)
        assert "supports neighborhood 8 only" in reason
    finally:
        unregister_algorithm("astar_uniform_test")
    assert "astar_uniform_test" not in client.get("/api/options").json()["algorithms"]


def test_the_opened_map_and_presets_are_served(client):
    record = client.get("/api/map").json()
    grid = wire.decode_grid(record)
    np.testing.assert_array_equal(grid.blocked, maze().blocked)
    assert record["name"] == "maze.map" and record["start"] == [0, 0] and record["goal"] == [39, 49]
    assert record["preset"] == {"heuristic": "euclidean"}


def test_no_map_opened_is_no_content_not_an_error():
    """The page starts on an empty map of its own; a 404 would be logged as a failed request."""
    with TestClient(create_app()) as c:
        answer = c.get("/api/map")
        assert answer.status_code == 204 and answer.content == b""


def test_the_page_and_its_modules_are_served_from_the_package(client):
    page = client.get("/")
    assert page.status_code == 200 and 'src="static/app.js"' in page.text
    for module in ("app.js", "wire.js", "render.js", "viewer.css"):
        assert client.get(f"/static/{module}").status_code == 200
    assert "http" not in page.text.split("<body>")[1]  # nothing from the network


# ------------------------------------------------------------------ planning
def test_plan_matches_the_library_and_the_trace_is_exact(client):
    grid = maze()
    header, columns = post_plan(client, plan_body(grid, (0, 0), (39, 49), heuristic="manhattan", neighborhood=4))
    assert header["result"]["status"] == "FOUND"
    expected = gridnav.plan(grid, (0, 0), (39, 49), heuristic="manhattan", neighborhood=4, trace=True)
    timings = {k: header["result"][k] for k in ("time_s", "setup_s", "backend")}
    assert header["result"] == json.loads(json.dumps(expected.to_dict())) | timings
    assert timings["setup_s"] >= 0 and (header["setup_detail"] != "") == (timings["setup_s"] > 0)
    again, _ = post_plan(client, plan_body(grid, (0, 0), (39, 49), heuristic="manhattan", neighborhood=4))
    assert again["result"]["setup_s"] == 0.0 and again["setup_detail"] == ""  # paid once, by the first run
    trace = expected.trace
    assert header["events"] == len(trace) and header["expansions"] == len(trace.order)
    np.testing.assert_array_equal(columns["kind"], trace.kind)
    np.testing.assert_array_equal(columns["cell"], trace.cell[:, 0] * grid.cols + trace.cell[:, 1])
    parent = np.where(trace.parent[:, 0] < 0, -1, trace.parent[:, 0] * grid.cols + trace.parent[:, 1])
    np.testing.assert_array_equal(columns["parent"], parent)
    for name in ("g", "h", "f"):
        np.testing.assert_array_equal(columns[name], getattr(trace, name).astype(np.float32))
    assert header["options"]["heuristic"] == "manhattan" and header["options"]["neighborhood"] == 4
    assert len(wire.encode_plan(expected, grid.shape)) - 8 < wire.plan_size(len(trace)) + 4096  # no per-event JSON


def test_plan_matches_the_published_optimal_length_on_a_moving_ai_map():
    folder = require_shared_data("movingai")
    grid = gridnav.load_map(folder / "Berlin_1_256.map")
    scenario = gridnav.load_scenarios(folder / "Berlin_1_256.map.scen")[-1]
    with TestClient(create_app(grid)) as c:
        header, columns = post_plan(c, plan_body(grid, scenario.start, scenario.goal))
    assert header["result"]["status"] == "FOUND"
    assert header["result"]["length"] == pytest.approx(scenario.optimal_length, abs=scenario.length_tolerance)
    assert header["result"]["path"][0] == list(scenario.start) and header["result"]["path"][-1] == list(scenario.goal)
    assert columns["kind"].sum() > 0


def test_cell_costs_travel_and_count(client):
    rng = np.random.default_rng(5)
    grid = gridnav.Grid(rng.random((20, 30)) < 0.2, cost=rng.uniform(1, 6, (20, 30)).astype(np.float32))
    start, goal = (0, 0), (19, 29)
    grid = grid.with_blocked(np.where(np.isin(np.arange(600).reshape(20, 30), [0, 599]), False, grid.blocked))
    header, _ = post_plan(client, plan_body(grid, start, goal, algorithm="dijkstra"))
    expected = gridnav.plan(grid, start, goal, algorithm="dijkstra")
    assert header["result"]["cost"] == expected.cost and header["result"]["path"] == expected.path.tolist()


def test_no_path_is_an_answer_not_an_error(client):
    blocked = np.zeros((5, 5), dtype=bool)
    blocked[:, 2] = True
    header, _ = post_plan(client, plan_body(gridnav.Grid(blocked), (0, 0), (0, 4)))
    assert header["result"]["status"] == "NO_PATH" and header["result"]["length"] is None


def test_a_trace_over_the_limit_is_not_sent_and_the_page_is_told():
    grid = maze()
    with TestClient(create_app(grid, limits=Limits(max_trace_events=10))) as c:
        header, columns = post_plan(c, plan_body(grid, (0, 0), (39, 49)))
    assert header["result"]["status"] == "FOUND" and columns == {} and header["events"] == 0
    assert "more than the limit of 10" in header["notes"][0]


# ------------------------------------------------------------------ refusing
@pytest.mark.parametrize("change, words", [
    (lambda b: b.update(options={"heuristic": "manhatan"}), "unknown heuristic 'manhatan'"),
    (lambda b: b.update(options={"colour": "red"}), "unknown option 'colour'"),
    (lambda b: b.update(options={"weight": 0.5}), "weight must be a finite number >= 1"),
    (lambda b: b.update(options=[1]), "options must be a JSON object"),
    (lambda b: b.update(start=[99, 0]), "start (99, 0) is outside the 40x50 grid"),
    (lambda b: b.update(goal=[1.5, 2]), "goal must be [row, col] of whole numbers"),
    (lambda b: b.update(trace="yes"), "trace must be true or false"),
    (lambda b: b.update(extra=1), "unknown request field 'extra'"),
    (lambda b: b["map"].update(blocked="not base64!"), "map 'blocked' is not valid base64"),
    (lambda b: b["map"].update(shape=[41, 50]), "map 'blocked' has 250 bytes, expected 257"),
    (lambda b: b["map"].update(shape=[0, 50]), "map 'shape' must be [rows, cols]"),
    (lambda b: b["map"].update(cost=base64.b64encode(b"1234").decode()), "map 'cost' has 4 bytes"),
    (lambda b: b["map"].update(origin=["a", 1]), "map 'origin' must be [x, y]"),
    (lambda b: b.update(map=[]), "the map must be a JSON object"),
])
def test_bad_plan_requests_get_a_400_with_one_line_and_the_server_keeps_serving(client, change, words):
    body = plan_body(maze(), (0, 0), (39, 49))
    change(body)
    assert words in error_of(client.post("/api/plan", json=body), 400)
    assert client.post("/api/plan", json=plan_body(maze(), (0, 0), (39, 49))).status_code == 200


def test_bodies_that_are_not_json_objects_are_refused(client):
    assert "not JSON" in error_of(client.post("/api/plan", content=b"{nope"), 400)
    assert "must be a JSON object" in error_of(client.post("/api/plan", content=b"[1, 2]"), 400)


def test_size_limits_refuse_big_maps_and_big_requests():
    small = Limits(max_cells=100, max_request_bytes=2000, max_upload_bytes=50)
    with TestClient(create_app(limits=small)) as c:
        reason = error_of(c.post("/api/plan", json=plan_body(gridnav.Grid(np.zeros((20, 20), dtype=bool)), (0, 0), (1, 1))), 400)
        assert "larger than the limit of 100 cells" in reason
        assert "more than the limit of 2000" in error_of(c.post("/api/plan", content=b" " * 3000), 413)
        assert "limit of 50" in error_of(c.post("/api/map?name=a.map", content=b"." * 60), 413)
        text = "type octile\nheight 11\nwidth 10\nmap\n" + ("." * 10 + "\n") * 11
        assert len(text) > 50
    with TestClient(create_app(limits=Limits(max_cells=100))) as c:
        assert "larger than the limit of 100 cells" in error_of(c.post("/api/map?name=a.map", content=text.encode()), 413)


# ------------------------------------------------------------------ uploads
def test_an_uploaded_map_is_read_from_its_bytes(client, tmp_path):
    path = require_shared_data("movingai", "arena.map")
    data = path.read_bytes()
    record = client.post("/api/map?name=arena.map", content=data).json()
    np.testing.assert_array_equal(wire.decode_grid(record).blocked, gridnav.load_map(path).blocked)
    assert record["name"] == "arena.map"
    image = tmp_path / "room.png"
    from PIL import Image

    pixels = np.full((6, 9), 255, dtype=np.uint8)
    pixels[2, 3] = 0
    Image.fromarray(pixels).save(image)
    record = client.post("/api/map?name=room.png", content=image.read_bytes()).json()
    np.testing.assert_array_equal(wire.decode_grid(record).blocked, gridnav.load_map(image).blocked)


def test_an_upload_name_is_only_a_format_never_a_path(client, tmp_path):
    secret = tmp_path / "secret.map"
    secret.write_text("type octile\nheight 1\nwidth 3\nmap\n@@@\n")
    body = b"type octile\nheight 1\nwidth 2\nmap\n..\n"
    record = client.post(f"/api/map?name={secret}", content=body).json()  # the bytes, not the named file
    assert record["shape"] == [1, 2] and record["name"] == "secret.map"
    record = client.post("/api/map?name=../../../x.map", content=body).json()
    assert record["shape"] == [1, 2] and record["name"] == "x.map"
    assert "upload the two files together" in error_of(client.post("/api/map?name=m.yaml", content=b"image: /etc/passwd\n"), 415)
    assert "cannot read a map named 'passwd'" in error_of(client.post("/api/map?name=/etc/passwd", content=b"x"), 415)


def files_body(*files):
    return {"files": [{"name": name, "data": base64.b64encode(data).decode()} for name, data in files]}


def test_a_map_server_yaml_uploads_with_its_image_and_names_stay_names(client):
    folder = require_shared_data("ros", "turtlebot3_world")
    yaml_text = (folder / "map.yaml").read_text()
    image_name = next(line.split(":", 1)[1].strip() for line in yaml_text.splitlines() if line.startswith("image:"))
    image = (folder / image_name).read_bytes()
    answer = client.post("/api/map/files", json=files_body(("map.yaml", yaml_text.encode()), (image_name, image)))
    assert answer.status_code == 200, answer.text
    expected = gridnav.load_map(folder / "map.yaml")
    grid = wire.decode_grid(answer.json())
    np.testing.assert_array_equal(grid.blocked, expected.blocked)
    assert grid.resolution == expected.resolution and grid.origin == expected.origin
    assert answer.json()["name"] == "map.yaml" and expected.unknown.any()
    np.testing.assert_array_equal(wire.decode_mask(answer.json()["unknown"], grid.shape), expected.unknown)
    for named in ("/etc/passwd", "../" + image_name, "sub/" + image_name, ".."):
        doctored = yaml_text.replace(f"image: {image_name}", f"image: {named}").encode()
        reason = error_of(client.post("/api/map/files", json=files_body(("map.yaml", doctored), (image_name, image))), 400)
        assert "bare file name" in reason, named
    reason = error_of(client.post("/api/map/files", json=files_body(("map.yaml", yaml_text.encode()), ("other.pgm", image))), 400)
    assert f"names its image {image_name!r}, but the other file is 'other.pgm'" in reason
    three = files_body(("map.yaml", b"x"), ("a.pgm", b"x"), ("b.pgm", b"x"))
    assert "together with its image" in error_of(client.post("/api/map/files", json=three), 400)
    assert "not valid base64" in error_of(client.post("/api/map/files", json={"files": [{"name": "a.map", "data": "%%"}]}), 400)
    assert "files must be a list" in error_of(client.post("/api/map/files", json={"files": "a.map"}), 400)
    one = client.post("/api/map/files", json=files_body(("a.map", b"type octile\nheight 1\nwidth 2\nmap\n..\n")))
    assert one.status_code == 200 and one.json()["shape"] == [1, 2]


def test_a_malformed_upload_names_the_upload_not_the_temporary_file(client):
    reason = error_of(client.post("/api/map?name=bad.map", content=b"type octile\nheight x\n"), 400)
    assert reason.startswith("bad.map:") and "gridnav-upload" not in reason


def test_static_files_stay_inside_the_package(client):
    for url in ("/static/../app.py", "/static/%2e%2e/app.py", "/static/..%2fapp.py", "/static//etc/passwd"):
        assert client.get(url).status_code == 404, url


# ------------------------------------------------------------------ command line
def test_view_html_writes_one_self_contained_page(tmp_path, capsys):
    out = tmp_path / "search.html"
    code, stdout, _ = run_cli(["view", "example:arena.map", "--start", "3,3", "--goal", "40,40", "--html", out,
                               "--algorithm", "dijkstra"], capsys)
    assert code == 0 and "wrote" in stdout
    page = out.read_text()
    assert "<script type=\"module\">" in page and "import " not in page.split("<script type=\"module\">")[1]
    assert 'src="' not in page and "href=\"static" not in page
    embedded = json.loads(page.split('id="gridnav-embedded">')[1].split("</script>")[0])
    header, columns = wire.decode_plan(base64.b64decode(embedded["plan"]))
    expected = gridnav.plan(gridnav.load_map(gridnav.examples.path("arena.map")), (3, 3), (40, 40),
                            algorithm="dijkstra", trace=True)
    assert header["result"]["length"] == expected.length and header["events"] == len(expected.trace)
    assert header["options"]["algorithm"] == "dijkstra"


@pytest.mark.parametrize("args, words", [
    (["--start", "3,3", "--html", "{out}"], "--html needs a MAP, --start R,C and --goal R,C"),
    (["--start", "3,3", "--goal", "4,4", "--html", "{tmp}/page.txt"], "must end in .html"),
    (["--start", "3,3", "--goal", "4,4", "--html", "{tmp}/no/page.html"], "does not exist"),
    (["--start", "300,3", "--goal", "4,4", "--html", "{out}"], "start (300, 3) is outside"),
    (["--start", "3,3", "--goal", "4,4", "--html", "{out}", "--weight", "0.5"], "0.5"),
])
def test_view_html_bad_input_is_one_line_and_no_file(tmp_path, capsys, args, words):
    out = tmp_path / "page.html"
    argv = ["view", "example:arena.map"] + [a.format(out=out, tmp=tmp_path) for a in args]
    code, _, err = run_cli(argv, capsys)
    assert code == 2 and words in err and len(err.strip().splitlines()) == 1
    assert not out.exists() and list(tmp_path.iterdir()) == []  # no temporary file left either


def test_view_html_never_writes_over_its_map_and_reads_maps_as_load_map_does(tmp_path, capsys):
    page = tmp_path / "arena.html"  # a Moving AI map is known by its header, whatever its name
    original = gridnav.examples.path("arena.map").read_bytes()
    page.write_bytes(original)
    code, _, err = run_cli(["view", page, "--start", "3,3", "--goal", "40,40", "--html", page], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and page.read_bytes() == original
    code, _, err = run_cli(["view", "example:no-such.map"], capsys)
    assert code == 2 and "gridnav examples" in err
    code, _, err = run_cli(["view", tmp_path, "--no-browser"], capsys)
    assert code == 2 and "is a directory" in err


def test_view_refuses_presets_without_a_map_or_that_the_algorithm_does_not_support(capsys):
    code, _, err = run_cli(["view", "--no-browser", "--start", "1,1"], capsys)
    assert code == 2 and "apply to a MAP file" in err
    with pytest.raises(gridnav.InvalidRequestError, match="supports neighborhood 8 only"):
        spec = replace(ALGORITHMS["astar"], name="astar8_test", neighborhoods=(8,))
        register_algorithm(spec)
        try:
            create_app(maze(), options={"algorithm": "astar8_test", "neighborhood": 4})
        finally:
            unregister_algorithm("astar8_test")


def test_view_serves_on_a_free_local_port_and_warns_on_other_hosts(tmp_path):
    import urllib.error
    import urllib.request

    def status(url):
        try:
            with urllib.request.urlopen(url, timeout=30) as answer:
                return answer.status
        except urllib.error.HTTPError as err:
            return err.code

    for host, warned in (("127.0.0.1", False), ("127.0.0.2", True)):
        proc = subprocess.Popen([sys.executable, "-m", "gridnav.cli", "view", "--no-browser", "--host", host],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            line = proc.stdout.readline()
            assert line.startswith(f"gridnav viewer on http://{host}:"), line
            url = line.split()[3]
            assert status(url + "api/options") == 200
            assert status(url + "api/map") == 204  # no map was opened
        finally:
            proc.terminate()
            _, err = proc.communicate(timeout=30)
        assert ("WARNING: listening on 127.0.0.2" in err) is warned


def test_a_run_on_the_same_map_reuses_the_planner_and_an_edit_does_not():
    from gridnav.viewer.app import PlannerCache

    cache, limits = PlannerCache(2), Limits()
    grid = maze()
    record = wire.encode_grid(grid)
    first = cache.get(record, {}, limits)
    assert cache.get(dict(record), {}, limits) is first
    assert cache.get(record, {"heuristic": "manhattan"}, limits) is not first
    edited = grid.blocked.copy()
    edited[5, 5] = not edited[5, 5]
    other = cache.get(wire.encode_grid(gridnav.Grid(edited)), {}, limits)
    assert other is not first and other.grid.blocked[5, 5] == edited[5, 5]
    assert cache.get(record, {}, limits) is not first  # the oldest of three was let go


def test_a_robot_radius_plans_on_the_inflated_map_and_sends_the_inflated_cells(client):
    yaml_path = require_shared_data("ros", "turtlebot3_world", "map.yaml")
    grid = gridnav.load_map(yaml_path)
    start, goal = grid.world_to_cell(-2.0, -0.5), grid.world_to_cell(1.5, 0.5)
    body = plan_body(grid, start, goal) | {"robot_radius_m": 0.2}
    header, _ = post_plan(client, body)
    route = gridnav.plan_world(grid, (-2.0, -0.5), (1.5, 0.5), robot_radius_m=0.2)
    assert header["result"]["status"] == "FOUND" and header["result"]["path"] == route.result.path.tolist()
    inflated = gridnav.inflate(grid, 0.2).blocked
    np.testing.assert_array_equal(wire.decode_mask(header["inflated"], grid.shape), inflated & ~grid.blocked)
    assert header["robot_radius_m"] == 0.2
    near_wall = tuple(int(v) for v in np.argwhere(inflated & ~grid.blocked)[0])
    header, _ = post_plan(client, plan_body(grid, near_wall, goal) | {"robot_radius_m": 0.2})
    assert header["result"]["status"] == "START_BLOCKED"
    assert "resolution" in error_of(client.post("/api/plan", json=plan_body(maze(), (0, 0), (39, 49)) | {"robot_radius_m": 0.2}), 400)
    for radius in (-1, 10**400, True, "0.2"):  # 10**400 raised OverflowError (a 500)
        assert "robot_radius_m must be a number of metres >= 0" in error_of(
            client.post("/api/plan", json=body | {"robot_radius_m": radius}), 400)


def test_an_any_angle_plan_in_metres_keeps_the_radius_as_the_robot_layer_does(client):
    """The metre mode plans through WorldPlanner: Theta*'s segments keep the radius from every blocked centre."""
    grid = gridnav.load_map(gridnav.examples.path("turtlebot3_world/map.yaml"))
    start, goal = grid.world_to_cell(0.775, 0.475), grid.world_to_cell(1.175, -1.625)
    options = {"algorithm": "theta_star", "sight_clearance": 0}  # the page sends every option, at its default here
    header, _ = post_plan(client, plan_body(grid, start, goal, **options) | {"robot_radius_m": 0.25})
    route = gridnav.plan_world(grid, (0.775, 0.475), (1.175, -1.625), robot_radius_m=0.25, algorithm="theta_star")
    assert header["result"]["path"] == route.result.path.tolist()
    obstacles = np.argwhere(grid.blocked).astype(float)
    for a, b in zip(route.result.path[:-1].astype(float), route.result.path[1:].astype(float)):
        t = np.clip((obstacles - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
        gap = obstacles - (a + t[:, None] * (b - a))
        assert np.sqrt((gap * gap).sum(axis=1)).min() >= 0.25 / 0.05 * (1 - 1e-9)  # in cells
    refused = client.post("/api/plan", json=plan_body(grid, start, goal, algorithm="theta_star", sight_clearance=2)
                          | {"robot_radius_m": 0.25})
    assert "sight_clearance is set by the robot layer" in error_of(refused, 400)


def test_without_the_viewer_extra_the_error_says_what_to_install(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "starlette.applications", None)  # as if Starlette were not installed
    with pytest.raises(gridnav.MissingDependencyError, match=r"pip install gridnav\[viewer\]"):
        create_app()
    code, _, err = run_cli(["view", "--no-browser"], capsys)
    assert code == 2 and "pip install gridnav[viewer]" in err and len(err.strip().splitlines()) == 1
    monkeypatch.setitem(sys.modules, "uvicorn", None)
    from gridnav.viewer import bind_socket, serve

    with bind_socket("127.0.0.1", 0) as sock, pytest.raises(gridnav.MissingDependencyError, match="viewer"):
        serve(None, sock)


def test_an_uploaded_yaml_is_read_with_the_map_yaml_bounds(client):
    """A yaml nested 5000 deep raised RecursionError in the upload (a 500), before the map reader's bounds."""
    for text, fragment in ((b"[" * 5000 + b"]" * 5000, "nested more than"), (b"image: [\n", "not valid YAML")):
        reason = error_of(client.post("/api/map/files", json=files_body(("m.yaml", text), ("m.pgm", b"x"))), 400)
        assert reason.startswith("m.yaml") and fragment in reason, reason


def test_view_takes_the_robot_layers_metres_and_radius(tmp_path, capsys):
    """view had no --start-xy, --goal-xy or --robot-radius: a ROS map's page showed a point robot hugging walls."""
    from scipy.ndimage import distance_transform_edt

    page = tmp_path / "robot.html"
    code, stdout, err = run_cli(["view", "example:turtlebot3_world/map.yaml", "--start-xy", "-2,-0.5", "--goal-xy",
                                 "1.5,0.5", "--robot-radius", "0.2", "--html", page], capsys)
    assert code == 0, err
    embedded = json.loads(page.read_text().split('id="gridnav-embedded">')[1].split("</script>")[0])
    header, _ = wire.decode_plan(base64.b64decode(embedded["plan"]))
    # 384 x 384 cells of 0.05 m from (-10, -10): x -2 is col 160, y -0.5 is row 383 - 190
    assert header["start"] == [193, 160] and header["goal"] == [173, 230]  # and 1.5, 0.5: col 230, row 383 - 210
    assert header["robot_radius_m"] == 0.2 and header["inflated"]
    grid = gridnav.load_map(gridnav.examples.path("turtlebot3_world/map.yaml"))
    clearance = distance_transform_edt(~grid.blocked)  # cells, centre to the nearest blocked centre
    path = np.array(header["result"]["path"])
    assert header["result"]["status"] == "FOUND" and clearance[path[:, 0], path[:, 1]].min() >= 4 * (1 - 1e-9)
    code, _, err = run_cli(["view", "example:arena.map", "--start", "3,3", "--goal", "40,45", "--robot-radius", "1",
                            "--html", tmp_path / "cells.html"], capsys)
    assert code == 2 and "no resolution" in err and not (tmp_path / "cells.html").exists()
    with TestClient(create_app(grid, name="map.yaml", start=(193, 160), goal=(173, 230), robot_radius_m=0.2)) as c:
        assert c.get("/api/map").json()["robot_radius_m"] == 0.2  # the page's robot radius, preset

"""The viewer in a real headless Chromium, driven by selenium: one browser for the whole module.

Needs Debian's ``chromium`` and ``chromium-driver`` (``.ci/run`` installs them);
skipped with the reason when they are absent. Set ``GRIDNAV_VIEWER_SCREENSHOT``
to a file name to keep a screenshot of the page (the README's picture).
"""

from __future__ import annotations

import base64
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import gridnav
from conftest import require_shared_data

webdriver = pytest.importorskip("selenium.webdriver", reason="selenium is not installed (the test extra installs it)")
pytest.importorskip("uvicorn", reason="the viewer extra (pip install gridnav[viewer]) is not installed")

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
DRIVER = shutil.which("chromedriver")
if not (CHROMIUM and DRIVER):
    pytest.skip("headless Chromium is absent: apt-get install chromium chromium-driver to run the browser tests",
                allow_module_level=True)

from selenium.webdriver.common.action_chains import ActionChains  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402
from selenium.webdriver.support.ui import Select, WebDriverWait  # noqa: E402

MAP = "Berlin_1_256.map"


@pytest.fixture(scope="module")
def map_path():
    return require_shared_data("movingai", MAP)


@pytest.fixture(scope="module")
def server(map_path):
    proc = subprocess.Popen([sys.executable, "-m", "gridnav.cli", "view", str(map_path), "--no-browser", "--port", "0"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = proc.stdout.readline()
    if not line.startswith("gridnav viewer on "):
        proc.kill()
        pytest.fail(f"the viewer did not start: {line!r} {proc.stderr.read()}")
    yield line.split()[3]
    proc.terminate()
    proc.communicate(timeout=30)


@pytest.fixture(scope="module")
def browser():
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for arg in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=1400,900"):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})  # the console, for errors the page logs
    driver = webdriver.Chrome(service=Service(DRIVER), options=options)
    yield driver
    driver.quit()


@pytest.fixture
def page(browser, server):
    browser.get(server)
    wait_for(browser, "return document.body.dataset.ready === '1'")
    return browser


def wait_for(driver, script, timeout=120):
    WebDriverWait(driver, timeout).until(lambda d: d.execute_script(script))


def at_cell(driver, cell, panel=0):
    """Move the mouse to the centre of ``cell`` on a panel's canvas (an ActionChains)."""
    stage, x, y = driver.execute_script(
        "const v = window.gridnavViewer.panels[arguments[2]].view;"
        "const [x, y] = v.toScreen(arguments[0], arguments[1]);"
        "const box = v.stage.getBoundingClientRect();"
        "return [v.stage, x - box.width / 2, y - box.height / 2];", cell[0], cell[1], panel)
    return ActionChains(driver).move_to_element_with_offset(stage, int(round(x)), int(round(y)))


def click_cell(driver, cell, tool=None):
    if tool:
        driver.find_element(By.CSS_SELECTOR, f"[name=tool][value={tool}]").click()
    at_cell(driver, cell).click().perform()


def run_and_wait(driver):
    runs = driver.execute_script("return window.gridnavViewer.runs")
    driver.find_element(By.ID, "run").click()
    wait_for(driver, f"const v = window.gridnavViewer; return v.runs > {runs} && !v.playing")


def metric(driver, name, panel="a"):
    cell = driver.find_element(By.CSS_SELECTOR, f"#panel-{panel} .metrics [data-metric={name}]")
    return cell.get_attribute("data-value")


def page_grid(driver):
    rows, cols, blocked = driver.execute_script(
        "const m = window.gridnavViewer.map; return [m.rows, m.cols, Array.from(m.blocked)];")
    return gridnav.Grid(np.array(blocked, dtype=bool).reshape(rows, cols))


def free_cells(grid):
    """A start and a goal far apart in the largest free region (found with the library)."""
    scenario = gridnav.load_scenarios(require_shared_data("movingai", MAP + ".scen"))[-1]
    return scenario.start, scenario.goal


def set_ends(driver, start, goal):
    click_cell(driver, start, "start")
    click_cell(driver, goal, "goal")
    assert driver.execute_script("return window.gridnavViewer.start") == list(start)
    assert driver.execute_script("return window.gridnavViewer.goal") == list(goal)


def test_click_start_and_goal_run_and_the_length_is_the_librarys(page, map_path):
    grid = gridnav.load_map(map_path)
    start, goal = free_cells(grid)
    set_ends(page, start, goal)
    speed = page.find_element(By.ID, "speed")
    page.execute_script("arguments[0].value = 60; arguments[0].dispatchEvent(new Event('input'))", speed)
    run_and_wait(page)
    expected = gridnav.plan(grid, start, goal, trace=True)
    assert float(metric(page, "length")) == expected.length
    assert int(metric(page, "expanded")) == expected.expanded and int(metric(page, "visited")) == expected.visited
    assert int(metric(page, "trace")) == expected.expanded  # the animation played every expansion
    assert page.execute_script("return window.gridnavViewer.stats.frames") > 1
    # hovering a closed cell shows its g, h and f as the trace recorded them
    at_cell(page, goal).perform()
    info = page.find_element(By.ID, "hover-info").text
    g = float(np.float32(expected.trace.g_map[goal]))
    assert f"A: closed g {g:.3f}" in info, info
    if os.environ.get("GRIDNAV_VIEWER_SCREENSHOT"):
        page.save_screenshot(os.environ["GRIDNAV_VIEWER_SCREENSHOT"])


def test_paint_a_wall_and_the_path_changes(page, map_path):
    grid = gridnav.load_map(map_path)
    start, goal = free_cells(grid)
    set_ends(page, start, goal)
    page.find_element(By.ID, "animate").click()  # off: show the result at once
    run_and_wait(page)
    before = page.execute_script("return window.gridnavViewer.panels[0].header.result.path")
    a, b = before[len(before) // 2 - 3], before[len(before) // 2 + 3]
    page.find_element(By.CSS_SELECTOR, "[name=tool][value=wall]").click()
    at_cell(page, a).click_and_hold().perform()
    at_cell(page, b).release().perform()
    edited = page_grid(page)
    assert edited.blocked[a[0], a[1]] and edited.blocked[b[0], b[1]]
    assert edited.blocked.sum() > grid.blocked.sum()
    run_and_wait(page)
    after = page.execute_script("return window.gridnavViewer.panels[0].header.result.path")
    expected = gridnav.plan(edited, start, goal)
    assert after != before and after == expected.path.tolist()
    assert float(metric(page, "length")) == expected.length


def test_drag_the_goal_marker(page, map_path):
    grid = gridnav.load_map(map_path)
    start, goal = free_cells(grid)
    set_ends(page, start, goal)
    target = next((goal[0] + dr, goal[1] + dc) for dr in range(-6, 7) for dc in range(-6, 7)
                  if abs(dr) + abs(dc) > 3 and not grid.blocked[goal[0] + dr, goal[1] + dc])
    page.find_element(By.CSS_SELECTOR, "[name=tool][value=wall]").click()  # dragging a marker works with any tool
    at_cell(page, goal).click_and_hold().perform()
    at_cell(page, target).release().perform()
    assert page.execute_script("return window.gridnavViewer.goal") == list(target)
    assert page_grid(page).blocked.sum() == grid.blocked.sum()  # the drag painted nothing


def test_compare_two_algorithms_side_by_side(page, map_path):
    grid = gridnav.load_map(map_path)
    start, goal = free_cells(grid)
    set_ends(page, start, goal)
    page.find_element(By.ID, "compare").click()
    Select(page.find_element(By.CSS_SELECTOR, "#config-b [name=algorithm]")).select_by_value("dijkstra")
    assert not page.find_element(By.CSS_SELECTOR, "#config-b [name=heuristic]").is_enabled()  # dijkstra reads none
    assert "does not use heuristic" in page.find_element(By.CSS_SELECTOR, "#config-b .notes").text
    run_and_wait(page)
    astar = gridnav.plan(grid, start, goal)
    dijkstra = gridnav.plan(grid, start, goal, algorithm="dijkstra")
    assert int(metric(page, "expanded", "a")) == astar.expanded
    assert int(metric(page, "expanded", "b")) == dijkstra.expanded > astar.expanded
    assert float(metric(page, "length", "a")) == astar.length == dijkstra.length == float(metric(page, "length", "b"))


def test_upload_a_map_in_the_page(page):
    arena = require_shared_data("movingai", "arena.map")
    page.find_element(By.ID, "upload").send_keys(str(arena))
    wait_for(page, "return window.gridnavViewer.map.name === 'arena.map'")
    np.testing.assert_array_equal(page_grid(page).blocked, gridnav.load_map(arena).blocked)
    ros = require_shared_data("ros", "turtlebot3_world")
    image = next(p for p in ros.iterdir() if p.suffix in (".pgm", ".png"))
    page.find_element(By.ID, "upload").send_keys(f"{ros / 'map.yaml'}\n{image}")  # both files, one choice
    wait_for(page, "return window.gridnavViewer.map.name === 'map.yaml'")
    expected = gridnav.load_map(ros / "map.yaml")
    np.testing.assert_array_equal(page_grid(page).blocked, expected.blocked)
    assert page.execute_script("return window.gridnavViewer.map.resolution") == expected.resolution
    assert page.find_element(By.ID, "robot-radius").is_displayed()
    # A map that comes without a start and goal gets both on free cells: the hint says to drag them.
    ends = page.execute_script("const v = window.gridnavViewer; return [v.start, v.goal];")
    assert all(end is not None and not expected.blocked[tuple(end)] for end in ends) and ends[0] != ends[1], ends


def test_the_static_page_opens_offline_and_plays(browser, map_path, tmp_path):
    from gridnav.viewer import render_static_page

    grid = gridnav.load_map(map_path)
    start, goal = free_cells(grid)
    out = tmp_path / "search.html"
    out.write_text(render_static_page(grid, start, goal, name=MAP, heuristic="euclidean"))
    browser.set_network_conditions(offline=True, latency=0, download_throughput=0, upload_throughput=0)
    try:
        browser.get(out.as_uri())
        wait_for(browser, "return document.body.dataset.ready === '1'")
        expected = gridnav.plan(grid, start, goal, heuristic="euclidean", trace=True)
        for _ in range(3):
            browser.find_element(By.ID, "step").click()
        assert int(metric(browser, "trace")) == 3  # one expansion (and the cells it opened) per step
        first = tuple(int(v) for v in expected.trace.order[2])
        at_cell(browser, first).perform()
        assert "A: closed" in browser.find_element(By.ID, "hover-info").text
        browser.find_element(By.ID, "play").click()
        browser.find_element(By.ID, "pause").click()
        shown = int(metric(browser, "trace"))
        assert 3 <= shown <= expected.expanded
        assert "press Play" in browser.find_element(By.ID, "message").text
        browser.find_element(By.ID, "end").click()
        assert float(metric(browser, "length")) == expected.length
        assert int(metric(browser, "trace")) == expected.expanded
        message = browser.find_element(By.ID, "message").text  # it kept saying "press Play" after the end
        assert "press Play" not in message and "shown to its end" in message and "FOUND" in message
        assert browser.execute_script(
            "return performance.getEntriesByType('resource').filter(e => !e.name.startsWith('data:')).length") == 0
        assert not browser.find_element(By.ID, "run").is_displayed()  # no server: no planning controls
    finally:
        browser.delete_network_conditions()


def test_a_ros_map_in_metres_with_the_robot_radius_shown(browser):
    yaml_path = require_shared_data("ros", "turtlebot3_world", "map.yaml")
    grid = gridnav.load_map(yaml_path)
    start, goal = grid.world_to_cell(-2.0, -0.5), grid.world_to_cell(1.5, 0.5)
    proc = subprocess.Popen([sys.executable, "-m", "gridnav.cli", "view", str(yaml_path), "--no-browser", "--port", "0",
                             "--start", f"{start[0]},{start[1]}", "--goal", f"{goal[0]},{goal[1]}"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        browser.get(proc.stdout.readline().split()[3])
        wait_for(browser, "return document.body.dataset.ready === '1'")
        radius = browser.find_element(By.ID, "robot-radius")
        assert radius.is_displayed()  # only maps with a resolution offer it
        radius.send_keys("0.2")
        browser.find_element(By.ID, "animate").click()
        run_and_wait(browser)
        route = gridnav.plan_world(grid, (-2.0, -0.5), (1.5, 0.5), robot_radius_m=0.2)
        assert float(metric(browser, "length")) == route.result.length
        assert float(metric(browser, "length-m")) == route.result.length * grid.resolution
        x, y = grid.cell_to_world(*start)
        shown = browser.find_element(By.CSS_SELECTOR, "#panel-a [data-metric=start-m]").text
        assert shown == f"{x:.3f}, {y:.3f}", shown
        inflated = browser.execute_script("return window.gridnavViewer.panels[0].view.inflated.reduce((a, b) => a + b, 0)")
        assert inflated == int((gridnav.inflate(grid, 0.2).blocked & ~grid.blocked).sum()) > 0
        # the saved nav_msgs/Path: the library's own YAML of the same route
        import yaml

        header = browser.execute_script("return window.gridnavViewer.panels[0].header")
        saved = yaml.safe_load(browser.execute_script("return window.gridnavViewer.exports.pathYaml(arguments[0])", header))
        library = yaml.safe_load(route.to_text(".yaml"))
        assert saved["poses"] == library["poses"] and saved["status"] == library["status"]
        assert saved["length_m"] == pytest.approx(library["length_m"], rel=1e-12)  # length x resolution, or summed in m
    finally:
        proc.terminate()
        proc.communicate(timeout=30)


def test_started_without_a_map_the_page_says_so_and_logs_no_error(browser):
    proc = subprocess.Popen([sys.executable, "-m", "gridnav.cli", "view", "--no-browser", "--port", "0"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        browser.get_log("browser")  # what earlier tests left
        browser.get(proc.stdout.readline().split()[3])
        wait_for(browser, "return document.body.dataset.ready === '1'")
        assert browser.find_element(By.ID, "message").text.startswith("no map was opened: draw walls")
        assert browser.find_element(By.ID, "map-name").text == "untitled: 64 x 64"
        errors = [entry for entry in browser.get_log("browser") if entry["level"] in ("SEVERE", "WARNING")]
        assert errors == []  # a 404 for /api/map was logged as "Failed to load resource" here
    finally:
        proc.terminate()
        proc.communicate(timeout=30)


def test_paint_costs_and_the_saved_files_read_back(page, map_path, tmp_path):
    from gridnav.io.movingai import parse_movingai_map

    grid = gridnav.load_map(map_path)
    start, goal = free_cells(grid)
    set_ends(page, start, goal)
    page.find_element(By.ID, "animate").click()
    run_and_wait(page)
    path = page.execute_script("return window.gridnavViewer.panels[0].header.result.path")
    cost_box = page.find_element(By.ID, "cost-value")
    cost_box.clear()
    cost_box.send_keys("7.5")
    page.find_element(By.CSS_SELECTOR, "[name=tool][value=cost]").click()
    a, b = path[len(path) // 3], path[len(path) // 3 + 5]
    at_cell(page, a).click_and_hold().perform()
    at_cell(page, b).release().perform()
    rows, cols, cost = page.execute_script(
        "const m = window.gridnavViewer.map; return [m.rows, m.cols, Array.from(m.cost)];")
    cost = np.array(cost).reshape(rows, cols)
    assert cost[a[0], a[1]] == 7.5 and set(np.unique(cost)) == {1.0, 7.5}
    costed = gridnav.Grid(grid.blocked, cost=cost)
    algorithm = Select(page.find_element(By.CSS_SELECTOR, "#config-a [name=algorithm]"))
    offered = {o.get_attribute("value"): o.is_enabled() for o in algorithm.options}
    assert offered == {name: spec.cell_costs for name, spec in gridnav.ALGORITHMS.items()
                       if "cells" in spec.spaces}  # jps: uniform cost only; the page plans between cells
    algorithm.select_by_value("dijkstra")
    run_and_wait(page)
    expected = gridnav.plan(costed, start, goal, algorithm="dijkstra")
    assert float(metric(page, "cost")) == expected.cost and float(metric(page, "length")) == expected.length
    assert expected.cost > expected.length or expected.path.tolist() != path
    # what the save buttons write
    text = page.execute_script("return window.gridnavViewer.exports.mapText(window.gridnavViewer.map)")
    np.testing.assert_array_equal(parse_movingai_map(text.encode()).blocked, grid.blocked)
    png = page.execute_async_script(
        "const done = arguments[0]; window.gridnavViewer.exports.mapPng(window.gridnavViewer.map).then((blob) => {"
        "const reader = new FileReader(); reader.onload = () => done(reader.result.split(',')[1]);"
        "reader.readAsDataURL(blob); });")
    image = tmp_path / "saved.png"
    image.write_bytes(base64.b64decode(png))
    np.testing.assert_array_equal(gridnav.load_map(image).blocked, grid.blocked)
    header = page.execute_script("return window.gridnavViewer.panels[0].header")
    csv = page.execute_script("return window.gridnavViewer.exports.pathCsv(arguments[0])", header)
    assert csv.splitlines()[0] == "row,col" and [list(map(int, r.split(","))) for r in csv.splitlines()[1:]] == \
        expected.path.tolist()


def test_zoom_and_pan_keep_clicks_on_the_right_cell(page, map_path):
    from selenium.webdriver.common.actions.wheel_input import ScrollOrigin
    from selenium.webdriver.common.keys import Keys

    grid = gridnav.load_map(map_path)
    stage = page.find_element(By.CSS_SELECTOR, "#panel-a .stage")
    before = page.execute_script("return {...window.gridnavViewer.camera}")
    ActionChains(page).scroll_from_origin(ScrollOrigin.from_element(stage), 0, -400).perform()
    zoomed = page.execute_script("return {...window.gridnavViewer.camera}")
    assert zoomed["scale"] > before["scale"] * 1.5
    ActionChains(page).move_to_element(stage).key_down(Keys.SHIFT).click_and_hold().move_by_offset(-120, -80) \
        .release().key_up(Keys.SHIFT).perform()
    panned = page.execute_script("return {...window.gridnavViewer.camera}")
    assert (panned["x"] - zoomed["x"], panned["y"] - zoomed["y"]) == pytest.approx((-120, -80), abs=2)
    assert page_grid(page).blocked.sum() == grid.blocked.sum()  # a pan paints nothing
    visible = page.execute_script(
        "const v = window.gridnavViewer.panels[0].view; const box = v.stage.getBoundingClientRect();"
        "return v.toCell(box.left + box.width / 2, box.top + box.height / 2);")
    cell = next((visible[0] + d, visible[1] + d) for d in range(30) if not grid.blocked[visible[0] + d, visible[1] + d])
    click_cell(page, cell, "start")
    assert page.execute_script("return window.gridnavViewer.start") == list(cell)


PLUGIN_SERVER = """
import sys
from dataclasses import replace
from gridnav.registry import ALGORITHMS, register_algorithm
register_algorithm(replace(ALGORITHMS["astar"], name="astar8_plugin", summary="A* for 8 neighbours only (a plug-in)",
                           neighborhoods=(8,), corner_rules=("never",), cell_costs=False))
from gridnav.cli import main
main(sys.argv[1:])
"""


def test_the_page_offers_what_the_registry_declares(browser, map_path):
    proc = subprocess.Popen([sys.executable, "-c", PLUGIN_SERVER, "view", str(map_path), "--no-browser", "--port", "0"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        browser.get(proc.stdout.readline().split()[3])
        wait_for(browser, "return document.body.dataset.ready === '1'")
        algorithm = Select(browser.find_element(By.CSS_SELECTOR, "#config-a [name=algorithm]"))
        cells = [name for name, spec in gridnav.ALGORITHMS.items() if "cells" in spec.spaces]  # what the page plans
        assert [o.get_attribute("value") for o in algorithm.options] == cells + ["astar8_plugin"]
        Select(browser.find_element(By.CSS_SELECTOR, "#config-a [name=neighborhood]")).select_by_value("4")
        algorithm.select_by_value("astar8_plugin")
        neighborhood = browser.find_element(By.CSS_SELECTOR, "#config-a [name=neighborhood]")
        assert neighborhood.get_attribute("value") == "8"
        offered = {o.get_attribute("value"): o.is_enabled() for o in Select(neighborhood).options}
        assert offered == {"4": False, "8": True}
        corners = Select(browser.find_element(By.CSS_SELECTOR, "#config-a [name=corner_cutting]")).options
        assert [o.get_attribute("value") for o in corners if o.is_enabled()] == ["never"]
        notes = browser.find_element(By.CSS_SELECTOR, "#config-a .notes").text
        assert "a plug-in" in notes and "supports neighborhood 8 only: set to 8" in notes
        # painting a cost takes the uniform-cost plug-in off the menu
        browser.find_element(By.CSS_SELECTOR, "[name=tool][value=cost]").click()
        at_cell(browser, (128, 128)).click().perform()
        plugin = next(o for o in algorithm.options if o.get_attribute("value") == "astar8_plugin")
        assert not plugin.is_enabled() and "uniform-cost grids only" in plugin.get_attribute("title")
        assert algorithm.first_selected_option.get_attribute("value") == "astar"
        assert "switched to astar" in browser.find_element(By.CSS_SELECTOR, "#config-a .notes").text
    finally:
        proc.terminate()
        proc.communicate(timeout=30)
